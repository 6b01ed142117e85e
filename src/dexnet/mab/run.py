"""Run the Dex-Net 1.0 study end to end: bandwidths on validation objects, trials, figures.

Output directory ``OUT``::

    OUT/config.json               BanditStudyConfig and the prior sizes
    OUT/bandwidths.json           the chosen inverse bandwidths, prior cap and update rule,
                                  with every validation setting's score
    OUT/candidates/<key>.npz      each test / validation object's candidates with true P_F
    OUT/results/<key>.npz         per method: (trials, 1 + R) normalized P_F; neighbors
    OUT/convergence.csv           method, iteration, mean normalized P_F, 95 % interval
    OUT/convergence.png           Fig. 3.5
    OUT/sensitivity/<variant>/    the same for each Fig. 3.8 variant (:func:`run_sensitivity`)
    OUT/sensitivity.csv, .png     Fig. 3.8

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
from dexnet.viz.bandits import plot_convergence, plot_sensitivity

__all__ = [
    "SENSITIVITY",
    "aggregate",
    "prior_index",
    "run_sensitivity",
    "run_study",
    "select_study_bandwidths",
]

#: Fig. 3.8's variants of a study: name → BanditStudyConfig changes (thesis 3.5: bandwidths
#: lower and higher; uncertainty (σ_t, σ_r, σ_γ) halved and doubled).
SENSITIVITY = {
    "bandwidth-x0.1": {"bandwidth_scale": 0.1},
    "bandwidth-x10": {"bandwidth_scale": 10.0},
    "uncertainty-x0.5": {"uncertainty_scale": 0.5},
    "uncertainty-x2": {"uncertainty_scale": 2.0},
}


def _file(key: str) -> str:
    return key.replace("/", "__") + ".npz"


def prior_index(index, database, size: int):
    """``index`` restricted to the first ``size`` prior objects that ``database`` holds.

    Parameters
    ----------
    index : ShapeIndex
        Embeddings of (at least) every object of the database.
    database : PriorDatabase
        The labelled prior objects.
    size : int
        Prior size n: the first n keys of :func:`~dexnet.mab.objects.prior_keys`, of which
        those the database holds are kept.

    Returns
    -------
    ShapeIndex
        The kept keys' rows, with ``index``'s PCA basis.

    Raises
    ------
    ConfigError
        If ``size`` is below 1 or exceeds the pool of prior objects.
    DexnetError
        If a kept key has no embedding in ``index``.
    """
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

    Labelled as the database (``labelling``) with the study's K, N, seed and uncertainty
    scale (the truth and the rewards of a sensitivity run's objects). Always the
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
        scaled = _with_uncertainty(labelling, config.uncertainty_scale)
        label_object(key, scaled.model_copy(update=update)).save(path)
    return LabelledGrasps.load(path)


def _with_uncertainty(labelling, scale: float):
    """``labelling`` (a PriorDatabaseConfig) with σ_t, σ_r, σ_γ × ``scale``."""
    names = ("sigma_translation", "sigma_rotation", "sigma_friction")
    return labelling.model_copy(update={n: getattr(labelling, n) * scale for n in names})


def embed_keys(keys: list[str], views_root: Path, index) -> np.ndarray:
    """ψ of objects outside the index (rendered and embedded by the trained MV-CNN).

    Parameters
    ----------
    keys : list of str
        n object keys.
    views_root : Path
        Directory holding ``mvcnn.pt`` (:mod:`dexnet.mab.embedding`).
    index : ShapeIndex
        Its PCA basis projects the embeddings.

    Returns
    -------
    (n, d) float64
        The objects' embeddings in ``index``'s space.
    """
    from dexnet.mab.embedding import load_model, views_of
    from dexnet.mab.similarity import embed_views

    model = load_model(views_root)
    views = np.stack([views_of(k) for k in keys])
    return index.project(embed_views(model, views))


def select_study_bandwidths(
    out: Path,
    validation: list[str],
    database,
    index,
    views_root,
    config: BanditStudyConfig,
    executor: str = "inline",
    workers: int | None = None,
) -> dict:
    """Fit (or read) ``OUT/bandwidths.json`` on the validation objects.

    Per prior cap of :data:`~dexnet.mab.tune.CAPS`: the bandwidths by the capped CCBP
    likelihood (:func:`~dexnet.mab.fit.select_bandwidths`); then, for each multiple of them
    in :data:`~dexnet.mab.tune.SCALES` and each update rule, the simulated bandit's
    :func:`~dexnet.mab.tune.log_area` on the validation objects (the simulations run on
    ``executor``); the best of those settings is the study's.

    Parameters
    ----------
    out : Path
        The study directory; ``bandwidths.json`` is read from or written to it, and the
        validation objects' candidates are cached in ``out/candidates``.
    validation : list of str
        Validation object keys.
    database : PriorDatabase
        The prior database (its config labels the validation candidates).
    index : ShapeIndex
        Embeddings of the prior objects the priors come from.
    views_root : Path
        Directory of the trained MV-CNN that embeds the validation objects.
    config : BanditStudyConfig
        Neighbors M, α₀, β₀ and the simulated bandit's settings.
    executor : str
        :func:`dexnet.data.executors.get_executor` name for the simulations.
    workers : int, optional
        Worker count for the executor; None: the CPU count.

    Returns
    -------
    dict
        ``bandwidths`` (KernelBandwidths, the scale applied), ``prior_cap`` (float),
        ``update`` (one of :data:`~dexnet.mab.tune.UPDATES`).

    Raises
    ------
    ConfigError
        If the stored ``bandwidths.json`` was fitted on other validation objects.
    DexnetError
        If a simulation task failed.
    """
    from dexnet.data.executors import TaskFailure, get_executor
    from dexnet.mab.fit import distance_blocks, select_bandwidths
    from dexnet.mab.kernel import KernelBandwidths
    from dexnet.mab.study import object_prior
    from dexnet.mab.tune import CAPS, SCALES, UPDATES, log_area

    path = out / "bandwidths.json"
    if path.is_file():
        stored = json.loads(path.read_text())
        if stored["validation"] != list(validation) or "prior_cap" not in stored:
            raise ConfigError(f"{path} was fitted on other validation objects; delete it")
        return {
            "bandwidths": KernelBandwidths.model_validate(stored["best"]),
            "prior_cap": float(stored["prior_cap"]),
            "update": stored["update"],
        }
    candidates = [_candidates(out, k, config, database.config) for k in validation]
    psis = embed_keys(validation, views_root, index)
    truths = [c.probability for c in candidates]
    blocks = distance_blocks(candidates, database, index, psis, config.neighbors)
    jobs, settings = [], []
    for cap in CAPS:
        fit = select_bandwidths(
            candidates,
            database,
            index,
            psis,
            config.neighbors,
            config.alpha0,
            config.beta0,
            prior_cap=cap,
            blocks=blocks,
        )
        for scale in SCALES:
            bandwidths = fit.best.scaled(scale)
            beliefs = [
                object_prior(
                    c,
                    psi,
                    database,
                    index,
                    bandwidths,
                    config.neighbors,
                    config.alpha0,
                    config.beta0,
                    cap,
                ).belief
                for c, psi in zip(candidates, psis, strict=True)
            ]
            for update in UPDATES:
                # the workers build the correlated updates' kernels from the features
                features = [c.features for c in candidates] if update == "correlated" else None
                jobs.append(
                    (
                        truths,
                        beliefs,
                        features,
                        bandwidths.model_dump_json(),
                        config.model_dump_json(),
                    )
                )
                settings.append(
                    {
                        "prior_cap": cap,
                        "bandwidth_scale": scale,
                        "update": update,
                        "bandwidths": bandwidths.model_dump(),
                        "loglik_per_candidate": max(ll for _, ll in fit.table),
                    }
                )
    pool = get_executor(executor, workers)
    try:
        for (number, _), result in pool.map(_simulate, list(enumerate(jobs))):
            if isinstance(result, TaskFailure):
                raise DexnetError(f"validation bandit run {number} failed: {result.error}")
            iterations, curve = result
            settings[number].update(
                log_area=log_area(iterations, curve[1:]),
                iterations=[0, *iterations.tolist()],
                curve=curve.tolist(),
            )
    finally:
        pool.close()
    best = max(settings, key=lambda row: row["log_area"])
    path.write_text(
        json.dumps(
            {
                "best": best["bandwidths"],
                "prior_cap": best["prior_cap"],
                "bandwidth_scale": best["bandwidth_scale"],
                "update": best["update"],
                "validation": validation,
                "settings": settings,
            },
            indent=1,
        )
    )
    return {
        "bandwidths": KernelBandwidths.model_validate(best["bandwidths"]),
        "prior_cap": float(best["prior_cap"]),
        "update": best["update"],
    }


def _simulate(item):
    """One validation setting's simulated bandit runs: ``item`` = (number, job), a task."""
    from dexnet.mab.kernel import KernelBandwidths
    from dexnet.mab.tune import simulated_curve

    _, (truths, beliefs, features, bandwidths_json, config_json) = item
    config = BanditStudyConfig.model_validate_json(config_json)
    if features is None:
        kernels = [None] * len(truths)
    else:
        bandwidths = KernelBandwidths.model_validate_json(bandwidths_json)
        kernels = [_self_kernel(f, bandwidths) for f in features]
    return simulated_curve(
        truths,
        beliefs,
        kernels,
        config.iterations,
        config.validation_trials,
        config.recorded,
        config.confidence,
        config.seed,
    )


def _self_kernel(features, bandwidths):
    """The candidates' kernel among themselves (no shape term: one object)."""
    from dexnet.mab.kernel import grasp_kernel

    return grasp_kernel(features, features, bandwidths)


def _study_object(
    key: str,
    out: str,
    config_json: str,
    databases: dict,
    views_root: str,
    choice_json: str,
    psi_json: str,
    labelling_json: str,
) -> str:
    """One test object: candidates, priors, every trial of every method (a worker task)."""
    import dexnet.objects
    from dexnet.grippers import ParallelJawGripper
    from dexnet.mab.database import PriorDatabase, PriorDatabaseConfig
    from dexnet.mab.kernel import KernelBandwidths
    from dexnet.mab.similarity import ShapeIndex
    from dexnet.mab.study import object_prior, run_methods

    out = Path(out)
    config = BanditStudyConfig.model_validate_json(config_json)
    choice = json.loads(choice_json)
    bandwidths = KernelBandwidths.model_validate(choice["bandwidths"])
    bandwidths = bandwidths.scaled(config.bandwidth_scale)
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
            choice["prior_cap"],
        )
        priors[name] = prior
        neighbors[name] = prior.neighbors
    obj = dexnet.objects.load(key, labelling.objects)
    correlated = choice["update"] == "correlated"
    kernel = _self_kernel(candidates.features, bandwidths) if correlated else None
    gripper = ParallelJawGripper.yumi()
    uncertainty = _with_uncertainty(labelling, config.uncertainty_scale).uncertainty()
    rows: dict[str, list] = {}
    for trial in range(config.trials):
        result = run_methods(candidates, obj, gripper, uncertainty, priors, kernel, config, trial)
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
    fit_from: str | Path | None = None,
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
    fit_from : str or Path, optional
        Another study's ``bandwidths.json`` to use instead of fitting (sensitivity runs).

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
    if fit_from is not None:  # a sensitivity run: the main study's choice, not a new fit
        fit_from = Path(fit_from)
        if not fit_from.is_file():
            raise DexnetError(f"{fit_from}: no such fitted study settings (bandwidths.json)")
        target = out / "bandwidths.json"
        if not target.is_file():
            target.write_text(fit_from.read_text())
    choice = select_study_bandwidths(
        out,
        validation,
        database,
        prior_index(base, database, largest),
        views_root,
        config,
        executor,
        workers,
    )
    choice_json = json.dumps(
        {
            "bandwidths": choice["bandwidths"].model_dump(),
            "prior_cap": choice["prior_cap"],
            "update": choice["update"],
        }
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
                choice_json=choice_json,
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

    Parameters
    ----------
    out : str or Path
        The study directory holding ``results/<key>.npz``.
    config : BanditStudyConfig
        Its ``iterations`` and ``recorded`` give the recorded iterations.
    prior_methods : list of str
        Names of the Dex-Net methods, drawn thicker in the figure.

    Returns
    -------
    dict
        ``objects`` (count), ``iterations`` (0, then the recorded ones) and ``methods``:
        method → ``mean`` and ``half_width`` (1 + R,) lists of normalized P_F.

    Raises
    ------
    DexnetError
        If ``out/results`` holds no results.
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
    plot_convergence(out / "convergence.png", iterations, summary, prior_methods)
    return summary


def run_sensitivity(
    study: str | Path,
    views_root: str | Path,
    executor: str = "local",
    workers: int | None = None,
    progress=None,
    variants: dict | None = None,
) -> dict:
    """Fig. 3.8: rerun a finished study's largest prior under each :data:`SENSITIVITY` variant.

    Each variant keeps the study's fitted bandwidths, prior cap and update rule (scaled
    inverse bandwidths, or the test objects' uncertainty scaled: their truth relabelled and
    their rewards drawn under it), runs Dex-Net 1.0 only, and resumes like the study. Writes
    ``STUDY/sensitivity.csv`` (variant, iteration, mean, interval) and ``sensitivity.png``.

    Parameters
    ----------
    study : str or Path
        A finished study's directory (``config.json`` and ``bandwidths.json``).
    views_root : str or Path
        The shape index and MV-CNN (:mod:`dexnet.mab.embedding`).
    executor : str
        :func:`dexnet.data.executors.get_executor` name.
    workers : int, optional
        Worker count for the executor; None: the CPU count.
    progress : callable, optional
        ``progress(variant, done, total)``.
    variants : dict, optional
        Variant name → :class:`BanditStudyConfig` changes; None: :data:`SENSITIVITY`.

    Returns
    -------
    dict
        variant → :func:`aggregate`'s summary (``"default"``: the study's own curve).

    Raises
    ------
    DexnetError
        If ``study`` holds no finished study.
    """
    import shutil

    study = Path(study)
    settings_path = study / "config.json"
    if not (settings_path.is_file() and (study / "bandwidths.json").is_file()):
        raise DexnetError(f"{study} holds no finished study; run `dexnet bandits study` first")
    settings = json.loads(settings_path.read_text())
    config = BanditStudyConfig.model_validate(settings["config"])
    name = max(settings["sizes"], key=settings["sizes"].get)
    size = settings["sizes"][name]
    summaries = {"default": aggregate(study, config, list(settings["sizes"]))}
    for variant, change in (variants or SENSITIVITY).items():
        out = study / "sensitivity" / variant
        changed = config.model_copy(update={**change, "baselines": False})
        if changed.uncertainty_scale == config.uncertainty_scale:  # same truth: reuse it
            (out / "candidates").mkdir(parents=True, exist_ok=True)
            for f in (study / "candidates").glob("*.npz"):
                if not (out / "candidates" / f.name).is_file():
                    shutil.copyfile(f, out / "candidates" / f.name)
        summary = run_study(
            out,
            changed,
            settings["database"],
            {name: size},
            views_root,
            settings["test"],
            settings["validation"],
            executor,
            workers,
            progress=None if progress is None else partial(progress, variant),
            fit_from=study / "bandwidths.json",
        )
        summaries[variant] = summary
    _write_sensitivity(study, name, summaries)
    return summaries


def _write_sensitivity(study: Path, name: str, summaries: dict) -> None:
    with (study / "sensitivity.csv").open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["variant", "iteration", "mean_normalized_pf", "ci_low", "ci_high"])
        for variant, summary in summaries.items():
            curve = summary["methods"][name]
            for it, mean, half in zip(
                summary["iterations"], curve["mean"], curve["half_width"], strict=True
            ):
                writer.writerow(
                    [variant, it, f"{mean:.4f}", f"{mean - half:.4f}", f"{mean + half:.4f}"]
                )
    plot_sensitivity(study / "sensitivity.png", name, summaries)
