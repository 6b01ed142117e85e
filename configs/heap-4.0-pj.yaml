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
# Labels: robust Ferrari-Canny > 0 (not the judge's 0.002) among the rows the heap judge's
# other checks passed. On heaps of training objects, grasps with quality in (0, 0.002] held in
# physics 67-100 % of the time: labels at 0 agree with physics on 81 % of 230 trials, at
# 0.002 on 64 %. Preferred on validation heaps in physics (benchmarks/heap_validation.py,
# seeds 7-9): the composite's success 71.2 % -> 75.9 %, every seed higher, the intervals
# overlapping; docs/benchmarks/2026-12-18/heaps-ranking/ says how the choice was made.
training:
  architecture: fc-gqcnn-4.0-pj-32-wide-sub
  label_threshold: 0.0
  split: heap
  epochs: 6
  lr_decay_rate: 0.78
  num_threads: 1
