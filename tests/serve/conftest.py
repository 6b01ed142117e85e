"""Fixtures for the service tests: payloads from a rendered scene, apps, a live server."""

from __future__ import annotations

import io
import socket
import sys
import threading
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "policy"))

from policy_helpers import GeometricTestModel, render_scene

pytest.importorskip("fastapi")
pytest.importorskip("httpx")


@pytest.fixture(scope="session")
def scene():
    return render_scene("box")


@pytest.fixture(scope="session")
def payload(scene) -> dict[str, bytes]:
    """The files of a valid request: depth .npy, intrinsics JSON, mask PNG."""
    buffer = io.BytesIO()
    np.save(buffer, scene.depth)
    ok, mask = cv2.imencode(".png", scene.mask.astype(np.uint8) * 255)
    assert ok
    return {
        "depth": buffer.getvalue(),
        "intrinsics": scene.camera.intrinsics.to_json().encode(),
        "segmask": mask.tobytes(),
    }


@pytest.fixture(scope="session")
def app():
    from dexnet.serve import create_app

    return create_app(
        {"geometric-pj": GeometricTestModel(), "geometric-suction": GeometricTestModel("suction")}
    )


@pytest.fixture
def client(app):
    import warnings

    with warnings.catch_warnings():  # starlette asks for httpx2; httpx works the same here
        warnings.simplefilter("ignore")
        from fastapi.testclient import TestClient

    with TestClient(app) as test_client:
        yield test_client


@pytest.fixture(scope="session")
def live_server(app):
    """The app served by uvicorn on 127.0.0.1 (a free port) in a background thread."""
    import uvicorn

    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", limit_concurrency=200))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    deadline = time.time() + 10
    while not server.started and time.time() < deadline:
        time.sleep(0.02)
    assert server.started, "uvicorn did not start"
    yield f"http://127.0.0.1:{port}"
    server.should_exit = True
    thread.join(timeout=10)
    sock.close()
