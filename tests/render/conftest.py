"""Fixtures for the render tests: backend availability.

A missing backend skips its tests with the reason, except the one named by
``DEXNET_TEST_GL_BACKEND`` (CI sets ``egl``): that one must work, so its absence fails the
run instead of hiding behind skips. The ``gl`` fixture is that backend, else ``opengl``
(EGL or OSMesa, whichever this machine has).
"""

from __future__ import annotations

import os

import pytest

from dexnet.render import BackendUnavailableError, get_backend

REQUIRED_GL = os.environ.get("DEXNET_TEST_GL_BACKEND", "")


def available(name: str) -> str:
    """``name`` if the backend can be created here; skip (or fail, if required) otherwise."""
    try:
        get_backend(name)
    except BackendUnavailableError as error:
        if name == REQUIRED_GL:
            pytest.fail(f"DEXNET_TEST_GL_BACKEND={name} but it is unavailable: {error}")
        pytest.skip(str(error))
    return name


@pytest.fixture(scope="session")
def gl() -> str:
    return available(REQUIRED_GL or "opengl")


@pytest.fixture(scope="session")
def raycast() -> str:
    return available("raycast")


@pytest.fixture(params=["opengl", "raycast"])
def backend(request) -> str:
    return available(REQUIRED_GL if request.param == "opengl" and REQUIRED_GL else request.param)
