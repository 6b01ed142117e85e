"""Shared pieces of the command-line interface: consoles, options, error printing."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console

from dexnet.errors import DexnetError

if TYPE_CHECKING:
    from dexnet.config import DexnetConfig

# soft_wrap: a message or result line is never broken at the console width (80 columns when
# the output is not a terminal, so a long path or "width = 37.8 px" would be cut mid-value);
# a terminal wraps long lines itself. Tables and progress bars still fit the width.
console = Console(soft_wrap=True)
err_console = Console(stderr=True, soft_wrap=True)

ConfigOption = Annotated[
    Path | None, typer.Option("--config", "-c", help="YAML config (see `dexnet config show`).")
]
ScaleOption = Annotated[
    float | None,
    typer.Option(help="Factor converting the mesh file's units to meters, e.g. 0.001 for mm."),
]


def configure_logging() -> None:
    """Show dexnet's warnings, and the render backend choice, on stderr (once per process).

    Library modules only log; the CLI decides what a user sees: warnings of every ``dexnet``
    logger, plus the one INFO line of :mod:`dexnet.render.backends` that says which renderer
    ``auto`` took and why the others were skipped.
    """
    import logging

    root = logging.getLogger("dexnet")
    if any(getattr(h, "_dexnet_cli", False) for h in root.handlers):
        return
    handler = logging.StreamHandler()  # stderr, so results on stdout stay clean
    handler.setFormatter(logging.Formatter("%(message)s"))
    handler._dexnet_cli = True
    root.addHandler(handler)
    root.setLevel(logging.WARNING)
    logging.getLogger("dexnet.render").setLevel(logging.INFO)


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
    """The object, pose and quality settings at ``path`` (defaults if None), scale applied.

    Parameters
    ----------
    path : path or None
        Holds :class:`~dexnet.config.DexnetConfig`'s sections at the top level, or is a
        combined file (``dexnet config show``), whose ``generation`` section they come from.
    scale : float, optional
        Factor from the mesh files' units to meters (``objects.scale``), e.g. 0.001 for mm.
    """
    from dexnet.config import SECTIONS, DexnetConfig, _read_yaml, load_config, update_config

    data = _read_yaml(Path(path)) if path is not None else {}
    if data and set(data) <= set(SECTIONS):  # a combined file: generation's settings
        from dexnet.data.config import GenerationConfig

        generation = load_config(path, GenerationConfig, section="generation")
        fields = generation.model_dump(include=set(DexnetConfig.model_fields))
        config = DexnetConfig.model_validate(fields)
    else:  # defaults, or a file of DexnetConfig's own sections
        config = load_config(path)
    return update_config(config, {"objects.scale": scale}) if scale is not None else config


def settings_from(
    ctx: typer.Context,
    path: Path | None,
    model: type,
    section: str,
    flags: dict[str, tuple[str, object]],
):
    """A command's settings: its flags, under the file's ``section``, under flags given.

    Lowest first: the model's defaults, each flag's value (its default unless given), the
    keys the file's section holds (``--config``), and the flags given on the command line.

    Parameters
    ----------
    ctx : typer.Context
        The command's context (which parameters came from the command line).
    path : path or None
        ``--config`` file (combined or the section alone).
    model : pydantic model class
    section : str
        The section of :data:`dexnet.config.SECTIONS` the command reads.
    flags : dict
        Model field (dotted for a nested one, ``"policy.top_k"``) -> (the command's parameter
        name, its value in the model's JSON form).

    Raises
    ------
    ConfigError
        An unknown key or invalid value in the file or the flags (named).
    """
    from dexnet.config import _validate, section_data

    def on_command_line(parameter: str) -> bool:  # by name: typer may vendor its own click
        source = ctx.get_parameter_source(parameter)
        return getattr(source, "name", None) == "COMMANDLINE"

    values = _nested({field: value for field, (_, value) in flags.items()})
    given = _nested(
        {field: value for field, (parameter, value) in flags.items() if on_command_line(parameter)}
    )
    defaults = model().model_dump(mode="json")  # nested sections keep their own defaults
    data = _merged(_merged(_merged(defaults, values), section_data(path, section)), given)
    return _validate(model, data, str(path) if path else f"{section} settings")


def _merged(low: dict, high: dict) -> dict:
    """``low`` updated by ``high``, nested mappings merged key by key."""
    out = dict(low)
    for key, value in high.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merged(out[key], value)
        else:
            out[key] = value
    return out


def _nested(flat: dict) -> dict:
    """``{"a.b": 1, "c": 2}`` -> ``{"a": {"b": 1}, "c": 2}``."""
    out: dict = {}
    for dotted, value in flat.items():
        node = out
        *parents, leaf = dotted.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return out
