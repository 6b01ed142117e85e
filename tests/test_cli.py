import json

import numpy as np
import pytest
import trimesh
import yaml
from typer.testing import CliRunner

import dexnet
from dexnet.cli import app

runner = CliRunner()

COMMANDS = [
    [],
    ["objects"],
    ["objects", "list"],
    ["objects", "show"],
    ["objects", "stable-poses"],
    ["objects", "report"],
    ["config"],
    ["config", "show"],
    ["grasps"],
    ["grasps", "sample"],
    ["grasps", "analyze"],
    ["render"],
    ["generate"],
    ["generate", "database"],
    ["generate", "dataset"],
    ["dataset"],
    ["dataset", "info"],
]


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: " ".join(c) or "dexnet")
def test_every_command_has_help_with_text(command):
    result = runner.invoke(app, [*command, "--help"])
    assert result.exit_code == 0, result.output
    assert "Usage" in result.output
    if len(command) == 2:
        assert "Example" in result.output


def test_version():
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0
    assert result.output.strip() == f"dexnet {dexnet.__version__}"


def test_objects_list_prints_one_key_per_line():
    result = runner.invoke(app, ["objects", "list"])
    assert result.exit_code == 0
    lines = result.output.strip().splitlines()
    assert lines == dexnet.objects.list_keys("builtin")


def test_show_and_stable_poses_write_pngs(tmp_path):
    key = dexnet.objects.list_keys("builtin")[0]
    result = runner.invoke(app, ["objects", "show", key, "--out", str(tmp_path / "v.png")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "v.png").read_bytes()[:4] == b"\x89PNG"
    result = runner.invoke(
        app,
        [
            "objects",
            "stable-poses",
            key,
            "--out",
            str(tmp_path / "p.png"),
            "--min-probability",
            "0",
        ],
    )
    assert result.exit_code == 0, result.output
    assert "stable poses" in result.output
    assert (tmp_path / "p.png").stat().st_size > 1000


def test_bad_input_is_one_clear_line_without_traceback(tmp_path):
    path = tmp_path / "empty.obj"
    path.write_text("")
    result = runner.invoke(app, ["objects", "show", str(path)])
    assert result.exit_code == 1
    assert "empty.obj" in result.output and "empty" in result.output
    assert "Traceback" not in result.output


def test_millimeter_file_needs_scale(tmp_path):
    path = tmp_path / "part_mm.stl"
    trimesh.creation.box([50.0, 40.0, 30.0]).export(path)
    result = runner.invoke(app, ["objects", "show", str(path)])
    assert result.exit_code == 1 and "--scale 0.001" in result.output
    result = runner.invoke(app, ["objects", "show", str(path), "--scale", "0.001"])
    assert result.exit_code == 0, result.output
    assert "0.0500" in result.output


def test_report_writes_files_and_resumes(tmp_path):
    out = tmp_path / "report"
    args = ["objects", "report", "--source", "builtin", "--out", str(out), "--limit", "3"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["objects"]) == 3
    for record in summary["objects"]:
        assert record["num_poses"] == len(record["probabilities"])
        assert sum(record["probabilities"]) <= 1 + 1e-9
        assert (out / record["preview"]).is_file()
    assert sum(r["num_poses"] > 0 for r in summary["objects"]) >= 2
    assert "| key |" in (out / "report.md").read_text()
    assert (out / "overview.png").is_file()
    again = runner.invoke(app, args)
    assert again.exit_code == 0
    assert "3 reused" in again.output
    assert json.loads((out / "summary.json").read_text())["objects"] == summary["objects"]


def test_report_lists_failures_without_stopping(tmp_path):
    folder = tmp_path / "meshes"
    folder.mkdir()
    trimesh.creation.box([0.05, 0.04, 0.03]).export(folder / "good.stl")
    (folder / "bad.obj").write_text("")
    result = runner.invoke(
        app, ["objects", "report", "--source", str(folder), "--out", str(tmp_path / "r")]
    )
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert [r["key"] for r in summary["objects"]] == ["meshes/good"]
    assert summary["failures"][0]["key"] == "meshes/bad"
    assert "empty" in summary["failures"][0]["error"]


def test_config_show_writes_one_file_every_command_reads_its_section_of(tmp_path):
    from dexnet.commands.common import config_from
    from dexnet.config import SECTIONS, load_config, section_model
    from dexnet.learn.config import TrainingConfig, load_training_config

    result = runner.invoke(app, ["config", "show"])
    assert result.exit_code == 0, result.output
    data = yaml.safe_load(result.output)
    assert list(data) == list(SECTIONS)  # every section, in order
    path = tmp_path / "dexnet.yaml"
    path.write_text(result.output)
    for name in SECTIONS:  # each section round-trips to its defaults
        model = section_model(name)
        assert load_config(path, model, section=name) == model()
    generation = load_config(path, section_model("generation"), section="generation")
    assert config_from(path).objects == generation.objects  # objects/grasps read generation's
    assert config_from(None) == dexnet.config.DexnetConfig()
    assert load_training_config(path) == TrainingConfig()
    # an edit in one section reaches the command that reads it, and only that
    data["training"]["epochs"] = 7
    data["generation"]["objects"]["mass"] = 0.3
    path.write_text(yaml.safe_dump(data))
    assert load_training_config(path).epochs == 7
    assert config_from(path).objects.mass == 0.3
    shown = runner.invoke(app, ["config", "show", "--config", str(path), "--section", "training"])
    assert yaml.safe_load(shown.output)["training"]["epochs"] == 7
    data["training"]["epoch"] = 3  # a typo is an error naming the key
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(dexnet.errors.ConfigError, match="epoch"):
        load_training_config(path)
    unknown = runner.invoke(app, ["config", "show", "--section", "planning"])
    assert unknown.exit_code != 0 and "training" in unknown.output


@pytest.mark.parametrize("gripper", ["yumi", "suction"])
def test_grasps_sample_and_analyze(tmp_path, gripper):
    grasps = tmp_path / "g.npz"
    result = runner.invoke(
        app,
        [
            "grasps",
            "sample",
            "builtin/box-01",
            "--gripper",
            gripper,
            "-n",
            "12",
            "--out",
            str(grasps),
            "--png",
            str(tmp_path / "g.png"),
        ],
    )
    assert result.exit_code == 0, result.output
    loaded, metadata, _ = dexnet.grasps.load_grasps(grasps)
    assert len(loaded) == 12 and metadata["object"] == "builtin/box-01"
    assert (tmp_path / "g.png").stat().st_size > 1000
    out = tmp_path / "m.npz"
    result = runner.invoke(
        app,
        [
            "grasps",
            "analyze",
            "builtin/box-01",
            str(grasps),
            "--gripper",
            gripper,
            "--samples",
            "5",
            "--out",
            str(out),
        ],
    )
    assert result.exit_code == 0, result.output
    _, metadata, arrays = dexnet.grasps.load_grasps(out)
    name = "robust_wrench_resistance" if gripper == "suction" else "robust_ferrari_canny"
    assert arrays[name].shape == (12,) and np.all(arrays[name] >= 0)
    np.testing.assert_array_equal(
        arrays["label"], arrays[name] > (0.5 if gripper == "suction" else 0.002)
    )


def _unwrapped(text: str) -> str:
    return " ".join(text.split())


def test_analyze_rejects_a_non_grasp_file(tmp_path):
    # a path far wider than 80 columns: the message must not be wrapped into it
    folder = tmp_path / ("a-long-folder-name-" * 6)
    folder.mkdir()
    bad = folder / "bad.npz"
    np.savez(bad, x=np.zeros(3))
    result = runner.invoke(app, ["grasps", "analyze", "builtin/box-01", str(bad)])
    assert result.exit_code == 1 and "not a grasp file" in _unwrapped(result.output)
    assert f"error: {bad}: not a grasp file" in result.output  # one unbroken line
    assert len(result.output.strip().splitlines()) == 1


def _grasp_files(tmp_path):
    from dexnet.grasps import ParallelJawGrasp, SuctionGrasp, save_grasps

    jaw = tmp_path / "pj.npz"
    save_grasps(jaw, [ParallelJawGrasp(np.zeros(3), np.array([1.0, 0, 0]), 0.03, 0.0)])
    cup = tmp_path / "suction.npz"
    save_grasps(cup, [SuctionGrasp(np.array([0, 0, 0.01]), np.array([0, 0, -1.0]))])
    return jaw, cup


@pytest.mark.parametrize(
    ("which", "gripper", "match"),
    [
        ("pj", "suction", "holds parallel-jaw grasps but --gripper suction"),
        ("suction", "yumi", "holds suction grasps but --gripper yumi"),
    ],
)
def test_analyze_refuses_grasps_of_the_other_gripper_in_one_line(tmp_path, which, gripper, match):
    jaw, cup = _grasp_files(tmp_path)
    path = jaw if which == "pj" else cup
    args = ["grasps", "analyze", "builtin/box-01", str(path), "--gripper", gripper]
    result = runner.invoke(app, args)
    assert result.exit_code == 1, result.output
    assert match in result.output and "Traceback" not in result.output
    assert len(result.output.strip().splitlines()) == 1


def test_sample_help_names_both_grippers():
    result = runner.invoke(app, ["grasps", "sample", "--help"])
    assert result.exit_code == 0
    assert "yumi" in result.output and "suction" in result.output


def test_results_are_not_wrapped_at_80_columns(tmp_path):
    from dexnet.commands.common import console

    with console.capture() as captured:
        console.print("x" * 70 + " width = 37.8 px (0.050 m)", highlight=False)
    assert captured.get().count("\n") == 1 and "width = 37.8 px" in captured.get()


def test_plan_lists_policies_without_a_depth_image():
    result = runner.invoke(app, ["plan", "--list-policies"])
    assert result.exit_code == 0, result.output
    lines = {line.split()[0]: line for line in result.output.splitlines() if line.strip()}
    assert set(lines) >= {"cem", "ranking", "fully-convolutional", "igq", "random"}
    from dexnet.shipped_models import default_model_path

    if default_model_path("parallel_jaw") is not None:  # the shipped models are installed
        for name in ("cem", "ranking", "fully-convolutional"):
            assert "shipped model" in lines[name] and "needs --model" not in lines[name]


def test_plan_without_depth_says_which_flag():
    result = runner.invoke(app, ["plan"])
    assert result.exit_code == 1 and "--depth" in result.output


def test_plan_hints_name_the_flags_not_the_keywords(tmp_path):
    np.save(tmp_path / "d.npy", np.full((48, 64), 700, dtype=np.int32))
    args = ["plan", "--depth", str(tmp_path / "d.npy"), "--fx", "50", "--fy", "50"]
    result = runner.invoke(app, [*args, "--cx", "32", "--cy", "24", "--policy", "igq"])
    assert result.exit_code == 1
    assert "--depth-scale" in result.output and "depth_scale" not in result.output


def test_dataset_info_on_an_empty_dataset_is_one_clear_line(tmp_path):
    from dexnet.data import ShardWriter, schema_for

    writer = ShardWriter(tmp_path / "ds", schema_for("parallel_jaw", 32), 10, {"objects": []})
    writer.close()
    result = runner.invoke(app, ["dataset", "info", str(tmp_path / "ds")])
    assert result.exit_code == 1
    assert "has no rows" in result.output and "Traceback" not in result.output


def _fake_stage(error: str | None):
    """A generation stage in which every object fails with ``error`` (or succeeds)."""
    from dexnet.data.generate import StageSummary

    def stage(*, config, progress=None, **kwargs):
        keys = list(config.database.keys)
        if error is None:
            return StageSummary(done=keys)
        return StageSummary(failures={key: error for key in keys})

    return stage


def test_demo_stops_at_a_stage_that_failed_naming_the_cause_once(tmp_path, monkeypatch):
    import dexnet.data.generate as generate

    cause = "BackendUnavailableError: OSMesa context creation failed; install libosmesa6"
    monkeypatch.setattr(generate, "generate_database", _fake_stage(cause))
    out = tmp_path / "demo"
    result = runner.invoke(app, ["demo", "--quick", "--out", str(out), "--workers", "1"])
    assert result.exit_code == 1
    assert "Stage 1/6" in result.output and "Stage 2/6" not in result.output
    text = _unwrapped(result.output)
    assert text.count("OSMesa context creation failed") == 1 and "4 of 4 objects failed" in text
    assert "run the same command again" in text and "Traceback" not in result.output


def test_demo_fresh_discards_the_previous_stages_only(tmp_path, monkeypatch):
    import dexnet.data.generate as generate

    monkeypatch.setattr(generate, "generate_database", _fake_stage("RenderError: stop here"))
    out = tmp_path / "demo"
    (out / "dataset" / "shards").mkdir(parents=True)
    (out / "report.md").write_text("old")
    (out / "notes.txt").write_text("the user's own file")
    runner.invoke(app, ["demo", "--quick", "--out", str(out), "--workers", "1"])
    assert (out / "dataset" / "shards").is_dir()  # without --fresh a run resumes
    result = runner.invoke(app, ["demo", "--quick", "--out", str(out), "--fresh"])
    assert result.exit_code == 1 and "stop here" in result.output
    assert not (out / "dataset").exists() and not (out / "report.md").exists()
    assert (out / "notes.txt").read_text() == "the user's own file"


#: Libraries that ``import dexnet`` and ``dexnet --help`` / ``--version`` must not import.
HEAVY = ("torch", "trimesh", "scipy", "matplotlib", "mujoco")

_PROBE = """
import json, sys
{code}
print(json.dumps(sorted(m for m in {heavy!r} if m in sys.modules)))
"""


def _heavy_modules_after(code: str) -> list[str]:
    import subprocess
    import sys

    script = _PROBE.format(code=code, heavy=HEAVY)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize(
    "code",
    [
        "import dexnet",
        "import dexnet; dexnet.__version__; dexnet.errors",
        "import dexnet.render, dexnet.grippers",
        "from dexnet.cli import app\ntry:\n    app(['--help'])\nexcept SystemExit:\n    pass",
        "from dexnet.cli import app\ntry:\n    app(['--version'])\nexcept SystemExit:\n    pass",
        "from dexnet.cli import app\ntry:\n    app(['plan', '--help'])\nexcept SystemExit:\n"
        "    pass",
    ],
    ids=["import", "version-attribute", "render-grippers", "help", "version", "plan-help"],
)
def test_start_up_imports_no_heavy_library(code):
    assert _heavy_modules_after(code) == []


def test_the_probe_sees_a_heavy_import():
    """The start-up test above can fail: a subpackage that needs trimesh is seen."""
    assert "trimesh" in _heavy_modules_after("import dexnet; dexnet.objects.load")


def test_subpackages_are_attributes_of_dexnet():
    import subprocess
    import sys

    code = (
        "import dexnet\n"
        "assert dexnet.geometry.CameraIntrinsics and dexnet.objects.load\n"
        "assert dexnet.render.Scene and dexnet.grippers.ParallelJawGripper.yumi()\n"
        "assert 'objects' in dir(dexnet) and dexnet.__version__\n"
        "from dexnet.render import render, Camera\n"
        "from dexnet.grippers import SuctionGripper, close_jaws\n"
        "import dexnet.render as R\n"
        "assert R.scene.sample_planar_poses and R.backends.backend_names()\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        dexnet.nope  # noqa: B018


def test_generate_and_dataset_info(tmp_path):
    config = tmp_path / "gen.yaml"
    config.write_text(
        "database:\n  keys: [builtin/box-03, builtin/extrusion-05]\n  num_grasps: 30\n"
        "  grippers: [yumi]\nrobust_quality:\n  num_samples: 5\n"
        "dataset:\n  images_per_pose: 3\n"
    )
    result = runner.invoke(
        app,
        ["generate", "database", str(tmp_path / "db"), "--config", str(config), "--workers", "1"],
    )
    assert result.exit_code == 0, result.output
    assert "2 computed" in result.output
    result = runner.invoke(
        app,
        [
            "generate",
            "dataset",
            str(tmp_path / "db"),
            str(tmp_path / "ds"),
            "--config",
            str(config),
            "--workers",
            "1",
        ],
    )
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, ["dataset", "info", str(tmp_path / "ds")])
    assert result.exit_code == 0, result.output
    assert "| builtin/box-03 |" in result.output and "positive" in result.output
    assert (tmp_path / "ds" / "card.png").stat().st_size > 1000


def test_dataset_info_on_a_non_dataset(tmp_path):
    result = runner.invoke(app, ["dataset", "info", str(tmp_path)])
    assert result.exit_code == 1 and "not a dexnet dataset" in result.output


def test_sigterm_stops_child_processes_instead_of_orphaning_them(tmp_path):
    """A terminated command kills the child it waits on (e.g. CoACD) and exits with 143."""
    import os
    import signal
    import subprocess
    import sys
    import time

    pidfile = tmp_path / "child.pid"
    script = (
        "import signal, subprocess\n"
        "from dexnet.cli import _exit_on_sigterm\n"
        "signal.signal(signal.SIGTERM, _exit_on_sigterm)\n"
        f"subprocess.run(['sh', '-c', 'echo $$ > {pidfile}; exec sleep 60'])\n"
    )
    parent = subprocess.Popen([sys.executable, "-c", script])
    deadline = time.monotonic() + 30
    while not (pidfile.exists() and pidfile.read_text().strip()):
        assert time.monotonic() < deadline and parent.poll() is None
        time.sleep(0.05)
    child = int(pidfile.read_text())
    parent.send_signal(signal.SIGTERM)
    assert parent.wait(timeout=20) == 128 + signal.SIGTERM
    with pytest.raises(ProcessLookupError):  # killed and reaped by subprocess.run
        os.kill(child, 0)


def test_commands_install_the_sigterm_handler():
    import signal

    from dexnet.cli import _exit_on_sigterm

    before = signal.getsignal(signal.SIGTERM)
    try:
        result = CliRunner().invoke(app, ["config", "show"])
        assert result.exit_code == 0
        assert signal.getsignal(signal.SIGTERM) is _exit_on_sigterm
    finally:
        signal.signal(signal.SIGTERM, before)


def test_generate_dataset_with_failed_objects_exits_1_naming_the_cause_once(tmp_path, monkeypatch):
    import dexnet.data.generate as generate

    cause = "BackendUnavailableError: no render backend works in this process"
    monkeypatch.setattr(generate, "generate_dataset", _fake_stage(cause))
    config = tmp_path / "gen.yaml"
    config.write_text("database:\n  keys: [builtin/box-03, builtin/box-04, builtin/box-05]\n")
    args = ["generate", "dataset", str(tmp_path / "db"), str(tmp_path / "ds"), "-c", str(config)]
    result = runner.invoke(app, args)
    assert result.exit_code == 1
    text = _unwrapped(result.output)
    assert text.count("no render backend works") == 1 and "3 of 3 objects failed" in text
    assert "dataset incomplete" in text and "Traceback" not in result.output
    monkeypatch.setattr(generate, "generate_database", _fake_stage(cause))
    result = runner.invoke(app, ["generate", "database", str(tmp_path / "db"), "-c", str(config)])
    assert result.exit_code == 1 and "database empty" in _unwrapped(result.output)


def test_demo_continues_past_a_partial_database_and_stops_at_a_failed_dataset(
    tmp_path, monkeypatch
):
    import dexnet.data.generate as generate
    from dexnet.data.generate import StageSummary

    def database(*, config, progress=None, **kwargs):
        keys = list(config.database.keys)
        return StageSummary(done=keys[1:], failures={keys[0]: "MeshLoadError: bad mesh"})

    monkeypatch.setattr(generate, "generate_database", database)
    monkeypatch.setattr(generate, "generate_dataset", _fake_stage("RenderError: no GL"))
    out = tmp_path / "demo"
    result = runner.invoke(app, ["demo", "--quick", "--out", str(out), "--workers", "1"])
    assert result.exit_code == 1
    text = _unwrapped(result.output)
    assert "warning: 1 of 4 objects failed: MeshLoadError: bad mesh" in text
    assert "Stage 2/6" in text and "Stage 3/6" not in text
    assert "the dataset stage did not finish: 4 of 4 objects failed: RenderError: no GL" in text


def test_render_names_the_backend_it_chose_once_on_stderr(tmp_path):
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    command = [sys.executable, "-m", "dexnet.cli", "render", "builtin/box-01", "--out",
               str(tmp_path)]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.startswith("render backend: ")]
    assert len(lines) == 1, done.stderr
    assert lines[0].split()[2] in ("egl", "osmesa", "raycast")
    assert "render backend" not in done.stdout  # results stay clean on stdout
    assert (tmp_path / "depth.npy").is_file()


def test_console_script_answers_version_without_typer_and_passes_the_rest_on():
    import subprocess
    import sys

    code = (
        "import sys; sys.argv = ['dexnet', '--version']\n"
        "from dexnet.entry import main; main()\n"
        "assert 'typer' not in sys.modules and 'rich' not in sys.modules, 'typer or rich loaded'\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout == f"dexnet {dexnet.__version__}\n"
    code = (
        "import sys; sys.argv = ['dexnet', 'objects', 'list']\n"
        "from dexnet.entry import main; main()"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "builtin/box-00" in done.stdout.splitlines()


def test_a_flag_given_beats_the_config_file_which_beats_the_flag_default(tmp_path):
    from typing import Annotated

    import typer

    from dexnet.bench import TabletopConfig
    from dexnet.commands.common import ConfigOption, settings_from

    probe = typer.Typer()

    @probe.command()
    def show(
        ctx: typer.Context,
        trials: Annotated[int, typer.Option()] = 100,
        seed: Annotated[int, typer.Option()] = 0,
        config: ConfigOption = None,
    ) -> None:
        flags = {"trials": ("trials", trials), "seed": ("seed", seed)}
        settings = settings_from(ctx, config, TabletopConfig, "tabletop", flags)
        print(settings.trials, settings.seed, settings.noise.sigma)

    path = tmp_path / "dexnet.yaml"
    path.write_text(yaml.safe_dump({"tabletop": {"trials": 7, "noise": {"sigma": 0.002}}}))
    default_sigma = TabletopConfig().noise.sigma
    assert runner.invoke(probe, []).output.split() == ["100", "0", str(default_sigma)]
    assert runner.invoke(probe, ["--config", str(path)]).output.split() == ["7", "0", "0.002"]
    shown = runner.invoke(probe, ["--config", str(path), "--trials", "3", "--seed", "5"])
    assert shown.output.split() == ["3", "5", "0.002"]
    path.write_text(yaml.safe_dump({"tabletop": {"trial": 7}}))  # a typo names the key
    assert "trial" in str(runner.invoke(probe, ["--config", str(path)]).exception)
