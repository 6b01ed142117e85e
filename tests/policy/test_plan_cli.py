"""``dexnet plan`` (the typer command function, mounted on a test app)."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from dexnet.commands.plan import plan_command


def _app() -> typer.Typer:
    app = typer.Typer()

    @app.callback()
    def main() -> None:
        """Test root."""

    app.command("plan")(plan_command)
    return app


@pytest.fixture
def files(box_scene, tmp_path):
    np.save(tmp_path / "d.npy", box_scene.depth)
    cv2.imwrite(str(tmp_path / "m.png"), box_scene.mask.astype(np.uint8) * 255)
    box_scene.camera.intrinsics.save(tmp_path / "cam.intr")
    cv2.imwrite(str(tmp_path / "d16.png"), (box_scene.depth * 1000).astype(np.uint16))
    return tmp_path


def _run(*args):
    return CliRunner().invoke(_app(), ["plan", *args])


def test_help_has_an_example():
    result = _run("--help")
    assert result.exit_code == 0 and "Example:" in result.output


def test_summary_and_png(files):
    png = files / "plan.png"
    result = _run(
        "--depth",
        str(files / "d.npy"),
        "--intrinsics",
        str(files / "cam.intr"),
        "--segmask",
        str(files / "m.png"),
        "--policy",
        "igq",
        "--png",
        str(png),
    )
    assert result.exit_code == 0, result.output
    assert "igq" in result.output and "q = " in result.output and "top grasps" in result.output
    assert png.stat().st_size > 10_000 and png.read_bytes().startswith(b"\x89PNG")


def test_json_output_is_one_object(files):
    result = _run(
        "--depth",
        str(files / "d16.png"),
        "--fx",
        "525",
        "--fy",
        "525",
        "--cx",
        "319.5",
        "--cy",
        "239.5",
        "--segmask",
        str(files / "m.png"),
        "--policy",
        "cem",
        "--quality",
        "jaw-clearance",
        "--json",
        "--png",
        str(files / "p.png"),
    )
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert out["policy"] == "cem" and out["gripper"] == "yumi" and 0 <= out["q"] <= 1
    assert len(out["grasp"]["center_px"]) == 2 and np.array(out["pose"]).shape == (4, 4)
    assert out["png"].endswith("p.png") and "total" in out["timing"]


def test_list_policies():
    result = _run("--depth", "unused.npy", "--list-policies")
    assert result.exit_code == 0 and "fully-convolutional" in result.output


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["--policy", "cem"], "pass a model"),
        (["--policy", "/etc/passwd"], "unknown policy"),
        (["--intrinsics", "MISSING"], "cannot read intrinsics"),
        (["--segmask", "BADMASK"], "differs from the depth image"),
        (["--depth", "ZERO"], "no valid pixel"),
        (["--depth", "RGB"], "shape"),
        (["--depth", "TEXT"], "not a .npy or PNG"),
    ],
)
def test_bad_input_gives_one_clear_line(files, extra, match, tmp_path, monkeypatch):
    monkeypatch.setenv("DEXNET_MODELS", str(tmp_path / "none"))  # no shipped models
    np.save(files / "zero.npy", np.zeros((480, 640), np.float32))
    np.save(files / "rgb.npy", np.zeros((480, 640, 3), np.float32))
    (files / "text.npy").write_text("hello")
    cv2.imwrite(str(files / "bad.png"), np.zeros((10, 10), np.uint8))
    paths = {
        "MISSING": str(files / "nope.intr"),
        "BADMASK": str(files / "bad.png"),
        "ZERO": str(files / "zero.npy"),
        "RGB": str(files / "rgb.npy"),
        "TEXT": str(files / "text.npy"),
    }
    args = {
        "--depth": str(files / "d.npy"),
        "--intrinsics": str(files / "cam.intr"),
        "--png": str(files / "x.png"),
    }
    for key, value in zip(extra[::2], extra[1::2], strict=True):
        args[key] = paths.get(value, value)
    result = _run(*[x for pair in args.items() for x in pair])
    assert result.exit_code == 1
    assert match in " ".join(result.output.split()) and "Traceback" not in result.output


def test_gripper_option_plans_suction_with_the_shipped_model(files):
    from dexnet.shipped_models import default_model_path

    if default_model_path("suction") is None:
        pytest.skip("no shipped suction model")
    common = ["--depth", str(files / "d.npy"), "--intrinsics", str(files / "cam.intr")]
    common += ["--segmask", str(files / "m.png"), "--json"]
    result = _run(*common, "--policy", "cem", "--gripper", "suction")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["grasp"]["type"] == "suction"
    result = _run(*common, "--policy", "igq", "--gripper", "suction")
    assert (
        result.exit_code == 1 and "plans for parallel_jaw, not --gripper 'suction'" in result.output
    )
    assert "planarity-centroid" in result.output  # names the policies that can


def test_list_policies_names_each_policys_gripper():
    result = _run("--list-policies")
    lines = {line.split()[0]: line for line in result.output.splitlines() if line.strip()}
    assert "suction" in lines["planarity-centroid"] and "suction" not in lines["igq"]
    assert "--gripper parallel_jaw|suction" in lines["cem"]
    assert "chooses jaw or suction" in lines["composite"]


def test_plan_reads_the_policies_section_of_a_config_file(files):
    """--config sets top_k and the samplers; --top-k on the command line still wins."""
    import yaml

    path = files / "dexnet.yaml"
    path.write_text(yaml.safe_dump({"policies": {"policy": {"top_k": 2}}}))
    base = ["--depth", str(files / "d.npy"), "--intrinsics", str(files / "cam.intr"),
            "--segmask", str(files / "m.png"), "--policy", "igq", "--json"]  # fmt: skip
    planned = json.loads(_run(*base, "--config", str(path)).output)
    assert len(planned["top_k"]) == 2
    wins = json.loads(_run(*base, "--config", str(path), "--top-k", "4").output)
    assert len(wins["top_k"]) == 4
    path.write_text(yaml.safe_dump({"policies": {"antipodal_sampler": {"num_grasps": 0}}}))
    refused = _run(*base, "--config", str(path))
    assert refused.exit_code != 0 and "num_grasps" in refused.output


def test_a_suction_model_gets_the_suction_sampler_of_the_config_file(files):
    """Without --gripper the registry gives the policy its model's gripper's sampler."""
    import yaml

    from dexnet.shipped_models import default_model_path

    model = default_model_path("suction")
    if model is None:
        pytest.skip("the shipped suction model is not installed")
    path = files / "dexnet.yaml"
    path.write_text(yaml.safe_dump({"policies": {"suction_sampler": {"num_grasps": 40}}}))
    base = ["--depth", str(files / "d.npy"), "--intrinsics", str(files / "cam.intr"),
            "--segmask", str(files / "m.png"), "--policy", "ranking", "--model", str(model),
            "--json"]  # fmt: skip
    planned = _run(*base, "--config", str(path))
    assert planned.exit_code == 0, planned.output
    assert json.loads(planned.output)["grasp"]["type"] == "suction"
    path.write_text(yaml.safe_dump({"policies": {"suction_sampler": {"num_grasps": 0}}}))
    refused = _run(*base, "--config", str(path))  # the file's suction sampler is the one used
    assert refused.exit_code != 0 and "num_grasps" in refused.output
