"""The physics judge of suction grasps: a compliant lip, contacts that seal, a vacuum force.

Nothing here calls the analytic models that label the training data (the spring seal of
thesis 7.2.1, the suction-ring wrench limits of 7.2.2). The cup is simulated:

- **Lip.** ``SuctionCupPhysics.lip_elements`` spheres on the cup's ring, each on a spring
  along the cup axis (:func:`dexnet.sim.mjspec.add_suction`), conform to the surface as the
  cup presses on; the rigid cup body stops them after ``lip_travel``.
- **Seal.** While the approach presses the lip ``TrialConfig.suction_press`` past first
  touch, MuJoCo's contacts decide: the seal forms when every lip element is within
  ``seal_gap`` of one object (an edge, a rod or a neighbour leaves elements in the air).
  The vacuum runs from the approach on (``suction_vacuum_on_approach``), so it pulls from
  the step the lip first closes; the seal must still be closed when the press ends.
- **Vacuum.** While sealed, the pressure difference ΔP acts on the object over the area
  inside the lip: a force ΔP·A along the lip ring's area vector (toward the cup), applied
  at the ring's centroid each step (``xfrc_applied``), and the opposite force on the hand.
  The lip elements push back with their springs and carry the friction.
- **Hold.** Whether the object stays attached follows from those forces under gravity and
  the lift and transport motions: when the load tilts or slides the object until some lip
  element's gap exceeds ``seal_gap`` for ``seal_break_steps`` steps, air leaks in, the
  vacuum is switched off, and the object falls.

For a load hanging below the cup the hand calculation is: the springs share the net pull
ΔP·A - m g, and a moment M about the ring center relieves the elements on one side until
the first one lifts off at M = (ΔP·A - m g)·r/2 (linear springs; a rigid ring tipping about
its edge would hold twice that). tests/sim/test_suction_physics.py measures it.
"""

from __future__ import annotations

import numpy as np

from dexnet.sim import tolerances as tol
from dexnet.sim.contact_queries import owner_name
from dexnet.sim.hands import smooth_path
from dexnet.sim.mjspec import LIP_CONAFFINITY, LIP_CONTYPE
from dexnet.sim.model_ids import HOUSING
from dexnet.sim.outcome import GraspOutcome
from dexnet.sim.trials import approach_with_cup
from dexnet.sim.world import PhysicsWorld

__all__ = ["CupLip", "execute_physics", "use_judge"]


class CupLip:
    """Model indices of the suction cup's lip in a compiled world, and what it does.

    Parameters
    ----------
    world : PhysicsWorld
        Look-ups are valid until the world recompiles (an object is added).
    """

    def __init__(self, world: PhysicsWorld):
        mj, model = world._mujoco, world.model
        self.world, self._mujoco = world, mj
        self.params = world.config.physics.suction_cup
        n = self.params.lip_elements
        geom, body, joint = mj.mjtObj.mjOBJ_GEOM, mj.mjtObj.mjOBJ_BODY, mj.mjtObj.mjOBJ_JOINT
        self.geoms = np.array([mj.mj_name2id(model, geom, f"suction:lip:{i}") for i in range(n)])
        self.bodies = np.array([mj.mj_name2id(model, body, f"suction:lip:{i}") for i in range(n)])
        joints = [mj.mj_name2id(model, joint, f"suction:lipjoint:{i}") for i in range(n)]
        if min(self.geoms.min(), self.bodies.min(), min(joints)) < 0:
            raise KeyError(f"the model has no suction lip of {n} elements")
        self.qpos = model.jnt_qposadr[joints]
        self.dof = model.jnt_dofadr[joints]
        self.body_geom = mj.mj_name2id(model, geom, "suction:body")
        self.hand_body = world.ids.suction_hand.body
        self.element_of = np.full(model.ngeom, -1)
        self.element_of[self.geoms] = np.arange(n)
        # the polygon of n elements encloses n/2 r² sin(2π/n); scale its area to π r²
        self._area_scale = np.pi / (0.5 * n * np.sin(2.0 * np.pi / n))

    # ----------------------------------------------------------------- state
    def reset(self) -> None:
        """Lip elements at rest (uncompressed)."""
        self.world.data.qpos[self.qpos] = 0.0
        self.world.data.qvel[self.dof] = 0.0

    def set_friction(self, mu: float) -> None:
        """Sliding μ of the lip's contacts (the lip's geoms take priority over objects')."""
        self.world.model.geom_friction[self.geoms, 0] = mu

    def compression(self) -> np.ndarray:
        """(n,) float64: how far each element is pushed back, m."""
        return self.world.data.qpos[self.qpos].copy()

    def tips(self) -> np.ndarray:
        """(n, 3) float64 front points of the elements (their body origins), world frame."""
        return self.world.data.xpos[self.bodies].copy()

    def sealed(self, index: int) -> np.ndarray:
        """(n,) bool: which elements are within ``seal_gap`` of object ``index`` now.

        Elements in contact with the object (MuJoCo's contacts) seal; for the others the
        engine's signed distance to the object's geoms decides (geoms are not given a
        contact margin: MuJoCo's margin contacts of meshes report a penetrating sphere at
        the margin distance at times, measured).
        """
        world = self.world
        data, model = world.data, world.model
        out = np.zeros(len(self.geoms), dtype=bool)
        ncon = data.ncon
        if ncon:
            geom = data.contact.geom[:ncon]
            first = self.element_of[geom[:, 0]]
            element = np.where(first >= 0, first, self.element_of[geom[:, 1]])
            other = np.where(first >= 0, geom[:, 1], geom[:, 0])
            ok = (element >= 0) & (world.ids.geom_owner[other] == index)
            out[element[ok]] = True
        if out.all():
            return out
        gap = self.params.seal_gap
        for element in np.flatnonzero(~out):
            for part in world.ids.objects[index].geoms:
                # beyond distmax the engine returns distmax: ask for twice the gap
                d = self._mujoco.mj_geomDistance(
                    model, data, self.geoms[element], part, 2.0 * gap, None
                )
                if d <= gap:
                    out[element] = True
                    break
        return out

    def touched_by(self) -> dict[int, int]:
        """``{owner code: number of elements}`` in contact with each thing now."""
        data = self.world.data
        found: dict[int, set[int]] = {}
        for a, b in data.contact.geom[: data.ncon]:
            for lip_geom, other in ((a, b), (b, a)):
                element = self.element_of[lip_geom]
                if element >= 0:
                    owner = int(self.world.ids.geom_owner[other])
                    found.setdefault(owner, set()).add(int(element))
        return {owner: len(elements) for owner, elements in found.items()}

    # ----------------------------------------------------------------- vacuum
    def vacuum_force(self) -> tuple[np.ndarray, np.ndarray]:
        """Force (3,) N on the sealed object and where it acts (3,) m, world frame.

        ΔP times the area vector of the lip ring (toward the cup), at the ring's centroid.
        """
        p = self.tips()
        area = 0.5 * np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0) * self._area_scale
        return -self.params.vacuum_pressure * area, p.mean(axis=0)

    def apply_vacuum(self, index: int) -> None:
        """Set this step's vacuum force on object ``index`` and its reaction on the hand."""
        data = self.world.data
        body = self.world.ids.objects[index].body
        force, at = self.vacuum_force()
        data.xfrc_applied[body, :3] = force
        data.xfrc_applied[body, 3:] = np.cross(at - data.xipos[body], force)
        data.xfrc_applied[self.hand_body, :3] = -force
        data.xfrc_applied[self.hand_body, 3:] = np.cross(at - data.xipos[self.hand_body], -force)

    def release(self, index: int | None = None) -> None:
        """Vacuum off: no applied force on the hand (and on object ``index``)."""
        data = self.world.data
        data.xfrc_applied[self.hand_body] = 0.0
        if index is not None:
            data.xfrc_applied[self.world.ids.objects[index].body] = 0.0


def use_judge(world: PhysicsWorld, physics: bool) -> CupLip:
    """Switch the cup model: lip and cup body (``physics``) or the rigid analytic cup.

    Parameters
    ----------
    world : PhysicsWorld
        Its model's collision masks of the cup geoms are changed in place.
    physics : bool
        True: the lip elements and the cup body collide and the rigid cup does not;
        False: the reverse.

    Returns
    -------
    CupLip
        The lip's geoms and bodies (its owner codes relabeled as the cup's).
    """
    lip = CupLip(world)
    model = world.model
    on_type, on_aff = (LIP_CONTYPE, LIP_CONAFFINITY) if physics else (0, 0)
    model.geom_contype[lip.geoms] = on_type
    model.geom_conaffinity[lip.geoms] = on_aff
    # the broad phase filters by body masks, compiled as the OR of the body's geoms (0: off)
    model.body_contype[lip.bodies] = on_type
    model.body_conaffinity[lip.bodies] = on_aff
    model.geom_contype[lip.body_geom] = model.geom_conaffinity[lip.body_geom] = int(physics)
    world._set_cup_collisions(not physics)
    return lip


def execute_physics(world: PhysicsWorld, T_world_cup: np.ndarray) -> GraspOutcome:
    """Approach, press, seal, evacuate, lift and transport with the simulated lip.

    Parameters
    ----------
    world : PhysicsWorld
    T_world_cup : (4, 4) float
        Cup frame at the target (``suction_trial.cup_frame``): origin on the target point,
        z along the approach, world frame.

    Returns
    -------
    GraspOutcome
    """
    cfg = world.config.trial
    lip = use_judge(world, physics=True)
    n = len(lip.geoms)
    T = np.asarray(T_world_cup, dtype=np.float64)
    v = T[:3, 2]
    lip.reset()
    lip.set_friction(world.config.physics.friction_coef)
    trial, index = approach_with_cup(world, T)
    if isinstance(index, GraspOutcome):
        return index

    def housing_hit():
        hit = trial.collision(parts=(HOUSING,))
        return ("collision", f"the approach hit the {hit} with the housing") if hit else None

    key = owner_name(world, index)
    lip.set_friction(world.friction_coef(key))
    press = trial.position + cfg.suction_press * v
    path = smooth_path(trial.position, press, cfg.approach_speed, world.timestep)
    still = np.repeat(press[None], tol.SUCTION_SETTLE_STEPS, axis=0)

    def pressing():
        hit = housing_hit()
        if hit or not cfg.suction_vacuum_on_approach:
            return hit
        if lip.sealed(index).all():  # the lip is closed all around: the vacuum pulls
            lip.apply_vacuum(index)
        else:
            lip.release(index)
        return None

    try:
        event = trial.follow(np.concatenate([path, still]), pressing)
    except BaseException:
        lip.release(index)
        raise
    if event:
        lip.release(index)
        return trial.finish(False, "collision", event[1], index)

    sealed = lip.sealed(index)
    if not sealed.all():
        lip.release(index)
        others = {owner_name(world, o): k for o, k in lip.touched_by().items() if o != index and k}
        also = "".join(f", {k} on the {name}" for name, k in others.items())
        detail = f"on {key}: {int(sealed.sum())} of {n} lip elements touch it{also}"
        return trial.finish(False, "no_seal", detail, index)

    strikes = [0]

    def seal_holds():
        sealed = lip.sealed(index)
        strikes[0] = 0 if sealed.all() else strikes[0] + 1
        if strikes[0] >= lip.params.seal_break_steps:
            lip.release(index)
            return f"{n - int(sealed.sum())} of {n} lip elements lost contact"
        lip.apply_vacuum(index)
        return None

    lip.apply_vacuum(index)
    T_hand_obj = trial.relative_pose(index)
    try:
        evacuate = np.repeat(press[None], round(cfg.suction_evacuation_time / world.timestep), 0)
        failure = trial.follow(evacuate, seal_holds)
        if failure:
            failure = ("evacuation", failure)
        else:
            trial.mark_heights()
            failure = trial.carry(per_step=seal_holds, shake=cfg.suction_shake)
    finally:
        lip.release(index)
    slip = float(np.linalg.norm(trial.relative_pose(index)[:3, 3] - T_hand_obj[:3, 3]))
    if failure:
        phase, detail = failure
        return trial.finish(False, "seal_broke", f"{detail} during {phase}", index, slip)
    lifted = trial.lifted()
    if lifted - {index}:
        names = ", ".join(owner_name(world, i) for i in sorted(lifted))
        return trial.finish(False, "multiple_objects", f"lifted {names}", index, slip)
    if index not in lifted:
        return trial.finish(False, "dropped", "not lifted clear (caught on something)", index, slip)
    done = "lift, transport and shake" if cfg.suction_shake else "lift and transport"
    return trial.finish(True, "held", f"held after {done}", index, slip)
