"""Every policy on the original Dex-Net depth images (research-only; skipped if absent).

Set DEXNET_FIGURES=/some/dir to keep the PNGs for looking at them.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np
import pytest
from policy_helpers import GeometricTestModel, fixture_path

import dexnet.policy as P
from dexnet.geometry import CameraIntrinsics
from dexnet.viz.plans import save_plan_figure

IMAGES = [
    ("single_object/primesense", 0, "primesense"),
    ("single_object/primesense", 3, "primesense"),
    ("clutter/primesense", 0, "primesense"),
    ("clutter/phoxi", 1, "phoxi"),
]
POLICIES = {
    "random": lambda: P.load("random"),
    "ranking": lambda: P.load("ranking", GeometricTestModel()),
    "cem": lambda: P.load("cem", GeometricTestModel()),
    "fully-convolutional": lambda: P.load("fc", GeometricTestModel()),
    "composite": lambda: P.load("composite", [GeometricTestModel(), GeometricTestModel("suction")]),
    "igq": lambda: P.load("igq"),
    "planarity-centroid": lambda: P.load("planarity-centroid"),
    "image-force-closure": lambda: P.load("image-force-closure"),
}


def _observation(folder: str, index: int, camera: str) -> P.Observation:
    depth = np.load(fixture_path(f"depth/{folder}/depth_{index}.npy"))
    mask = cv2.imread(str(fixture_path(f"depth/{folder}/segmask_{index}.png")), 0)
    intrinsics = CameraIntrinsics.load(fixture_path(f"calib/{camera}.intr"))
    return P.Observation.create(depth, intrinsics, mask)


@pytest.mark.parametrize(("folder", "index", "camera"), IMAGES)
def test_every_policy_returns_grasps_on_the_mask(folder, index, camera, tmp_path):
    observation = _observation(folder, index, camera)
    out = Path(os.environ.get("DEXNET_FIGURES", tmp_path))
    out.mkdir(parents=True, exist_ok=True)
    for name, make in POLICIES.items():
        action = make().plan(observation)
        for item in action.top_k:
            u, v = np.floor(item.center_px + 0.5).astype(int)
            assert observation.segmask[v, u], (name, folder, index, item.center_px)
            assert 0.3 < item.depth < 1.6
        png = out / f"{folder.replace('/', '-')}-{index}-{name}.png"
        save_plan_figure(observation.depth, action, png, mask=observation.segmask)
        assert png.stat().st_size > 0
