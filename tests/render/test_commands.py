"""The ``dexnet render`` command."""

from __future__ import annotations

import numpy as np
import typer
from render_helpers import fixture_path
from typer.testing import CliRunner

from dexnet.commands.render import render_app
from dexnet.render import ImageGraspBatch


def _app() -> typer.Typer:
    app = typer.Typer()

    @app.callback()
    def main() -> None:
        """Test root."""

    app.registered_commands.extend(render_app.registered_commands)
    return app


def test_help_has_an_example():
    result = CliRunner().invoke(_app(), ["render", "--help"])
    assert result.exit_code == 0 and "Example:" in result.output


def test_render_writes_depth_mask_and_png(gl, tmp_path):
    grasps = ImageGraspBatch([[320.0, 240.0]], [0.3], [0.65], [40.0])
    grasps.save(tmp_path / "g.npz")
    args = ["render", "builtin/box-00", "--seed", "2", "--out", str(tmp_path / "out"),
            "--grasps", str(tmp_path / "g.npz")]  # fmt: skip
    result = CliRunner().invoke(_app(), args)
    assert result.exit_code == 0, result.output
    depth = np.load(tmp_path / "out" / "depth.npy")
    mask = np.load(tmp_path / "out" / "mask.npy")
    assert depth.dtype == np.float32 and depth.shape == (480, 640) and np.all(depth > 0)
    assert set(np.unique(mask).tolist()) == {1, 3}
    assert (tmp_path / "out" / "depth.png").stat().st_size > 10_000


def test_render_fixed_camera_without_noise(gl, tmp_path):
    args = ["render", "builtin/box-00", "--no-noise", "--out", str(tmp_path),
            "--camera-intr", str(fixture_path("calib/primesense.intr")),
            "--camera-pose", str(fixture_path("calib/primesense.tf"))]  # fmt: skip
    result = CliRunner().invoke(_app(), args)
    assert result.exit_code == 0, result.output
    depth = np.load(tmp_path / "depth.npy")
    assert 0.8 < np.median(depth[depth > 0]) < 1.0


def test_bad_arguments_print_one_line_errors(tmp_path):
    result = CliRunner().invoke(_app(), ["render", "builtin/box-00", "--stable-pose", "99",
                                         "--out", str(tmp_path)])  # fmt: skip
    assert result.exit_code == 1 and "out of range" in result.output
    result = CliRunner().invoke(_app(), ["render", "builtin/box-00", "--camera-intr", "x.intr"])
    assert result.exit_code == 1 and "both" in result.output
