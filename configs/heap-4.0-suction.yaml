# Dex-Net 4.0 suction GQ-CNN (thesis 8.3): trained from scratch on heap rollouts, the
# parallel-jaw network's width (fc-gqcnn-4.0-suction-32-wide-sub, 187,618 parameters; the
# narrow 41,602-parameter network shipped before 2026-12-18 ranks held-out rollouts worse:
# validation AP 0.509 vs 0.527, top-1 per image 0.40 vs 0.58; see
# docs/benchmarks/2026-12-18/heaps-ranking/). Data: the heap dataset of
# configs/heap-4.0-pj.yaml (309,253 cup rows). Four passes; the learning rate ends at 5 % of
# its start (0.69^8). One torch thread, as the shipped weights were trained. Held-out split:
# whole rollouts, for model choice only.
training:
  architecture: fc-gqcnn-4.0-suction-32-wide-sub
  split: heap
  epochs: 4
  lr_decay_rate: 0.69
  num_threads: 1
