"""Command-line interface: ``dexnet <group> <command>``; thin wrappers over library calls.

Each group lives in :mod:`dexnet.commands` (or its layer's ``commands`` module); this module
only assembles them.
"""

from __future__ import annotations

import signal
import sys
import threading
from typing import Annotated

import typer

import dexnet
from dexnet.commands.bandits import bandits_app
from dexnet.commands.bench import bench_app
from dexnet.commands.cage import cage_app
from dexnet.commands.common import ConfigOption, configure_logging, console, friendly_errors
from dexnet.commands.demo import demo_command
from dexnet.commands.generate import dataset_app, generate_app
from dexnet.commands.gpis import gpis_command
from dexnet.commands.grasps import grasps_app
from dexnet.commands.learn import evaluate_command, train_command
from dexnet.commands.objects import objects_app
from dexnet.commands.plan import plan_command, serve_command
from dexnet.commands.render import render_command

app = typer.Typer(
    name="dexnet",
    help="Dexterity Network: objects, robust grasp metrics, synthetic depth data, GQ-CNNs.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
config_app = typer.Typer(help="Configuration files.", no_args_is_help=True)
app.add_typer(objects_app, name="objects")
app.add_typer(grasps_app, name="grasps")
app.add_typer(generate_app, name="generate")
app.add_typer(dataset_app, name="dataset")
app.add_typer(bench_app, name="bench")
app.add_typer(bandits_app, name="bandits")
app.add_typer(cage_app, name="cage")
app.add_typer(config_app, name="config")
app.command("render")(render_command)
app.command("train")(train_command)
app.command("evaluate")(evaluate_command)
app.command("plan")(plan_command)
app.command("serve")(serve_command)
app.command("demo")(demo_command)
app.command("gpis")(gpis_command)


def _version_callback(value: bool) -> None:
    if value:
        console.print(f"dexnet {dexnet.__version__}")
        raise typer.Exit()


def _exit_on_sigterm(signum, frame) -> None:
    """SIGTERM ends a command the way Ctrl-C does, so its cleanup runs.

    Python's default SIGTERM action ends the process on the spot: no ``finally`` blocks, so a
    child process (a CoACD decomposition, a renderer) would run on orphaned and open record
    logs would not be closed. Raising SystemExit instead unwinds normally: ``subprocess.run``
    kills its child and record logs close. Resumable runs continue from their records.
    """
    raise SystemExit(128 + signum)


@app.callback()
def main(
    version: Annotated[
        bool,
        typer.Option(
            "--version",
            callback=_version_callback,
            is_eager=True,
            help="Print the version and exit.",
        ),
    ] = False,
) -> None:
    """Dexterity Network: objects, robust grasp metrics, synthetic depth data, GQ-CNNs."""
    configure_logging()
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _exit_on_sigterm)


@config_app.command("show")
@friendly_errors
def config_show(
    config: ConfigOption = None,
    section: Annotated[
        str | None,
        typer.Option(
            help="One section only (generation, training, policies, simulation, tabletop, "
            "bin, service); default: all of them."
        ),
    ] = None,
) -> None:
    """Print every configuration section (defaults, or a file merged over them) as YAML.

    The output is one file: edit it and pass it to any command with --config; each command
    reads its own section (generation: objects, grasps, generate; training: train;
    policies: plan; tabletop, bin: bench; service: serve), and flags given on the command
    line win over it. simulation lists the physics settings the benchmarks use, for
    reference. Example: dexnet config show > dexnet.yaml
    """
    import yaml

    from dexnet.config import SECTIONS, load_config, section_model

    names = list(SECTIONS) if section is None else [section]
    out, header = {}, ["# dexnet configuration: one section per stage."]
    for name in names:
        model = section_model(name)
        out[name] = load_config(config, model, section=name).model_dump(mode="json")
        readers = SECTIONS[name][1]
        header.append(
            f"#   {name}: read by dexnet {readers}" if readers else f"#   {name}: reference only"
        )
    text = yaml.safe_dump(out, sort_keys=False)
    sys.stdout.write(("\n".join(header) + "\n" if section is None else "") + text)


if __name__ == "__main__":  # pragma: no cover
    app()
