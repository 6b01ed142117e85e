"""Fixtures for the render tests: backend availability (skip when not installed)."""

from __future__ import annotations

import pytest

from dexnet.render import BackendUnavailableError, get_backend


@pytest.fixture(scope="session")
def gl() -> str:
    try:
        get_backend("opengl")
    except BackendUnavailableError as error:
        pytest.skip(str(error))
    return "opengl"


@pytest.fixture(scope="session")
def raycast() -> str:
    try:
        get_backend("raycast")
    except BackendUnavailableError as error:
        pytest.skip(str(error))
    return "raycast"


@pytest.fixture(params=["opengl", "raycast"])
def backend(request) -> str:
    try:
        get_backend(request.param)
    except BackendUnavailableError as error:
        pytest.skip(str(error))
    return request.param
