"""HTTP grasp planning service: ``create_app(models)`` → FastAPI app; ``dexnet serve``.

>>> app = dexnet.serve.create_app({"gqcnn-2.0": model})
>>> uvicorn.run(app, host="127.0.0.1", port=8000)

FastAPI, uvicorn and python-multipart are imported only when an app is created or served.
"""

from __future__ import annotations

from dexnet.serve.app import ServeConfig, create_app
from dexnet.serve.payload import PayloadError

__all__ = ["PayloadError", "ServeConfig", "create_app", "run"]


def run(app, host: str = "127.0.0.1", port: int = 8000) -> None:
    """Serve ``app`` with uvicorn on ``host:port`` (loopback unless told otherwise).

    Blocks until the server is stopped (Ctrl-C).

    Parameters
    ----------
    app : fastapi.FastAPI
        The application, e.g. from :func:`create_app`.
    host : str
        Interface to listen on; ``"127.0.0.1"`` accepts local connections only,
        ``"0.0.0.0"`` every interface.
    port : int
        TCP port.

    Raises
    ------
    ConfigError
        If uvicorn is not installed.
    """
    try:
        import uvicorn
    except ImportError as error:  # pragma: no cover - depends on the environment
        from dexnet.errors import ConfigError

        raise ConfigError("dexnet serve needs uvicorn: pip install uvicorn") from error
    uvicorn.run(app, host=host, port=port, log_level="info")
