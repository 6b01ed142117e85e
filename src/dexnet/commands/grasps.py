"""``dexnet grasps ...``: sample grasps on an object and analyze them with robust metrics."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.table import Table

import dexnet
from dexnet.commands.common import ConfigOption, ScaleOption, config_from, console, friendly_errors
from dexnet.config import update_config
from dexnet.grasps import load_grasps, save_grasps

grasps_app = typer.Typer(
    help="Grasps: sample on meshes, analyze robust quality.", no_args_is_help=True
)

GripperOption = Annotated[
    str, typer.Option(help="Gripper preset ('yumi') or a path to an original params.json.")
]
SeedOption = Annotated[int, typer.Option(help="Random seed (same seed, same result).")]


@grasps_app.command("sample")
@friendly_errors
def grasps_sample(
    key: Annotated[str, typer.Argument(help="Object key (builtin/box-00) or mesh file path.")],
    gripper: GripperOption = "yumi",
    num_grasps: Annotated[int, typer.Option("-n", "--num-grasps", help="Grasps wanted.")] = 100,
    seed: SeedOption = 0,
    out: Annotated[Path, typer.Option(help="Grasp file (.npz).")] = Path("grasps.npz"),
    png: Annotated[Path | None, typer.Option(help="PNG of the grasps on the object.")] = None,
    scale: ScaleOption = None,
    config: ConfigOption = None,
) -> None:
    """Sample antipodal parallel-jaw grasps on an object (thesis 3.2.2).

    Example: dexnet grasps sample builtin/union-01 --gripper yumi -n 100 --png grasps.png
    """
    from dexnet.sampling import antipodal_grasps

    cfg = config_from(config, scale)
    obj = dexnet.objects.load(key, cfg.objects)
    grip = dexnet.grippers.get_gripper(gripper)
    grasps = antipodal_grasps(obj, grip, num_grasps, rng=np.random.default_rng(seed))
    metadata = {
        "object": obj.key,
        "gripper": grip.model_dump(),
        "seed": seed,
        "dexnet": dexnet.__version__,
    }
    save_grasps(out, grasps, metadata)
    console.print(f"{len(grasps)} grasps on {obj.key} → {out}")
    if png is not None:
        from dexnet.viz.grasps import save_grasp_figure

        save_grasp_figure(obj.mesh, grasps, png, title=f"{obj.key}: {len(grasps)} grasps")
        console.print(f"wrote {png}")


@grasps_app.command("analyze")
@friendly_errors
def grasps_analyze(
    key: Annotated[str, typer.Argument(help="Object key or mesh file the grasps belong to.")],
    grasp_file: Annotated[Path, typer.Argument(help="Grasps from `dexnet grasps sample`.")],
    gripper: GripperOption = "yumi",
    samples: Annotated[int | None, typer.Option(help="Monte-Carlo samples per grasp.")] = None,
    seed: SeedOption = 0,
    out: Annotated[
        Path | None, typer.Option(help="Output .npz (default: <grasps>-metrics).")
    ] = None,
    png: Annotated[Path | None, typer.Option(help="PNG colored by the robust metric.")] = None,
    scale: ScaleOption = None,
    config: ConfigOption = None,
) -> None:
    """Compute nominal and robust quality of grasps (robust metric from the config).

    Writes the grasps with arrays ``ferrari_canny``, ``force_closure``, ``robust_<metric>``,
    ``robust_<metric>_std_error`` and ``label`` (robust value > label_threshold).

    Example: dexnet grasps analyze builtin/union-01 grasps.npz --png analyzed.png
    """
    from dexnet.quality import evaluate, robust

    cfg = config_from(config, scale)
    if samples is not None:
        cfg = update_config(cfg, {"robust_quality.num_samples": samples})
    quality_cfg = cfg.robust_quality
    obj = dexnet.objects.load(key, cfg.objects)
    grip = dexnet.grippers.get_gripper(gripper)
    grasps, metadata, _ = load_grasps(grasp_file)
    nominal = evaluate("ferrari_canny", obj, grasps, grip, quality_cfg.friction_coef)
    closure = (nominal > 0).astype(np.float64)
    result = robust(quality_cfg.metric, obj, grasps, grip, quality_cfg, np.random.default_rng(seed))
    name = f"robust_{quality_cfg.metric}"
    label = result.mean > quality_cfg.label_threshold
    out = out or grasp_file.with_name(grasp_file.stem + "-metrics.npz")
    metadata = {**metadata, "robust_quality": quality_cfg.model_dump(), "analyze_seed": seed}
    save_grasps(
        out,
        grasps,
        metadata,
        ferrari_canny=nominal,
        force_closure=closure,
        **{name: result.mean, f"{name}_std_error": result.std_error, "label": label},
    )
    order = np.argsort(-result.mean)
    table = Table(
        title=f"{obj.key}: {len(grasps)} grasps, {int(label.sum())} positive "
        f"({name} > {quality_cfg.label_threshold})"
    )
    for column in ("rank", "grasp", "width (m)", "ferrari_canny", name, "± s.e."):
        table.add_column(column, justify="right")
    for rank, i in enumerate(order[:10]):
        table.add_row(
            str(rank),
            str(i),
            f"{grasps[i].width:.3f}",
            f"{nominal[i]:.4f}",
            f"{result.mean[i]:.4f}",
            f"{result.std_error[i]:.4f}",
        )
    console.print(table)
    console.print(f"→ {out}")
    if png is not None:
        from dexnet.viz.grasps import save_grasp_figure

        save_grasp_figure(
            obj.mesh, grasps, png, values=result.mean, label=name, title=f"{obj.key}: {name}"
        )
        console.print(f"wrote {png}")
