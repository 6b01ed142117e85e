"""``dexnet objects ...``: list, inspect, stable poses, reports."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

import dexnet
from dexnet.commands.common import (
    ConfigOption,
    ScaleOption,
    config_from,
    console,
    err_console,
    friendly_errors,
)

objects_app = typer.Typer(
    help="Object meshes: list, inspect, stable poses, reports.", no_args_is_help=True
)


@objects_app.command("list")
@friendly_errors
def objects_list(
    source: Annotated[
        str, typer.Option(help="'builtin', 'procedural', 'pybullet', or a folder of meshes.")
    ] = "builtin",
) -> None:
    """List object keys, one per line.

    Example: dexnet objects list --source pybullet | head
    """
    for key in dexnet.objects.list_keys(source):
        print(key)


@objects_app.command("show")
@friendly_errors
def objects_show(
    key: Annotated[str, typer.Argument(help="Object key (builtin/box-00) or mesh file path.")],
    out: Annotated[Path | None, typer.Option(help="Write a PNG with three views here.")] = None,
    scale: ScaleOption = None,
    config: ConfigOption = None,
) -> None:
    """Load, repair and normalize one object and print its facts.

    Example: dexnet objects show builtin/revolve-03 --out revolve.png
    """
    cfg = config_from(config, scale)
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
@friendly_errors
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
    cfg = config_from(config, scale)
    pose_cfg = cfg.stable_poses
    if min_probability is not None:
        from dexnet.config import update_config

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
@friendly_errors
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
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    from dexnet.viz.object_report import write_object_report

    cfg = config_from(config)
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
