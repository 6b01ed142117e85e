import subprocess
import sys

import typer
from learn_helpers import write_bars
from typer.testing import CliRunner

from dexnet.commands.learn import evaluate_command, train_command

app = typer.Typer()
app.command("train")(train_command)
app.command("evaluate")(evaluate_command)
runner = CliRunner()


def test_train_and_evaluate_commands(tmp_path, pj_dataset):
    config = tmp_path / "train.yaml"
    config.write_text("training:\n  batch_size: 64\n  log_every: 2\n")
    out = tmp_path / "model"
    result = runner.invoke(
        app,
        [
            "train",
            str(pj_dataset.root),
            "--config",
            str(config),
            "--out",
            str(out),
            "--epochs",
            "2",
            "--set",
            "seed=3",
        ],
    )
    assert result.exit_code == 0, result.output
    assert "gqcnn-4.0-pj-32" in result.output and "held-out" in result.output
    assert (out / "report.md").is_file()
    result = runner.invoke(app, ["evaluate", str(out), str(pj_dataset.root)])
    assert result.exit_code == 0, result.output
    assert (out / "evaluation" / "dataset-val" / "report.md").is_file()
    other = write_bars(tmp_path / "other", n=64, seed=5)
    result = runner.invoke(app, ["evaluate", str(out), str(other.root), "-o", str(tmp_path / "r")])
    assert result.exit_code == 0 and "(all)" in result.output


def test_commands_print_errors_without_traceback(tmp_path, pj_dataset):
    result = runner.invoke(
        app,
        ["train", str(pj_dataset.root), "-a", "gqcnn-4.0-suction", "--out", str(tmp_path / "m")],
    )
    assert result.exit_code == 1 and "error:" in result.output
    assert "cannot train gqcnn-4.0-suction" in " ".join(result.output.split())
    result = runner.invoke(app, ["train", str(pj_dataset.root), "--set", "epochs"])
    assert result.exit_code == 1 and "key=value" in result.output
    result = runner.invoke(app, ["evaluate", str(tmp_path), str(pj_dataset.root)])
    assert result.exit_code == 1 and "no config.json" in " ".join(result.output.split())


def test_torch_is_imported_only_by_dexnet_learn():
    code = (
        "import sys, dexnet, dexnet.data, dexnet.render, dexnet.quality, dexnet.commands.learn;"
        "assert 'torch' not in sys.modules, 'torch imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
