"""Failure memory [8.4.10]: heap segments, their re-identification, masked sampling."""

from __future__ import annotations

import numpy as np
import pytest

from dexnet import policy as P
from dexnet.geometry import CameraIntrinsics
from dexnet.policy import FailureMemory, MemoryConfig, MemoryPolicy, Observation
from dexnet.policy.segments import segment_at, segment_depth, segment_features

TABLE = 0.70  # camera height above the table, m (looking straight down)
INTRINSICS = CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
#: (top depth m, rows, cols): three 3 cm-wide bars (24 px at 0.66 m) of different heights
BARS = {
    "a": (0.660, slice(200, 260), slice(200, 224)),
    "b": (0.670, slice(200, 260), slice(300, 324)),
    "c": (0.655, slice(200, 260), slice(400, 424)),
}


def _scene(shift: dict | None = None, noise: float = 0.0, seed: int = 0):
    """Depth (m), object mask and the true label of each pixel (1, 2, 3 for a, b, c)."""
    shift = shift or {}
    depth = np.full((480, 640), TABLE, dtype=np.float32)
    truth = np.zeros((480, 640), dtype=np.int32)
    for i, (name, (z, rows, cols)) in enumerate(BARS.items(), start=1):
        du, dv = shift.get(name, (0, 0))
        r = slice(rows.start + dv, rows.stop + dv)
        c = slice(cols.start + du, cols.stop + du)
        depth[r, c] = z
        truth[r, c] = i
    if noise:
        depth += np.random.default_rng(seed).normal(0, noise, depth.shape).astype(np.float32)
    return depth, truth > 0, truth


def _observation(**kwargs) -> Observation:
    depth, mask, _ = _scene(**kwargs)
    return Observation.create(depth, INTRINSICS, mask)


def _center(name: str, shift=(0, 0)) -> np.ndarray:
    _, rows, cols = BARS[name]
    return np.array([(cols.start + cols.stop - 1) / 2 + shift[0],
                     (rows.start + rows.stop - 1) / 2 + shift[1]])  # fmt: skip


@pytest.mark.parametrize("noise", [0.0, 0.001])
def test_segments_follow_depth_steps_and_ignore_sensor_noise(noise):
    depth, mask, truth = _scene(noise=noise)
    labels = segment_depth(depth, mask)
    assert set(np.unique(labels)) == {0, 1, 2, 3}
    assert np.array_equal(labels > 0, mask)
    for t in (1, 2, 3):  # each bar is exactly one segment
        assert len(np.unique(labels[truth == t])) == 1
    # two touching objects at one height are one segment (documented): a step splits them
    depth[200:260, 224:248] = BARS["a"][0] + 0.01
    mask[200:260, 224:248] = True
    assert len(np.unique(segment_depth(depth, mask)[200:260, 200:248])) == 2


def test_features_match_a_nudged_object_and_nothing_else():
    config = MemoryConfig().segmentation
    depth, mask, _ = _scene()
    before = segment_features(segment_depth(depth, mask), depth)
    depth2, mask2, _ = _scene(shift={"a": (6, -4)})
    labels2 = segment_depth(depth2, mask2)
    after = segment_features(labels2, depth2)
    a = before[segment_at(segment_depth(depth, mask), _center("a"), 10)]
    a2 = after[segment_at(labels2, _center("a", (6, -4)), 10)]
    assert a.matches(a2, config)
    assert not any(a.matches(f, config) for f in after.values() if f is not a2)
    far, mask3, _ = _scene(shift={"a": (60, 120)})
    moved = segment_features(segment_depth(far, mask3), far)
    assert not any(a.matches(f, config) for f in moved.values())


def test_segment_at_falls_back_to_the_nearest_segment():
    depth, mask, _ = _scene()
    labels = segment_depth(depth, mask)
    a = labels[230, 210]
    assert segment_at(labels, (196.0, 230.0), 10) == a  # 4 px left of bar a
    assert segment_at(labels, (100.0, 100.0), 10) == 0


def test_memory_masks_the_failed_segment_for_its_gripper_only():
    memory = FailureMemory()
    obs = _observation()
    assert memory.exclusions(obs) == {}
    assert not memory.record(obs, "parallel_jaw", _center("b"), success=True)
    assert memory.record(obs, "parallel_jaw", _center("a"), success=False)
    _, _, truth = _scene(shift={"a": (3, 2)})
    nudged = _observation(shift={"a": (3, 2)})
    excluded = memory.exclusions(nudged)
    assert set(excluded) == {"parallel_jaw"}
    assert np.array_equal(excluded["parallel_jaw"], truth == 1)  # the moved bar, all of it
    # the bar taken away: nothing matches, the failure is forgotten
    depth, mask, _ = _scene()
    depth[mask & (_scene()[2] == 1)] = TABLE
    mask[_scene()[2] == 1] = False
    assert memory.exclusions(Observation.create(depth, INTRINSICS, mask)) == {}
    assert memory.failures == []


def test_memory_forgets_after_the_configured_number_of_attempts():
    memory = FailureMemory(MemoryConfig(forget_after=2))
    obs = _observation()
    memory.record(obs, "suction", _center("c"), success=False)
    for _ in range(2):
        memory.record(obs, "suction", _center("b"), success=True)
    assert set(memory.exclusions(obs)) == {"suction"}
    memory.record(obs, "suction", _center("b"), success=True)
    assert memory.exclusions(obs) == {}


def _in_bar(action, name: str, shift=(0, 0)) -> bool:
    _, rows, cols = BARS[name]
    u, v = action.center_px
    return (cols.start + shift[0] - 0.5 <= u < cols.stop + shift[0] - 0.5
            and rows.start + shift[1] - 0.5 <= v < rows.stop + shift[1] - 0.5)  # fmt: skip


def test_a_failed_bar_is_never_sampled_again_by_that_gripper():
    inner = P.load("planarity-centroid")
    policy = MemoryPolicy(inner)
    obs = _observation()
    first = policy.plan(obs, rng=np.random.default_rng(0))
    failed = next(n for n in BARS if _in_bar(first, n))
    assert policy.record(obs, first, success=False)
    for seed in range(8):
        action = policy.plan(obs, rng=np.random.default_rng(seed))
        assert not _in_bar(action, failed)
        assert all(not _in_bar(a, failed) for a in action.top_k)
    assert policy.last_masked["suction"] == 60 * 24
    policy.reset()
    assert policy.plan(obs, rng=np.random.default_rng(0)).center_px.tolist() == (
        first.center_px.tolist()
    )


def test_a_composite_keeps_the_other_gripper_on_the_failed_segment():
    inner = P.CompositePolicy([P.load("igq"), P.load("planarity-centroid")])
    policy = MemoryPolicy(inner)
    obs = _observation()
    for name in ("a", "b"):  # the jaws failed on bars a and b
        policy.memory.record(obs, "parallel_jaw", _center(name), success=False)
    seen = {"parallel_jaw": set(), "suction": set()}
    for seed in range(6):
        for action in policy.plan(obs, rng=np.random.default_rng(seed)).top_k:
            seen[action.kind] |= {n for n in BARS if _in_bar(action, n)}
    assert seen["parallel_jaw"] <= {"c"}
    assert seen["suction"] & {"a", "b"}  # the cup still plans on the jaws' failures


def test_when_every_segment_failed_the_memory_starts_over():
    policy = MemoryPolicy(P.load("planarity-centroid"))
    obs = _observation()
    for name in BARS:
        policy.memory.record(obs, "suction", _center(name), success=False)
    action = policy.plan(obs, rng=np.random.default_rng(0))
    assert policy.memory.failures == [] and policy.last_masked == {}
    assert any(_in_bar(action, n) for n in BARS)


def test_the_bench_registry_wraps_heap_policies_in_memory():
    from dexnet.bench.policies import BENCH_POLICIES, _build

    built = _build(P, "composite", [], BENCH_POLICIES["dexnet-4.0-memory"][1])
    assert isinstance(built, MemoryPolicy) and isinstance(built.inner, P.CompositePolicy)
    assert built.memory.config.push_after is None
    pushing = _build(P, "composite", [], BENCH_POLICIES["dexnet-4.0-memory-push"][1])
    assert pushing.memory.config.push_after == 3 == MemoryConfig().push_after  # the thesis


#: Camera 0.7 m above the table looking straight down: world (x, y, z) = (X, -Y, 0.7 - Z).
T_DOWN = np.array([[1.0, 0, 0, 0], [0, -1.0, 0, 0], [0, 0, -1.0, TABLE], [0, 0, 0, 1.0]])


def _neighbour_scene(gap_px: int):
    """A 3 cm block and a taller one ``gap_px`` above it in the image (world +y)."""
    depth = np.full((480, 640), TABLE, dtype=np.float32)
    depth[228:252, 308:332] = 0.66  # the target: 4 cm tall, 24 px ≈ 3 cm
    depth[202 - gap_px : 228 - gap_px, 290:350] = 0.64  # the neighbour, 6 cm tall
    mask = depth < TABLE
    return Observation.create(depth, INTRINSICS, mask, T_DOWN)


def _push_of_the_block(obs):
    from dexnet.policy.push import plan_push

    labels = segment_depth(obs.depth, obs.object_mask)
    push = plan_push(obs, labels, segment_at(labels, (319.5, 239.5), 5))
    delta = (push.end - push.start)[:2]
    return push, delta / np.linalg.norm(delta)


def test_a_push_goes_into_free_space_at_half_the_objects_height():
    from dexnet.policy.push import plan_push

    push, direction = _push_of_the_block(_neighbour_scene(gap_px=60))  # ~7.6 cm apart
    # every corridor is free; away from the heap (the neighbour, world +y) wins
    assert direction @ np.array([0.0, -1.0]) > np.cos(np.radians(25))  # image down = world -y
    assert push.start[2] == pytest.approx(0.02, abs=2e-3) == push.end[2]
    # the fingers start behind the block (its far side from the push), not on it
    assert push.start[:2] @ direction < -0.015  # the block is centered on the optical axis
    assert push.obstruction == 0
    # 2.5 cm apart: the palm cannot descend between them, nor push into the neighbour
    push, direction = _push_of_the_block(_neighbour_scene(gap_px=20))
    assert abs(direction @ np.array([0.0, 1.0])) < np.sin(np.radians(30))
    assert push.obstruction == 0
    obs = _neighbour_scene(gap_px=20)
    labels = segment_depth(obs.depth, obs.object_mask)
    with pytest.raises(Exception, match="camera pose"):
        plan_push(Observation.create(obs.depth, INTRINSICS, obs.object_mask), labels, 1)


def test_after_more_than_three_failures_in_a_row_the_memory_pushes_the_most_failed():
    policy = MemoryPolicy(P.load("planarity-centroid"), MemoryConfig(push_after=3))
    depth, mask, _ = _scene()
    obs = Observation.create(depth, INTRINSICS, mask, T_DOWN)
    for name in ("b", "a", "b"):
        policy.memory.record(obs, "suction", _center(name), success=False)
    assert not policy.wants_push()
    policy.memory.record(obs, "parallel_jaw", _center("b"), success=False)
    assert policy.wants_push()
    push = policy.plan_push(obs)
    labels = policy.memory.segments(obs)
    assert push.target == labels[230, 312]  # bar b: three of the four failures
    assert not policy.wants_push()  # the run of failures ends with the push
    policy.memory.record(obs, "suction", _center("c"), success=True)
    assert policy.memory.streak == 0
    never = MemoryPolicy(P.load("igq"), MemoryConfig(push_after=None))
    for _ in range(6):
        never.memory.record(obs, "parallel_jaw", _center("a"), success=False)
    assert not never.wants_push()
