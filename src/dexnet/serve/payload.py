"""Parsing a ``POST /plan`` form into an observation and planning options.

Form fields (multipart/form-data):

=====================  ======  =========================================================
``depth``              file    ``.npy`` (float meters or uint16 mm) or 16-bit PNG (mm)
``intrinsics``         file    gqcnn ``.intr`` JSON (or the same JSON as a text field)
``fx fy cx cy``        text    instead of ``intrinsics``: pixels (size from the image)
``segmask``            file    PNG or ``.npy``, nonzero = object (optional)
``camera_pose``        text    JSON 4×4 ``T_world_camera`` (optional)
``depth_scale``        text    meters per unit of integer depth (default 0.001 for uint16)
``policy``             text    registry name (default: the service's default policy)
``gripper``            text    ``parallel_jaw`` or ``suction`` for random/ranking/cem
``model``              text    name of a model the service loaded (optional)
``top_k``              text    1..``max_top_k``
``confidence_threshold``  text  0..1
``seed``               text    integer
``preview``            text    ``1``/``true``: add a colormapped PNG of the depth image
=====================  ======  =========================================================

Every problem raises :class:`PayloadError` (a 400 answer) with a message naming the field.
Nothing in a request is ever used as a file path.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from dexnet.errors import DexnetError

__all__ = ["FIELDS", "PayloadError", "PlanRequest", "parse_form"]

FIELDS = (
    "depth",
    "intrinsics",
    "fx",
    "fy",
    "cx",
    "cy",
    "segmask",
    "camera_pose",
    "depth_scale",
    "policy",
    "gripper",
    "model",
    "top_k",
    "confidence_threshold",
    "seed",
    "preview",
)
_FILES = ("depth", "segmask")


class PayloadError(DexnetError, ValueError):
    """A request field is missing, of the wrong type, or malformed."""


@dataclass
class PlanRequest:
    """The decoded parts of a plan request (arrays not yet validated as an observation)."""

    depth: Any
    intrinsics: Any
    segmask: Any = None
    camera_pose: Any = None
    depth_scale: float | None = None
    policy: str | None = None
    model: str | None = None
    options: dict[str, Any] = field(default_factory=dict)
    preview: bool = False


def _number(form: dict, key: str, kind: type, low=None, high=None):
    value = form.get(key)
    if value is None or value == "":
        return None
    if not isinstance(value, str):
        raise PayloadError(f"field {key!r} must be a text value, not a file")
    try:
        number = kind(value)
    except ValueError:
        raise PayloadError(f"field {key!r} must be {kind.__name__}, got {value[:40]!r}") from None
    if kind is float and number != number:  # NaN
        raise PayloadError(f"field {key!r} must be a finite number")
    if (low is not None and number < low) or (high is not None and number > high):
        raise PayloadError(f"field {key!r} must be in [{low}, {high}], got {number}")
    return number


def _text(form: dict, key: str, limit: int = 100) -> str | None:
    value = form.get(key)
    if value is None or value == "":
        return None
    if not isinstance(value, str):
        raise PayloadError(f"field {key!r} must be a text value, not a file")
    if len(value) > limit:
        raise PayloadError(f"field {key!r} is longer than {limit} characters")
    return value


def parse_form(
    form: dict[str, Any], files: dict[str, bytes], max_top_k: int, max_pixels: int | None = None
) -> PlanRequest:
    """Decode a form (text fields) and its uploaded files' bytes.

    Parameters
    ----------
    form : dict
        Text fields; file fields appear in ``files`` instead.
    files : dict of str to bytes
        Contents of uploaded files by field name.
    max_top_k : int
        Largest ``top_k`` accepted.
    max_pixels : int, optional
        Largest depth image accepted, pixels (planning time grows with the image).
    """
    from dexnet.render.image_files import decode_image, parse_pose, read_intrinsics

    unknown = sorted((set(form) | set(files)) - set(FIELDS))
    if unknown:
        raise PayloadError(f"unknown field(s) {', '.join(unknown)}; known: {', '.join(FIELDS)}")
    for key in _FILES:
        if key in form and key not in files:
            raise PayloadError(f"field {key!r} must be an uploaded file")
    if "depth" not in files:
        raise PayloadError("missing the depth image: upload a .npy or 16-bit PNG as 'depth'")
    depth = decode_image(files["depth"], "depth")
    pixels = int(depth.shape[0] * depth.shape[1]) if getattr(depth, "ndim", 0) >= 2 else 0
    if max_pixels is not None and pixels > max_pixels:
        raise PayloadError(
            f"depth image of {depth.shape[1]}x{depth.shape[0]} = {pixels:,} pixels exceeds this "
            f"service's limit of {max_pixels:,} (dexnet serve --max-pixels); downsample it"
        )
    segmask = decode_image(files["segmask"], "segmask") if "segmask" in files else None
    if "intrinsics" in files or form.get("intrinsics"):
        text = files.get("intrinsics", form.get("intrinsics"))
        intrinsics = read_intrinsics(text, "intrinsics")
    else:
        values = {key: _number(form, key, float) for key in ("fx", "fy", "cx", "cy")}
        missing = [key for key, value in values.items() if value is None]
        if missing:
            raise PayloadError(
                "missing camera intrinsics: upload an .intr file as 'intrinsics' or give "
                f"fx, fy, cx, cy (missing: {', '.join(missing)})"
            )
        intrinsics = values
    pose = _text(form, "camera_pose", 2000)
    options: dict[str, Any] = {}
    for key, kind, low, high in (
        ("top_k", int, 1, max_top_k),
        ("confidence_threshold", float, 0.0, 1.0),
        ("seed", int, 0, 2**63 - 1),
    ):
        value = _number(form, key, kind, low, high)
        if value is not None:
            options[key] = value
    gripper = _text(form, "gripper")
    if gripper is not None:
        if gripper not in ("parallel_jaw", "suction"):
            raise PayloadError(f"field 'gripper' must be parallel_jaw or suction, got {gripper!r}")
        options["kind"] = gripper
    return PlanRequest(
        depth=depth,
        intrinsics=intrinsics,
        segmask=segmask,
        camera_pose=None if pose is None else parse_pose(pose),
        depth_scale=_number(form, "depth_scale", float, 1e-9, 1e3),
        policy=_text(form, "policy"),
        model=_text(form, "model"),
        options=options,
        preview=(_text(form, "preview") or "").lower() in ("1", "true", "yes", "on"),
    )
