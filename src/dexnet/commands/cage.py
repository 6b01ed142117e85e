"""``dexnet cage``: energy-bounded caging in the plane (thesis chapter 6, EBCS-2D / EBCA-2D)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import typer

from dexnet.commands.common import console, friendly_errors

__all__ = ["cage_app"]

cage_app = typer.Typer(
    help="Energy-bounded cages of planar parts: synthesize (EBCS-2D) and analyze (EBCA-2D).",
    no_args_is_help=True,
)

PartArgument = Annotated[
    str,
    typer.Argument(
        help="A named part (square, disk, l-bracket, tee, cross, trapezoid, dumbbell, star, "
        "hook), a polygon file (.json/.wkt/.csv, meters), or object:<key>[#pose] for an "
        "object's silhouette in a stable pose."
    ),
]
GripperOption = Annotated[str, typer.Option(help="parallel-jaw, zymark or four-finger.")]
SizeOption = Annotated[
    list[float],
    typer.Option(help="Jaw opening (or finger spread), m; repeat to sweep configurations."),
]


def _part(name: str):
    from dexnet.caging.parts import named_part
    from dexnet.caging.polygons import make_part

    path = Path(name)
    return make_part(path, name=path.stem) if path.suffix and path.exists() else named_part(name)


def _grippers(gripper: str, sizes: list[float]):
    from dexnet.caging.grippers import GRIPPERS
    from dexnet.errors import UnknownNameError

    if gripper not in GRIPPERS:
        raise UnknownNameError(f"unknown gripper {gripper!r}; known: {', '.join(GRIPPERS)}")
    build, _ = GRIPPERS[gripper]
    return [build(size) for size in sizes]


def _say_frame(made) -> None:
    """Poses are of the center of mass: say where it is in the input polygon's frame."""
    x, y = (float(v) * 1000 for v in made.offset)
    console.print(
        f"{made.name}: poses are of its center of mass, the centroid at ({x:.2f}, {y:.2f}) mm "
        "of the input polygon's frame",
        highlight=False,
    )


def _energy(value: float) -> str:
    return "inf (complete)" if math.isinf(value) else f"{value * 1000:.2f} mm"


@cage_app.command("synthesize")
@friendly_errors
def synthesize_command(
    part: PartArgument,
    gripper: GripperOption = "parallel-jaw",
    size: SizeOption = [0.03],  # noqa: B006 (typer needs a literal default)
    potential: Annotated[
        str, typer.Option(help="push (a sweep of directions) or gravity.")
    ] = "push",
    directions: Annotated[int, typer.Option(help="Push directions swept.", min=1)] = 5,
    angle_limit: Annotated[
        float, typer.Option(help="Sweep half-range, degrees (thesis 45).")
    ] = 45.0,
    samples: Annotated[
        int, typer.Option(help="Pose samples in collision (thesis 200,000).")
    ] = 200_000,
    min_energy: Annotated[float, typer.Option(help="Prune cages below this energy (m).")] = 0.002,
    max_cages: Annotated[int, typer.Option(help="Cages kept per gripper and direction.")] = 3,
    seed: Annotated[int, typer.Option(help="Seed of the pose samples.")] = 0,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output directory.")] = Path("cages"),
) -> None:
    """Synthesize energy-bounded cages of a part, ranked by certified escape energy û.

    Writes cages.json, cages.png (Fig. 6.5 style) and persistence.png (Fig. 6.7 style).

    Example: dexnet cage synthesize l-bracket --gripper zymark --size 0.035 --samples 50000
    """
    import numpy as np
    from rich.table import Table

    from dexnet.caging import gravity, push_directions, synthesize
    from dexnet.viz.caging import plot_cages, plot_persistence

    made = _part(part)
    _say_frame(made)
    grippers = _grippers(gripper, size)
    if potential == "push":
        potentials = push_directions(math.radians(angle_limit), directions)
    elif potential == "gravity":
        potentials = [gravity()]
    else:
        raise typer.BadParameter(f"potential must be push or gravity, got {potential!r}")
    with console.status("EBCS-2D") as status:
        result = synthesize(
            made,
            grippers,
            potentials,
            samples=samples,
            rng=np.random.default_rng(seed),
            min_energy=min_energy,
            max_cages=max_cages,
            progress=status.update,
        )
    out.mkdir(parents=True, exist_ok=True)
    table = Table(title=f"{made.name}: cages by {gripper}, s = {samples:,}")
    for column in ("rank", "û", "x (mm)", "y (mm)", "θ (deg)", "field", "gripper", "reachable"):
        table.add_column(column)
    for rank, cage in enumerate(result.cages, 1):
        table.add_row(
            str(rank),
            _energy(cage.energy),
            f"{cage.pose[0] * 1000:.1f}",
            f"{cage.pose[1] * 1000:.1f}",
            f"{math.degrees(cage.pose[2]):.1f}",
            f"{cage.potential.name} {math.degrees(cage.potential.angle):.0f}°",
            cage.gripper,
            "-" if cage.reachable is None else str(cage.reachable),
        )
    console.print(table)
    seconds = {k: round(v, 2) for k, v in result.seconds.items()}
    console.print(f"time by stage (s): {seconds}; poses drawn: {result.drawn}")
    record = {
        "part": made.name,
        "frame": "poses are of the part's center of mass (its polygon's centroid) in the "
        "gripper frame; the centroid is 'offset' from the input polygon's origin",
        "offset": [float(v) for v in made.offset],
        "samples": samples,
        "seed": seed,
        "seconds": seconds,
        "drawn": result.drawn,
        "cages": [c.describe() for c in result.cages],
    }
    (out / "cages.json").write_text(json.dumps(record, indent=2))
    plot_cages(result, out / "cages.png")
    best = result.best()
    key = (best.gripper_index, result.potentials.index(best.potential)) if best else (0, 0)
    selected = [
        (c.birth_level, c.escape_level)
        for c in result.cages
        if (c.gripper_index, result.potentials.index(c.potential)) == key
    ]
    plot_persistence(
        result.diagrams[key], out / "persistence.png", threshold=min_energy, selected=selected
    )
    console.print(f"wrote {out}/cages.json, cages.png, persistence.png")


@cage_app.command("analyze")
@friendly_errors
def analyze_command(
    part: PartArgument,
    pose: Annotated[
        str,
        typer.Option(
            help="Pose x,y,theta (m, m, rad) of the part's center of mass (its polygon's "
            "centroid) in the gripper frame, as synthesize reports them."
        ),
    ],
    gripper: GripperOption = "parallel-jaw",
    size: Annotated[float, typer.Option(help="Jaw opening or finger spread, m.")] = 0.03,
    obstacles: Annotated[
        Path | None, typer.Option(help="JSON list of obstacle polygons (vertex lists, m) instead.")
    ] = None,
    potential: Annotated[
        str, typer.Option(help="gravity, or push:<direction in degrees>.")
    ] = "gravity",
    samples: Annotated[int, typer.Option(help="Pose samples in collision.")] = 200_000,
    seed: Annotated[int, typer.Option(help="Seed of the pose samples.")] = 0,
) -> None:
    """Certified lower bound on the escape energy of one part pose (EBCA-2D).

    Example: dexnet cage analyze square --gripper four-finger --size 0.02 --pose 0,0,0
    """
    import numpy as np

    from dexnet.caging import escape_analysis, gravity, make_obstacles, push

    made = _part(part)
    _say_frame(made)
    if obstacles is not None:
        scene = make_obstacles(json.loads(obstacles.read_text()), name=obstacles.stem)
    else:
        scene = _grippers(gripper, [size])[0]
    if potential == "gravity":
        field = gravity()
    elif potential.startswith("push:"):
        field = push(math.radians(float(potential[5:])))
    else:
        raise typer.BadParameter(f"potential must be gravity or push:<degrees>, got {potential!r}")
    values = [float(v) for v in pose.split(",")]
    with console.status("EBCA-2D"):
        result = escape_analysis(
            made, scene, values, field, samples=samples, rng=np.random.default_rng(seed)
        )
    seconds = {k: round(v, 2) for k, v in result.seconds.items()}
    console.print(
        f"{made.name} at {values} in {scene.name}: û = {_energy(result.energy)} ({result.located})"
    )
    console.print(f"time by stage (s): {seconds}")
