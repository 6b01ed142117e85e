"""The ``dexnet`` console script: ``dexnet --version`` answers before typer and rich load.

Building the typer application costs ~0.3 s of imports (typer, click, rich); printing the
version needs none of it. Everything else goes to :data:`dexnet.cli.app`.
"""

from __future__ import annotations

import sys

__all__ = ["main"]


def main() -> None:
    """Run the command line (``dexnet ...``)."""
    if sys.argv[1:] == ["--version"]:
        import dexnet

        sys.stdout.write(f"dexnet {dexnet.__version__}\n")
        return
    from dexnet.cli import app

    app()
