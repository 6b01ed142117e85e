"""Physics frames of a trial: one per event, from MuJoCo's renderer or the depth fallback."""

from __future__ import annotations

import numpy as np
import pytest
from sim_helpers import top_down

from dexnet.sim import PhysicsWorld, execute_parallel_jaw
from dexnet.sim.frames import FRAME_EVENTS, FrameRecorder, FrameView, frame_renderer
from dexnet.sim.trials import observing

_ALL = ["approach", "closed", "lifted", "transported", "end"]


def _world(bar, T_bar):
    world = PhysicsWorld(bin=True)
    key = world.add_object(bar)
    world.place_object(key, T_bar)
    world.settle()
    return world, key


def _record(world, key, prefer):
    renderer, note = frame_renderer(world, FrameView.around([0.0, 0.0, 0.015]), prefer, "raycast")
    recorder = FrameRecorder(renderer, key)
    try:
        with observing(recorder):
            outcome = execute_parallel_jaw(world, top_down(0.0, 0.0, 0.015))
    finally:
        renderer.close()
    return outcome, recorder, renderer, note


def test_depth_fallback_draws_a_frame_per_event(bar, T_bar):
    world, key = _world(bar, T_bar)
    outcome, recorder, renderer, note = _record(world, key, "depth")
    assert outcome.success and renderer.name == "depth" and note == ""
    assert list(recorder.frames) == _ALL == [FRAME_EVENTS[e] for e in FRAME_EVENTS]
    approach, lifted = recorder.frames["approach"], recorder.frames["lifted"]
    assert approach.shape == (480, 640, 3) and approach.dtype == np.uint8
    red = lambda image: (image[..., 0] > 150) & (image[..., 1] < 80)  # noqa: E731 - the target
    assert red(approach).sum() > 100
    # lifting moves the target's pixels (it rises 15 cm towards the camera)
    assert (red(approach) != red(lifted)).sum() > 100


def test_mujoco_frames_or_a_working_fallback(bar, T_bar):
    world, key = _world(bar, T_bar)
    outcome, recorder, renderer, note = _record(world, key, "mujoco")
    assert outcome.success
    assert renderer.name in ("mujoco", "depth")
    # EGL works on this machine's image; elsewhere the fallback must have said why
    print(renderer.name, note)
    assert (renderer.name == "depth") == bool(note)
    assert list(recorder.frames) == _ALL
    assert all(f.std() > 5 for f in recorder.frames.values())  # not blank


def test_observing_does_not_change_the_trial(bar, T_bar):
    world, _ = _world(bar, T_bar)
    snapshot = world.snapshot()
    plain = execute_parallel_jaw(world, top_down(0.0, 0.02, 0.015))
    world.restore(snapshot)
    events = []
    with observing(lambda w, event: events.append(event)):
        watched = execute_parallel_jaw(world, top_down(0.0, 0.02, 0.015))
    assert (plain.reason, plain.detail, plain.lifted_height) == pytest.approx(
        (watched.reason, watched.detail, watched.lifted_height)
    )
    assert events[0] == "approach" and events[1] == "closed" and events[-1] == "end"
