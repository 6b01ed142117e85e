"""Headless Chromium: the page uploads a rendered fixture and shows the grasp overlay.

Needs Debian's chromium and npm's playwright-core in tests/serve/browser/node_modules
(``npm install --prefix tests/serve/browser playwright-core``); skipped otherwise.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

BROWSER_DIR = Path(__file__).parent / "browser"
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")


@pytest.mark.slow
def test_page_uploads_and_draws_the_grasps(live_server, payload, tmp_path):
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} not installed (apt-get install chromium)")
    if shutil.which("node") is None or not (BROWSER_DIR / "node_modules/playwright-core").exists():
        pytest.skip("playwright-core not installed under tests/serve/browser")
    paths = {}
    for key, name in (
        ("depth", "depth.npy"),
        ("intrinsics", "camera.intr"),
        ("segmask", "mask.png"),
    ):
        paths[key] = tmp_path / name
        paths[key].write_bytes(payload[key])
    shot = Path(os.environ.get("DEXNET_FIGURES", tmp_path)) / "service-page.png"
    run = subprocess.run(
        [
            "node",
            str(BROWSER_DIR / "upload.mjs"),
            f"{live_server}/",
            str(paths["depth"]),
            str(paths["intrinsics"]),
            str(paths["segmask"]),
            str(shot),
        ],
        capture_output=True,
        text=True,
        timeout=90,
        env={**os.environ, "CHROMIUM": CHROMIUM},
    )
    assert run.returncode == 0, run.stderr[-2000:]
    result = json.loads(run.stdout.strip().splitlines()[-1])
    assert result["errors"] == [], result
    assert result["grasps"] >= 1 and result["rows"] == result["grasps"], result
    assert (result["width"], result["height"]) == (640, 480)
    assert result["redPixels"] > 20 and "best q" in result["status"], result
    assert shot.stat().st_size > 0 and np.isfinite(result["redPixels"])
