# Dex-Net 2.1 (thesis 5.2.2) on the second heap data set (`--urdf-pool 760`): the shipped
# single-object parallel-jaw GQ-CNN with its convolutions frozen and its fully connected
# layers fine-tuned; the schedule of configs/heap-4.0-pj.yaml. Not shipped: on validation
# its AP (0.626) is below the from-scratch dexnet-4.0-pj's (0.667). Held out: whole rollouts.
training:
  architecture: fc-gqcnn-4.0-pj-32-wide-sub
  init_model: models/fc-gqcnn-4.0-pj-32-wide-sub
  freeze_conv: true
  split: heap
  epochs: 6
  lr_decay_rate: 0.78
  num_threads: 1
