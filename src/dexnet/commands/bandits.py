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

    from dexnet.mab.database import PriorDatabaseConfig, build_database
    from dexnet.mab.objects import prior_keys

    config = PriorDatabaseConfig(grasps_per_object=grasps, draws=draws, seed=seed)
    keys = prior_keys(size)
    start = time.perf_counter()
    with _bar("objects", len(keys)) as update:
        report = build_database(
            out, keys, config, executor, workers, progress=lambda done, total: update(done)
        )
    seconds = time.perf_counter() - start
    per = seconds / max(report.built, 1)
    console.print(
        f"{out}: {report.built} objects labelled ({per:.2f} s each), "
        f"{report.reused} already done, {len(report.failed)} failed "
        f"(see {out / 'failures.json'})"
    )


@bandits_app.command("refeature")
@friendly_errors
def refeature_command(
    source: Annotated[Path, typer.Option(help="An existing prior database.")] = Path("priors-10k"),
    out: Annotated[Path, typer.Option("--out", "-o", help="The new database directory.")] = Path(
        "priors-10k-axis"
    ),
    projection: Annotated[
        str, typer.Option(help="Depthmap projection: axis or center_of_mass.")
    ] = "axis",
    executor: Annotated[str, typer.Option(help="inline, local or ray.")] = "local",
    workers: Annotated[int | None, typer.Option(help="Worker processes (default: CPUs).")] = None,
) -> None:
    """Recompute a database's grasp features into a new directory, keeping its counts; resumes.

    The grasps and their force-closure counts do not depend on the features, so the result
    equals a fresh build with the new projection at a fraction of its cost (no draws).

    Example: dexnet bandits refeature --source priors-10k --out priors-10k-axis
    """
    import time

    from dexnet.mab.database import refeature_database

    start = time.perf_counter()
    with _bar("objects", len(list((source / "objects").glob("*.npz")))) as update:
        report = refeature_database(
            source, out, projection, executor, workers, progress=lambda d, t: update(d)
        )
    seconds = time.perf_counter() - start
    console.print(
        f"{out}: {report.built} objects refeatured in {seconds:.0f} s, {report.reused} already "
        f"done, {len(report.failed)} failed (see {out / 'failures.json'})"
    )


@bandits_app.command("embed")
@friendly_errors
def embed_command(
    views: Annotated[
        Path, typer.Option(help="Directory for renders, the MV-CNN and the index.")
    ] = Path("views-10k"),
    size: Annotated[int, typer.Option(help="Prior objects to render and index.")] = 10000,
    train_objects: Annotated[int, typer.Option(help="Objects the MV-CNN trains on.")] = 3000,
    steps: Annotated[int, typer.Option(help="Training steps.")] = 1500,
    executor: Annotated[str, typer.Option(help="inline, local or ray (rendering).")] = "local",
    workers: Annotated[int | None, typer.Option(help="Worker processes (rendering).")] = None,
) -> None:
    """Render the prior objects, train the multi-view CNN, index every object (resumes renders).

    Prints the SHREC-style retrieval scores (thesis Fig. 3.4) of the built-in objects (none
    is a prior object) by family, for the trained network and for the same network untrained.

    Example: dexnet bandits embed --views views-10k
    """
    import json

    import numpy as np
    from rich.table import Table

    from dexnet.mab.database import PriorDatabaseConfig
    from dexnet.mab.embedding import family_label, render_all, train_and_index, views_of
    from dexnet.mab.objects import prior_keys
    from dexnet.mab.similarity import MultiViewCNN, ShapeIndex, embed_views, retrieval_metrics
    from dexnet.objects.sources import list_keys

    keys = prior_keys(size)
    with _bar("renders", len(keys)) as update:
        rendered = render_all(
            views,
            keys,
            PriorDatabaseConfig().objects,
            executor,
            workers,
            progress=lambda done, total: update(done),
        )
    from dexnet.mab.similarity import SimilarityTrainConfig

    config = SimilarityTrainConfig(steps=steps)
    with _bar("training", steps) as update:
        index, model = train_and_index(
            views,
            keys,
            rendered,
            train_objects,
            config,
            progress=lambda step, total, loss: update(step),
        )
    queries = list_keys("builtin")
    labels = [family_label(k) for k in queries]
    query_views = np.stack([views_of(k) for k in queries])
    scores = {"trained": retrieval_metrics(index.project(embed_views(model, query_views)), labels)}
    import torch

    torch.manual_seed(0)
    untrained = MultiViewCNN(model.classifier.out_features, config.feature_dim)
    raw = embed_views(untrained, np.asarray(rendered[: min(len(keys), 2000)]))
    baseline = ShapeIndex.fit(keys[: len(raw)], raw)
    scores["untrained"] = retrieval_metrics(
        baseline.project(embed_views(untrained, query_views)), labels
    )
    (Path(views) / "retrieval.json").write_text(
        json.dumps(
            {"queries": "the 95 built-in objects, classes = their 8 families", **scores}, indent=1
        )
    )
    table = Table(title=f"Retrieval of {len(queries)} built-ins by family (Fig. 3.4 metrics)")
    table.add_column("network")
    for name in scores["trained"]:
        table.add_column(name.replace("_", " "))
    for network, values in scores.items():
        table.add_row(network, *(f"{v:.3f}" for v in values.values()))
    console.print(table)


def _bar(label: str, total: int):
    from contextlib import contextmanager

    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    @contextmanager
    def bar():
        columns = (
            TextColumn(label),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
        )
        with Progress(*columns, console=err_console) as progress:
            task = progress.add_task(label, total=total)
            yield lambda done: progress.update(task, completed=done)

    return bar()


@bandits_app.command("study")
@friendly_errors
def study_command(
    out: Annotated[Path, typer.Option("--out", "-o", help="Study directory.")] = Path("bandits"),
    database: Annotated[
        Path, typer.Option(help="Prior database (dexnet bandits database).")
    ] = Path("priors-10k"),
    views: Annotated[Path, typer.Option(help="Shape index (dexnet bandits embed).")] = Path(
        "views-10k"
    ),
    sizes: Annotated[str, typer.Option(help="Prior sizes, comma-separated.")] = "1000,10000",
    objects: Annotated[int, typer.Option(help="Test objects (of the fixed 45).")] = 45,
    trials: Annotated[int, typer.Option(help="Trials per object.")] = 25,
    iterations: Annotated[int, typer.Option(help="Bandit iterations T.")] = 2000,
    executor: Annotated[str, typer.Option(help="inline, local or ray.")] = "local",
    workers: Annotated[int | None, typer.Option(help="Worker processes.")] = None,
    seed: Annotated[int, typer.Option(help="Global seed.")] = 0,
) -> None:
    """The Fig. 3.5 study: uniform allocation, Thompson sampling and Dex-Net 1.0 per prior size.

    Chooses the kernel bandwidths on the 40 validation objects, runs every trial of every
    method on the test objects (resumes), and writes convergence.csv and convergence.png.

    Example: dexnet bandits study --database priors-10k --views views-10k --out bandits
    """
    import json
    import time

    from dexnet.mab import objects as study_objects
    from dexnet.mab.run import run_study
    from dexnet.mab.study import BanditStudyConfig

    config = BanditStudyConfig(trials=trials, iterations=iterations, seed=seed)
    named = {}
    for text in sizes.split(","):
        size = int(text)
        named[f"dexnet-{size // 1000}k" if size % 1000 == 0 else f"dexnet-{size}"] = size
    test = study_objects.test_keys()[:objects]
    start = time.perf_counter()
    with _bar("objects", len(test)) as update:
        summary = run_study(
            out,
            config,
            database,
            named,
            views,
            test,
            study_objects.validation_keys(),
            executor,
            workers,
            progress=lambda done, total: update(done),
        )
    seconds = time.perf_counter() - start
    fitted = json.loads((out / "bandwidths.json").read_text())
    console.print(
        f"chosen on the validation objects: prior cap {fitted['prior_cap']} pseudo-counts per "
        f"arm, {fitted['update']} updates, inverse bandwidths {fitted['best']}"
    )
    iterations_list = summary["iterations"]
    marks = [i for i, it in enumerate(iterations_list) if it in (0, 10, 100, 1000, iterations)]
    from rich.table import Table

    table = Table(title=f"Mean normalized P_F over {summary['objects']} test objects")
    table.add_column("method")
    for i in marks:
        table.add_column(f"t={iterations_list[i]}")
    for name, curve in summary["methods"].items():
        table.add_row(name, *(f"{curve['mean'][i]:.3f}" for i in marks))
    console.print(table)
    for key, reason in summary["failed"].items():
        err_console.print(f"[yellow]skipped[/] {key}: {reason}")
    console.print(f"{out / 'convergence.csv'}, {out / 'convergence.png'} ({seconds:.0f} s)")


@bandits_app.command("sensitivity")
@friendly_errors
def sensitivity_command(
    study: Annotated[Path, typer.Option(help="A finished `dexnet bandits study` directory.")] = (
        Path("bandits")
    ),
    views: Annotated[Path, typer.Option(help="Shape index (dexnet bandits embed).")] = Path(
        "views-10k"
    ),
    executor: Annotated[str, typer.Option(help="inline, local or ray.")] = "local",
    workers: Annotated[int | None, typer.Option(help="Worker processes.")] = None,
) -> None:
    """The Fig. 3.8 study: the largest prior under other bandwidths and uncertainty (resumes).

    Inverse bandwidths ×0.1 and ×10; the test objects' σ_t, σ_r, σ_γ halved and doubled.
    Writes STUDY/sensitivity.csv and STUDY/sensitivity.png.

    Example: dexnet bandits sensitivity --study bandits --views views-10k
    """
    import json
    import time

    from rich.table import Table

    from dexnet.mab.run import SENSITIVITY, run_sensitivity

    settings = json.loads((study / "config.json").read_text()) if study.is_dir() else {}
    total = len(settings.get("test", [])) * len(SENSITIVITY)
    start = time.perf_counter()
    finished: dict[str, int] = {}
    with _bar("objects", total) as update:

        def progress(variant, done, count):
            finished[variant] = done
            update(sum(finished.values()))

        summaries = run_sensitivity(study, views, executor, workers, progress)
    seconds = time.perf_counter() - start
    iterations = summaries["default"]["iterations"]
    marks = [i for i, it in enumerate(iterations) if it in (0, 10, 100, 1000, iterations[-1])]
    name = max(settings["sizes"], key=settings["sizes"].get)
    table = Table(title=f"{name}: mean normalized P_F (Fig. 3.8)")
    table.add_column("variant")
    for i in marks:
        table.add_column(f"t={iterations[i]}")
    for variant, summary in summaries.items():
        table.add_row(variant, *(f"{summary['methods'][name]['mean'][i]:.3f}" for i in marks))
    console.print(table)
    console.print(f"{study / 'sensitivity.csv'}, {study / 'sensitivity.png'} ({seconds:.0f} s)")
