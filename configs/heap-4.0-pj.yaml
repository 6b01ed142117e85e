# Dex-Net 4.0 parallel-jaw GQ-CNN (thesis 8.3): trained from scratch on heap rollouts, the
# shipped single-object network's architecture. Data (27 min on 2 cores, 201,588 jaw rows):
#   dexnet generate heap-dataset heaps/ --episodes 48 --num-objects 20 --urdf-pool 760 \
#       --epsilon 0.1 --backend raycast --workers 2
# (the 60 training built-ins and random_urdfs 000-759; 760-799 stay unseen, for the
# calibration of benchmarks/model_calibration.py). Six passes; the learning rate ends at 5 %
# of its start (0.78^12). One torch thread, as the shipped weights were trained (ran beside
# the suction model). Held-out split: whole rollouts (heaps of training objects), for model
# choice only; the test is a heap dataset of held-out objects (`--objects test`) and the bin
# benchmark on held-out objects.
training:
  architecture: fc-gqcnn-4.0-pj-32-wide-sub
  split: heap
  epochs: 6
  lr_decay_rate: 0.78
  num_threads: 1
