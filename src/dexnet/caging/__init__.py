"""Energy-bounded caging in the plane: EBCA-2D analysis and EBCS-2D synthesis (thesis ch. 6).

A planar part (a polygon, center of mass at its frame's origin) among fixed obstacle
polygons (a gripper's jaws, a cup) under a linear potential (gravity, or a quasi-static push):
:func:`escape_energy` bounds from below the energy the part needs to escape from a given pose;
:func:`synthesize` finds and ranks the part poses (equivalently gripper placements) that are
energy-bounded cages. Both sample the configuration space, certify forbidden samples with
exact penetration depths, build gudhi's weighted alpha shape, and read bounded free
components off the energy filtration. :func:`grid_escape_energy` is the independent judge: a
grid search for escape paths that never shares code with the algorithm.
"""

from dexnet.caging.escape import Escape, escape_analysis, escape_energy, in_collision
from dexnet.caging.grippers import GRIPPERS, four_finger_disc, parallel_jaws, u_cup, zymark_jaws
from dexnet.caging.polygons import Obstacles, Part, make_obstacles, make_part, mesh_silhouette
from dexnet.caging.potential import LinearPotential, gravity, push
from dexnet.caging.synthesis import Cage, Synthesis, push_directions, push_reachable, synthesize

__all__ = [
    "GRIPPERS",
    "Cage",
    "Escape",
    "LinearPotential",
    "Obstacles",
    "Part",
    "Synthesis",
    "escape_analysis",
    "escape_energy",
    "four_finger_disc",
    "gravity",
    "in_collision",
    "make_obstacles",
    "make_part",
    "mesh_silhouette",
    "parallel_jaws",
    "push",
    "push_directions",
    "push_reachable",
    "synthesize",
    "u_cup",
    "zymark_jaws",
]
