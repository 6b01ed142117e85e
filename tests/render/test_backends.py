"""Backend selection: auto order and its log line, one OpenGL platform a process, EGL = OSMesa.

Selection and platform binding are per process, so most checks run in a fresh interpreter.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import threading

import numpy as np
import pytest
import trimesh

from dexnet.errors import BackendUnavailableError, RenderError
from dexnet.render import Scene, place_on_table, render, sample_cameras
from dexnet.render.backends import AUTO_ORDER, backend_names, get_backend, resolve_backend

_SCENE = """
import numpy as np, trimesh
from dexnet.render import Scene, place_on_table, render, sample_cameras
from dexnet.render.config import CameraSamplingConfig
box = trimesh.creation.box((0.06, 0.04, 0.05))
T = np.eye(4); T[2, 3] = 0.025
scene = Scene((place_on_table(box, T, 0.01, -0.02, 0.4),))
cameras = sample_cameras(np.random.default_rng(3), 2)
"""


def run_python(code: str, **env: str) -> subprocess.CompletedProcess:
    """Run ``code`` in a new interpreter with ``env`` added; stdout and stderr captured.

    ``PYOPENGL_PLATFORM`` is not inherited (this process set it when it chose a platform).
    """
    inherited = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True, text=True, timeout=300, env={**inherited, **env},
    )  # fmt: skip


def last_json(process: subprocess.CompletedProcess) -> dict:
    assert process.returncode == 0, process.stderr[-2000:]
    return json.loads(process.stdout.strip().splitlines()[-1])


def test_auto_is_listed_and_tries_egl_then_osmesa_then_raycast():
    assert backend_names()[0] == "auto"
    assert AUTO_ORDER == ("egl", "osmesa", "raycast")


def test_auto_takes_the_first_backend_that_works_and_logs_why(gl):
    chosen = resolve_backend("auto")
    assert chosen in ("egl", "osmesa")  # an OpenGL platform works here (the gl fixture)
    process = run_python(
        """
        import json, logging
        logging.basicConfig(level=logging.INFO, format="%(name)s|%(message)s")
        from dexnet.render.backends import resolve_backend
        print(json.dumps({"auto": resolve_backend("auto")}))
        """
    )
    assert last_json(process)["auto"] == chosen
    lines = [line for line in process.stderr.splitlines() if line.startswith("dexnet.render|")]
    assert len(lines) == 1, process.stderr
    assert lines[0].startswith(f"dexnet.render|render backend: {chosen} (OpenGL on ")
    assert ("egl skipped" in lines[0]) == (chosen != "egl")


def test_auto_falls_back_past_a_broken_egl_with_the_reason():
    process = run_python(
        """
        import json, logging
        logging.basicConfig(level=logging.INFO, format="%(name)s|%(message)s")
        from dexnet.errors import BackendUnavailableError
        from dexnet.render.backends import gl_context, resolve_backend
        def missing():
            raise BackendUnavailableError("EGL is not installed (test)")
        gl_context._egl_library = missing
        print(json.dumps({"auto": resolve_backend("auto")}))
        """
    )
    chosen = last_json(process)["auto"]
    assert chosen in ("osmesa", "raycast")
    log = [line for line in process.stderr.splitlines() if line.startswith("dexnet.render|")]
    assert log == [log[0]] and "egl skipped: EGL is not installed (test)" in log[0]
    if chosen == "raycast":
        assert "osmesa skipped" in log[0]


def test_the_other_opengl_platform_is_refused_in_a_bound_process(gl):
    platform = get_backend(gl)._platform
    other = {"egl": "osmesa", "osmesa": "egl"}[platform]
    with pytest.raises(BackendUnavailableError, match="one platform per process"):
        get_backend(other)
    with pytest.raises(BackendUnavailableError, match="one platform per process"):
        get_backend(other)  # the same answer again, not a retry


def test_pyopengl_platform_variable_naming_another_platform_is_refused():
    process = run_python(
        """
        import json
        from dexnet.errors import BackendUnavailableError
        from dexnet.render.backends import get_backend
        try:
            get_backend("egl")
            print(json.dumps({"error": None}))
        except BackendUnavailableError as error:
            print(json.dumps({"error": str(error)}))
        """,
        PYOPENGL_PLATFORM="glx",
    )
    assert "PYOPENGL_PLATFORM is 'glx'" in last_json(process)["error"]


def _render_in_subprocess(backend: str) -> dict:
    process = run_python(
        _SCENE
        + f"""
import json
from dexnet.errors import BackendUnavailableError
try:
    depth, labels = render(scene, cameras[1], backend={backend!r})
except BackendUnavailableError as error:
    print(json.dumps({{"error": str(error)}}))
else:
    print(json.dumps({{"depth": depth.tobytes().hex(), "labels": labels.tobytes().hex()}}))
"""
    )
    return last_json(process)


def test_egl_and_osmesa_render_the_same_bytes():
    egl, osmesa = _render_in_subprocess("egl"), _render_in_subprocess("osmesa")
    if "error" in egl or "error" in osmesa:
        pytest.skip(f"needs both platforms: {egl.get('error') or osmesa.get('error')}")
    assert egl["labels"] == osmesa["labels"]
    assert egl["depth"] == osmesa["depth"]


def _box_scene():
    box = trimesh.creation.box((0.06, 0.04, 0.05))
    T = np.eye(4)
    T[2, 3] = 0.025
    return Scene((place_on_table(box, T, 0.01, -0.02, 0.4),))


def test_each_thread_renders_with_its_own_context_and_the_same_result(gl):
    scene, cameras = _box_scene(), sample_cameras(np.random.default_rng(3), 2)
    expected = [render(scene, camera, backend=gl) for camera in cameras]
    results: dict[int, list] = {}

    def work(index: int) -> None:
        results[index] = [render(scene, camera, backend=gl) for camera in cameras]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    again = [render(scene, camera, backend=gl) for camera in cameras]  # main thread still works
    for result in [*results.values(), again]:
        for (depth, labels), (depth0, labels0) in zip(result, expected, strict=True):
            np.testing.assert_array_equal(depth, depth0)
            np.testing.assert_array_equal(labels, labels0)
    assert (expected[0][1] > 0).any() and len(results) == 2


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_forked_child_gets_a_clear_error_not_a_hang(gl):
    scene, camera = _box_scene(), sample_cameras(np.random.default_rng(3), 1)[0]
    render(scene, camera, backend=gl)
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        try:
            render(scene, camera, backend=gl)
            message = b"rendered"
        except RenderError as error:
            message = str(error).encode()
        os.write(write, message)
        os._exit(0)
    os.close(write)
    message = os.read(read, 4096).decode()
    os.waitpid(pid, 0)
    assert "do not survive a fork" in message and "'spawn'" in message


def test_two_opengl_backends_in_one_thread_each_render_with_their_own_context(gl):
    scene, camera = _box_scene(), sample_cameras(np.random.default_rng(5), 1)[0]
    items = scene.render_items()
    kind = type(get_backend(gl))
    first = kind()
    expected = first.render(items, camera)  # buffers made in first's context
    second = kind()  # creating a context makes it current on this thread
    for backend in (first, second, first):
        depth, labels = backend.render(items, camera)
        np.testing.assert_array_equal(depth, expected[0])
        np.testing.assert_array_equal(labels, expected[1])
    assert (expected[1] > 0).any()


def test_a_registered_backend_can_be_removed_again():
    from dexnet.errors import UnknownNameError
    from dexnet.render.backends import register_backend, unregister_backend

    register_backend("raycast-copy", "dexnet.render.backends.raycast:RaycastBackend")
    assert "raycast-copy" in backend_names()
    get_backend("raycast-copy")
    unregister_backend("raycast-copy")
    assert "raycast-copy" not in backend_names()
    with pytest.raises(UnknownNameError, match="raycast-copy"):
        get_backend("raycast-copy")
    with pytest.raises(ValueError, match="reserved"):
        register_backend("auto", "dexnet.render.backends.raycast:RaycastBackend")
