"""Replay one attempt of the bin benchmark and draw it: observation, plan, physics frames.

``replay_attempt(out, config, policy, episode, attempt)`` rebuilds episode ``episode``'s heap
from the seed, re-runs attempts ``0 … attempt-1`` of ``policy`` exactly as the benchmark did
(the same per-attempt generators, :func:`dexnet.bench.bin.attempt_rng`), then plans and
executes attempt ``attempt`` while :class:`dexnet.sim.frames.FrameRecorder` watches. It writes
into ``out/replay/e<episode>-a<attempt>-<policy>/``:

- ``observation.png``: the depth image with the planned grasp drawn
  (:func:`dexnet.viz.plans.save_plan_figure`; for a full-state oracle, which sees no
  image, the noiseless depth of the heap with the oracle's grasp projected into it);
- ``1_approach.png``, ``2_closed.png``, ``3_lifted.png``, ``4_transported.png``,
  ``5_end.png``: physics frames of the moments the trial reached (a trial that failed
  before lifting has no lifted frame);
- ``replay.json``: the replayed attempt record, the stored one (from ``out/episodes.jsonl``
  when its settings match) and whether they agree.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dexnet.bench.bin import (
    EPISODES_FILE,
    BinBenchConfig,
    attempt_rng,
    build_heap,
    execute_attempt,
    plan_attempt,
    push_step,
    run_attempt,
    start_episode,
)
from dexnet.bench.policies import resolve_policies
from dexnet.bench.records import load_records
from dexnet.errors import DexnetError

__all__ = ["ReplayResult", "parse_attempt", "replay_attempt"]

#: Record fields a replay must reproduce.
COMPARED = ("success", "reason", "outcome", "detail", "gripper", "object", "target")


@dataclass
class ReplayResult:
    """What a replay found and wrote.

    Attributes
    ----------
    record : dict
        The replayed attempt's record (as in ``episodes.jsonl``).
    stored : dict or None
        The benchmark's record of that attempt, if ``episodes.jsonl`` holds one with the
        same settings.
    matches : bool or None
        ``record`` agrees with ``stored`` on :data:`COMPARED` (None without ``stored``).
    directory : Path
    files : list of Path
        The PNGs written, observation first.
    renderer : str
        ``"mujoco"`` or ``"depth"`` (the frames' renderer).
    notes : list of str
    """

    record: dict
    stored: dict | None
    matches: bool | None
    directory: Path
    files: list[Path] = field(default_factory=list)
    renderer: str = ""
    notes: list[str] = field(default_factory=list)


def parse_attempt(text: str) -> tuple[int, int]:
    """``"EPISODE:ATTEMPT"`` → ``(episode, attempt)``, both counted from 0."""
    try:
        episode, attempt = (int(part) for part in text.split(":"))
    except ValueError:
        raise DexnetError(f"--replay takes EPISODE:ATTEMPT (e.g. 0:3), got {text!r}") from None
    if episode < 0 or attempt < 0:
        raise DexnetError(f"episode and attempt count from 0, got {text!r}")
    return episode, attempt


def _stored(out: Path, fingerprint: str, episode: int, policy: str) -> dict | None:
    for r in load_records(out / EPISODES_FILE):
        if (r["fingerprint"], r["episode"], r["policy"]) == (fingerprint, episode, policy):
            return r
    return None


def _oracle_action(plan, camera, target: str | None):
    """A :class:`GraspAction` of an oracle's camera-frame plan, for drawing."""
    from dexnet.policy.action import GraspAction
    from dexnet.render.image_grasps import project_grasps, project_suction_grasps

    pose = np.asarray(plan.pose, dtype=np.float64)
    if plan.kind == "suction":
        grasp = project_suction_grasps(pose[None, :3, 3], pose[None, :3, 2], np.eye(4),
                                       camera.intrinsics)  # fmt: skip
    else:
        grasp = project_grasps(None, np.eye(4), camera.intrinsics, centers=pose[None, :3, 3],
                               axes=pose[None, :3, 0], widths=[plan.width_m])  # fmt: skip
    name = f"oracle (target {target})"
    return GraspAction(grasp, pose, plan.q, plan.kind, name, plan.width_m, plan.declined)


def _observation(path: Path, world, camera, planned, config: BinBenchConfig, title: str) -> None:
    from dexnet import render
    from dexnet.viz.plans import save_plan_figure

    if planned.action is not None:
        save_plan_figure(planned.depth, planned.action, path, planned.mask, title)
        return
    depth, labels = render.render(world.scene(), camera, backend=config.backend)
    mask = labels >= render.LABEL_FIRST_OBJECT
    if planned.plan.pose is None:  # declined with nothing to draw
        from dexnet.viz.plans import save_depth_only

        save_depth_only(depth, mask, path, f"{title}: declined ({planned.error})")
        return
    action = _oracle_action(planned.plan, camera, planned.target)
    save_plan_figure(depth, action, path, mask, title)


def _png(path: Path, rgb: np.ndarray, caption: str) -> None:
    import cv2

    image = np.ascontiguousarray(rgb[..., ::-1])
    cv2.rectangle(image, (0, 0), (image.shape[1], 30), (0, 0, 0), thickness=-1)
    cv2.putText(image, caption, (8, 21), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (255, 255, 255), 1,
                cv2.LINE_AA)  # fmt: skip
    cv2.imwrite(str(path), image)


def replay_attempt(
    out: str | Path,
    config: BinBenchConfig,
    policy: str,
    episode: int,
    attempt: int,
    model_pj=None,
    model_suction=None,
    renderer: str = "mujoco",
) -> ReplayResult:
    """Re-run one attempt deterministically and draw it (see the module docstring).

    Parameters
    ----------
    out : str or Path
        The benchmark's report directory (its ``episodes.jsonl`` is compared against).
    config : BinBenchConfig
        The settings of the run (the same options as the benchmark).
    policy : str
        Bench name of the policy.
    episode, attempt : int
        From 0, as in ``episodes.jsonl`` (the attempt's index in the episode's list).
    model_pj, model_suction : optional
        As for :func:`dexnet.bench.bin.run_bin`.
    renderer : str
        ``"mujoco"`` (falls back to ``"depth"`` when MuJoCo cannot render) or ``"depth"``.

    Returns
    -------
    ReplayResult

    Raises
    ------
    DexnetError
        The episode ended (bin empty) before that attempt.
    """
    from dexnet.sim.frames import FrameRecorder, FrameView, configure_mujoco_gl, frame_renderer
    from dexnet.sim.trials import observing

    if renderer == "mujoco":
        configure_mujoco_gl()  # before MuJoCo is first imported by the heap
    out = Path(out)
    (bp,), notes = resolve_policies([policy], model_pj, model_suction)
    fingerprint = config.fingerprint(bp.identity)
    stored_episode = _stored(out, fingerprint, episode, bp.name)
    if stored_episode is not None and attempt >= len(stored_episode["attempts"]):
        notes.append(
            f"the benchmark's episode {episode} has {len(stored_episode['attempts'])} attempts; "
            f"attempt {attempt} was never run there"
        )
    world, camera, snapshot = build_heap(config, episode)
    world.restore(snapshot)
    start_episode(bp)
    for k in range(attempt):
        if not world.keys:
            raise DexnetError(f"episode {episode} of {policy} cleared the bin after {k} attempts")
        run_attempt(world, camera, bp, config, episode, k)
    if not world.keys:
        raise DexnetError(f"episode {episode} of {policy} cleared the bin after {attempt} attempts")
    wants_push = getattr(bp.policy, "wants_push", None)
    if callable(wants_push) and wants_push():  # as run_attempt: the push comes first
        push_step(world, camera, bp, config, episode, attempt)
    rng = attempt_rng(config, episode, bp.name, attempt)
    planned = plan_attempt(world, camera, bp, rng, config)
    directory = out / "replay" / f"e{episode}-a{attempt}-{bp.name}"
    directory.mkdir(parents=True, exist_ok=True)
    title = f"{bp.name}, episode {episode}, attempt {attempt}"
    files = [directory / "observation.png"]
    _observation(files[0], world, camera, planned, config, title)
    frames, note = None, ""
    if planned.plan.pose is not None:
        point = (camera.T_world_camera @ planned.plan.pose)[:3, 3]
        frames, note = frame_renderer(world, FrameView.around(point), renderer, config.backend)
    if note:
        notes.append(note)
    recorder = FrameRecorder(frames, planned.target)
    try:
        if frames is None:
            record = execute_attempt(world, camera, planned, rng)
        else:
            with observing(recorder):
                record = execute_attempt(world, camera, planned, rng)
    finally:
        if frames is not None:
            frames.close()
    for i, (name, image) in enumerate(recorder.frames.items(), start=1):
        path = directory / f"{i}_{name}.png"
        _png(path, image, f"{title}: {name} ({record['outcome']})")
        files.append(path)
    stored = None
    if stored_episode is not None and attempt < len(stored_episode["attempts"]):
        stored = stored_episode["attempts"][attempt]
    matches = None if stored is None else all(record.get(k) == stored.get(k) for k in COMPARED
                                              if k in stored)  # fmt: skip
    result = ReplayResult(record, stored, matches, directory, files,
                          getattr(frames, "name", ""), notes)  # fmt: skip
    summary = {"policy": bp.name, "episode": episode, "attempt": attempt, "record": record,
               "stored": stored, "matches": matches, "renderer": result.renderer,
               "notes": notes, "files": [p.name for p in files]}  # fmt: skip
    (directory / "replay.json").write_text(json.dumps(summary, indent=1, default=str) + "\n")
    return result
