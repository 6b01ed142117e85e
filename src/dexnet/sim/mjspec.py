"""Building the MuJoCo model: table, bin, grippers and objects (``mujoco.MjSpec``).

Names in the compiled model (used to look ids up after every compile):

- ``table`` (plane geom at z = 0), ``bin:<i>`` (four wall boxes);
- ``pj:hand`` on joints ``pj:joint:<x|y|z|rz|ry|rx>`` with servos ``pj:<kp|kv>:<joint>``,
  ``pj:palm``,
  ``pj:finger:<l|r>`` bodies/geoms with slide joints ``pj:joint:<l|r>`` and servos
  ``pj:servo:<l|r>``; the hand frame is the parallel-jaw grasp frame (DESIGN.md section 3);
- ``suction:hand`` (same joints and servos), geoms ``suction:cup``, ``suction:body`` and
  ``suction:housing``, lip bodies/geoms ``suction:lip:<i>`` on slide joints
  ``suction:lipjoint:<i>``; the hand frame has its origin at the cup's contact ring and z
  along the approach;
- ``obj:<i>`` bodies (free joint, geoms ``obj:<i>:<part>``) and their inactive suction welds
  ``suction:attach:<i>``.
"""

from __future__ import annotations

import numpy as np

from dexnet.grippers import ParallelJawGripper, SuctionGripper
from dexnet.sim import tolerances as tol
from dexnet.sim.config import BinConfig, PhysicsConfig
from dexnet.sim.errors import PhysicsUnavailableError

__all__ = [
    "add_bin",
    "add_object",
    "add_parallel_jaw",
    "add_suction",
    "add_table",
    "bin_mesh",
    "import_mujoco",
    "new_spec",
    "object_name",
]


def import_mujoco():
    """The ``mujoco`` module, or :class:`PhysicsUnavailableError` with an install hint."""
    try:
        import mujoco
    except ImportError as exc:
        raise PhysicsUnavailableError("dexnet.sim needs MuJoCo: pip install 'mujoco>=4.0'") from exc
    return mujoco


def object_name(index: int) -> str:
    """Body name of the ``index``-th object added to a world."""
    return f"obj:{index}"


def _stiff(physics: PhysicsConfig) -> float:
    """Time constant of stiff constraints: STIFF_TIMECONST, never under 2 timesteps."""
    return max(tol.STIFF_TIMECONST, 2.0 * physics.timestep)


def friction_vector(mu: float, physics: PhysicsConfig) -> list[float]:
    """MuJoCo geom friction (sliding μ, torsional length, rolling length).

    Parameters
    ----------
    mu : float
        Sliding friction coefficient (dimensionless).
    physics : PhysicsConfig
        ``torsional_radius`` (meters) and ``rolling_friction`` (meters).

    Returns
    -------
    list of float
        ``[mu, mu * 2/3 * torsional_radius, rolling_friction]``: μ, then two lengths in
        meters (the torsional one of a uniform disc contact patch).
    """
    return [mu, mu * 2.0 / 3.0 * physics.torsional_radius, physics.rolling_friction]


def new_spec(physics: PhysicsConfig):
    """An empty spec with the engine options of ``physics``."""
    mujoco = import_mujoco()
    spec = mujoco.MjSpec()
    spec.modelname = "dexnet"
    opt = spec.option
    opt.timestep = physics.timestep
    opt.gravity = [0.0, 0.0, -physics.gravity]
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.impratio = physics.impratio
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    opt.iterations = physics.solver_iterations
    opt.noslip_iterations = physics.noslip_iterations
    return spec


def _static_geom(spec, name: str, physics: PhysicsConfig):
    geom = spec.worldbody.add_geom()
    geom.name = name
    geom.friction = friction_vector(physics.friction_coef, physics)
    geom.condim = 4
    return geom


def add_table(spec, physics: PhysicsConfig) -> None:
    """The table: an infinite plane z = 0 (collision); 2 m square when drawn.

    Parameters
    ----------
    spec : mujoco.MjSpec
        Gets the static geom ``table`` (world frame).
    physics : PhysicsConfig
        Its friction (:func:`friction_vector` of ``friction_coef``).
    """
    mujoco = import_mujoco()
    geom = _static_geom(spec, "table", physics)
    geom.type = mujoco.mjtGeom.mjGEOM_PLANE
    geom.size = [1.0, 1.0, 0.05]


def bin_wall_boxes(config: BinConfig) -> list[tuple[tuple[float, float, float], np.ndarray]]:
    """(full size (3,), center (3,)) of the four walls, as in ``render.scene.bin_walls``."""
    lx, ly = config.inner_size
    t, h = config.thickness, config.height
    cx, cy = config.center
    layout = [
        ((lx + 2 * t, t, h), (0.0, 0.5 * (ly + t))),
        ((lx + 2 * t, t, h), (0.0, -0.5 * (ly + t))),
        ((t, ly, h), (0.5 * (lx + t), 0.0)),
        ((t, ly, h), (-0.5 * (lx + t), 0.0)),
    ]
    return [(size, np.array([cx + dx, cy + dy, 0.5 * h])) for size, (dx, dy) in layout]


def bin_mesh(config: BinConfig):
    """The bin walls as one trimesh, world frame (``dexnet.render.scene.bin_walls``)."""
    from dexnet.render.scene import bin_walls

    return bin_walls(config.inner_size, config.height, config.thickness, config.center)


def add_bin(spec, config: BinConfig, physics: PhysicsConfig) -> None:
    """Four static wall boxes standing on the table.

    Parameters
    ----------
    spec : mujoco.MjSpec
        Gets the static geoms ``bin:0`` … ``bin:3`` (world frame, :func:`bin_wall_boxes`).
    config : BinConfig
        Inner size, wall height and thickness (meters) and center (world x, y, meters).
    physics : PhysicsConfig
        The walls' friction (:func:`friction_vector` of ``friction_coef``).
    """
    mujoco = import_mujoco()
    for i, (size, center) in enumerate(bin_wall_boxes(config)):
        geom = _static_geom(spec, f"bin:{i}", physics)
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = 0.5 * np.asarray(size)
        geom.pos = center


#: The hand's joints, outermost first: slides along world x, y, z, then hinges z, y, x, so
#: the joint values are the hand position and its z-y-x Euler angles.
HAND_JOINTS = (
    ("x", "slide", (1, 0, 0)),
    ("y", "slide", (0, 1, 0)),
    ("z", "slide", (0, 0, 1)),
    ("rz", "hinge", (0, 0, 1)),
    ("ry", "hinge", (0, 1, 0)),
    ("rx", "hinge", (1, 0, 0)),
)


def _hand(spec, prefix: str, physics: PhysicsConfig):
    """A hand on six servoed joints (position + velocity feed-forward, see :mod:`hands`).

    Servo gains put the tracking bandwidth at :data:`~tolerances.HAND_BANDWIDTH`; contacts
    see the hand's true joint velocities, so held objects do not creep (they do when a free
    body's state is overwritten each step, measured).
    """
    mujoco = import_mujoco()
    body = spec.worldbody
    w = tol.HAND_BANDWIDTH
    for name, kind, axis in HAND_JOINTS:
        body = body.add_body()
        body.name = f"{prefix}:link:{name}"
        body.gravcomp = 1.0
        body.explicitinertial = True
        body.mass, body.inertia = 1e-3, [1e-6] * 3
        joint = body.add_joint()
        joint.name = f"{prefix}:joint:{name}"
        joint.type = mujoco.mjtJoint.mjJNT_SLIDE if kind == "slide" else mujoco.mjtJoint.mjJNT_HINGE
        joint.axis = list(axis)
        inertia = tol.HAND_MASS if kind == "slide" else tol.HAND_INERTIA
        for role, gain in (("kp", inertia * w * w), ("kv", 2.0 * inertia * w)):
            servo = spec.add_actuator()
            servo.name = f"{prefix}:{role}:{name}"
            servo.trntype = mujoco.mjtTrn.mjTRN_JOINT
            servo.target = joint.name
            if role == "kp":
                servo.set_to_position(kp=gain)
            else:
                servo.set_to_velocity(kv=gain)
    hand = body.add_body()
    hand.name = f"{prefix}:hand"
    hand.gravcomp = 1.0
    hand.explicitinertial = True
    hand.mass = tol.HAND_MASS
    hand.inertia = [tol.HAND_INERTIA] * 3
    return hand


def _box_geom(body, name: str, box, physics: PhysicsConfig):
    mujoco = import_mujoco()
    geom = body.add_geom()
    geom.name = name
    geom.type = mujoco.mjtGeom.mjGEOM_BOX
    geom.size = 0.5 * np.asarray(box.size)
    geom.pos = np.asarray(box.center)
    geom.friction = friction_vector(physics.friction_coef, physics)
    geom.condim = 4
    return geom


def add_parallel_jaw(spec, gripper: ParallelJawGripper, physics: PhysicsConfig) -> None:
    """Palm and two force-limited fingers in the grasp frame, coupled to close symmetrically.

    The finger boxes are ``gripper.collision_boxes(swept=False)`` at ``max_width``; joint
    value q is each finger's closing travel, so the opening is ``max_width - 2 q``.

    Parameters
    ----------
    spec : mujoco.MjSpec
        Gets the ``pj:`` hand, fingers, servos and their coupling (names: module docstring).
    gripper : ParallelJawGripper
        Box geometry and widths (meters) and the finger servos' force limit (newtons).
    physics : PhysicsConfig
        Friction and timestep (stiffness of the joint limits and the coupling).
    """
    mujoco = import_mujoco()
    hand = _hand(spec, "pj", physics)
    left, right, palm = gripper.collision_boxes(gripper.max_width, swept=False)
    _box_geom(hand, "pj:palm", palm, physics)
    travel = 0.5 * (gripper.max_width - gripper.min_width)
    for side, box, sign in (("l", left, 1.0), ("r", right, -1.0)):
        finger = hand.add_body()
        finger.name = f"pj:finger:{side}"
        finger.gravcomp = 1.0
        finger.explicitinertial = True
        finger.mass = tol.FINGER_MASS
        finger.inertia = [1e-5, 1e-5, 1e-5]
        joint = finger.add_joint()
        joint.name = f"pj:joint:{side}"
        joint.type = mujoco.mjtJoint.mjJNT_SLIDE
        joint.axis = [sign, 0.0, 0.0]  # +q moves the finger towards the jaw center
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.range = [0.0, travel]
        joint.damping = [tol.FINGER_DAMPING, 0.0, 0.0]
        joint.armature = tol.FINGER_ARMATURE
        joint.solref_limit = [_stiff(physics), 1.0]
        _box_geom(finger, f"pj:finger:{side}", box, physics)
        servo = spec.add_actuator()
        servo.name = f"pj:servo:{side}"
        servo.trntype = mujoco.mjtTrn.mjTRN_JOINT
        servo.target = joint.name
        servo.set_to_position(kp=tol.FINGER_SERVO_GAIN)
        servo.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        servo.forcerange = [-gripper.force_limit, gripper.force_limit]
    couple = spec.add_equality()
    couple.name = "pj:couple"
    couple.type = mujoco.mjtEq.mjEQ_JOINT
    couple.objtype = mujoco.mjtObj.mjOBJ_JOINT
    couple.name1, couple.name2 = "pj:joint:l", "pj:joint:r"
    couple.data = np.array([0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0], dtype=np.float64)
    couple.solref = [_stiff(physics), 1.0]
    exclude = spec.add_exclude()
    exclude.bodyname1, exclude.bodyname2 = "pj:finger:l", "pj:finger:r"


def add_suction(spec, cup: SuctionGripper, physics: PhysicsConfig) -> None:
    """The suction hand in the cup frame: two cup models and the housing behind them.

    - ``suction:cup``: a rigid cylinder of the ring radius and cone height, front face on
      the ring plane (z = 0), for the ``analytic`` judge;
    - for the ``physics`` judge, the lip: ``lip_elements`` bodies ``suction:lip:<i>`` on the
      ring, each a sphere whose front point is its body origin (on z = 0 at rest) on a slide
      joint ``suction:lipjoint:<i>`` along -z (q = how far it is pushed back, 0 … lip_travel)
      with a spring of ``lip_stiffness / lip_elements``; and ``suction:body``, the rigid cup
      behind the lip, front face at z = -lip_travel.

    The lip and the cup body collide only while a ``physics``-judged trial has switched them
    on and the rigid cup off (:func:`dexnet.sim.suction_physics.use_judge`); the housing
    collides always.

    Parameters
    ----------
    spec : mujoco.MjSpec
        Gets the ``suction:`` hand, cup, body, housing and lip (names: module docstring).
    cup : SuctionGripper
        Ring radius, cone height and housing size, meters.
    physics : PhysicsConfig
        Friction, timestep and the lip model (``physics.suction_cup``: element count,
        travel and radius in meters, stiffness in N/m, damping in N·s/m).
    """
    mujoco = import_mujoco()
    hand = _hand(spec, "suction", physics)
    lip = physics.suction_cup
    body_back = max(cup.height, lip.lip_travel + 0.001)
    for name, radius, front, back in (
        ("suction:cup", cup.radius, 0.0, cup.height),
        ("suction:body", cup.radius, lip.lip_travel, body_back),
        ("suction:housing", cup.housing_radius, cup.height, cup.height + cup.housing_length),
    ):
        geom = hand.add_geom()
        geom.name = name
        geom.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        geom.size = [radius, 0.5 * (back - front), 0.0]
        geom.pos = [0.0, 0.0, -0.5 * (front + back)]
        geom.friction = friction_vector(physics.friction_coef, physics)
        geom.condim = 4
        if name == "suction:body":  # off until a physics-judged trial switches it on
            geom.contype = geom.conaffinity = 0
    k = lip.lip_stiffness / lip.lip_elements
    reflected = k / tol.LIP_BANDWIDTH**2  # see tolerances.LIP_BANDWIDTH
    for i in range(lip.lip_elements):
        angle = 2.0 * np.pi * i / lip.lip_elements  # counterclockwise about the cup axis
        element = hand.add_body()
        element.name = f"suction:lip:{i}"
        element.pos = [cup.radius * np.cos(angle), cup.radius * np.sin(angle), 0.0]
        element.gravcomp = 1.0
        element.explicitinertial = True
        element.mass, element.inertia = tol.LIP_MASS, [1e-9] * 3
        joint = element.add_joint()
        joint.name = f"suction:lipjoint:{i}"
        joint.type = mujoco.mjtJoint.mjJNT_SLIDE
        joint.axis = [0.0, 0.0, -1.0]  # +q pushes the element back into the cup
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.range = [0.0, lip.lip_travel]
        joint.stiffness = [k, 0.0, 0.0]
        joint.springref = 0.0
        joint.armature = reflected
        joint.damping = [lip.lip_damping / lip.lip_elements, 0.0, 0.0]
        joint.solref_limit = [_stiff(physics), 1.0]
        geom = element.add_geom()
        geom.name = f"suction:lip:{i}"
        geom.type = mujoco.mjtGeom.mjGEOM_SPHERE
        geom.size = [lip.lip_radius, 0.0, 0.0]
        geom.pos = [0.0, 0.0, -lip.lip_radius]
        geom.mass = 0.0
        # the lip governs its contacts: condim 3 (the ring's torsion comes from the
        # elements' sliding friction at radius r), object-like softness; the trial sets
        # the sliding μ to the touched object's
        geom.priority = 2
        geom.condim = 3
        geom.friction = [physics.friction_coef, 0.0, 0.0]
        geom.solref = [physics.contact_timeconst, 1.0]
        geom.solimp = [*physics.contact_impedance, 0.001, 0.5, 2.0]
        geom.contype = geom.conaffinity = 0  # off until a physics-judged trial


#: Collision bits of an active lip element: it collides with everything of contype 1 (table,
#: bin, objects) but not with the other elements (contype 2 & conaffinity 1 = 0).
LIP_CONTYPE, LIP_CONAFFINITY = 2, 1


def add_object(
    spec,
    index: int,
    parts: tuple[np.ndarray, ...],
    mass: float,
    center_of_mass: np.ndarray,
    inertia: np.ndarray,
    friction_coef: float,
    physics: PhysicsConfig,
    park,
) -> int:
    """A free rigid body with one convex mesh geom per part, and its inactive suction weld.

    Parameters
    ----------
    parts : tuple of (k, 3) float64
        Convex part vertices, meters, object frame (the body frame is the object frame).
    mass : float
        Kilograms.
    center_of_mass : (3,) float64
        Meters, object frame.
    inertia : (3, 3) float64
        About the center of mass, kg·m², object-frame axes.

    Returns
    -------
    int
        Number of geoms added (degenerate flat parts are skipped).
    """
    mujoco = import_mujoco()
    name = object_name(index)
    body = spec.worldbody.add_body()
    body.name = name
    body.pos = np.asarray(park, dtype=np.float64)
    body.add_freejoint()
    body.explicitinertial = True
    body.mass = float(mass)
    body.ipos = np.asarray(center_of_mass, dtype=np.float64)
    tensor = np.asarray(inertia, dtype=np.float64)
    body.fullinertia = [tensor[i, j] for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))]
    added = 0
    for k, vertices in enumerate(parts):
        centered = vertices - vertices.mean(axis=0)
        if len(vertices) < 4 or np.linalg.matrix_rank(centered, tol=1e-7) < 3:
            continue  # a flat sliver has no volume; the engine cannot collide it
        mesh = spec.add_mesh()
        mesh.name = f"{name}:{k}"
        mesh.uservert = np.asarray(vertices, dtype=np.float32).reshape(-1).tolist()
        geom = body.add_geom()
        geom.name = f"{name}:{k}"
        geom.type = mujoco.mjtGeom.mjGEOM_MESH
        geom.meshname = mesh.name
        geom.friction = friction_vector(friction_coef, physics)
        geom.condim = 6
        geom.priority = 1  # the object's friction governs its contacts with grippers and table
        geom.solref = [physics.contact_timeconst, 1.0]
        geom.solimp = [*physics.contact_impedance, 0.001, 0.5, 2.0]
        geom.mass = 0.0
        added += 1
    weld = spec.add_equality()
    weld.name = f"suction:attach:{index}"
    weld.type = mujoco.mjtEq.mjEQ_WELD
    weld.objtype = mujoco.mjtObj.mjOBJ_BODY
    weld.name1, weld.name2 = "suction:hand", name
    weld.active = False
    weld.data = np.array([0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0], dtype=np.float64)
    weld.solref = [_stiff(physics), 1.0]
    return added
