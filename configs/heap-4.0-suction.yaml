# Dex-Net 4.0 suction GQ-CNN (thesis 8.3): trained from scratch on heap rollouts, the
# shipped single-object suction network's architecture; held out: whole rollouts.
training:
  architecture: fc-gqcnn-4.0-suction-32-sub
  split: heap
  epochs: 10
  lr_decay_rate: 0.86
