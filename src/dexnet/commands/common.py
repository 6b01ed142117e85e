"""Shared pieces of the command-line interface: consoles, options, error printing."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from dexnet.config import DexnetConfig, load_config, update_config
from dexnet.errors import DexnetError

console = Console()
err_console = Console(stderr=True)

ConfigOption = Annotated[
    Path | None, typer.Option("--config", "-c", help="YAML config (see `dexnet config show`).")
]
ScaleOption = Annotated[
    float | None,
    typer.Option(help="Factor converting the mesh file's units to meters, e.g. 0.001 for mm."),
]


def friendly_errors(func):
    """Print dexnet errors as one line on stderr and exit 1, without a traceback."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except DexnetError as exc:
            err_console.print(f"[bold red]error:[/] {exc}", highlight=False)
            raise typer.Exit(1) from None

    return wrapper


def config_from(path: Path | None, scale: float | None = None) -> DexnetConfig:
    """The config file at ``path`` (defaults if None), with an optional units scale."""
    config = load_config(path)
    return update_config(config, {"objects.scale": scale}) if scale is not None else config
