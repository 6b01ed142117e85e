# Dex-Net 4.0 parallel-jaw GQ-CNN (thesis 8.3): trained from scratch on heap rollouts
# (`dexnet generate heap-dataset`), the shipped single-object network's architecture.
# Held-out split: whole rollouts (heaps of training objects), for model choice only; the
# test is the bin benchmark on held-out objects.
training:
  architecture: fc-gqcnn-4.0-pj-32-wide-sub
  split: heap
  epochs: 10
  lr_decay_rate: 0.86
