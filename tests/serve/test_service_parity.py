"""Service parity with the CLI: role models, the gripper field, limits, the schema."""

from __future__ import annotations

import io
from types import SimpleNamespace

import numpy as np
import pytest


def _files(payload, **override):
    files = {key: (key, value) for key, value in payload.items()}
    files.update({key: (key, value) for key, value in override.items()})
    return files


def _model(gripper: str):
    return SimpleNamespace(config=SimpleNamespace(gripper=gripper), predict_image=lambda *a: None)


def test_models_serve_their_roles():
    from dexnet.serve.app import ServeConfig, _Planner

    jaw, cup, dense = _model("parallel_jaw"), _model("suction"), _model("parallel_jaw")
    planner = _Planner({"parallel_jaw": jaw, "suction": cup, "dense": dense}, ServeConfig())
    assert planner._model_for("fully-convolutional", None) is dense
    assert planner._model_for("cem", None) is jaw
    assert planner._model_for("cem", None, "suction") is cup
    assert planner._model_for("composite", None) == {"parallel_jaw": jaw, "suction": cup}
    only_cup = _Planner({"cup": cup}, ServeConfig())
    assert only_cup._model_for("ranking", None) is cup  # no jaw model: what is loaded
    with pytest.raises(Exception, match="no parallel_jaw model loaded"):
        only_cup._model_for("ranking", None, "parallel_jaw")


def test_health_lists_each_policys_grippers(client):
    policies = {p["name"]: p for p in client.get("/health").json()["policies"]}
    assert policies["planarity-centroid"]["grippers"] == ["suction"]
    assert policies["cem"]["grippers"] == ["parallel_jaw", "suction"]


def test_gripper_field_picks_the_suction_model(client, payload):
    response = client.post(
        "/plan", files=_files(payload), data={"policy": "cem", "gripper": "suction"}
    )
    assert response.status_code == 200, response.text
    assert response.json()["grasp"]["type"] == "suction"
    response = client.post(
        "/plan", files=_files(payload), data={"policy": "igq", "gripper": "suction"}
    )
    assert response.status_code == 400 and "plans for parallel_jaw" in response.json()["error"]
    response = client.post("/plan", files=_files(payload), data={"gripper": "vacuum"})
    assert response.status_code == 400 and "parallel_jaw or suction" in response.json()["error"]


def test_openapi_documents_the_plan_form_and_docs_are_off(client):
    schema = client.get("/openapi.json").json()
    body = schema["paths"]["/plan"]["post"]["requestBody"]["content"]["multipart/form-data"]
    fields = body["schema"]["properties"]
    assert fields["depth"]["format"] == "binary" and "gripper" in fields and "policy" in fields
    assert body["schema"]["required"] == ["depth"]
    assert client.get("/docs").status_code == 404  # no CDN-loaded page offline


def test_pixel_limit(payload):
    import warnings

    from dexnet.serve import ServeConfig, create_app

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from fastapi.testclient import TestClient

    app = create_app({}, ServeConfig(max_pixels=640 * 480 - 1))
    with TestClient(app) as client:
        response = client.post("/plan", files=_files(payload), data={"policy": "igq"})
    assert (
        response.status_code == 400 and "exceeds this service's limit" in response.json()["error"]
    )
    big = io.BytesIO()
    np.save(big, np.full((480, 640), 0.7, np.float32))
    app = create_app({}, ServeConfig(max_pixels=640 * 480))
    with TestClient(app) as client:
        response = client.post(
            "/plan", files=_files(payload, depth=big.getvalue()), data={"policy": "igq"}
        )
    assert "exceeds" not in response.text


def test_serve_without_models_loads_the_shipped_roles(monkeypatch):
    import typer
    from typer.testing import CliRunner

    import dexnet.serve
    from dexnet.commands.plan import serve_command
    from dexnet.shipped_models import default_model_path

    if any(default_model_path(r) is None for r in ("parallel_jaw", "suction", "dense")):
        pytest.skip("shipped models not installed")
    apps = []
    monkeypatch.setattr(dexnet.serve, "run", lambda app, host, port: apps.append(app))
    app = typer.Typer()

    @app.callback()
    def main() -> None:
        """Test root."""

    app.command("serve")(serve_command)
    result = CliRunner().invoke(app, ["serve"])
    assert result.exit_code == 0, result.output
    planner = apps[0].app.state.planner
    assert planner.grippers == {
        "parallel_jaw": "parallel_jaw",
        "suction": "suction",
        "dense": "parallel_jaw",
    }
