"""``dexnet bandits ...``: Dex-Net 1.0 prior databases and the bandit study (thesis chapter 3)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from dexnet.commands.common import console, err_console, friendly_errors

__all__ = ["bandits_app"]

bandits_app = typer.Typer(
    help="Dex-Net 1.0: prior databases of labelled grasps and correlated-bandit grasp planning.",
    no_args_is_help=True,
)


@bandits_app.command("database")
@friendly_errors
def database_command(
    out: Annotated[Path, typer.Option("--out", "-o", help="Database directory.")] = Path(
        "priors-10k"
    ),
    size: Annotated[int, typer.Option(help="Objects (the study uses 1000 and 10000).")] = 10000,
    grasps: Annotated[int, typer.Option(help="Antipodal grasps per object.")] = 250,
    draws: Annotated[int, typer.Option(help="Perturbed draws per grasp (N).")] = 100,
    executor: Annotated[str, typer.Option(help="inline, local or ray.")] = "local",
    workers: Annotated[int | None, typer.Option(help="Worker processes (default: CPUs).")] = None,
    seed: Annotated[int, typer.Option(help="Global seed.")] = 0,
) -> None:
    """Label the prior objects' grasps (features and force-closure counts); resumes.

    The objects are the first SIZE of the study's fixed draw from random_urdfs 000-699 and
    the procedural objects (dexnet.mab.objects), so a 1000-object database is a subset of a
    10000-object one.

    Example: dexnet bandits database --size 1000 --out priors-1k
    """
    import time

    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from dexnet.mab.database import PriorDatabaseConfig, build_database
    from dexnet.mab.objects import prior_keys

    config = PriorDatabaseConfig(grasps_per_object=grasps, draws=draws, seed=seed)
    keys = prior_keys(size)
    start = time.perf_counter()
    columns = (
        TextColumn("objects"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
    )
    with Progress(*columns, console=err_console) as bar:
        task = bar.add_task("objects", total=len(keys))

        def progress(done: int, total: int) -> None:
            bar.update(task, completed=done)

        report = build_database(out, keys, config, executor, workers, progress=progress)
    seconds = time.perf_counter() - start
    per = seconds / max(report.built, 1)
    console.print(
        f"{out}: {report.built} objects labelled ({per:.2f} s each), "
        f"{report.reused} already done, {len(report.failed)} failed "
        f"(see {out / 'failures.json'})"
    )
