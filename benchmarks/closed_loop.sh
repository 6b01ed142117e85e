#!/usr/bin/env bash
# The full closed-loop benchmark runs of issue 9 (thesis Tables 4.3, 5.2, 7.3, Fig. 8.5), in
# simulation, with the shipped models. Resumable: rerun the same command to continue.
#   bash benchmarks/closed_loop.sh [OUT]        (default OUT=runs; ~1 h on 2 cores)
set -euo pipefail
OUT=${1:-runs}
SEED=0
# single objects on a table: every policy, 200 trials each, held-out built-ins and household
dexnet bench tabletop --trials 200 --seed "$SEED" --out "$OUT/tabletop-builtin"
dexnet bench tabletop --trials 200 --seed "$SEED" --source household --out "$OUT/tabletop-household" \
  --policies random,igq,planarity-centroid,composite,gqcnn-pj,gqcnn-suction,composite-gqcnn,oracle,oracle-suction
# bin picking: 5 heaps of each size per policy
for n in 5 10 20; do
  dexnet bench bin --episodes 5 --num-objects "$n" --seed "$SEED" --out "$OUT/bin-$n" \
    --policies random,igq,planarity-centroid,gqcnn-pj,gqcnn-suction,composite-gqcnn,oracle
done
