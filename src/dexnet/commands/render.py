"""``dexnet render``: render an object on the table to depth, mask and a PNG.

Typer sub-groups cannot take a positional argument themselves, so ``render_app`` holds one
command named ``render``; mount it into the main app with
``app.registered_commands.extend(render_app.registered_commands)`` (or
``app.command("render")(render_command)``) to get ``dexnet render OBJECT [options]``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from dexnet.errors import DexnetError

__all__ = ["render_app", "render_command"]

render_app = typer.Typer(
    help="Render synthetic depth images of an object on a table.",
    add_completion=False,
    pretty_exceptions_enable=False,
)


def render_command(
    key: Annotated[str, typer.Argument(metavar="OBJECT", help="Object key or mesh file.")],
    stable_pose: Annotated[int, typer.Option(help="Index of the stable pose (0 = likeliest).")] = 0,
    seed: Annotated[int, typer.Option(help="Seed for the planar pose, camera and noise.")] = 0,
    camera_intr: Annotated[
        Path | None, typer.Option(help="Fixed camera: gqcnn .intr intrinsics file.")
    ] = None,
    camera_pose: Annotated[
        Path | None, typer.Option(help="Fixed camera pose: .tf file or 4x4 T_world_camera.")
    ] = None,
    noise: Annotated[bool, typer.Option(help="Add the thesis depth noise.")] = True,
    grasps: Annotated[
        Path | None, typer.Option(help="Overlay image grasps from an .npz (ImageGraspBatch).")
    ] = None,
    backend: Annotated[
        str,
        typer.Option(
            help="Renderer: auto (EGL, OSMesa, then ray casting), egl, osmesa, opengl or raycast."
        ),
    ] = "auto",
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("render-out"),
) -> None:
    """Render OBJECT in a stable pose at a random planar pose to depth, mask and PNG.

    Writes depth.npy (float32 meters, 0 = missing), mask.npy (uint16 labels: 0 none,
    1 table, 3 object) and depth.png to --out.

    Example: dexnet render builtin/box-00 --seed 3 --out render-box
    """
    try:
        _render(key, stable_pose, seed, camera_intr, camera_pose, noise, grasps, backend, out)
    except DexnetError as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(1) from None


render_app.command("render")(render_command)


def _render(key, stable_pose, seed, camera_intr, camera_pose, noise, grasps, backend, out):
    import numpy as np

    import dexnet.objects
    from dexnet import render as R
    from dexnet.viz.depth import save_depth_figure

    if (camera_intr is None) != (camera_pose is None):
        raise R.CameraError("pass both --camera-intr and --camera-pose, or neither")
    obj = dexnet.objects.load(key)
    poses = dexnet.objects.stable_poses(obj)
    if not 0 <= stable_pose < len(poses):
        raise R.SceneError(f"{obj.key} has {len(poses)} stable poses; --stable-pose "
                           f"{stable_pose} is out of range")  # fmt: skip
    rng = np.random.default_rng(seed)
    x, y, theta = R.sample_planar_poses(rng, 1)[0]
    scene = R.Scene((R.place_on_table(obj.mesh, poses[stable_pose].T_table_obj, x, y, theta,
                                      name=obj.key),))  # fmt: skip
    if camera_intr is not None:
        camera = R.load_camera(camera_intr, camera_pose)
    else:
        camera = R.sample_cameras(rng, 1)[0]
    depth, mask = R.render(scene, camera, backend=backend)
    if not depth.any():
        raise R.RenderError(f"the camera sees nothing of {obj.key} or the table; check the pose")
    if noise:
        depth = R.add_noise(depth, rng)
    overlay = R.ImageGraspBatch.load(grasps) if grasps is not None else None
    out.mkdir(parents=True, exist_ok=True)
    np.save(out / "depth.npy", depth)
    np.save(out / "mask.npy", mask)
    save_depth_figure(depth, out / "depth.png", grasps=overlay,
                      title=f"{obj.key}  pose {stable_pose}  seed {seed}")  # fmt: skip
    typer.echo(f"wrote {out / 'depth.npy'}, {out / 'mask.npy'}, {out / 'depth.png'}")
