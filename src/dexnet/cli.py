"""Command-line interface: ``dexnet <group> <command>``; thin wrappers over library calls."""

from __future__ import annotations

import functools
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

import dexnet
from dexnet.config import DexnetConfig, load_config, update_config
from dexnet.errors import DexnetError

app = typer.Typer(
    name="dexnet",
    help="Dexterity Network: objects, robust grasp metrics, synthetic depth data, GQ-CNNs.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
objects_app = typer.Typer(
    help="Object meshes: list, inspect, stable poses, reports.", no_args_is_help=True
)
config_app = typer.Typer(help="Configuration files.", no_args_is_help=True)
app.add_typer(objects_app, name="objects")
app.add_typer(config_app, name="config")

console = Console()
err_console = Console(stderr=True)

ConfigOption = Annotated[
    Path | None, typer.Option("--config", "-c", help="YAML config (see `dexnet config show`).")
]
ScaleOption = Annotated[
    float | None,
    typer.Option(help="Factor converting the mesh file's units to meters, e.g. 0.001 for mm."),
]


def _friendly_errors(func):
    """Print dexnet errors as one line on stderr and exit 1, without a traceback."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except DexnetError as exc:
            err_console.print(f"[bold red]error:[/] {exc}", highlight=False)
            raise typer.Exit(1) from None

    return wrapper


def _version_callback(value: bool) -> None:
    if value:
        console.print(f"dexnet {dexnet.__version__}")
        raise typer.Exit()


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


def _config(path: Path | None, scale: float | None = None) -> DexnetConfig:
    config = load_config(path)
    return update_config(config, {"objects.scale": scale}) if scale is not None else config


@objects_app.command("list")
@_friendly_errors
def objects_list(
    source: Annotated[
        str, typer.Option(help="'builtin', 'pybullet', or a folder of meshes.")
    ] = "builtin",
) -> None:
    """List object keys, one per line.

    Example: dexnet objects list --source pybullet | head
    """
    for key in dexnet.objects.list_keys(source):
        print(key)


@objects_app.command("show")
@_friendly_errors
def objects_show(
    key: Annotated[str, typer.Argument(help="Object key (builtin/box-00) or mesh file path.")],
    out: Annotated[Path | None, typer.Option(help="Write a PNG with three views here.")] = None,
    scale: ScaleOption = None,
    config: ConfigOption = None,
) -> None:
    """Load, repair and normalize one object and print its facts.

    Example: dexnet objects show builtin/revolve-03 --out revolve.png
    """
    cfg = _config(config, scale)
    obj = dexnet.objects.load(key, cfg.objects)
    props = obj.mass_properties
    table = Table(title=obj.key, show_header=False)
    table.add_row("source", obj.source)
    table.add_row("vertices / faces", f"{len(obj.mesh.vertices)} / {len(obj.mesh.faces)}")
    table.add_row("extents (m)", " × ".join(f"{e:.4f}" for e in obj.extents))
    table.add_row("scale applied", f"{obj.scale:g}")
    table.add_row("watertight", str(obj.watertight))
    table.add_row("repair", obj.repair.summary())
    table.add_row("mass (kg)", f"{props.mass:g}")
    table.add_row("volume (m³)", f"{props.volume:.4g}  [{props.method}]")
    table.add_row("center of mass (m)", str(props.center_of_mass.round(6).tolist()))
    table.add_row("inertia diag (kg·m²)", str(props.inertia.diagonal().round(8).tolist()))
    console.print(table)
    if out is not None:
        from dexnet.viz.meshes import save_object_views

        save_object_views(obj.mesh, out, title=obj.key)
        console.print(f"wrote {out}")


@objects_app.command("stable-poses")
@_friendly_errors
def objects_stable_poses(
    key: Annotated[str, typer.Argument(help="Object key or mesh file path.")],
    out: Annotated[Path | None, typer.Option(help="PNG of the object in each pose.")] = None,
    min_probability: Annotated[
        float | None, typer.Option(help="Override stable_poses.min_probability.")
    ] = None,
    scale: ScaleOption = None,
    config: ConfigOption = None,
) -> None:
    """Compute quasi-static stable poses; print them and draw them.

    Example: dexnet objects stable-poses builtin/box-00 --out box-poses.png
    """
    cfg = _config(config, scale)
    pose_cfg = cfg.stable_poses
    if min_probability is not None:
        pose_cfg = update_config(
            cfg, {"stable_poses.min_probability": min_probability}
        ).stable_poses
    obj = dexnet.objects.load(key, cfg.objects)
    poses = dexnet.objects.stable_poses(obj, pose_cfg)
    table = Table(title=f"{obj.key}: {len(poses)} stable poses")
    for column in ("pose", "probability", "facet normal (object frame)", "COM height (m)"):
        table.add_column(column)
    for i, pose in enumerate(poses):
        height = (pose.T_table_obj @ [*obj.center_of_mass, 1.0])[2]
        table.add_row(
            str(i), f"{pose.probability:.4f}", str(pose.normal.round(4).tolist()), f"{height:.4f}"
        )
    console.print(table)
    if out is not None:
        from dexnet.viz.meshes import save_stable_pose_grid

        save_stable_pose_grid(
            obj.mesh,
            [p.T_table_obj for p in poses],
            [p.probability for p in poses],
            out,
            title=obj.key,
        )
        console.print(f"wrote {out}")


@objects_app.command("report")
@_friendly_errors
def objects_report(
    source: Annotated[str, typer.Option(help="'builtin', 'pybullet', or a folder.")] = "builtin",
    out: Annotated[Path, typer.Option(help="Report folder.")] = Path("reports/objects"),
    limit: Annotated[int | None, typer.Option(help="Only the first N objects.")] = None,
    previews: Annotated[bool, typer.Option(help="Draw per-object pose PNGs.")] = True,
    config: ConfigOption = None,
) -> None:
    """Normalize every object of a source, compute stable poses, write a report.

    Resumes: objects already in the report folder with the same config are reused.

    Example: dexnet objects report --source builtin --out reports/objects
    """
    from dexnet.viz.object_report import write_object_report

    cfg = _config(config)
    keys = dexnet.objects.list_keys(source)
    keys = keys[:limit] if limit is not None else keys
    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[key]}"),
        TimeRemainingColumn(),
    )
    with Progress(*columns, console=err_console, transient=False) as bar:
        task = bar.add_task("objects", total=len(keys), key="")
        report = write_object_report(
            source,
            out,
            cfg,
            keys=keys,
            previews=previews,
            progress=lambda key: bar.update(task, advance=1, key=key),
        )
    n_poses = sum(r["num_poses"] for r in report.records)
    console.print(
        f"{len(report.records)} objects, {n_poses} stable poses, {len(report.failures)} failed "
        f"({report.reused} reused from a previous run) → {out / 'report.md'}"
    )
    for failure in report.failures:
        err_console.print(f"  [yellow]failed[/] {failure['key']}: {failure['error']}")


@config_app.command("show")
@_friendly_errors
def config_show(config: ConfigOption = None) -> None:
    """Print a configuration (the defaults, or a file merged over them) as YAML.

    Example: dexnet config show > dexnet.yaml
    """
    import yaml

    cfg = load_config(config)
    sys.stdout.write(yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False))


if __name__ == "__main__":  # pragma: no cover
    app()
