"""Plots and images (matplotlib, Agg backend, imported on use): every figure of dexnet.

- :mod:`~dexnet.viz.plans`: depth images with planned grasps (CLI, service, demo);
- :mod:`~dexnet.viz.depth`: rendered depth images and masks;
- :mod:`~dexnet.viz.datasets`: a training dataset's card figure;
- :mod:`~dexnet.viz.learning`: training curves, ROC, precision-recall, reliability;
- :mod:`~dexnet.viz.bench`: benchmark success rates and cumulative successes;
- :mod:`~dexnet.viz.grasps`, :mod:`~dexnet.viz.meshes`, :mod:`~dexnet.viz.object_report`:
  objects and mesh grasps; :mod:`~dexnet.viz.caging`: EBCS-2D cages and persistence;
  :mod:`~dexnet.viz.gpis`: Gaussian process implicit surfaces and their grasps.

The packages that write reports (``learn``, ``bench``, ``data``, ``commands``) call these;
nothing here is imported by a lower layer at import time.
"""
