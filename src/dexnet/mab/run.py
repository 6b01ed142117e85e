"""Run the Dex-Net 1.0 study end to end: bandwidths on validation objects, trials, figures.

Output directory ``OUT``::

    OUT/config.json               BanditStudyConfig and the prior sizes
    OUT/bandwidths.json           the chosen inverse bandwidths and the grid's log-likelihoods
    OUT/candidates/<key>.npz      each test / validation object's candidates with true P_F
    OUT/results/<key>.npz         per method: (trials, 1 + R) normalized P_F; neighbors
    OUT/convergence.csv           method, iteration, mean normalized P_F, 95 % interval
    OUT/convergence.png           Fig. 3.5

Priors of size n are those of the first n objects of the study's draw order
(:func:`dexnet.mab.objects.prior_keys`) that the database holds (a few fail to label: too
large or broken meshes), so the 1,000-object prior is a subset of the 10,000-object one, as
the thesis's uniform samples. Every object is independent and skipped
when its results exist: an interrupted run resumes.
"""

from __future__ import annotations

import csv
import json
from functools import partial
from pathlib import Path

import numpy as np

from dexnet.errors import ConfigError, DexnetError
from dexnet.mab.study import BanditStudyConfig, record_iterations

__all__ = ["aggregate", "prior_index", "run_study", "select_study_bandwidths"]


def _file(key: str) -> str:
    return key.replace("/", "__") + ".npz"


def prior_index(index, database, size: int):
    """``index`` restricted to the first ``size`` prior objects that ``database`` holds."""
    from dexnet.mab.objects import prior_keys
    from dexnet.mab.similarity import ShapeIndex

    held = set(database.keys())
    wanted = [k for k in prior_keys(size) if k in held]
    position = {k: i for i, k in enumerate(index.keys)}
    missing = [k for k in wanted if k not in position]
    if missing:
        raise DexnetError(
            f"{len(missing)} prior objects have no embedding (e.g. {missing[0]}); "
            "rerun `dexnet bandits embed`"
        )
    rows = [position[k] for k in wanted]
    return ShapeIndex(wanted, index.vectors[rows], index.mean, index.components)


def _candidates(out: Path, key: str, config: BanditStudyConfig, labelling):
    """A test or validation object's candidates with their true P_F, cached.

    Labelled as the database (``labelling``) with the study's K, N and seed. Always the
    stored copy is returned, so that a resumed run sees the same float32 depthmaps as a
    fresh one.
    """
    from dexnet.mab.database import LabelledGrasps, label_object

    path = out / "candidates" / _file(key)
    if not path.is_file():
        update = {
            "grasps_per_object": config.candidates,
            "draws": config.truth_draws,
            "seed": config.seed,
        }
        label_object(key, labelling.model_copy(update=update)).save(path)
    return LabelledGrasps.load(path)


def embed_keys(keys: list[str], views_root: Path, index) -> np.ndarray:
    """(n, d) ψ of objects outside the index (rendered and embedded by the trained MV-CNN)."""
    from dexnet.mab.embedding import load_model, views_of
    from dexnet.mab.similarity import embed_views

    model = load_model(views_root)
    views = np.stack([views_of(k) for k in keys])
    return index.project(embed_views(model, views))


def select_study_bandwidths(
    out: Path, validation: list[str], database, index, views_root, config: BanditStudyConfig
):
    """Fit (or read) ``OUT/bandwidths.json`` on the validation objects."""
    from dexnet.mab.fit import select_bandwidths
    from dexnet.mab.kernel import KernelBandwidths

    path = out / "bandwidths.json"
    if path.is_file():
        stored = json.loads(path.read_text())
        if stored["validation"] != list(validation):
            raise ConfigError(f"{path} was fitted on other validation objects; delete it")
        return KernelBandwidths.model_validate(stored["best"])
    candidates = [_candidates(out, k, config, database.config) for k in validation]
    psis = embed_keys(validation, views_root, index)
    fit = select_bandwidths(
        candidates, database, index, psis, config.neighbors, config.alpha0, config.beta0
    )
    table = [{**bw.model_dump(), "loglik_per_candidate": ll} for bw, ll in fit.table]
    path.write_text(
        json.dumps(
            {
                "best": fit.best.model_dump(),
                "scales": fit.scales,
                "validation": validation,
                "grid": table,
            },
            indent=1,
        )
    )
    return fit.best


def _study_object(
    key: str,
    out: str,
    config_json: str,
    databases: dict,
    views_root: str,
    bandwidths_json: str,
    psi_json: str,
    labelling_json: str,
) -> str:
    """One test object: candidates, priors, every trial of every method (a worker task)."""
    import dexnet.objects
    from dexnet.grippers import ParallelJawGripper
    from dexnet.mab.database import PriorDatabase, PriorDatabaseConfig
    from dexnet.mab.kernel import KernelBandwidths, grasp_kernel
    from dexnet.mab.similarity import ShapeIndex
    from dexnet.mab.study import object_prior, run_methods

    out = Path(out)
    config = BanditStudyConfig.model_validate_json(config_json)
    bandwidths = KernelBandwidths.model_validate_json(bandwidths_json)
    labelling = PriorDatabaseConfig.model_validate_json(labelling_json)
    psis = json.loads(psi_json)
    candidates = _candidates(out, key, config, labelling)
    if candidates.probability.max() <= 0:
        raise DexnetError(f"{key}: no candidate has a positive P_F; it cannot be normalized")
    base = ShapeIndex.load(Path(views_root) / "shape_index.npz")
    priors, neighbors = {}, {}
    for name, (root, size) in databases.items():
        database = PriorDatabase(root)
        index = prior_index(base, database, size)
        prior = object_prior(
            candidates,
            np.asarray(psis[name]),
            database,
            index,
            bandwidths,
            config.neighbors,
            config.alpha0,
            config.beta0,
        )
        priors[name] = prior
        neighbors[name] = prior.neighbors
    obj = dexnet.objects.load(key, labelling.objects)
    kernel = grasp_kernel(candidates.features, candidates.features, bandwidths)
    gripper = ParallelJawGripper.yumi()
    rows: dict[str, list] = {}
    for trial in range(config.trials):
        result = run_methods(
            candidates, obj, gripper, labelling.uncertainty(), priors, kernel, config, trial
        )
        for name, values in result.items():
            rows.setdefault(name, []).append(values)
    path = out / "results" / _file(key)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez(
        tmp,
        key=key,
        methods=np.array(list(rows)),
        values=np.array([rows[m] for m in rows]),
        neighbors=json.dumps(neighbors),
        best_probability=candidates.probability.max(),
    )
    tmp.replace(path)
    return key


def run_study(
    out: str | Path,
    config: BanditStudyConfig,
    database_root: str | Path,
    sizes: dict[str, int],
    views_root: str | Path,
    test: list[str],
    validation: list[str],
    executor: str = "local",
    workers: int | None = None,
    progress=None,
) -> dict:
    """Bandwidths, then every test object's trials (resuming), then :func:`aggregate`.

    Parameters
    ----------
    out : str or Path
    config : BanditStudyConfig
    database_root : str or Path
        The prior database (:class:`~dexnet.mab.database.PriorDatabase`).
    sizes : dict
        Method name → prior size, e.g. ``{"dexnet-1k": 1000, "dexnet-10k": 10000}``.
    views_root : str or Path
        The shape index and MV-CNN (:mod:`dexnet.mab.embedding`).
    test, validation : list of str
        Object keys.
    executor, workers
        :func:`dexnet.data.executors.get_executor`.
    progress : callable, optional
        ``progress(done, total)``.

    Returns
    -------
    dict
        :func:`aggregate`'s summary, plus ``failed`` (key → reason).
    """
    import hashlib

    from dexnet.data.executors import TaskFailure, get_executor
    from dexnet.mab.database import PriorDatabase
    from dexnet.mab.similarity import ShapeIndex

    out, views_root = Path(out), Path(views_root)
    out.mkdir(parents=True, exist_ok=True)
    database = PriorDatabase(database_root)
    index_path = views_root / "shape_index.npz"
    if not index_path.is_file():
        raise DexnetError(f"no shape index in {views_root}; run `dexnet bandits embed` first")
    settings = {
        "config": config.model_dump(),
        "sizes": sizes,
        "test": list(test),
        "validation": list(validation),
        "database": str(database_root),
        "database_config": database.config.model_dump(mode="json"),
        "shape_index_sha256": hashlib.sha256(index_path.read_bytes()).hexdigest(),
    }
    config_path = out / "config.json"
    if config_path.is_file():
        stored = json.loads(config_path.read_text())
        changed = [k for k in settings if k != "database" and stored.get(k) != settings[k]]
        if changed:
            raise ConfigError(
                f"{out} holds a study with other {', '.join(changed)}; use a new directory"
            )
    config_path.write_text(json.dumps(settings, indent=1))
    base = ShapeIndex.load(index_path)
    largest = max(sizes.values())
    bandwidths = select_study_bandwidths(
        out, validation, database, prior_index(base, database, largest), views_root, config
    )
    psis = {}
    todo = [k for k in test if not (out / "results" / _file(k)).is_file()]
    if todo:  # one PCA for every prior size: ψ does not depend on the size
        for key, psi in zip(todo, embed_keys(todo, views_root, base), strict=True):
            psis[key] = {name: psi.tolist() for name in sizes}
    databases = {name: (str(database_root), size) for name, size in sizes.items()}
    pool = get_executor(executor, workers)
    failed = {}
    try:
        tasks = {
            key: partial(
                _study_object,
                out=str(out),
                config_json=config.model_dump_json(),
                databases=databases,
                views_root=str(views_root),
                bandwidths_json=bandwidths.model_dump_json(),
                psi_json=json.dumps(psis[key]),
                labelling_json=database.config.model_dump_json(),
            )
            for key in todo
        }
        done = len(test) - len(todo)
        for key, result in pool.map(_call_task, [(k, tasks[k]) for k in todo]):
            done += 1
            if isinstance(result, TaskFailure):
                failed[key[0]] = result.error
            if progress is not None:
                progress(done, len(test))
    finally:
        pool.close()
    summary = aggregate(out, config, list(sizes))
    summary["failed"] = failed
    return summary


def _call_task(item):
    return item[1](item[0])


def aggregate(out: str | Path, config: BanditStudyConfig, prior_methods: list[str]) -> dict:
    """Write ``convergence.csv`` and ``convergence.png`` from the results; return a summary.

    The mean over objects of each object's mean over trials, with a 95 % interval over
    objects (t distribution): trials of one object are not independent evidence.
    """
    from scipy import stats

    out = Path(out)
    files = sorted((out / "results").glob("*.npz"))
    files = [f for f in files if not f.name.endswith(".tmp.npz")]
    if not files:
        raise DexnetError(f"no results in {out / 'results'}")
    per_method: dict[str, list] = {}
    for f in files:
        with np.load(f) as data:
            for name, values in zip(data["methods"], data["values"], strict=True):
                per_method.setdefault(str(name), []).append(values.mean(axis=0))
    iterations = np.concatenate([[0], record_iterations(config.iterations, config.recorded)])
    summary = {"objects": len(files), "iterations": iterations.tolist(), "methods": {}}
    with (out / "convergence.csv").open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            ["method", "iteration", "mean_normalized_pf", "ci_low", "ci_high", "objects"]
        )
        for name, curves in per_method.items():
            curves = np.array(curves)  # (objects, 1 + R)
            mean = curves.mean(axis=0)
            if len(curves) > 1:
                sem = curves.std(axis=0, ddof=1) / np.sqrt(len(curves))
                half = stats.t.ppf(0.975, len(curves) - 1) * sem
            else:  # one object: no interval over objects
                half = np.full(mean.shape, np.nan)
            for i, it in enumerate(iterations):
                writer.writerow(
                    [
                        name,
                        int(it),
                        f"{mean[i]:.4f}",
                        f"{(mean - half)[i]:.4f}",
                        f"{(mean + half)[i]:.4f}",
                        len(curves),
                    ]
                )
            summary["methods"][name] = {
                "mean": mean.tolist(),
                "half_width": np.broadcast_to(half, mean.shape).tolist(),
            }
    _plot(out / "convergence.png", iterations, summary, prior_methods)
    return summary


def _plot(path: Path, iterations, summary, prior_methods) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    x = np.maximum(np.asarray(iterations), 0.8)  # iteration 0 (prior only) drawn at the left
    for name, curve in summary["methods"].items():
        mean, half = np.array(curve["mean"]), np.array(curve["half_width"])
        ax.plot(x, mean, label=name, lw=2 if name in prior_methods else 1.5)
        ax.fill_between(x, mean - half, mean + half, alpha=0.2)
    ax.set_xscale("log")
    ax.set_xlabel("iteration (log; leftmost: before any pull)")
    ax.set_ylabel("normalized P_F of the reported grasp")
    ax.set_title(f"Dex-Net 1.0 bandits: {summary['objects']} test objects (Fig. 3.5)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
