"""The HTTP service: health, page, plans, and 4xx (never 500) for malformed payloads."""

from __future__ import annotations

import io
import socket
from urllib.parse import urlparse

import cv2
import numpy as np
import pytest
from policy_helpers import GeometricTestModel

import dexnet.policy as P


def _files(payload, **override):
    files = {key: (key, value) for key, value in payload.items()}
    for key, value in override.items():
        if value is None:
            files.pop(key, None)
        else:
            files[key] = (key, value)
    return files


def _npy(array) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()


def test_health_lists_models_and_policies(client):
    health = client.get("/health").json()
    assert health["status"] == "ok" and health["default_policy"] == "cem"
    assert health["models"] == {"geometric-pj": "parallel_jaw", "geometric-suction": "suction"}
    assert {p["name"] for p in health["policies"]} >= {"cem", "igq", "composite"}


def test_page_and_script_are_served(client):
    page = client.get("/")
    assert page.status_code == 200 and "<canvas" in page.text and "app.js" in page.text
    script = client.get("/app.js")
    assert script.status_code == 200 and "javascript" in script.headers["content-type"]


@pytest.mark.parametrize(
    "policy", ["cem", "ranking", "fc", "igq", "planarity-centroid", "composite", "random"]
)
def test_plan_returns_the_documented_json(client, payload, scene, policy):
    response = client.post("/plan", files=_files(payload), data={"policy": policy, "top_k": "3"})
    assert response.status_code == 200, response.text
    plan = response.json()
    assert plan["image"] == {"width": 640, "height": 480}
    u, v = np.floor(np.array(plan["grasp"]["center_px"]) + 0.5).astype(int)
    assert scene.mask[v, u]
    assert np.array(plan["pose"]).shape == (4, 4) and 1 <= len(plan["top_k"]) <= 3
    assert "preview_png" not in plan


def test_numbers_instead_of_an_intr_file_and_16_bit_png(client, payload, scene):
    _, png = cv2.imencode(".png", (scene.depth * 1000).astype(np.uint16))
    data = {"fx": "525", "fy": "525", "cx": "319.5", "cy": "239.5", "policy": "igq", "preview": "1"}
    response = client.post(
        "/plan", files=_files(payload, depth=png.tobytes(), intrinsics=None), data=data
    )
    assert response.status_code == 200, response.text
    assert response.json()["preview_png"].startswith("data:image/png;base64,")


def test_the_model_can_be_chosen_by_name(client, payload):
    response = client.post(
        "/plan", files=_files(payload), data={"policy": "cem", "model": "geometric-suction"}
    )
    assert response.status_code == 200 and response.json()["gripper"] == "suction"


def test_confidence_threshold_declines(client, payload):
    response = client.post(
        "/plan", files=_files(payload), data={"policy": "ranking", "confidence_threshold": "0.9999"}
    )
    assert response.status_code == 200 and response.json()["declined"] is True


ZERO = _npy(np.zeros((480, 640), np.float32))


@pytest.mark.parametrize(
    ("override", "data", "status", "match"),
    [
        ({"depth": _npy(np.zeros((480, 640, 3), np.float32))}, {}, 400, "shape"),
        ({"depth": _npy(np.full((400, 640), 0.7, np.float32))}, {}, 400, "shape"),
        ({"depth": _npy(np.zeros((480, 640), np.complex64))}, {}, 400, "dtype"),
        ({"depth": _npy(np.full((480, 640), 7, np.int8))}, {}, 400, "depth_scale"),
        ({"depth": _npy(np.array(["a"] * 4))}, {}, 400, "dtype"),
        ({"depth": ZERO}, {}, 400, "no valid pixel"),
        ({"depth": b"not an image"}, {}, 400, "not a .npy or PNG"),
        ({"depth": None}, {}, 400, "missing the depth image"),
        ({"intrinsics": None}, {}, 400, "missing camera intrinsics"),
        ({"intrinsics": b"{not json"}, {}, 400, "not valid JSON"),
        ({"intrinsics": b'{"_fx": 525}'}, {}, 400, "missing key"),
        ({"segmask": _npy(np.zeros((10, 10), np.uint8))}, {}, 400, "differs"),
        ({"segmask": _npy(np.zeros((480, 640), np.uint8))}, {}, 400, "no pixel"),
        ({}, {"policy": "/etc/passwd"}, 400, "unknown policy"),
        ({}, {"policy": "../../models/evil"}, 400, "unknown policy"),
        ({}, {"model": "/work/shared/fixtures/x.pt"}, 400, "unknown model"),
        ({}, {"model": "geometric-pj/../../etc"}, 400, "unknown model"),
        ({}, {"top_k": "many"}, 400, "top_k"),
        ({}, {"top_k": "1000"}, 400, "top_k"),
        ({}, {"confidence_threshold": "nan"}, 400, "finite"),
        ({}, {"camera_pose": "[1, 2]"}, 400, "16"),
        ({}, {"colour": "red"}, 400, "unknown field"),
        ({}, {"depth_scale": "-1"}, 400, "depth_scale"),
    ],
)
def test_malformed_payloads_get_4xx_with_a_message(client, payload, override, data, status, match):
    response = client.post("/plan", files=_files(payload, **override), data=data)
    assert response.status_code == status, response.text
    assert match in response.json()["error"]


def test_no_candidates_is_422(client, payload):
    flat = _npy(np.full((480, 640), 0.7, np.float32))
    response = client.post(
        "/plan", files=_files(payload, depth=flat, segmask=None), data={"policy": "igq"}
    )
    assert response.status_code == 422 and "no grasp candidate" in response.json()["error"]


def test_not_multipart_and_wrong_methods(client):
    assert client.post("/plan", json={"depth": [1, 2]}).status_code == 400
    assert (
        client.post(
            "/plan",
            content=b"--x\r\nbroken",
            headers={"content-type": "multipart/form-data; boundary=x"},
        ).status_code
        == 400
    )
    assert client.get("/plan").status_code == 405
    assert client.get("/nope").status_code == 404


def test_request_names_are_never_opened_as_files(client, payload, monkeypatch):
    import builtins
    import pathlib

    opened = []
    real_open, real_read = builtins.open, pathlib.Path.read_bytes
    monkeypatch.setattr(
        builtins, "open", lambda f, *a, **k: (opened.append(f), real_open(f, *a, **k))[1]
    )
    monkeypatch.setattr(pathlib.Path, "read_bytes", lambda p: (opened.append(p), real_read(p))[1])
    for data in ({"policy": "/etc/hostname"}, {"model": "/etc/hostname"}):
        assert client.post("/plan", files=_files(payload), data=data).status_code == 400
    assert not [f for f in opened if "hostname" in str(f)]


def _raw_post(url: str, headers: str, body: bytes = b"") -> tuple[int, bytes]:
    parsed = urlparse(url)
    with socket.create_connection((parsed.hostname, parsed.port), timeout=10) as sock:
        sock.sendall(headers.encode() + b"\r\n" + body)
        data = b""
        while True:  # the server answers and closes ("connection: close")
            chunk = sock.recv(65536)
            if not chunk:
                break
            data += chunk
        status = int(data.split(b" ", 2)[1])
        return status, data


def test_a_200_mb_upload_is_refused_without_reading_it(live_server):
    head = (
        "POST /plan HTTP/1.1\r\nHost: x\r\nContent-Type: multipart/form-data; boundary=b\r\n"
        f"Content-Length: {200 * 2**20}\r\n"
    )
    status, data = _raw_post(live_server, head, b"--b\r\n")
    assert status == 413 and b"too large" in data


def test_a_200_mb_chunked_upload_is_cut_off(live_server):
    import httpx

    sent = 0

    def stream():
        nonlocal sent
        chunk = b"\0" * 2**20
        for _ in range(200):
            sent += len(chunk)
            yield chunk

    response = httpx.post(
        f"{live_server}/plan",
        content=stream(),
        timeout=30,
        headers={"content-type": "multipart/form-data; boundary=b"},
    )
    assert response.status_code == 413 and "too large" in response.json()["error"]


def test_the_service_binds_to_loopback_by_default():
    import inspect

    from dexnet.commands.plan import serve_command
    from dexnet.serve import run

    assert inspect.signature(run).parameters["host"].default == "127.0.0.1"
    host = inspect.signature(serve_command).parameters["host"].default
    assert getattr(host, "default", host) == "127.0.0.1"


def test_health_reports_what_the_service_enforces(client):
    import dexnet
    from dexnet.policy import describe_policies
    from dexnet.serve import ServeConfig

    health = client.get("/health").json()
    assert health["version"] == dexnet.__version__
    assert health["max_upload_bytes"] == ServeConfig().max_upload_bytes == 32 * 2**20
    assert [p["name"] for p in health["policies"]] == list(describe_policies())
    assert all(isinstance(p["available"], bool) for p in health["policies"])


#: (policy, gripper field) pairs whose /plan answer is compared with the policy run in-process.
PLANS = [
    ("cem", None),
    ("cem", "suction"),
    ("ranking", None),
    ("igq", None),
    ("planarity-centroid", None),
    ("random", "suction"),
]


def _plan(client, payload, policy, gripper, **data):
    form = {"policy": policy, "top_k": "3", **data}
    if gripper is not None:
        form["gripper"] = gripper
    response = client.post("/plan", files=_files(payload), data=form)
    assert response.status_code == 200, response.text
    return response.json()


def _without_timing(plan: dict) -> dict:
    return {k: v for k, v in plan.items() if k not in ("timing", "image")}


@pytest.mark.parametrize(("policy", "gripper"), PLANS)
def test_plan_is_the_policys_own_plan_of_the_same_image(client, payload, scene, policy, gripper):
    """The service plans exactly what ``dexnet.policy.load(...).plan`` does on the image."""
    served = _plan(client, payload, policy, gripper)
    model = GeometricTestModel(gripper or "parallel_jaw")
    options = {"top_k": 3} | ({"kind": gripper} if gripper else {})
    local = P.load(policy, model if P.requires_model(policy) else None, **options)
    action = local.plan(scene.observation())
    assert _without_timing(served) == _without_timing(action.to_dict())
    assert set(served["timing"]) == set(action.timing)


def test_the_seed_field_reaches_the_policy(client, payload):
    plans = [_plan(client, payload, "random", None, seed=str(seed))["grasp"] for seed in (0, 0, 1)]
    assert plans[0] == plans[1] != plans[2]


@pytest.mark.parametrize(("policy", "gripper"), PLANS)
def test_plan_fields_have_the_documented_types_frames_and_units(
    client, payload, scene, policy, gripper
):
    """dexnet.policy.action: pose is T_camera_grasp in meters, center_px its projection."""
    plan = _plan(client, payload, policy, gripper)
    intr = scene.camera.intrinsics
    assert isinstance(plan["declined"], bool) and isinstance(plan["gripper"], str)
    assert plan["policy"] == P.canonical_name(policy)
    assert plan["q"] is None if policy == "random" else 0.0 <= plan["q"] <= 1.0
    stages = plan["timing"]
    assert all(isinstance(t, float) and t >= 0 for t in stages.values())
    assert stages["total"] >= max(t for k, t in stages.items() if k != "total")
    for entry in [plan, *plan["top_k"]]:
        grasp, pose = entry["grasp"], np.array(entry["pose"])
        R, t = pose[:3, :3], pose[:3, 3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-9)
        assert np.linalg.det(R) == pytest.approx(1.0) and pose[3].tolist() == [0, 0, 0, 1]
        # the grasp center is at camera depth z = "depth" and projects onto center_px
        assert t[2] == pytest.approx(grasp["depth"], abs=1e-9)
        u, v = intr.fx * t[0] / t[2] + intr.cx, intr.fy * t[1] / t[2] + intr.cy
        np.testing.assert_allclose([u, v], grasp["center_px"], atol=1e-6)
        # meters: at or below the box top seen at that pixel (0.66 m), above the table (0.7 m)
        pixel = np.floor(np.array(grasp["center_px"]) + 0.5).astype(int)
        surface = float(scene.depth[pixel[1], pixel[0]])
        assert surface == pytest.approx(0.66, abs=1e-3)
        assert surface - 1e-3 <= grasp["depth"] < 0.7
        if grasp["type"] == "parallel_jaw":
            angle = grasp["angle"]  # x = grasp axis in the image plane, z = optical axis
            np.testing.assert_allclose(R[:, 0], [np.cos(angle), np.sin(angle), 0], atol=1e-9)
            np.testing.assert_allclose(R[:, 2], [0, 0, 1], atol=1e-9)
            # pixels and meters of the opening agree at the grasp depth; it spans the 3 cm box
            width = grasp["width_m"] * intr.fx / grasp["depth"]
            assert grasp["width"] == pytest.approx(width, rel=1e-6)
            assert 0.03 < grasp["width_m"] <= 0.05 + 1e-12
        else:
            approach = np.array(grasp["approach"])
            np.testing.assert_allclose(approach, R[:, 2], atol=1e-12)
            assert np.linalg.norm(approach) == pytest.approx(1.0) and approach[2] > 0
            assert grasp["approach_angle"] == pytest.approx(np.arccos(approach[2]), abs=1e-6)
    assert plan["top_k"][0]["grasp"] == plan["grasp"] and plan["top_k"][0]["q"] == plan["q"]
    qs = [entry["q"] for entry in plan["top_k"]]
    assert policy == "random" or qs == sorted(qs, reverse=True)


def test_serve_command_binds_loopback_and_refuses_bad_defaults(monkeypatch):
    import typer
    from typer.testing import CliRunner

    import dexnet.serve
    from dexnet.commands.plan import serve_command

    calls = []
    monkeypatch.setattr(dexnet.serve, "run", lambda app, host, port: calls.append((host, port)))
    app = typer.Typer()

    @app.callback()
    def main() -> None:
        """Test root."""

    app.command("serve")(serve_command)
    result = CliRunner().invoke(app, ["serve", "--port", "8123"])
    assert result.exit_code == 0, result.output
    assert calls == [("127.0.0.1", 8123)]
    result = CliRunner().invoke(app, ["serve", "--default-policy", "/etc/passwd"])
    assert result.exit_code == 1 and "unknown policy" in result.output
