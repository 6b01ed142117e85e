"""Counterfactual: tabletop suction policies with 0.1 kg objects, not the 0.25 kg payload."""

import sys

from dexnet.bench.tabletop import TabletopConfig, run_tabletop
from dexnet.sim.config import PhysicsConfig, SimConfig

mass = float(sys.argv[1])
cfg = TabletopConfig(trials=100, sim=SimConfig(physics=PhysicsConfig(object_mass=mass)))
r = run_tabletop(f"/tmp/tt/mass-{mass}", cfg, ["oracle-suction", "planarity-centroid"])
print(open(f"/tmp/tt/mass-{mass}/report.md").read()[:3000])
