"""The grasp planning HTTP service (FastAPI): ``POST /plan``, ``GET /health``, ``GET /``.

Models are loaded once, when the app is created, from paths the operator gives; requests
name policies and models only by registry or model name, and nothing in a request is
opened as a file. Planning runs in a worker thread per request; policies are built per
request from the shared, read-only models (whose calls are serialized by
:class:`~dexnet.policy.GQCNNQuality`'s per-model lock), so concurrent requests are safe.

Answers: 200 with the plan JSON (:meth:`dexnet.policy.GraspAction.to_dict`, plus
``image`` and optionally ``preview_png``); 400 for malformed input, 413 for bodies over
the upload limit, 422 when the image is valid but holds no grasp candidate; every error
is ``{"error": message}``.
"""

# no `from __future__ import annotations`: FastAPI reads the route annotations at runtime

import base64
import logging
import threading
from collections.abc import Mapping
from importlib import resources
from typing import Any

from pydantic import Field

from dexnet.config import DexnetModel
from dexnet.errors import DexnetError

__all__ = ["ServeConfig", "create_app"]

log = logging.getLogger("dexnet.serve")


class ServeConfig(DexnetModel):
    """Service limits and defaults."""

    max_upload_bytes: int = Field(
        32 * 2**20,
        gt=0,
        description="Largest request body, bytes (a 640×480 float32 .npy "
        "is 1.2 MB; 32 MiB fits 4K float images).",
    )
    default_policy: str | None = Field(
        None,
        description="Policy when a request names none (None: 'cem' if a model is "
        "loaded, else 'igq').",
    )
    max_top_k: int = Field(20, ge=1, le=100, description="Largest top_k a request may ask.")
    max_pixels: int = Field(
        4_000_000,
        gt=0,
        description="Largest depth image, pixels (a PhoXi M's 2064x1544 is 3.2 M; planning "
        "time grows with the image: a 4000x4000 image took 21 s).",
    )


def _error(status: int, message: str):
    from fastapi.responses import JSONResponse

    return JSONResponse({"error": message}, status_code=status)


def _static(name: str) -> str:
    return resources.files("dexnet.serve").joinpath("static", name).read_text(encoding="utf-8")


class _Planner:
    """Holds the loaded models; plans one request (runs in a worker thread)."""

    def __init__(self, models: Mapping[str, Any], config: ServeConfig) -> None:
        from dexnet.policy import canonical_name

        self.models = dict(models)
        self.config = config
        default = config.default_policy or ("cem" if self.models else "igq")
        self.default_policy = canonical_name(default)
        self.grippers = {name: str(m.config.gripper) for name, m in self.models.items()}
        self._lock = threading.Lock()

    def policies(self) -> list[dict[str, Any]]:
        from dexnet.policy import describe_policies, policy_grippers, requires_model

        return [
            {
                "name": name,
                "description": text,
                "grippers": list(policy_grippers(name)),
                "needs_model": requires_model(name),
                "available": bool(self.models) or not requires_model(name),
            }
            for name, text in describe_policies().items()
        ]

    def _model_for(self, policy: str, name: str | None, kind: str | None = None):
        """The loaded model(s) a request's policy uses.

        Models loaded under a role name (``parallel_jaw``, ``suction``, ``dense``, as
        ``dexnet serve`` does with no ``--model``) serve their role; otherwise by gripper:
        the fully-convolutional policy takes a model named ``dense`` (else the first with a
        dense forward), ranking and CEM the first model for ``kind`` (default: parallel jaw if
        one is loaded), composite one model per gripper.
        """
        from dexnet.errors import UnknownNameError
        from dexnet.policy import requires_model

        if name is not None:
            if name not in self.models:
                known = ", ".join(self.models) or "none"
                raise UnknownNameError(
                    f"unknown model {name!r}; models loaded by this service: {known}"
                )
            return self.models[name] if policy != "composite" else {name: self.models[name]}
        per_grasp = {n: m for n, m in self.models.items() if n != "dense"} or self.models
        if policy == "composite":
            chosen: dict[str, Any] = {}
            for n, m in per_grasp.items():
                chosen.setdefault(self.grippers[n], (n, m))
            return {n: m for n, m in chosen.values()} or None
        if not requires_model(policy):
            return None
        if not self.models:
            from dexnet.policy import describe_policies

            free = [p for p in describe_policies() if not requires_model(p)]
            raise UnknownNameError(
                f"policy {policy!r} needs a model and this service has none loaded (start "
                f"it with --model PATH); policies without a model: {', '.join(free)}"
            )
        if policy == "fully-convolutional":
            if "dense" in self.models:
                return self.models["dense"]
            dense = [m for m in self.models.values() if hasattr(m, "predict_image")]
            return dense[0] if dense else next(iter(self.models.values()))
        for n, m in per_grasp.items():
            if self.grippers[n] == (kind or "parallel_jaw"):
                return m
        if kind is None:  # no parallel-jaw model: the policy plans for what is loaded
            return next(iter(per_grasp.values()))
        raise UnknownNameError(
            f"no {kind} model loaded for policy {policy!r}; loaded: "
            + ", ".join(f"{n} ({g})" for n, g in self.grippers.items())
        )

    def plan(self, request) -> dict[str, Any]:
        import dexnet.policy as P
        from dexnet.render.image_files import intrinsics_from_values

        policy_name = P.canonical_name(request.policy or self.default_policy)
        intrinsics = request.intrinsics
        if isinstance(intrinsics, dict):
            shape = request.depth.shape
            intrinsics = intrinsics_from_values(**intrinsics, width=shape[1], height=shape[0])
        observation = P.Observation.create(
            request.depth,
            intrinsics,
            request.segmask,
            request.camera_pose,
            depth_scale=request.depth_scale,
        )
        model = self._model_for(policy_name, request.model, request.options.get("kind"))
        policy = P.load(policy_name, model, **request.options)
        action = policy.plan(observation)
        out = action.to_dict()
        out["image"] = {"width": observation.shape[1], "height": observation.shape[0]}
        if request.preview:
            from dexnet.viz.plans import depth_preview_png

            png = depth_preview_png(observation.depth, observation.segmask)
            out["preview_png"] = "data:image/png;base64," + base64.b64encode(png).decode()
        return out


def _plan_request_schema(fields) -> dict:
    """OpenAPI ``requestBody`` of ``POST /plan``: the multipart form of :mod:`.payload`."""
    files = {"depth", "segmask", "intrinsics"}
    properties = {
        name: ({"type": "string", "format": "binary"} if name in files else {"type": "string"})
        for name in fields
    }
    return {
        "required": True,
        "content": {
            "multipart/form-data": {
                "schema": {"type": "object", "properties": properties, "required": ["depth"]}
            }
        },
    }


def create_app(models: Mapping[str, Any] | None = None, config: ServeConfig | None = None):
    """Build the FastAPI application.

    Parameters
    ----------
    models : mapping of str to model, optional
        Already loaded grasp quality models by the name requests use.
    config : ServeConfig, optional

    Returns
    -------
    ASGI application (FastAPI wrapped in the upload size limit).
    """
    from fastapi import FastAPI, Request
    from fastapi.exceptions import RequestValidationError
    from fastapi.responses import HTMLResponse, JSONResponse, Response
    from starlette.concurrency import run_in_threadpool
    from starlette.datastructures import UploadFile
    from starlette.exceptions import HTTPException

    import dexnet
    from dexnet.policy import NoGraspFoundError
    from dexnet.serve.limits import BodySizeLimit
    from dexnet.serve.payload import FIELDS, PayloadError, parse_form

    config = config or ServeConfig()
    planner = _Planner(models or {}, config)
    # No /docs page: FastAPI's Swagger UI loads its scripts from a CDN, which an offline
    # robot cell cannot reach. The schema is at /openapi.json (the /plan form included).
    app = FastAPI(
        title="dexnet grasp planning", version=dexnet.__version__, docs_url=None, redoc_url=None
    )
    app.state.planner = planner

    @app.exception_handler(HTTPException)
    async def http_error(_, exc: HTTPException):
        return _error(exc.status_code, str(exc.detail))

    @app.exception_handler(RequestValidationError)
    async def validation_error(_, exc: RequestValidationError):
        return _error(400, f"invalid request: {exc.errors()}")

    @app.exception_handler(Exception)
    async def unexpected(_, exc: Exception):  # pragma: no cover - a bug, logged
        log.exception("unexpected error while planning")
        return _error(500, f"internal error ({type(exc).__name__}); see the service log")

    @app.get("/", response_class=HTMLResponse)
    async def index() -> HTMLResponse:
        return HTMLResponse(_static("index.html"))

    @app.get("/app.js")
    async def script() -> Response:
        return Response(_static("app.js"), media_type="text/javascript")

    @app.get("/health")
    async def health() -> JSONResponse:
        return JSONResponse(
            {
                "status": "ok",
                "version": dexnet.__version__,
                "models": planner.grippers,
                "default_policy": planner.default_policy,
                "policies": planner.policies(),
                "max_upload_bytes": config.max_upload_bytes,
            }
        )

    @app.post("/plan", openapi_extra={"requestBody": _plan_request_schema(FIELDS)})
    async def plan(request: Request) -> JSONResponse:
        content_type = request.headers.get("content-type", "")
        if not content_type.startswith("multipart/form-data"):
            return _error(
                400,
                "send multipart/form-data with a 'depth' file (and "
                f"'intrinsics'); fields: {', '.join(FIELDS)}",
            )
        try:
            form = await request.form(
                max_files=4, max_fields=len(FIELDS) + 4, max_part_size=64 * 1024
            )
        except Exception as exc:  # malformed multipart bodies raise parser-specific errors
            return _error(400, f"malformed multipart form: {exc}")
        texts, files = {}, {}
        for key, value in form.multi_items():
            if isinstance(value, UploadFile):
                files[key] = await value.read()
            else:
                texts[key] = value
        try:
            parsed = parse_form(texts, files, config.max_top_k, config.max_pixels)
            result = await run_in_threadpool(planner.plan, parsed)
        except NoGraspFoundError as exc:
            return _error(422, str(exc))
        except (DexnetError, PayloadError) as exc:
            return _error(400, str(exc))
        except (ValueError, TypeError) as exc:  # bad input our checks missed: still the client's
            log.warning("unchecked bad input: %r", exc)
            return _error(400, f"invalid input: {exc}")
        return JSONResponse(result)

    return BodySizeLimit(app, config.max_upload_bytes)
