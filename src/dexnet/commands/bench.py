"""``dexnet bench tabletop|bin``: benchmark grasp policies in simulation.

Mount with ``app.add_typer(bench_app, name="bench")``; ``bench_command`` is the same app.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from dexnet.commands.common import (
    ConfigOption,
    console,
    err_console,
    friendly_errors,
    settings_from,
)

__all__ = ["bench_app", "bench_command"]

bench_app = typer.Typer(
    help="Benchmark grasp policies: single objects on a table, or clearing a bin.",
    no_args_is_help=True,
)
bench_command = bench_app

PoliciesOption = Annotated[
    list[str] | None,
    typer.Option(
        "--policies",
        "-p",
        help="Bench policy names, repeated or comma-separated (default: every available).",
    ),
]
OutOption = Annotated[Path, typer.Option("--out", "-o", help="Report directory.")]
SeedOption = Annotated[int, typer.Option(help="Global seed.")]
ModelPJ = Annotated[
    Path | None,
    typer.Option(
        "--model-pj", help="Parallel-jaw GQ-CNN model directory (default: the shipped model)."
    ),
]
ModelSuction = Annotated[
    Path | None,
    typer.Option(
        "--model-suction", help="Suction GQ-CNN model directory (default: the shipped model)."
    ),
]
ObjectsOption = Annotated[
    list[str] | None,
    typer.Option(
        "--objects",
        help="Object keys or mesh paths, repeated or comma-separated (default: the held-out "
        "split).",
    ),
]
SourceOption = Annotated[
    str,
    typer.Option(
        help="Held-out split of an object source (builtin: the revolve family, pybullet), "
        "household: the named pybullet_data models (duck, mug, bunny, toys, ...), mixed: all "
        "of them, each object drawn from revolve built-ins, random_urdfs 800-999 or household "
        "alike, basic: the held-out prism built-ins (boxes, cylinders, n-gon prisms), the "
        "thesis's Basic test class, or adversarial: ten held-out objects that defeat the "
        "single-shot policies (jenga, torus, duck, ...)."
    ),
]
BackendOption = Annotated[
    str,
    typer.Option(
        help="Renderer: auto (EGL, OSMesa, then ray casting), egl, osmesa, opengl or raycast."
    ),
]
NoiseOption = Annotated[
    float, typer.Option("--noise-sigma", help="Additive depth noise σ, meters.")
]


def _names(values: list[str] | None) -> list[str] | None:
    if not values:
        return None
    return [n.strip() for v in values for n in v.split(",") if n.strip()]


def _progress(label: str):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    columns = (
        TextColumn(label),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
    )
    return Progress(*columns, console=err_console, transient=False)


def _finish(out: Path, result, table_md: str) -> None:
    for note in result.notes:
        err_console.print(f"[yellow]note:[/] {note}", highlight=False)
    if result.reused:
        err_console.print(f"reused {result.reused} recorded result(s) from {out}")
    console.print(table_md, highlight=False, markup=False, soft_wrap=True)
    console.print(f"report: {out / 'report.md'}", highlight=False)


@bench_app.command("tabletop")
@friendly_errors
def tabletop_command(
    ctx: typer.Context,
    out: OutOption = Path("bench-tabletop"),
    policies: PoliciesOption = None,
    trials: Annotated[int, typer.Option(help="Number of trials (scenes).")] = 100,
    seed: SeedOption = 0,
    model_pj: ModelPJ = None,
    model_suction: ModelSuction = None,
    objects: ObjectsOption = None,
    source: SourceOption = "builtin",
    backend: BackendOption = "auto",
    noise_sigma: NoiseOption = 0.001,
    config: ConfigOption = None,
) -> None:
    """Single-object tabletop benchmark: plan, then judge analytically and in physics.

    With --config, the file's tabletop section sets what no flag on the command line does.

    Writes OUT/results.csv (one row per policy: policy, trials, success_rate (analytic),
    physics_success_rate, precision, robust_grasp_rate, ap, planning_time_s, ci_low, ci_high,
    agreement), report.md, PNG plots and trials.jsonl; a rerun resumes.

    Example: dexnet bench tabletop --policies random,igq,gqcnn-pj,oracle --trials 50 --out b/
    """
    from dexnet.bench import TabletopConfig, run_tabletop
    from dexnet.bench.report import format_table

    flags = {
        "seed": ("seed", seed), "trials": ("trials", trials), "source": ("source", source),
        "backend": ("backend", backend),
        "objects": ("objects", _names(objects) if objects else None),
        "noise.sigma": ("noise_sigma", noise_sigma),
    }  # fmt: skip
    config = settings_from(ctx, config, TabletopConfig, "tabletop", flags)
    with _progress("trials") as bar:
        task = bar.add_task("trials", total=config.trials)
        result = run_tabletop(
            out, config, _names(policies), model_pj, model_suction,
            progress=lambda done, total: bar.update(task, completed=done),
        )  # fmt: skip
    _finish(out, result, format_table(result.summary))


@bench_app.command("bin")
@friendly_errors
def bin_command(
    ctx: typer.Context,
    out: OutOption = Path("bench-bin"),
    policies: PoliciesOption = None,
    episodes: Annotated[int, typer.Option(help="Heaps to clear per policy.")] = 1,
    num_objects: Annotated[int, typer.Option("--num-objects", help="Objects per heap.")] = 5,
    max_attempts: Annotated[
        int | None, typer.Option(help="Attempts per episode (default 2 × objects + 10).")
    ] = None,
    motion_time: Annotated[
        float,
        typer.Option(
            help="Sensing and robot motion seconds per attempt, on top of planning (picks per "
            "hour); 7.2 s from the thesis's Table 5.2."
        ),
    ] = 7.2,
    seed: SeedOption = 0,
    model_pj: ModelPJ = None,
    model_suction: ModelSuction = None,
    objects: ObjectsOption = None,
    source: SourceOption = "builtin",
    backend: BackendOption = "auto",
    noise_sigma: NoiseOption = 0.001,
    replay: Annotated[
        str | None,
        typer.Option(
            "--replay",
            metavar="EPISODE:ATTEMPT",
            help="Re-run one attempt of a finished run (same options, one policy) and write "
            "OUT/replay/e<E>-a<A>-<policy>/: the observation with the plan drawn and physics "
            "frames (approach, closed, lifted, transported, end) as PNGs.",
        ),
    ] = None,
    frames: Annotated[
        str, typer.Option(help="Replay frame renderer: mujoco (falls back to depth) or depth.")
    ] = "mujoco",
    config: ConfigOption = None,
) -> None:
    """Bin picking: drop a heap, pick until empty (or 10 failures in a row).

    With --config, the file's bin section sets what no flag on the command line does.

    Writes OUT/results.csv, reasons.csv (outcome counts per policy), report.md, a plot and
    episodes.jsonl (every attempt with its outcome); a rerun resumes.

    Example: dexnet bench bin --policies igq,gqcnn-pj,oracle --num-objects 5 --out bin/

    Replay attempt 3 of episode 0: dexnet bench bin -p oracle --replay 0:3 --out bin/
    """
    from dexnet.bench.bin import BinBenchConfig, run_bin

    flags = {
        "seed": ("seed", seed), "episodes": ("episodes", episodes),
        "num_objects": ("num_objects", num_objects), "max_attempts": ("max_attempts", max_attempts),
        "motion_time_s": ("motion_time", motion_time), "source": ("source", source),
        "backend": ("backend", backend),
        "objects": ("objects", _names(objects) if objects else None),
        "noise.sigma": ("noise_sigma", noise_sigma),
    }  # fmt: skip
    config = settings_from(ctx, config, BinBenchConfig, "bin", flags)
    if replay is not None:
        _replay(out, config, _names(policies), replay, model_pj, model_suction, frames)
        return
    with _progress("episodes") as bar:
        task = bar.add_task("episodes", total=None)
        result = run_bin(
            out, config, _names(policies), model_pj, model_suction,
            progress=lambda done, total: bar.update(task, completed=done, total=total),
        )  # fmt: skip
    _finish(out, result, (out / "report.md").read_text())


def _replay(out: Path, config, names, text: str, model_pj, model_suction, frames: str) -> None:
    from dexnet.bench.replay import parse_attempt, replay_attempt
    from dexnet.errors import DexnetError

    episode, attempt = parse_attempt(text)
    if not names or len(names) != 1:
        raise DexnetError(f"--replay needs exactly one policy (--policies NAME), got {names}")
    result = replay_attempt(
        out, config, names[0], episode, attempt, model_pj, model_suction, renderer=frames
    )
    for note in result.notes:
        err_console.print(f"[yellow]note:[/] {note}", highlight=False)
    r = result.record
    console.print(
        f"{names[0]} episode {episode} attempt {attempt}: {r['outcome']} ({r['detail']})",
        highlight=False, markup=False,
    )  # fmt: skip
    if result.matches is False:
        err_console.print("[red]the replay differs from the recorded attempt:[/] "
                          f"{result.stored}", highlight=False)  # fmt: skip
    elif result.matches is None:
        err_console.print("no recorded attempt with these settings to compare with")
    console.print(f"frames ({result.renderer or 'none'}): {result.directory}", highlight=False)


@bench_app.command("metrics")
@friendly_errors
def metrics_command(
    gripper: Annotated[
        str, typer.Option(help="Gripper whose analytic metrics are judged: yumi or suction.")
    ] = "suction",
    grasps: Annotated[int, typer.Option(help="Grasps to execute in physics.")] = 150,
    out: OutOption = Path("bench-metrics"),
    seed: SeedOption = 0,
    objects: ObjectsOption = None,
    grasps_per_pose: Annotated[
        int, typer.Option(help="Grasps per (object, stable pose) scene.")
    ] = 10,
) -> None:
    """Which analytic metric predicts the physics trial (thesis 3.6.3, Table 7.4).

    Random sampled grasps on held-out objects in known stable poses are scored by every
    analytic metric of the gripper and executed in physics. Writes OUT/metrics.csv (AP,
    accuracy at the natural and the best threshold, Spearman ρ, 95 % bootstrap intervals),
    report.md, metric-vs-physics.png and grasps.jsonl; a rerun resumes.

    Example: dexnet bench metrics --gripper suction --grasps 150 --out metrics-suction/
    """
    from dexnet.bench.metric_agreement import (
        DEFAULT_OBJECTS,
        METRIC_SPECS,
        MetricAgreementConfig,
        format_agreement_table,
        run_metric_agreement,
    )
    from dexnet.errors import DexnetError

    if gripper not in METRIC_SPECS:
        raise DexnetError(f"--gripper must be one of {', '.join(METRIC_SPECS)}, got {gripper!r}")
    config = MetricAgreementConfig(
        gripper=gripper, grasps=grasps, seed=seed, grasps_per_pose=grasps_per_pose,
        objects=tuple(_names(objects)) if objects else DEFAULT_OBJECTS,
    )  # fmt: skip
    with _progress("grasps") as bar:
        task = bar.add_task("grasps", total=grasps)
        result = run_metric_agreement(
            out, config, progress=lambda done, total: bar.update(task, completed=done)
        )
    _finish(out, result, format_agreement_table(result.table))
