"""``dexnet plan`` (plan a grasp on a depth image) and ``dexnet serve`` (the HTTP service).

Both are plain typer command functions; mount them with
``app.command("plan")(plan_command)`` and ``app.command("serve")(serve_command)``.
"""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from dexnet.commands.common import ConfigOption, console, friendly_errors, settings_from
from dexnet.errors import CameraError, ConfigError, DexnetError, IntrinsicsError

__all__ = ["plan_command", "serve_command"]

ModelOption = Annotated[
    list[Path] | None,
    typer.Option("--model", "-m", help="GQ-CNN model directory (repeat: one per gripper)."),
]


#: Library keyword -> the ``dexnet plan`` flag that sets it (for error hints).
_FLAGS = {
    "depth_scale": "--depth-scale",
    "camera_pose": "--camera-pose",
    "confidence_threshold": "--threshold",
    "top_k": "--top-k",
    "kind": "--gripper",
}
_KEYWORD = re.compile(r"\b(" + "|".join(_FLAGS) + r")\b(=(?=\S))?")


def _in_flags(error: DexnetError) -> DexnetError:
    """The same error with library keywords (``depth_scale=0.001``) named as flags."""
    text = _KEYWORD.sub(lambda m: _FLAGS[m.group(1)] + (" " if m.group(2) else ""), str(error))
    if text == str(error):
        return error
    try:
        return type(error)(text)
    except TypeError:  # an error type with another constructor: keep it as it is
        return error


def _list_policies() -> None:
    """Print each policy with what it scores grasps with."""
    import dexnet.policy as P
    from dexnet.shipped_models import default_model_path

    for name, text in P.describe_policies().items():
        need = ""
        grippers = P.policy_grippers(name)
        roles = ["dense"] if name == "fully-convolutional" else list(grippers)
        if P.requires_model(name) or name == "composite":
            shipped = [default_model_path(role) for role in roles]
            names = ", ".join(path.name for path in shipped if path is not None)
            plural = "s" if ", " in names else ""
            need = (
                f" (shipped model{plural} {names}; or --model / --quality)"
                if names
                else " (needs --model or --quality: no shipped model installed)"
            )
        if name == "composite":
            which = "chooses jaw or suction"
        elif len(grippers) > 1:
            which = f"{grippers[0]}; --gripper {'|'.join(grippers)}"
        else:
            which = grippers[0]
        console.print(f"{name:20s} {which:44s} {text}{need}", highlight=False, markup=False)


def _camera_pose(path: Path):
    import numpy as np

    from dexnet.render.tf_files import read_tf

    if path.suffix == ".tf":
        return read_tf(path).matrix
    try:
        matrix = np.load(path) if path.suffix == ".npy" else np.loadtxt(path)
    except (OSError, ValueError) as error:
        raise CameraError(f"cannot read a 4x4 T_world_camera from {path}: {error}") from None
    return np.asarray(matrix, dtype=np.float64)


def _intrinsics(path, values, shape):
    from dexnet.geometry import CameraIntrinsics
    from dexnet.render.image_files import intrinsics_from_values

    if path is not None:
        return CameraIntrinsics.load(path)
    if any(v is None for v in values):
        raise IntrinsicsError(
            "camera intrinsics are required: pass --intrinsics cam.intr or "
            "all of --fx --fy --cx --cy"
        )
    return intrinsics_from_values(*values, width=shape[1], height=shape[0])


def _models(paths: list[Path] | None):
    if not paths:
        return []
    try:
        from dexnet.learn import load_model
    except ImportError as error:
        raise ConfigError(f"loading models needs dexnet.learn ({error})") from None
    return [load_model(path) for path in paths]


def _summary(action, png: Path | None) -> None:
    q = "n/a" if action.q is None else f"{action.q:.3f}"
    verdict = "[bold red]DECLINED[/] (q below the threshold)" if action.declined else "[green]ok[/]"
    console.print(f"[bold]{action.policy}[/] → {action.gripper} grasp, q = {q}, {verdict}")
    g = action.grasp_dict()
    line = (
        f"  center (u, v) = ({g['center_px'][0]:.1f}, {g['center_px'][1]:.1f}) px, "
        f"angle = {math.degrees(g['angle']):.1f}°, depth = {g['depth']:.3f} m"
    )
    if g["type"] == "parallel_jaw":
        line += f", width = {g['width']:.1f} px ({g['width_m']:.3f} m)"
    else:
        line += f", approach angle = {math.degrees(g['approach_angle']):.1f}°"
    console.print(line, highlight=False)
    position = ", ".join(f"{x:+.4f}" for x in action.pose[:3, 3])
    console.print(f"  pose T_camera_grasp: position ({position}) m", highlight=False)
    table = Table(title="top grasps")
    for column in ("#", "q", "gripper", "u", "v", "angle °", "depth m"):
        table.add_column(column, justify="right")
    for rank, item in enumerate(action.top_k):
        table.add_row(
            str(rank),
            "n/a" if item.q is None else f"{item.q:.3f}",
            item.gripper,
            f"{item.center_px[0]:.1f}",
            f"{item.center_px[1]:.1f}",
            f"{math.degrees(item.angle):.1f}",
            f"{item.depth:.3f}",
        )
    console.print(table)
    timing = ", ".join(f"{k} {v * 1000:.1f}" for k, v in action.timing.items())
    console.print(f"  timing (ms): {timing}", highlight=False)
    if png is not None:
        console.print(f"wrote {png}")


@friendly_errors
def plan_command(
    ctx: typer.Context,
    depth: Annotated[
        Path | None,
        typer.Option(help="Depth image: .npy (float m or uint16 mm) or 16-bit PNG (mm)."),
    ] = None,
    intrinsics: Annotated[Path | None, typer.Option(help="Camera intrinsics (.intr JSON).")] = None,
    segmask: Annotated[Path | None, typer.Option(help="Object mask (PNG/.npy, nonzero).")] = None,
    camera_pose: Annotated[
        Path | None, typer.Option(help="T_world_camera: .tf file or 4x4 .npy/text (table z=0).")
    ] = None,
    policy: Annotated[str, typer.Option(help="Policy name (see --list-policies).")] = "cem",
    model: ModelOption = None,
    quality: Annotated[
        str | None, typer.Option(help="Heuristic quality for ranking/cem instead of a model.")
    ] = None,
    gripper: Annotated[
        str | None,
        typer.Option(
            help="parallel_jaw or suction, for random/ranking/cem (ranking and cem then use "
            "that gripper's shipped model; see --list-policies)."
        ),
    ] = None,
    top_k: Annotated[int, typer.Option(help="Grasps to report.", min=1, max=100)] = 5,
    threshold: Annotated[
        float, typer.Option(help="Decline when the best q is below this.", min=0.0, max=1.0)
    ] = 0.0,
    seed: Annotated[int, typer.Option(help="Random seed (same seed, same plan).")] = 0,
    depth_scale: Annotated[
        float | None, typer.Option(help="Meters per unit of integer depth (uint16: 0.001).")
    ] = None,
    fx: Annotated[float | None, typer.Option(help="Focal length x, px (instead of .intr).")] = None,
    fy: Annotated[float | None, typer.Option(help="Focal length y, px.")] = None,
    cx: Annotated[float | None, typer.Option(help="Principal point u, px.")] = None,
    cy: Annotated[float | None, typer.Option(help="Principal point v, px.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    png: Annotated[
        Path | None, typer.Option(help="Also draw the grasps to this PNG (default: no figure).")
    ] = None,
    list_policies: Annotated[
        bool, typer.Option("--list-policies", help="List the policies and exit.")
    ] = False,
    config: ConfigOption = None,
) -> None:
    """Plan a grasp on a depth image and print it (and with --png, draw it).

    With --config, the file's policies section sets the sampler of the policy's gripper
    (not a composite's members'), CEM, the dense map and what --top-k, --threshold and
    --seed do not.

    Example: dexnet plan --depth d.npy --intrinsics cam.intr --segmask m.png --png plan.png
    """
    if list_policies:
        _list_policies()
        return
    if depth is None:
        raise ConfigError("pass a depth image with --depth (or --list-policies to list policies)")
    from dexnet.policy.config import PolicySettings

    flags = {"policy.top_k": ("top_k", top_k), "policy.seed": ("seed", seed),
             "policy.confidence_threshold": ("threshold", threshold)}  # fmt: skip
    settings = settings_from(ctx, config, PolicySettings, "policies", flags)
    try:
        _plan(depth, intrinsics, segmask, camera_pose, policy, model, quality, settings,
              depth_scale, (fx, fy, cx, cy), as_json, png, gripper)  # fmt: skip
    except DexnetError as error:
        raise _in_flags(error) from None


def _plan(depth, intrinsics, segmask, camera_pose, policy, model, quality, settings,
          depth_scale, focal, as_json, png, gripper=None) -> None:  # fmt: skip
    import numpy as np

    import dexnet.policy as P
    from dexnet.render.image_files import read_image

    image = read_image(depth)
    mask = read_image(segmask) if segmask is not None else None
    intr = _intrinsics(intrinsics, focal, np.shape(image))
    pose = _camera_pose(camera_pose) if camera_pose is not None else None
    observation = P.Observation.create(image, intr, mask, pose, depth_scale=depth_scale)
    # paths, loaded by the registry: per-grasp policies score with a fresh model.onnx on
    # onnxruntime and never import torch (about 2.5 s of start-up)
    models = list(model or [])
    options = policy_options(P.canonical_name(policy), settings)
    if quality is not None:
        options["quality"] = quality
    if gripper is not None:
        options["kind"] = gripper.replace("-", "_")
    chosen = P.canonical_name(policy)
    argument = models if chosen == "composite" else (models[0] if models else None)
    action = P.load(chosen, argument or None, **options).plan(observation)
    if png is not None:
        from dexnet.viz.plans import save_plan_figure

        save_plan_figure(observation.depth, action, png, mask=observation.segmask)
    if as_json:
        out = action.to_dict()
        out["png"] = None if png is None else str(png)
        sys.stdout.write(json.dumps(out) + "\n")
    else:
        _summary(action, png)


def policy_options(name: str, settings) -> dict:
    """Keywords of :func:`dexnet.policy.load` for policy ``name`` from a ``PolicySettings``.

    The shared options (top_k, confidence_threshold, seed), the heuristic, CEM and dense-map
    sections where the policy takes them, and both samplers, of which the registry gives the
    policy its gripper's (a composite's CEM members keep the default samplers).

    Parameters
    ----------
    name : str
        Canonical policy name.
    settings : dexnet.policy.config.PolicySettings
    """
    options = settings.policy.model_dump()
    options["heuristic"] = settings.heuristic
    if name in ("cem", "composite"):
        options["cem"] = settings.cem
    if name == "fully-convolutional":
        options["fc"] = settings.fully_convolutional
    options["sampler"] = {  # the registry gives each gripper its own
        "parallel_jaw": settings.antipodal_sampler,
        "suction": settings.suction_sampler,
    }
    return options


@friendly_errors
def serve_command(
    ctx: typer.Context,
    host: Annotated[str, typer.Option(help="Address to bind (loopback by default).")] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="TCP port.", min=0, max=65535)] = 8000,
    model: Annotated[
        list[str] | None,
        typer.Option("--model", "-m", help="Model to load, PATH or NAME=PATH (repeatable)."),
    ] = None,
    default_policy: Annotated[str | None, typer.Option(help="Policy when none is asked.")] = None,
    max_upload_mb: Annotated[float, typer.Option(help="Largest request body, MiB.", min=0.01)] = 32,
    max_pixels: Annotated[
        int, typer.Option(help="Largest depth image, pixels.", min=1)
    ] = 4_000_000,
    config: ConfigOption = None,
) -> None:
    """Serve grasp planning over HTTP: POST /plan, GET /health, and a web page at /.

    With --config, the file's service section sets what no flag on the command line does.

    With no --model, the shipped models are loaded under their roles (parallel_jaw, suction,
    dense), as `dexnet plan` uses them. The request schema is at /openapi.json.

    Example: dexnet serve --model gqcnn=models/gqcnn-2.0 --port 8000
    """
    from dexnet.serve import ServeConfig, create_app, run

    named = {}
    for item in model or []:
        name, _, path = item.partition("=") if "=" in item else (Path(item).name, "", item)
        named[name] = path
    if not named:  # as the CLI: the shipped models, each under its role
        from dexnet.shipped_models import default_model_path

        for role in ("parallel_jaw", "suction", "dense"):
            path = default_model_path(role)
            if path is not None and str(path) not in named.values():
                named[role] = str(path)
    loaded = dict(zip(named, _models([Path(p) for p in named.values()]), strict=True))
    flags = {
        "max_upload_bytes": ("max_upload_mb", int(max_upload_mb * 2**20)),
        "default_policy": ("default_policy", default_policy),
        "max_pixels": ("max_pixels", max_pixels),
    }
    config = settings_from(ctx, config, ServeConfig, "service", flags)
    app = create_app(loaded, config)
    console.print(f"dexnet serve on http://{host}:{port}/  models: {', '.join(loaded) or 'none'}")
    run(app, host=host, port=port)
