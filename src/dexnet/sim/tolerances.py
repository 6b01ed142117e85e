"""Fixed numbers of the physics layer, each with the reason for its value.

Configurable quantities (friction, motion speeds, drop heights) live in
:mod:`dexnet.sim.config`; the numbers here are modelling choices that are not meant to be
tuned per experiment.
"""

from __future__ import annotations

#: Objects not in the world are parked this far above the table (meters), with collisions and
#: gravity switched off, so they never touch anything and never appear in poses.
PARK_HEIGHT = 50.0

#: Spacing between parked bodies (meters): keeps parked bodies apart in the broad phase.
PARK_SPACING = 2.0

#: Mass (kg) and rotational inertia (kg·m²) of each hand. With the servo bandwidth below a
#: 10 N load deflects the hand by 10 / (10 · 200²) = 2.5e-5 m.
HAND_MASS = 10.0
HAND_INERTIA = 0.05

#: Hand servo bandwidth (rad/s): gains kp = m ω², kv = 2 m ω (critically damped). ω·dt = 0.4
#: at 2 ms keeps the explicit stiffness term stable.
HAND_BANDWIDTH = 200.0

#: Mass of each parallel-jaw finger body and its joint armature (kg): light against the
#: object, heavy enough that the finger servo and joint limit are stable at a 2 ms step.
FINGER_MASS = 0.1

#: Reflected inertia of each finger drive (kg), as of a geared motor. MuJoCo's soft contacts
#: penetrate in proportion to force / effective mass: a 20 N squeeze sinks 0.074 mm into a
#: held box at 0.1 kg and 0.038 mm at 1 kg (measured).
FINGER_ARMATURE = 1.0

#: Time constant (s) of the finger limits, the finger coupling and the suction weld: two
#: timesteps at 2 ms, the stiffest MuJoCo integrates stably. Fingers closed on nothing pass
#: their limit by 0.03 mm; with MuJoCo's default 0.02 s by 0.5 mm (measured).
STIFF_TIMECONST = 0.004

#: Finger servo stiffness (N/m). The servo target is beyond the closed limit by
#: force_limit / gain, so the finger pushes with the full force limit until it touches.
FINGER_SERVO_GAIN = 2000.0

#: Finger joint damping (N·s/m): closes at about force_limit / damping = 0.1 m/s at 20 N,
#: slow enough not to knock objects away on contact.
FINGER_DAMPING = 200.0

#: Jaw closing runs at least this long (s): the fingers start at rest, so a speed test alone
#: would end the closing before it began.
FINGER_MIN_CLOSE_TIME = 0.05

#: Jaw-closing is done when the finger speed stays below this (m/s) ...
FINGER_REST_SPEED = 1e-3

#: ... for this many consecutive steps.
FINGER_REST_STEPS = 10

#: A grasp is lost when no step of this many (20 ms at 2 ms) had both fingers touching the
#: object: stiff soft contacts under a 20 N squeeze open for single steps while the object
#: stays put (revolve-04 in the tabletop benchmark: "lost" with 0.6 mm slip, measured).
GRIP_LOST_STEPS = 10

#: A contact counts as a collision only when penetration exceeds this (meters): deeper than
#: the soft-contact resting penetration of a 1 kg object (about 1e-4 m, measured), shallower
#: than any real collision.
COLLISION_DEPTH = 5e-4

#: The suction ring constraints are tested with this slack (wrench units): MuJoCo constraint
#: forces carry solver noise of this order on a static hold.
SUCTION_BREAK_SLACK = 1e-6

#: Consecutive steps the ring constraints must be violated before the seal breaks: one-step
#: spikes are contact impulses of the solver, not sustained loads.
SUCTION_BREAK_STEPS = 3

#: Bandwidth (rad/s) of each suction lip element on its spring: its reflected inertia
#: (joint armature) is k / ω², so ω·dt = 0.4 at 2 ms like the hand servos (MuJoCo integrates
#: joint stiffness explicitly); critically damped. 16 elements of the default 500 N/m
#: reflect 12.5 g each, a 0.016 N inertial load per element at the lift's 1.3 m/s².
LIP_BANDWIDTH = 200.0

#: Mass of each lip element body (kg); gravity-compensated, it only has to be nonzero.
LIP_MASS = 1e-4

#: Steps the suction cup rests after pressing, before the seal is judged (10 ms): the lip
#: elements, stopped with the hand, settle on the surface.
SUCTION_SETTLE_STEPS = 5
