"""Fixtures for the policy tests: rendered scenes (session-scoped, raycast backend)."""

from __future__ import annotations

import numpy as np
import pytest
from policy_helpers import GeometricTestModel, render_scene


@pytest.fixture(scope="session")
def box_scene():
    return render_scene("box")


@pytest.fixture(scope="session")
def tilted_box_scene():
    return render_scene("box", polar=0.1 * np.pi)


@pytest.fixture(scope="session")
def cylinder_scene():
    return render_scene("cylinder")


@pytest.fixture(scope="session")
def clutter_scene():
    return render_scene("two-boxes")


@pytest.fixture
def pj_model():
    return GeometricTestModel("parallel_jaw")


@pytest.fixture
def suction_model():
    return GeometricTestModel("suction")
