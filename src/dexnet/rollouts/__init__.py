"""Supervisor rollouts in the bin world that label training data (Dex-Net 2.1 / 4.0 heaps).

The top layer over :mod:`dexnet.bench` (the heap world, its judge and supervisor),
:mod:`dexnet.policy` (the image candidate samplers) and :mod:`dexnet.data` (the shards):
:mod:`dexnet.rollouts.heap_dataset` rolls out noisy supervisor episodes, labels every
candidate with the full-state judge and packs both grippers' datasets. It lives above the
packages it combines, so none of them imports it.
"""
