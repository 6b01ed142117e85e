"""``dexnet grasps ...``: sample grasps on an object and analyze them with robust metrics."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

import dexnet
from dexnet.commands.common import ConfigOption, ScaleOption, config_from, console, friendly_errors
from dexnet.errors import ConfigError

grasps_app = typer.Typer(
    help="Grasps: sample on meshes, analyze robust quality.", no_args_is_help=True
)

GripperOption = Annotated[
    str,
    typer.Option(
        help="Gripper: 'yumi' (parallel jaw), 'suction', or a path to an original params.json."
    ),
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
    """Sample grasps on an object: antipodal pairs or suction points.

    Parallel jaw: antipodal pairs (thesis 3.2.2); suction: surface points approached along the
    inward normal (thesis 7.7.3).

    Example: dexnet grasps sample builtin/union-01 --gripper yumi -n 100 --png grasps.png
    """
    import numpy as np

    from dexnet.grasps import save_grasps
    from dexnet.sampling import antipodal_grasps, suction_grasps

    cfg = config_from(config, scale)
    obj = dexnet.objects.load(key, cfg.objects)
    grip = dexnet.grippers.get_gripper(gripper)
    rng = np.random.default_rng(seed)
    if isinstance(grip, dexnet.grippers.SuctionGripper):
        grasps = suction_grasps(obj, grip, num_grasps, rng=rng)
    else:
        grasps = antipodal_grasps(obj, grip, num_grasps, rng=rng)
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
    import numpy as np

    from dexnet.config import update_config
    from dexnet.grasps import load_grasps, save_grasps

    cfg = config_from(config, scale)
    if samples is not None:
        section = "suction_quality" if gripper == "suction" else "robust_quality"
        cfg = update_config(cfg, {f"{section}.num_samples": samples})
    grip = dexnet.grippers.get_gripper(gripper)
    grasps, metadata, _ = load_grasps(grasp_file)
    _check_grasp_type(grasp_file, grasps, grip, gripper)
    obj = dexnet.objects.load(key, cfg.objects)
    rng = np.random.default_rng(seed)
    if isinstance(grip, dexnet.grippers.SuctionGripper):
        name, threshold, arrays, nominal_name = _analyze_suction(obj, grip, grasps, cfg, rng)
        metadata = {**metadata, "suction_quality": cfg.suction_quality.model_dump()}
    else:
        name, threshold, arrays, nominal_name = _analyze_parallel_jaw(obj, grip, grasps, cfg, rng)
        metadata = {**metadata, "robust_quality": cfg.robust_quality.model_dump()}
    result_mean, std_error, nominal = (
        arrays[name],
        arrays[f"{name}_std_error"],
        arrays[nominal_name],
    )
    label = arrays["label"]
    out = out or grasp_file.with_name(grasp_file.stem + "-metrics.npz")
    save_grasps(out, grasps, {**metadata, "analyze_seed": seed}, **arrays)
    order = np.argsort(-result_mean)
    table = Table(
        title=f"{obj.key}: {len(grasps)} grasps, {int(label.sum())} positive ({name} > {threshold})"
    )
    for column in ("rank", "grasp", nominal_name, name, "± s.e."):
        table.add_column(column, justify="right")
    for rank, i in enumerate(order[:10]):
        table.add_row(
            str(rank), str(i), f"{nominal[i]:.4f}", f"{result_mean[i]:.4f}", f"{std_error[i]:.4f}"
        )
    console.print(table)
    console.print(f"→ {out}")
    if png is not None:
        from dexnet.viz.grasps import save_grasp_figure

        save_grasp_figure(
            obj.mesh, grasps, png, values=result_mean, label=name, title=f"{obj.key}: {name}"
        )
        console.print(f"wrote {png}")


def _check_grasp_type(path: Path, grasps: list, grip, name: str) -> None:
    """Refuse grasps of the other kind than the gripper (suction points for jaws, or back)."""
    from dexnet.grasps import SuctionGrasp

    suction_file = bool(grasps) and isinstance(grasps[0], SuctionGrasp)
    suction_gripper = isinstance(grip, dexnet.grippers.SuctionGripper)
    if suction_file and not suction_gripper:
        raise ConfigError(
            f"{path} holds suction grasps but --gripper {name} is a parallel-jaw gripper; "
            "analyze them with --gripper suction"
        )
    if suction_gripper and grasps and not suction_file:
        raise ConfigError(
            f"{path} holds parallel-jaw grasps but --gripper suction is a suction cup; analyze "
            "them with --gripper yumi (or a params.json), or sample suction grasps with "
            "`dexnet grasps sample KEY --gripper suction`"
        )


def _analyze_parallel_jaw(obj, grip, grasps, cfg, rng):
    """Nominal Ferrari-Canny, force closure and the configured robust metric."""
    import numpy as np

    from dexnet.quality import evaluate, robust

    quality_cfg = cfg.robust_quality
    nominal = evaluate("ferrari_canny", obj, grasps, grip, quality_cfg.friction_coef)
    result = robust(quality_cfg.metric, obj, grasps, grip, quality_cfg, rng)
    name = f"robust_{quality_cfg.metric}"
    arrays = {
        "ferrari_canny": nominal,
        "force_closure": (nominal > 0).astype(np.float64),
        name: result.mean,
        f"{name}_std_error": result.std_error,
        "label": result.mean > quality_cfg.label_threshold,
    }
    return name, quality_cfg.label_threshold, arrays, "ferrari_canny"


def _analyze_suction(obj, cup, grasps, cfg, rng):
    """Seal, spring stretch, wrench resistance, planarity-centroid and robust RWR."""
    import numpy as np

    from dexnet.quality.suction import (
        planarity_centroid,
        resist_with_ring,
        robust_suction,
        seal_grasps,
    )
    from dexnet.quality.wrench_resistance import GRAVITY

    quality_cfg = cfg.suction_quality
    points = np.array([g.point for g in grasps]).reshape(-1, 3)
    approaches = np.array([g.approach for g in grasps]).reshape(-1, 3)
    seal = seal_grasps(obj, cup, points, approaches)
    gravity = np.r_[0.0, 0.0, -obj.mass * GRAVITY, 0.0, 0.0, 0.0]
    resist = resist_with_ring(
        seal.frame, seal.center, obj.center_of_mass, gravity, quality_cfg.friction_coef, cup
    )
    result = robust_suction(obj, cup, grasps, quality_cfg, rng)
    arrays = {
        "seal": seal.sealed,
        "spring_stretch": seal.max_stretch,
        "wrench_resistance": (seal.sealed & resist.resisted).astype(np.float64),
        "planarity_centroid": planarity_centroid(obj, cup, grasps),
        "robust_wrench_resistance": result.mean,
        "robust_wrench_resistance_std_error": result.std_error,
        "label": result.mean > quality_cfg.label_threshold,
    }
    return "robust_wrench_resistance", quality_cfg.label_threshold, arrays, "wrench_resistance"
