"""ASGI middleware that refuses request bodies above a size limit with 413.

The body is read (up to the limit) before the application sees the request: a declared
``Content-Length`` above the limit is refused without reading anything, and a chunked body
is refused as soon as the running count passes the limit. The buffered body is then
replayed to the application, so memory per request stays below the limit.
"""

from __future__ import annotations

import json

__all__ = ["BodySizeLimit"]


class BodySizeLimit:
    """Wrap an ASGI app; HTTP requests with bodies over ``max_bytes`` get 413.

    Parameters
    ----------
    app : ASGI application
    max_bytes : int
        Largest accepted body, bytes.
    """

    def __init__(self, app, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = int(max_bytes)

    async def _refuse(self, send, received: int | None) -> None:
        seen = "" if received is None else f" (got more than {received} bytes)"
        body = json.dumps(
            {
                "error": f"request body too large{seen}: the limit is {self.max_bytes} bytes "
                f"({self.max_bytes / 2**20:.0f} MiB)"
            }
        ).encode()
        await send(
            {
                "type": "http.response.start",
                "status": 413,
                "headers": [
                    (b"content-type", b"application/json"),
                    (b"content-length", str(len(body)).encode()),
                    (b"connection", b"close"),
                ],
            }
        )
        await send({"type": "http.response.body", "body": body})

    async def __call__(self, scope, receive, send) -> None:
        """ASGI entry point: buffer (or refuse) the body, then call the wrapped app."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = dict(scope.get("headers") or [])
        declared = headers.get(b"content-length")
        if declared is not None:
            try:
                size = int(declared)
            except ValueError:
                size = -1
            if size > self.max_bytes:
                await self._refuse(send, None)
                return
        chunks, total = [], 0
        while True:
            message = await receive()
            if message["type"] == "http.disconnect":
                return
            chunk = message.get("body", b"")
            total += len(chunk)
            if total > self.max_bytes:
                await self._refuse(send, self.max_bytes)
                return
            chunks.append(chunk)
            if not message.get("more_body", False):
                break
        body = b"".join(chunks)
        replayed = False

        async def replay():
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)
