"""Policy registry: ``dexnet.policy.load(name, model=None, **config)``.

Names (aliases in brackets):

- ``random``: uniform random antipodal grasp (``kind="suction"`` for suction points).
- ``ranking`` [``ranking-gqcnn``]: sample + score with the model (or ``quality=``) [4.3].
- ``cem`` [``cem-gqcnn``]: cross-entropy method on the model (or ``quality=``) [Alg. 2].
- ``fully-convolutional`` [``fc``, ``fc-gqcnn``]: dense scoring (model ``predict_image``,
  or ``quality="jaw-clearance"``).
- ``composite``: best of one CEM policy per model (a mapping or sequence of models, one
  per gripper) [8.3.4], by calibrated probability when every model directory holds a
  ``calibration.json`` (``calibrated``: ``"auto"``, the default, true or false; see
  :mod:`dexnet.policy.calibration`); without models, IGQ + planarity-centroid [8.4.4].
- ``igq``, ``planarity-centroid``, ``image-force-closure``: the baselines [4.4.3, 8.4.4,
  5.3.5].

Configuration keywords: ``top_k``, ``confidence_threshold``, ``seed``, ``min_distance_px``
(:class:`PolicyConfig`); ``sampler``, ``cem``, ``fc``, ``heuristic`` (a config or a dict
of its fields); ``gripper`` (a gripper object); ``quality`` (a heuristic name or a
:class:`GraspQualityFunction`); ``kind`` ("parallel_jaw" or "suction": the gripper a
single-gripper policy plans for; random, ranking and CEM take either, and without a model
ranking and CEM then use that gripper's shipped model); ``calibrated`` (composite).
Names are looked up, never opened as files; a model given as a string or path is loaded
with ``dexnet.learn.load_model``, or, for the per-grasp policies, from its fresh
``model.onnx`` with onnxruntime (:func:`dexnet.onnx_gqcnn.load_onnx_model`), which
needs no torch.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Any

from pydantic import BaseModel, ValidationError

from dexnet.errors import ConfigError, UnknownNameError
from dexnet.policy.base import Policy
from dexnet.policy.candidates import PARALLEL_JAW, SUCTION
from dexnet.policy.config import (
    AntipodalSamplerConfig,
    CEMConfig,
    FullyConvolutionalConfig,
    HeuristicConfig,
    PolicyConfig,
    SuctionSamplerConfig,
)

__all__ = ["load", "policy_grippers", "policy_names", "quality_names", "requires_model"]

_ALIASES = {
    "cem-gqcnn": "cem",
    "ranking-gqcnn": "ranking",
    "fc": "fully-convolutional",
    "fc-gqcnn": "fully-convolutional",
}
_POLICY_KEYS = set(PolicyConfig.model_fields)
_SECTIONS = {"sampler", "cem", "fc", "heuristic", "gripper", "quality", "kind", "calibrated"}
_HEURISTICS = ("igq", "image-force-closure", "planarity-centroid", "jaw-clearance")


def _section(cls: type[BaseModel], value: Any, key: str):
    if value is None or isinstance(value, cls):
        return value
    if not isinstance(value, Mapping):
        raise ConfigError(
            f"{key} must be a {cls.__name__} or a dict of its fields, got {type(value).__name__}"
        )
    try:
        return cls(**value)
    except ValidationError as error:
        raise ConfigError(f"invalid {key} config: {error}") from None


def _default_models(key: str, options: dict):
    """The shipped models a GQ-CNN policy uses when given none (None if not installed)."""
    from dexnet.shipped_models import default_model_path

    if key == "composite":
        paths = [default_model_path(g) for g in ("parallel_jaw", "suction")]
        paths = [p for p in paths if p is not None]
        return paths or None
    if not _POLICIES[key][1]:  # the policy needs no model
        return None
    if key == "fully-convolutional":
        return default_model_path("dense")
    kind = options.get("kind") or PARALLEL_JAW
    path = default_model_path(kind)
    if path is None and kind == SUCTION:
        raise ConfigError(
            f"policy {key!r} with kind='suction' needs a suction model: none is shipped in "
            "this install (pass --model PATH)"
        )
    return path


def _as_model(model, dense: bool = False):
    """A model object from a model given as a path (others are returned as they are).

    Per-grasp policies score with the directory's fresh ``model.onnx`` through onnxruntime
    when they can (:mod:`dexnet.onnx_gqcnn`: no torch import, about 2.5 s less
    start-up); the fully-convolutional policy (``dense``) and every other case load the
    torch model.
    """
    if isinstance(model, str | PathLike):
        if not dense:
            from dexnet.onnx_gqcnn import load_onnx_model

            onnx_model = load_onnx_model(model)
            if onnx_model is not None:
                return onnx_model
        try:
            from dexnet.learn import load_model
        except ImportError as error:  # pragma: no cover - depends on the learn layer
            raise ConfigError(
                f"cannot load model {model!r}: dexnet.learn is unavailable ({error})"
            ) from error
        return load_model(model)
    return model


def _quality(name: str, model, options: dict, config=None):
    from dexnet.policy import scoring as Q

    quality = options.get("quality")
    heuristic = options.get("heuristic")
    if quality is None:
        if model is None:
            raise ConfigError(
                f"policy {name!r} scores grasps with a GQ-CNN: pass a model "
                "(--model PATH; in Python dexnet.learn.load_model) or a heuristic quality, "
                f"one of {', '.join(_HEURISTICS)}; "
                f"policies that need no model: {', '.join(_model_free())}"
            )
        return Q.GQCNNQuality(model, flip_average=bool(config and config.flip_average))
    if isinstance(quality, str):
        table = {
            "igq": lambda: Q.IGQQuality(heuristic),
            "image-force-closure": lambda: Q.ImageForceClosureQuality(heuristic),
            "planarity-centroid": lambda: Q.PlanarityCentroidQuality(heuristic),
            "jaw-clearance": Q.JawClearanceQuality,
        }
        if quality not in table:
            raise UnknownNameError(f"unknown quality {quality!r}; known: {', '.join(table)}")
        return table[quality]()
    return quality


def _sampler(options: dict, kind: str, **overrides):
    cls = AntipodalSamplerConfig if kind == PARALLEL_JAW else SuctionSamplerConfig
    value = options.get("sampler")
    if isinstance(value, Mapping) and value and set(value) <= {PARALLEL_JAW, SUCTION}:
        value = value.get(kind)  # one sampler per gripper: the policy's gripper takes its own
    base = _section(cls, value, "sampler") or cls()
    if not isinstance(base, cls):
        raise ConfigError(f"a {kind} sampler needs a {cls.__name__}, got {type(base).__name__}")
    return cls(**{**base.model_dump(), **overrides}) if overrides else base


def _random(model, options, config):
    from dexnet.policy.ranking import RandomPolicy

    kind = options.get("kind") or PARALLEL_JAW
    return RandomPolicy(kind, options.get("gripper"), _sampler(options, kind), config)


def _ranking(model, options, config):
    from dexnet.policy.ranking import RankingPolicy

    quality = _quality("ranking", model, options, config)
    return RankingPolicy(
        quality, options.get("gripper"), _sampler(options, quality.gripper), config
    )


def _cem(model, options, config):
    from dexnet.policy.cem import CEMPolicy

    quality = _quality("cem", model, options, config)
    cem = _section(CEMConfig, options.get("cem"), "cem")
    return CEMPolicy(
        quality, cem, options.get("gripper"), _sampler(options, quality.gripper), config
    )


def _fully_convolutional(model, options, config):
    from dexnet.policy import fully_conv as F
    from dexnet.policy.scoring import GQCNNQuality

    fc = _section(FullyConvolutionalConfig, options.get("fc"), "fc") or FullyConvolutionalConfig()
    quality = options.get("quality")
    gripper = options.get("gripper")
    if quality == "jaw-clearance":
        opening = gripper.max_width if gripper is not None else 0.05
        quality = F.JawClearanceMap(opening, fc.num_angle_bins, fc.stride)
    elif quality is None:
        if model is None:
            raise ConfigError(
                "policy 'fully-convolutional' needs a fully-convolutional model "
                "(predict_image) or quality='jaw-clearance'"
            )
        quality = F.GQCNNDenseQuality(model)
    elif isinstance(quality, str | GQCNNQuality):
        raise ConfigError(
            "fully-convolutional takes a dense quality (score_map) or 'jaw-clearance'"
        )
    return F.FullyConvolutionalPolicy(quality, fc, gripper, _sampler(options, PARALLEL_JAW), config)


def _composite(model, options, config):
    from dexnet.policy.calibration import model_calibration
    from dexnet.policy.cem import CEMPolicy
    from dexnet.policy.composite import CompositePolicy
    from dexnet.policy.scoring import GQCNNQuality

    if model is None:
        members = [
            _igq(None, {"heuristic": options.get("heuristic")}, config),
            _planarity_centroid(None, {"heuristic": options.get("heuristic")}, config),
        ]
        return CompositePolicy(members, config)
    models = (
        list(model.values())
        if isinstance(model, Mapping)
        else (list(model) if isinstance(model, Sequence) else [model])
    )
    cem = _section(CEMConfig, options.get("cem"), "cem")
    members, calibrations = [], []
    for item in models:
        model = _as_model(item)
        quality = GQCNNQuality(model, flip_average=config.flip_average)
        member = CEMPolicy(quality, cem, None, None, config)
        member.name = f"cem-{quality.gripper}"
        members.append(member)
        calibrations.append(model_calibration(model))  # beside its directory, if any
    calibrate = options.get("calibrated", "auto")
    if calibrate not in ("auto", True, False):
        raise ConfigError(
            f"composite option calibrated must be 'auto', true or false, got {calibrate!r}"
        )
    have = all(c is not None for c in calibrations)
    if calibrate is True and not have:
        lacking = [m.name for m, c in zip(members, calibrations, strict=True) if c is None]
        raise ConfigError(
            f"calibrated composite: no calibration.json beside the model of {', '.join(lacking)}"
            " (fit one with benchmarks/model_calibration.py)"
        )
    use = have and calibrate is not False
    return CompositePolicy(members, config, calibrations if use else None)


def _igq(model, options, config):
    from dexnet.policy.ranking import RankingPolicy
    from dexnet.policy.scoring import IGQQuality

    heuristic = _section(HeuristicConfig, options.get("heuristic"), "heuristic")
    heuristic = heuristic or HeuristicConfig()
    offset = heuristic.igq_depth_offset
    sampler = _sampler(options, PARALLEL_JAW, min_depth_offset=offset, max_depth_offset=offset)
    policy = RankingPolicy(IGQQuality(heuristic), options.get("gripper"), sampler, config)
    policy.name = "igq"
    return policy


def _planarity_centroid(model, options, config):
    from dexnet.policy.ranking import RankingPolicy
    from dexnet.policy.scoring import PlanarityCentroidQuality

    heuristic = _section(HeuristicConfig, options.get("heuristic"), "heuristic")
    policy = RankingPolicy(
        PlanarityCentroidQuality(heuristic),
        options.get("gripper"),
        _sampler(options, SUCTION),
        config,
    )
    policy.name = "planarity-centroid"
    return policy


def _image_force_closure(model, options, config):
    from dexnet.policy.ranking import RankingPolicy
    from dexnet.policy.scoring import ImageForceClosureQuality

    heuristic = _section(HeuristicConfig, options.get("heuristic"), "heuristic")
    mu = (heuristic or HeuristicConfig()).force_closure_friction_coef
    sampler = _sampler(
        options, PARALLEL_JAW, min_friction_coef=mu, max_friction_coef=mu, friction_coef_step=0.0
    )
    policy = RankingPolicy(
        ImageForceClosureQuality(heuristic), options.get("gripper"), sampler, config
    )
    policy.name = "image-force-closure"
    return policy


#: name → (factory, needs a model unless ``quality=`` is given, one-line description)
_POLICIES: dict[str, tuple[Callable, bool, str]] = {
    "random": (_random, False, "uniform random antipodal grasp (kind='suction': a suction point)"),
    "ranking": (_ranking, True, "sample candidates, rank by the GQ-CNN [4.3]"),
    "cem": (_cem, True, "cross-entropy method on the GQ-CNN [Alg. 2]"),
    "fully-convolutional": (_fully_convolutional, True, "score every pixel/angle/depth"),
    "composite": (
        _composite,
        False,
        "best of one CEM per gripper; by calibrated probability when each model has a map",
    ),
    "igq": (_igq, False, "antipodal grasp nearest the mask centroid [4.4.3]"),
    "planarity-centroid": (_planarity_centroid, False, "planar suction point near the centroid"),
    "image-force-closure": (_image_force_closure, False, "random force-closure pair, μ 0.8"),
}


#: name → the grippers a policy plans for (the first is its default).
_GRIPPERS = {
    "random": (PARALLEL_JAW, SUCTION),
    "ranking": (PARALLEL_JAW, SUCTION),
    "cem": (PARALLEL_JAW, SUCTION),
    "fully-convolutional": (PARALLEL_JAW,),
    "composite": (PARALLEL_JAW, SUCTION),
    "igq": (PARALLEL_JAW,),
    "planarity-centroid": (SUCTION,),
    "image-force-closure": (PARALLEL_JAW,),
}


def policy_grippers(name: str) -> tuple[str, ...]:
    """The grippers a policy plans for, its default first (composite: chooses among them)."""
    return _GRIPPERS[canonical_name(name)]


def _check_kind(key: str, options: dict) -> None:
    kind = options.get("kind")
    if kind is None:
        return
    if key == "composite":
        raise ConfigError(
            "composite chooses the gripper itself: kind applies to one-gripper policies"
        )
    if kind not in _GRIPPERS[key]:
        able = [k for k, v in _GRIPPERS.items() if kind in v and k != "composite"]
        raise ConfigError(
            f"policy {key!r} plans for {' or '.join(_GRIPPERS[key])}, not kind={kind!r}; "
            f"policies for {kind}: {', '.join(able) or 'none'}"
        )


def _model_free() -> list[str]:
    return [name for name, (_, needs, _) in _POLICIES.items() if not needs]


def policy_names() -> list[str]:
    """Registered policy names (without aliases)."""
    return list(_POLICIES)


def quality_names() -> list[str]:
    """Heuristic quality names accepted by ``quality=``."""
    return list(_HEURISTICS)


def describe_policies() -> dict[str, str]:
    """``{name: one-line description}``."""
    return {name: spec[2] for name, spec in _POLICIES.items()}


def canonical_name(name: str) -> str:
    """The registered name of ``name`` or an alias.

    Raises
    ------
    UnknownNameError
        If ``name`` is not a policy name (the message lists the known ones).
    """
    if not isinstance(name, str):
        raise UnknownNameError(f"policy name must be a string, got {type(name).__name__}")
    key = _ALIASES.get(name, name)
    if key not in _POLICIES:
        raise UnknownNameError(
            f"unknown policy {name!r}; known: {', '.join(_POLICIES)} (aliases: "
            f"{', '.join(_ALIASES)})"
        )
    return key


def requires_model(name: str) -> bool:
    """Whether the policy needs a model when no ``quality=`` is given."""
    return _POLICIES[canonical_name(name)][1]


def load(name: str, model=None, **config: Any) -> Policy:
    """Build a policy by registry name.

    Parameters
    ----------
    name : str
        A name of :func:`policy_names` or an alias (see the module docstring).
    model : object, str, path, or a sequence/mapping of them, optional
        A grasp quality model of the ``dexnet.learn`` contract (strings and paths are
        loaded with ``dexnet.learn.load_model``).
    **config
        Keywords of the module docstring.

    Raises
    ------
    UnknownNameError
        Unknown policy or quality name (the message lists the known ones).
    ConfigError
        Unknown keyword, invalid value, or a missing model.
    """
    key = canonical_name(name)
    unknown = set(config) - _POLICY_KEYS - _SECTIONS
    if unknown:
        raise ConfigError(
            f"unknown option(s) {', '.join(sorted(unknown))} for policy {key!r}; allowed: "
            f"{', '.join(sorted(_POLICY_KEYS | _SECTIONS))}"
        )
    try:
        policy_config = PolicyConfig(**{k: v for k, v in config.items() if k in _POLICY_KEYS})
    except ValidationError as error:
        raise ConfigError(f"invalid policy options: {error}") from None
    options = {k: v for k, v in config.items() if k in _SECTIONS}
    _check_kind(key, options)
    if model is None and options.get("quality") is None:
        model = _default_models(key, options)
    if key != "composite":
        model = None if model is None else _as_model(model, dense=key == "fully-convolutional")
    policy = _POLICIES[key][0](model, options, policy_config)
    kind, quality = options.get("kind"), getattr(policy, "quality", None)
    if kind is not None and quality is not None and getattr(quality, "gripper", kind) != kind:
        raise ConfigError(
            f"policy {key!r} asked for kind={kind!r} scores {quality.gripper} grasps "
            f"(its model or quality is for {quality.gripper})"
        )
    if policy.name in ("policy", "ranking", "cem", "random", "fully-convolutional", "composite"):
        policy.name = key
    return policy
