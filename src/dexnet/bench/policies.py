"""The policies a benchmark compares, by bench name.

====================== ================================================= =================
bench name             what                                              needs
====================== ================================================= =================
random                 uniform random antipodal grasp (parallel jaw)     --
random-suction         uniform random suction point                      --
igq                    IGQ heuristic [4.4.3]                             --
image-force-closure    random image force-closure pair [5.3.5]           --
planarity-centroid     planar suction point near the centroid [8.4.4]    --
composite              best of IGQ and planarity-centroid [8.4.4]        --
gqcnn-pj               CEM on the parallel-jaw GQ-CNN [Alg. 2]           ``model_pj``
gqcnn-pj-ranking       sample, rank by the parallel-jaw GQ-CNN [4.3]     ``model_pj``
gqcnn-pj-fc            fully-convolutional parallel-jaw GQ-CNN           ``model_pj``
gqcnn-suction          CEM on the suction GQ-CNN                         ``model_suction``
gqcnn-suction-ranking  sample, rank by the suction GQ-CNN                ``model_suction``
composite-gqcnn        best of the two CEM policies [8.3.4]              both models
dexnet-2.0             ``gqcnn-pj`` under its thesis name                ``model_pj``
dexnet-2.1             CEM, pj model fine-tuned on heap rollouts [5.2]   shipped
dexnet-4.0-pj          CEM, pj model trained on heap rollouts [8.3]      shipped
dexnet-4.0-pj-ranking  sample, rank by the heap-trained pj model         shipped
dexnet-4.0-suction     CEM, suction model trained on heap rollouts       shipped
dexnet-4.0             best of the two heap-trained CEM policies [8.3.4] shipped
dexnet-4.0-memory      ``dexnet-4.0`` with failure memory, no push       shipped
dexnet-4.0-memory-push ... and a push after 3 failures in a row [8.4.10] shipped
dexnet-4.0-pj-memory   ``dexnet-4.0-pj`` with failure memory, no push    shipped
oracle                 best robust antipodal grasp on the true mesh      --
oracle-suction         best robust suction grasp on the true mesh        --
oracle-composite       the better of the two oracles by q [8.3.4]        --
====================== ================================================= =================

In a heap the oracles are the full-state supervisor of
:func:`dexnet.bench.heap_oracle.plan_heap_oracle` (objects on top, collision filtering
against the whole heap, unpinned objects first).

A GQ-CNN policy uses the model given (``model_pj`` / ``model_suction``, the ``--model-*``
flags) or else the shipped default model (:mod:`dexnet.shipped_models`; ``gqcnn-pj-fc``:
the shipped dense model); without either it is skipped with a note. The heap-trained
``dexnet-2.1`` / ``dexnet-4.0*`` policies always use the shipped heap models (``models/``
or ``$DEXNET_MODELS``). A model directory's
identity (part of the record fingerprint) is its path and a digest of its files, so retrained
weights are never mixed with old records; so are the policy's settings (sampler, gripper,
policy and heuristic configs), so a changed default re-runs the policies it affects.
A composite whose models carry a ``calibration.json`` compares calibrated probabilities
(:mod:`dexnet.policy.calibration`); the calibrations are part of its identity. The
``-memory`` entries wrap the policy in :class:`dexnet.policy.MemoryPolicy` (failed segments
masked per gripper; told the outcome by the bin's scale, :func:`dexnet.bench.bin.run_attempt`);
``-memory-push`` also pushes after more than three failures in a row (the thesis's policy,
and :class:`dexnet.policy.MemoryConfig`'s default).
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from dexnet.errors import DexnetError, UnknownNameError

__all__ = ["BENCH_POLICIES", "BenchPolicy", "resolve_policies"]

#: bench name → (registry name or "oracle", registry options, models needed)
BENCH_POLICIES: dict[str, tuple[str, dict, tuple[str, ...]]] = {
    "random": ("random", {}, ()),
    "random-suction": ("random", {"kind": "suction"}, ()),
    "igq": ("igq", {}, ()),
    "image-force-closure": ("image-force-closure", {}, ()),
    "planarity-centroid": ("planarity-centroid", {}, ()),
    "composite": ("composite", {}, ()),
    "gqcnn-pj": ("cem", {}, ("pj",)),
    "gqcnn-pj-ranking": ("ranking", {}, ("pj",)),
    "gqcnn-pj-fc": ("fully-convolutional", {}, ("pj_dense",)),
    "gqcnn-suction": ("cem", {}, ("suction",)),
    "gqcnn-suction-ranking": ("ranking", {}, ("suction",)),
    "composite-gqcnn": ("composite", {}, ("pj", "suction")),
    "dexnet-2.0": ("cem", {}, ("pj",)),
    "dexnet-2.1": ("cem", {}, ("pj_2_1",)),
    "dexnet-4.0-pj": ("cem", {}, ("pj_heap",)),
    "dexnet-4.0-pj-ranking": ("ranking", {}, ("pj_heap",)),
    "dexnet-4.0-suction": ("cem", {}, ("suction_heap",)),
    "dexnet-4.0": ("composite", {}, ("pj_heap", "suction_heap")),
    "dexnet-4.0-memory": (
        "composite",
        {"memory": {"push_after": None}},
        ("pj_heap", "suction_heap"),
    ),
    "dexnet-4.0-memory-push": (
        "composite",
        {"memory": {"push_after": 3}},
        ("pj_heap", "suction_heap"),
    ),
    "dexnet-4.0-pj-memory": ("cem", {"memory": {"push_after": None}}, ("pj_heap",)),
    "oracle": ("oracle", {"kind": "parallel_jaw"}, ()),
    "oracle-suction": ("oracle", {"kind": "suction"}, ()),
    "oracle-composite": ("oracle", {"kind": "composite"}, ()),
}

#: Bench names that run another entry under its thesis name (left out of "every policy").
ALIASES = {"dexnet-2.0": "gqcnn-pj"}

#: Version of the oracles' planning, part of their record identity: bump it when their
#: choices change (2: the heap supervisor prefers unpinned objects; composite oracle;
#: 3: it searches further down the heap when the top objects have no positive grasp;
#: 4: no other object inside the space the closing jaws sweep; 5: nor in the cup's path;
#: 6: the heap supervisor's jaw checks also meet every object's convex collision parts;
#: 7: so do its cup housing checks, and the lip must reach round the target's parts).
ORACLE_VERSION = 7


@dataclass
class BenchPolicy:
    """One benchmarked policy.

    Attributes
    ----------
    name : str
        Bench name (a key of :data:`BENCH_POLICIES`).
    policy : dexnet.policy.Policy or None
        The image policy; None for an oracle.
    oracle_kind : str or None
        ``"parallel_jaw"``, ``"suction"`` or ``"composite"`` for an oracle.
    identity : str
        What distinguishes its results (name and model paths): part of the fingerprint.
    """

    name: str
    policy: object | None
    oracle_kind: str | None
    identity: str

    @property
    def kind(self) -> str:
        """The gripper kind it plans for first (``"parallel_jaw"`` or ``"suction"``)."""
        if self.oracle_kind is not None:
            return "parallel_jaw" if self.oracle_kind == "composite" else self.oracle_kind
        return next(iter(self.policy.gripper_names), "parallel_jaw")

    @property
    def gripper(self) -> str:
        """What it grasps with, for reports: "parallel jaw", "suction" or "composite" (both)."""
        if self.oracle_kind is not None:
            kinds = (
                {"parallel_jaw", "suction"}
                if self.oracle_kind == "composite"
                else {self.oracle_kind}
            )
        else:
            kinds = set(self.policy.gripper_names)
        if len(kinds) > 1:
            return "composite"
        return (kinds.pop() if kinds else "parallel_jaw").replace("_", " ")


#: model slot → role of :data:`dexnet.shipped_models.DEFAULT_MODELS`
_GRIPPERS = {
    "pj": "parallel_jaw",
    "suction": "suction",
    "pj_dense": "dense",
    "pj_heap": "heap_parallel_jaw",
    "suction_heap": "heap_suction",
    "pj_2_1": "heap_parallel_jaw_2_1",
}
#: the flag that gives a slot's model, for the skip note
_FLAGS = {"pj": "--model-pj", "suction": "--model-suction", "pj_dense": "--model-pj"}


def resolve_policies(
    names: Sequence[str] | None, model_pj=None, model_suction=None
) -> tuple[list[BenchPolicy], list[str]]:
    """Build the requested policies (default: every one whose models are available).

    Parameters
    ----------
    names : sequence of str or None
        Bench names; None for all available (but the :data:`ALIASES`).
    model_pj, model_suction : str, path or model, optional
        GQ-CNN models (paths are loaded with ``dexnet.learn.load_model``); when None, the
        shipped default model of that gripper (:func:`dexnet.shipped_models.default_model_path`).

    Returns
    -------
    policies : list of BenchPolicy
    notes : list of str
        Policies skipped because a model is missing or does not fit the policy.

    Raises
    ------
    UnknownNameError
        An unknown bench name (the message lists the known ones).
    """
    from dexnet import policy as P
    from dexnet.shipped_models import DEFAULT_MODELS, default_model_path, models_dir

    # the FC policy runs the given parallel-jaw model, else the shipped dense model
    models = dict.fromkeys(_GRIPPERS)
    models.update(pj=model_pj, suction=model_suction, pj_dense=model_pj)
    for slot, gripper in _GRIPPERS.items():
        if models[slot] is None:
            models[slot] = default_model_path(gripper)
    if names is None:  # every policy once: not the aliases of another
        requested = [n for n in BENCH_POLICIES if n not in ALIASES]
    else:
        requested = list(dict.fromkeys(names))
    unknown = [n for n in requested if n not in BENCH_POLICIES]
    if unknown:
        raise UnknownNameError(
            f"unknown bench policy {', '.join(unknown)}; known: {', '.join(BENCH_POLICIES)}"
        )
    loaded: dict = {}
    identities: dict = {}
    out, notes = [], []
    for name in requested:
        registry, options, needs = BENCH_POLICIES[name]
        missing = [m for m in needs if models[m] is None]
        if missing:
            given = [_FLAGS[m] for m in missing if m in _FLAGS]
            shipped = [str(models_dir() / DEFAULT_MODELS[_GRIPPERS[m]]) for m in missing]
            how = f"no model given ({', '.join(given)}) and " if given else ""
            notes.append(f"{name}: skipped, {how}no shipped model ({', '.join(shipped)})")
            continue
        for m in needs:
            if m not in loaded:
                loaded[m] = _load_model(models[m])
                identities[m] = _model_identity(models[m])
        identity = name + "".join(f"|{m}={identities[m]}" for m in needs)
        if registry == "oracle":
            identity += f"|oracle=v{ORACLE_VERSION}"
            if options["kind"] == "composite":
                identity += f"|calibration={_calibration_digest()}"
            out.append(BenchPolicy(name, None, options["kind"], identity))
            continue
        try:
            policy = _build(P, registry, [loaded[m] for m in needs], options)
        except DexnetError as error:  # e.g. a model without predict_image for "fc"
            notes.append(f"{name}: skipped, {error}")
            continue
        identity += f"|settings={_settings(policy)}"
        if getattr(policy, "calibrations", None):
            identity += f"|calibration={_model_calibrations_digest(policy.calibrations)}"
        out.append(BenchPolicy(name, policy, None, identity))
    return out, notes


def _model_calibrations_digest(calibrations) -> str:
    """Digest of a calibrated composite's member calibrations (a refit re-runs its records)."""
    import json

    text = json.dumps([c.to_json() for c in calibrations], sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def _calibration_digest() -> str:
    """Digest of the shipped supervisor calibration, which the composite oracle's picks use."""
    from dexnet.bench.calibration import DEFAULT_CALIBRATION

    return hashlib.sha256(DEFAULT_CALIBRATION.read_bytes()).hexdigest()[:12]


def _settings(policy) -> str:
    """Digest of the pydantic settings a policy holds, so a changed default re-runs it.

    Walks the policy's attributes (its config, sampler, gripper), the quality function's
    and a composite's members', and hashes every pydantic model found.
    """
    from pydantic import BaseModel

    parts: list[str] = []

    def walk(obj, prefix: str, depth: int) -> None:
        for key, value in sorted(vars(obj).items()):
            name = f"{prefix}{key}"
            if isinstance(value, BaseModel):
                parts.append(f"{name}={value.model_dump_json()}")
            elif depth < 3 and isinstance(value, (list, tuple)):
                for i, item in enumerate(value):
                    if type(item).__module__.startswith("dexnet.policy"):
                        walk(item, f"{name}[{i}].", depth + 1)
            elif depth < 3 and type(value).__module__.startswith("dexnet.policy"):
                walk(value, f"{name}.", depth + 1)

    walk(policy, "", 0)
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:12]


def _build(P, registry: str, models: list, options: dict):
    """The image policy of a bench entry, with explicit models (never registry defaults)."""
    if "memory" in options:  # MemoryConfig fields
        inner = _build(P, registry, models, {k: v for k, v in options.items() if k != "memory"})
        return P.MemoryPolicy(inner, P.MemoryConfig(**options["memory"]))
    if registry == "composite" and not models:
        # the heuristic composite [8.4.4]; the registry's "composite" without a model
        # would pick up the shipped GQ-CNNs instead
        members = [P.load("igq"), P.load("planarity-centroid")]
        return P.CompositePolicy(members)
    if registry == "composite":
        return P.load(registry, models, **options)
    return P.load(registry, models[0] if models else None, **options)


def _load_model(model):
    if isinstance(model, str) or hasattr(model, "__fspath__"):
        from dexnet.learn import load_model

        return load_model(model)
    return model


def _model_identity(model) -> str:
    """The model directory's name plus a digest of its files, else the model's class name.

    Not the full path: the same model in another checkout or on another machine resumes
    the same records.
    """
    if isinstance(model, str) or hasattr(model, "__fspath__"):
        path = Path(model)
        digest = hashlib.sha256()
        files = sorted(path.glob("*.json")) + sorted(path.glob("*.safetensors"))
        for file in files:
            if file.name in ("config.json", "normalization.json") or file.suffix == ".safetensors":
                digest.update(file.name.encode() + file.read_bytes())
        return f"{path.resolve().name}@{digest.hexdigest()[:12]}"
    return type(model).__name__
