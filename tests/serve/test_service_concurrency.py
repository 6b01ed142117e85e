"""50 concurrent requests to a live server (127.0.0.1) are all answered correctly."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import httpx
import numpy as np

POLICIES = ("cem", "ranking", "igq", "composite", "fc")


def test_fifty_concurrent_requests(live_server, payload, scene):
    files = {key: (key, value) for key, value in payload.items()}

    def one(i: int):
        policy = POLICIES[i % len(POLICIES)]
        with httpx.Client(timeout=60) as client:
            response = client.post(f"{live_server}/plan", files=files, data={"policy": policy})
        return policy, response.status_code, response.json()

    with ThreadPoolExecutor(max_workers=50) as pool:
        results = list(pool.map(one, range(50)))
    assert all(status == 200 for _, status, _ in results), [r[2] for r in results if r[1] != 200]
    by_policy: dict[str, list] = {}
    for policy, _, plan in results:
        u, v = np.floor(np.array(plan["grasp"]["center_px"]) + 0.5).astype(int)
        assert scene.mask[v, u]
        by_policy.setdefault(policy, []).append(plan["pose"])
    # same input, same seed: every answer of a policy is the same, whatever the interleaving
    for poses in by_policy.values():
        assert all(p == poses[0] for p in poses)
    assert len(by_policy) == len(POLICIES)
