"""Typed configuration of the physics layer; defaults are thesis values where it gives them.

Every model is frozen and rejects unknown keys. Lengths are meters, times seconds, forces
newtons. World frame: z up, table plane z = 0 (DESIGN.md section 3).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator

from dexnet.config import DexnetModel
from dexnet.grippers.suction import HOLDING_PRESSURE

__all__ = [
    "BinConfig",
    "DecompositionConfig",
    "HeapConfig",
    "PhysicsConfig",
    "SettleConfig",
    "SimConfig",
    "SuctionCupPhysics",
    "TrialConfig",
]


class SuctionCupPhysics(DexnetModel):
    """The simulated suction cup: a compliant lip on springs, and the vacuum it holds.

    The cup's ring (``SuctionGripper.radius``) is ``lip_elements`` small spheres, each on a
    spring-loaded slide along the cup axis (the bellows). A seal forms when every element
    touches one object; while sealed the pressure difference pulls the object into the cup
    with ΔP times the area inside the lip (:mod:`dexnet.sim.suction_physics`).
    """

    vacuum_pressure: float = Field(
        HOLDING_PRESSURE,
        gt=0,
        description="Pressure difference ΔP across the sealed cup, Pa. The thesis gives the "
        "hardware, not the vacuum: a 15 mm single-bellows cup on a VacMotion VM5-NC with a "
        "payload of about 0.9 kg [7.5.2]. A holding force ΔP·π r² equal to that payload "
        "(0.9 kg × 9.81 = 8.8 N at r = 7.5 mm) needs 50 kPa, a relative vacuum of 50 % "
        "(cup makers rate holding forces at 60 %). The thesis's analytic V = 250 N [7.7.1] "
        "would need 1.4 MPa, 14 atmospheres, over that cup; the analytic cup now takes its "
        "V and κ from this pressure (dexnet.grippers.suction.ring_limits).",
    )
    lip_elements: int = Field(
        16,
        ge=6,
        description="Spheres on the lip ring. 16 on a 7.5 mm ring are 2.9 mm apart with gaps "
        "of 0.5 mm between 1.2 mm spheres, so no edge or rod fits between two of them.",
    )
    lip_radius: float = Field(
        0.0012, gt=0, description="Radius of each lip sphere, m (the lip's thickness)."
    )
    lip_travel: float = Field(
        0.005,
        gt=0,
        description="How far a lip element can be pushed back before the rigid cup body "
        "behind it touches, m: the stroke of a 15 mm single bellows (not in the thesis).",
    )
    lip_stiffness: float = Field(
        8000.0,
        gt=0,
        description="Axial stiffness of the whole lip ring, N/m, shared equally by the "
        "elements. Not in the thesis; chosen so the vacuum force alone (8.8 N) compresses "
        "the ring by 1.1 mm, a fifth of its travel. With linear springs the torque at which "
        "the lip peels, (ΔP·A - load)·r/2, does not depend on this stiffness; it sets how "
        "far the object tilts before. Measured on a 0.25 kg bar (hand calculation 8.2 mm): it "
        "peels between 7.5 and 8.75 mm off its COM at 8000 N/m, between 8.75 and 10 mm at "
        "4000 and at 16000 N/m (damping scaled alike).",
    )
    lip_damping: float = Field(
        80.0,
        gt=0,
        description="Axial damping of the whole lip ring, N·s/m, shared by the elements. Not "
        "in the thesis; with a 0.25 kg load on the 8000 N/m ring the axial mode is damped "
        "at 0.9 of critical (silicone bellows do not ring).",
    )
    seal_gap: float = Field(
        0.0005,
        gt=0,
        description="A lip element seals while its gap to the surface is at most this, m: "
        "10 % of the lip travel, as the analytic seal allows 10 % spring stretch [7.6]. "
        "Closer is a seal (the lip edge conforms), wider lets air in.",
    )
    seal_break_steps: int = Field(
        3,
        ge=1,
        description="A seal breaks when some lip element stays unsealed this many "
        "consecutive steps (6 ms): single-step separations are contact-solver chatter.",
    )

    @model_validator(mode="after")
    def _check(self) -> SuctionCupPhysics:
        if self.seal_gap >= self.lip_travel:
            raise ValueError(
                f"seal_gap ({self.seal_gap}) must be smaller than lip_travel ({self.lip_travel})"
            )
        return self


class PhysicsConfig(DexnetModel):
    """Engine settings (MuJoCo) and contact parameters."""

    timestep: float = Field(
        0.002,
        gt=0,
        le=0.004,
        description="Integration step, s. Hand servos and stiff constraints are tuned for "
        "2 ms; above 4 ms the hand servo (200 rad/s) is no longer stable.",
    )
    friction_coef: float = Field(
        0.5, ge=0, description="Coulomb friction μ of every surface unless overridden [5.3.5]."
    )
    torsional_radius: float = Field(
        0.01,
        ge=0,
        description="Contact-patch radius r for torsional friction μ·(2/3)·r (uniform disc): "
        "the YuMi finger radius (orig params.json).",
    )
    rolling_friction: float = Field(
        1e-4,
        ge=0,
        description="Rolling resistance length, m. Not in the thesis; a small value lets round "
        "objects come to rest instead of rolling forever on an ideal plane.",
    )
    impratio: float = Field(
        10.0,
        ge=1,
        description="Frictional-to-normal impedance ratio of MuJoCo's elliptic cones: a box "
        "held at 2x its weight creeps 0.62 mm/s at 1 and 0.22 mm/s at 10 (measured).",
    )
    contact_timeconst: float = Field(
        0.01,
        gt=0,
        description="MuJoCo contact solref time constant of object contacts, s. With the "
        "impedance below, a resting 1 kg box sinks 0.013 mm and a 20 N squeeze 0.038 mm; "
        "MuJoCo's defaults (0.02 s; 0.9, 0.95) give 0.11 and 0.28 mm (measured).",
    )
    contact_impedance: tuple[float, float] = Field(
        (0.95, 0.99),
        description="MuJoCo solimp (d0, dwidth) of object contacts: the fraction of the "
        "reference acceleration enforced at zero and at 1 mm penetration.",
    )
    solver_iterations: int = Field(100, ge=1, description="Newton solver iterations per step.")
    noslip_iterations: int = Field(
        0,
        ge=0,
        description="MuJoCo no-slip solver passes against the creep of soft friction. A box "
        "held at 2x its weight creeps 0.26 mm/s without and 0.21 mm/s with 10 passes, which "
        "cost 45% more time per trial (measured), hence 0.",
    )
    gravity: float = Field(9.81, ge=0, description="Gravity along -z, m/s².")
    # Deviation from the 1 kg of thesis 4.2.2 (objects.normalize): that mass serves the
    # analytic metrics, and robust Ferrari-Canny does not depend on it. The physical trials
    # the metric was validated on used objects under 0.25 kg, the YuMi payload [4.4.1, 5.3].
    # At 1 kg, 2 x 20 N at μ 0.5 carries only ~2x the weight on a vertical face and nothing on
    # a face tilted 14° (the squeeze then pushes the object down as hard as friction lifts
    # it), so oracle grasps that are robust by the metric dropped (measured: docs/deviations).
    object_mass: float | None = Field(
        0.25,
        gt=0,
        description="Mass of every object in a world, kg, unless add_object gets mass=: the "
        "heaviest object of the physical trials (the YuMi payload, thesis 4.4.1, 5.3). None: "
        "the GraspableObject's mass (1 kg after normalization).",
    )
    suction_cup: SuctionCupPhysics = Field(
        default_factory=SuctionCupPhysics,
        description="Lip and vacuum of the simulated suction cup (judge 'physics').",
    )

    @model_validator(mode="after")
    def _check(self) -> PhysicsConfig:
        if self.contact_timeconst < 2 * self.timestep:
            raise ValueError(
                f"contact_timeconst ({self.contact_timeconst}) must be at least 2 timesteps "
                f"({2 * self.timestep}) for MuJoCo to integrate contacts stably"
            )
        if not 0 < self.contact_impedance[0] <= self.contact_impedance[1] < 1:
            raise ValueError(
                f"contact_impedance must satisfy 0 < d0 <= dwidth < 1, got {self.contact_impedance}"
            )
        return self


class DecompositionConfig(DexnetModel):
    """Collision shapes: convex hull or a convex decomposition (CoACD), cached on disk."""

    method: Literal["auto", "coacd", "hull"] = Field(
        "auto",
        description="'auto': convex hull for convex or tiny meshes, the connected components "
        "for meshes made of closed convex pieces, CoACD otherwise; 'hull': always the convex "
        "hull; 'coacd': always decompose.",
    )
    convex_volume_ratio: float = Field(
        0.95,
        gt=0,
        le=1,
        description="'auto' treats a watertight mesh as convex when volume / hull volume is at "
        "least this.",
    )
    min_faces: int = Field(
        24,
        ge=4,
        description="'auto' uses the hull for open (not watertight) meshes with fewer faces; "
        "a watertight mesh is judged by its volume ratio whatever its size.",
    )
    threshold: float = Field(
        0.02,
        gt=0,
        le=1,
        description="CoACD concavity threshold. Parts stand outside the mesh where their hull "
        "faces bridge a concavity, so palms hit bulges the mesh does not have and fingers "
        "bridged concavities. Measured on points sampled on the parts' faces: at 0.03 with "
        "at most 16 parts the bowls revolve-02/08 had parts up to 8.7/6.8 mm outside and "
        "the duck 3.4 mm; at 0.02 with 64 parts 3.2/2.5 mm and 1.9 mm (0.1-10 s per revolve "
        "object, ~90 s for the duck; cached).",
    )
    max_convex_hulls: int = Field(
        64,
        ge=1,
        description="Cap on the number of parts; thin-walled bowls need the most (16 "
        "bridged their walls, see threshold).",
    )
    resolution: int = Field(1000, ge=100, description="CoACD sampling resolution.")
    mcts_iterations: int = Field(50, ge=1, description="CoACD tree-search iterations.")
    mcts_nodes: int = Field(10, ge=1, description="CoACD tree-search children per node.")
    preprocess: Literal["on", "off", "auto"] = Field(
        "auto",
        description="CoACD manifold preprocessing. 'on' remeshes every mesh on a voxel grid "
        "(preprocess_resolution), which inflates parts by ~1-2 mm; 'auto' remeshes only "
        "non-manifold meshes; 'off' never returns on some (random_urdfs/003, measured).",
    )
    preprocess_resolution: int = Field(
        30, ge=10, description="CoACD remeshing resolution (its default 50 is slower)."
    )
    seed: int = Field(0, description="CoACD random seed (decompositions are reproducible).")
    timeout: float = Field(
        300.0, gt=0, description="Seconds before CoACD is stopped and the hull used instead."
    )
    cache_dir: Path | None = Field(
        None,
        description="Where decompositions are cached, keyed by mesh hash. None: "
        "$DEXNET_CACHE/convex, else ~/.cache/dexnet/convex.",
    )


class BinConfig(DexnetModel):
    """An open bin standing on the table: the geometry of ``dexnet.render.scene.bin_walls``."""

    inner_size: tuple[float, float] = Field((0.4, 0.3), description="Inside x, y length, m.")
    height: float = Field(0.1, gt=0, description="Wall height, m.")
    thickness: float = Field(0.01, gt=0, description="Wall thickness, m.")
    center: tuple[float, float] = Field((0.0, 0.0), description="Bin center on the table, m.")

    @model_validator(mode="after")
    def _check(self) -> BinConfig:
        if min(self.inner_size) <= 0:
            raise ValueError(f"bin inner_size must be positive, got {self.inner_size}")
        return self


class SettleConfig(DexnetModel):
    """When a world is at rest: over a window of time no object moves more than a little.

    Poses are compared rather than speeds because resting contacts vibrate at a few mm/s
    with amplitudes of microns (measured on random_urdfs heaps: 0.01 mm and 0.01° per 0.5 s).
    """

    window: float = Field(0.2, gt=0, description="Poses are compared this far apart, s.")
    max_translation: float = Field(
        2e-4, gt=0, description="Largest move of any object within a window, m (1 mm/s)."
    )
    max_rotation: float = Field(
        0.0035, gt=0, description="Largest rotation of any object within a window, rad (1°/s)."
    )
    max_time: float = Field(5.0, gt=0, description="Bound on simulated settling time, s.")


class HeapConfig(DexnetModel):
    """Heaps for bin picking (Dex-Net 2.1, thesis 5.3.5)."""

    drop_height: float = Field(0.2, gt=0, description="Height of the COM at release, m [5.3.5].")
    xy_range: tuple[float, float] = Field(
        (-0.1, 0.1), description="Release x and y uniform on this range, m [5.3.5]."
    )
    drop_interval: float = Field(
        0.2,
        ge=0,
        description="Objects are released one by one [5.1.1] this far apart in time, s; each "
        "has fallen 0.2 m before the next appears, so releases never overlap.",
    )
    lift_step: float = Field(
        0.05, gt=0, description="A release pose that overlaps something is raised by this, m."
    )
    workspace_radius: float = Field(
        0.2,
        gt=0,
        description="W: objects farther than this from the world z axis are re-dropped "
        "[5.1.1, 5.3.5], m.",
    )
    max_redrops: int = Field(3, ge=0, description="Re-drop rounds before giving up.")


class TrialConfig(DexnetModel):
    """Grasp execution: approach, close or attach, lift, transport, shake, hold check."""

    approach_speed: float = Field(0.1, gt=0, description="Mean approach speed, m/s.")
    close_time: float = Field(0.6, gt=0, description="Bound on jaw closing time, s.")
    lift_height: float = Field(0.15, gt=0, description="Straight up in the world, m.")
    lift_speed: float = Field(0.2, gt=0, description="Mean lifting speed, m/s.")
    transport_distance: float = Field(0.1, ge=0, description="Sideways after lifting, m.")
    transport_direction: tuple[float, float] = Field(
        (1.0, 0.0), description="World xy direction of transport (normalized)."
    )
    transport_speed: float = Field(0.2, gt=0, description="Mean transport speed, m/s.")
    shake_amplitude: float = Field(
        0.02, ge=0, description="Translation amplitude of the shake along x, y and z, m."
    )
    shake_frequency: float = Field(2.0, gt=0, description="Hz; 2 Hz × 2 cm peaks at 0.32 g.")
    shake_cycles: int = Field(2, ge=0, description="Full oscillations.")
    jaw_shake: bool = Field(
        True,
        description="Shake parallel-jaw grasps after the transport: the Dex-Net 2.0 success "
        "criterion, lift, transport and hold after shaking [4.4]. The bin-picking benchmark "
        "counts an attempt that moved the object to the receptacle [5.3] and turns it off.",
    )
    suction_shake: bool = Field(
        False,
        description="Shake suction grasps too. Dex-Net 3.0/4.0 count a suction grasp that lifts "
        "and transports the object as a success [7.5, 8.4], with no shake (the jaw trials of "
        "Dex-Net 2.0 shake [4.4]); the shake's sideways 0.32 g acts at the COM below the cup, "
        "a torque the suction ring model (gravity only, 7.2.2) never sees.",
    )
    hold_time: float = Field(0.2, ge=0, description="Still time before the final check, s.")
    min_lift_fraction: float = Field(
        0.5, gt=0, le=1, description="Held means the object rose at least this × lift_height."
    )
    suction_overshoot: float = Field(
        0.01, ge=0, description="The cup moves this far past the target point before a miss, m."
    )
    suction_judge: Literal["physics", "analytic"] = Field(
        "physics",
        description="How a suction trial decides seal and hold. 'physics': the lip's contacts "
        "decide the seal, the vacuum acts as a force, and the object stays attached while "
        "every lip element keeps touching it (dexnet.sim.suction_physics). 'analytic': the "
        "spring seal model of the labels (quality.suction_seal) and a weld broken by the "
        "suction-ring wrench limits [7.2] -- the same model that labels the training data.",
    )
    suction_press: float = Field(
        0.002,
        ge=0,
        description="Judge 'physics': after the lip first touches, the cup presses this much "
        "further along the approach before the vacuum is switched on, m.",
    )
    suction_vacuum_on_approach: bool = Field(
        True,
        description="Judge 'physics': the vacuum generator runs before the cup touches, so "
        "the vacuum pulls from the step the lip first closes all around during the press "
        "(the seal is checked every step). False: the lip must still be closed when the "
        "press ends, and the vacuum starts then. A cup pressing on a sloped face pushes a "
        "light object sideways: a 30 g cylinder lying on its side rolls out from under a "
        "2 mm press within 30 ms (measured), which a running vacuum would have stopped.",
    )
    suction_evacuation_time: float = Field(
        0.05,
        ge=0,
        description="Judge 'physics': the cup waits this long with the vacuum on before "
        "lifting, s (a 15 mm cup's few cm³ evacuate in tens of ms).",
    )
    remove_held: bool = Field(
        True, description="A held object is removed from the world (it reached the receptacle)."
    )
    settle_after: bool = Field(True, description="Settle the world after each trial.")

    @model_validator(mode="after")
    def _check(self) -> TrialConfig:
        if math.hypot(*self.transport_direction) == 0:
            raise ValueError(f"transport_direction must be nonzero, got {self.transport_direction}")
        return self


class SimConfig(DexnetModel):
    """Everything a :class:`dexnet.sim.PhysicsWorld` needs."""

    physics: PhysicsConfig = Field(default_factory=PhysicsConfig)
    decomposition: DecompositionConfig = Field(default_factory=DecompositionConfig)
    settle: SettleConfig = Field(default_factory=SettleConfig)
    heap: HeapConfig = Field(default_factory=HeapConfig)
    trial: TrialConfig = Field(default_factory=TrialConfig)
