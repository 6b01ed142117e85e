"""``dexnet gpis``: a Gaussian process implicit surface from one depth image (appendix A)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from dexnet.commands.common import console, friendly_errors

__all__ = ["gpis_command"]


@friendly_errors
def gpis_command(
    depth: Annotated[
        Path, typer.Option(help="Overhead depth image: .npy (float m or uint16 mm) or PNG (mm).")
    ],
    segmask: Annotated[Path, typer.Option(help="The object's mask (PNG/.npy, nonzero).")],
    intrinsics: Annotated[Path, typer.Option(help="Camera intrinsics (.intr JSON).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Figure to write (PNG).")] = Path(
        "gpis.png"
    ),
    grid: Annotated[int, typer.Option(help="M: cells per side of the SDF grid.", min=8)] = 40,
    grasps: Annotated[int, typer.Option(help="Antipodal planar grasps to score.", min=0)] = 30,
    samples: Annotated[int, typer.Option(help="Shape samples behind each P_F.", min=1)] = 1000,
    width: Annotated[float, typer.Option(help="Jaw opening, m.")] = 0.1,
    friction: Annotated[float, typer.Option(help="Friction coefficient μ.")] = 0.5,
    seed: Annotated[int, typer.Option(help="Seed of the grasps and the shape samples.")] = 0,
) -> None:
    """Build a 2D GPIS of one object on a table seen from above, sample shapes, score grasps.

    The A.0.2 construction (segmentations combined by inverse variance, SDF by distance
    transform, GP regression with maximum-likelihood hyperparameters), then planar
    parallel-jaw grasps sampled antipodal on the mean shape, each with its probability of
    force closure over the shape samples and that estimate's standard error.

    Example: dexnet gpis --depth depth_0.npy --segmask segmask_0.png --intrinsics cam.intr
    """
    import time

    import numpy as np
    from rich.table import Table

    from dexnet.geometry import CameraIntrinsics
    from dexnet.gpis import antipodal_planar_grasps, gpis_from_depth, grasp_probability
    from dexnet.render.image_files import read_image
    from dexnet.viz.gpis import plot_gpis

    raw = np.asarray(read_image(depth))
    image = raw.astype(np.float64)
    if image.ndim == 3:
        image = image[..., 0]
    if np.issubdtype(raw.dtype, np.integer):
        image = image / 1000.0  # millimeters
    mask = np.asarray(read_image(segmask))
    start = time.perf_counter()
    built = gpis_from_depth(image, mask, CameraIntrinsics.load(intrinsics), grid_size=grid)
    fitted = time.perf_counter() - start
    rng = np.random.default_rng(seed)
    shapes = built.gpis.sample(built.grid.points(), samples, rng)
    planar = antipodal_planar_grasps(built.gpis, built.grid, grasps, width, rng, friction)
    p, se = grasp_probability(shapes, built.grid, planar, friction)
    plot_gpis(built, out, planar, p, shapes, image, title=f"GPIS of {depth.name}")
    g = built.gpis
    console.print(
        f"GPIS {grid} x {grid}, cell {built.grid.cell * 1000:.2f} mm, "
        f"{int(built.observed.sum())} observed cells, C = {g.scale:.3g} m², "
        f"ℓ = {g.bandwidth * 1000:.1f} mm, table at {built.table_depth:.3f} m "
        f"(built in {fitted:.2f} s)"
    )
    table = Table(title=f"{len(planar)} antipodal grasps, P_F over {samples} shape samples")
    for column in ("#", "x mm", "y mm", "angle °", "P_F", "± SE"):
        table.add_column(column, justify="right")
    for rank, j in enumerate(np.argsort(-p)[:10]):
        x, y = planar.centers[j] * 1000
        table.add_row(
            str(rank),
            f"{x:.1f}",
            f"{y:.1f}",
            f"{np.degrees(planar.angles[j]):.1f}",
            f"{p[j]:.3f}",
            f"{se[j]:.3f}",
        )
    console.print(table)
    console.print(f"wrote {out}")
