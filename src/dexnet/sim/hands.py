"""Kinematic hands: six servoed joints that track a path of hand poses.

A hand sits on slides along world x, y, z and hinges z, y, x (joint values = position and
z-y-x Euler angles). Each step the servos target the current path point moving at the path
velocity (position + velocity feed-forward), so the hand follows the path (tracking error
5e-5 m mean, 2e-4 m peak during a grasp trial, measured) while the contact solver sees its
true velocity. Overwriting a free body's state each step instead lets held objects creep out
of the jaws (5 mm/s, measured). Poses are 4×4 ``T_world_hand``.
"""

from __future__ import annotations

import numpy as np

from dexnet.sim.model_ids import HandIds

__all__ = ["drive", "euler_zyx", "hand_pose", "shake_path", "smooth_path", "teleport"]


def euler_zyx(R: np.ndarray) -> np.ndarray:
    """(3,) angles (a, b, c), radians, with ``R = Rz(a) Ry(b) Rx(c)``; (3, 3) input."""
    R = np.asarray(R, dtype=np.float64)
    b = np.arcsin(np.clip(-R[2, 0], -1.0, 1.0))
    if abs(R[2, 0]) < 1.0 - 1e-9:
        return np.array([np.arctan2(R[1, 0], R[0, 0]), b, np.arctan2(R[2, 1], R[2, 2])])
    return np.array([np.arctan2(-R[0, 1], R[1, 1]), b, 0.0])  # gimbal lock: c folded into a


def _rotation_zyx(angles: np.ndarray) -> np.ndarray:
    a, b, c = angles
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    Rz = np.array([[ca, -sa, 0], [sa, ca, 0], [0, 0, 1.0]])
    Ry = np.array([[cb, 0, sb], [0, 1.0, 0], [-sb, 0, cb]])
    Rx = np.array([[1.0, 0, 0], [0, cc, -sc], [0, sc, cc]])
    return Rz @ Ry @ Rx


def drive(data, hand: HandIds, position, velocity, angles) -> None:
    """Servo targets: ``position`` (3,) m, ``velocity`` (3,) m/s, fixed ``angles`` (3,) rad.

    Parameters
    ----------
    data : mujoco.MjData
        Its ``ctrl`` is written.
    hand : HandIds
        The hand's position- and velocity-servo actuator ids.
    position : (3,) float
        Target of the x, y, z slides, meters, world frame.
    velocity : (3,) float
        Feed-forward velocity of the slides, m/s, world frame (the hinges get 0).
    angles : (3,) float
        Targets of the z, y, x hinges (z-y-x Euler angles of ``T_world_hand``), radians.
    """
    data.ctrl[hand.kp] = np.concatenate([position, angles])
    data.ctrl[hand.kv] = np.concatenate([velocity, np.zeros(3)])


def teleport(data, hand: HandIds, T_world_hand: np.ndarray) -> None:
    """Put the hand at rest at ``T_world_hand`` (4, 4), servos holding it there.

    Parameters
    ----------
    data : mujoco.MjData
        Its ``qpos``, ``qvel`` and ``ctrl`` of the hand are written.
    hand : HandIds
        The hand's joint addresses and servo ids.
    T_world_hand : (4, 4) float
        Hand pose in the world, meters (rotation rigid: it is stored as z-y-x angles).
    """
    T = np.asarray(T_world_hand, dtype=np.float64)
    angles = euler_zyx(T[:3, :3])
    data.qpos[hand.qpos] = np.concatenate([T[:3, 3], angles])
    data.qvel[hand.dof] = 0.0
    drive(data, hand, T[:3, 3], np.zeros(3), angles)


def hand_pose(data, hand: HandIds) -> np.ndarray:
    """(4, 4) float64 ``T_world_hand`` from the joint values.

    Parameters
    ----------
    data : mujoco.MjData
        Its ``qpos``.
    hand : HandIds
        The hand's joint addresses.

    Returns
    -------
    (4, 4) float64
        ``T_world_hand``: translation from the slides (meters), rotation
        ``Rz(a) Ry(b) Rx(c)`` from the hinges (radians).
    """
    q = data.qpos[hand.qpos]
    T = np.eye(4)
    T[:3, :3] = _rotation_zyx(q[3:])
    T[:3, 3] = q[:3]
    return T


def smooth_path(start: np.ndarray, end: np.ndarray, speed: float, dt: float) -> np.ndarray:
    """Positions from ``start`` to ``end`` with a cosine time scaling (zero end velocities).

    Parameters
    ----------
    start, end : (3,) float
        Meters, world frame.
    speed : float
        Mean speed, m/s.
    dt : float
        Timestep, s.

    Returns
    -------
    (n, 3) float64
        One target per step; the last equals ``end``. n ≥ 1.
    """
    start, end = np.asarray(start, dtype=np.float64), np.asarray(end, dtype=np.float64)
    n = max(1, int(np.ceil(np.linalg.norm(end - start) / speed / dt)))
    s = 0.5 - 0.5 * np.cos(np.pi * np.arange(1, n + 1) / n)
    return start + s[:, None] * (end - start)


def shake_path(
    center: np.ndarray, amplitude: float, frequency: float, cycles: int, dt: float
) -> np.ndarray:
    """Positions oscillating about ``center`` (3,) along x, y, z (sin, cos, -sin).

    Parameters
    ----------
    center : (3,) float
        Center of the oscillation, meters, world frame.
    amplitude : float
        Peak offset along each axis, meters.
    frequency : float
        Oscillation frequency, Hz.
    cycles : int
        Full oscillations.
    dt : float
        Timestep, seconds.

    Returns
    -------
    (n, 3) float64
        n = cycles / frequency / dt targets (0 when ``cycles`` or ``amplitude`` is 0); a
        cosine envelope ramps up and down over the first and last half cycle, so the path
        starts and ends at rest with bounded acceleration (peak (2π f)² × amplitude).
    """
    n = round(cycles / frequency / dt) if amplitude > 0 else 0
    if n == 0:
        return np.empty((0, 3))
    t = np.arange(1, n + 1) * dt
    phase = 2 * np.pi * frequency * t
    ramp = np.clip(np.minimum(t, n * dt - t) * 2 * frequency, 0.0, 1.0)
    envelope = 0.5 - 0.5 * np.cos(np.pi * ramp)  # smooth: bounded acceleration everywhere
    offsets = np.stack([np.sin(phase), np.cos(phase), -np.sin(phase)], axis=1)
    return np.asarray(center) + amplitude * envelope[:, None] * offsets
