# Dex-Net 4.0 suction GQ-CNN (thesis 8.3): trained from scratch on heap rollouts, the
# shipped single-object suction network's architecture. Data: the heap dataset of
# configs/heap-4.0-pj.yaml (309,253 cup rows). Four passes; the learning rate ends at 5 % of
# its start (0.69^8). One torch thread, as the shipped weights were trained. Held-out split:
# whole rollouts, for model choice only.
training:
  architecture: fc-gqcnn-4.0-suction-32-sub
  split: heap
  epochs: 4
  lr_decay_rate: 0.69
  num_threads: 1
