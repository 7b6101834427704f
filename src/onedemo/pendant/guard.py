"""The guards in front of every route of the pendant: who may ask, from where, and with what body.

:class:`Guard` is one ASGI middleware; a request passes its checks in this order, and the first that fails
answers at once with one line ``{"error": …}``:

1. **Host.** The ``Host`` header must name the server: ``localhost``, a loopback address (``127.0.0.0/8``,
   ``::1``), the address it is bound to, or a name given with ``--allow-host``. Anything else is 421: a page on
   another site that has a name resolve to this machine (DNS rebinding) reaches nothing.
2. **Origin.** A state-changing request (``POST``, ``PUT``, ``PATCH``, ``DELETE``) that carries ``Origin`` must
   come from the server's own origin (403). API clients send none and are judged by their credentials alone.
3. **Credentials** on ``/api``: ``Authorization: Bearer T`` or ``?token=T`` (API clients, scripts), or the
   session cookie (the page) — else 401. The token is exchanged once: ``GET /?token=T`` answers with the
   cookie (``HttpOnly``, ``SameSite=Strict``, a random value of its own) and a redirect to ``/``, so no URL the
   page uses afterwards carries the token, and no script on the page can read the cookie.
4. **Body.** A body larger than :data:`MAX_BODY_BYTES` is 413, whether its ``Content-Length`` says so or its
   chunks add up to more; the body is read here, whole, before any route sees it. A JSON body must be strict
   JSON: a key may appear once in an object, and ``NaN`` or ``Infinity`` are no numbers (422).
"""

from __future__ import annotations

import hmac
import ipaddress
import json
import secrets
from collections.abc import Iterable
from http.cookies import SimpleCookie
from typing import NoReturn
from urllib.parse import parse_qs

from starlette.types import ASGIApp, Message, Receive, Scope, Send

MAX_BODY_BYTES = 2 * 2**20
"""The largest request body accepted (2 MiB: a scene of a few thousand objects)."""
COOKIE = "onedemo_session"
"""The name of the session cookie."""
CHANGING = frozenset({"POST", "PUT", "PATCH", "DELETE"})


class RefusedError(Exception):
    """A request the guard refuses: its status and one line."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status
        self.message = message


def answer(status: int, message: str, headers: Iterable[tuple[bytes, bytes]] = ()) -> list[Message]:
    """The ASGI messages of a one-line JSON answer."""
    body = json.dumps({"error": message}).encode()
    head = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()), *headers]
    start: Message = {"type": "http.response.start", "status": status, "headers": head}
    return [start, {"type": "http.response.body", "body": body}]


def is_loopback(host: str) -> bool:
    """Whether ``host`` (without a port) is ``localhost`` or a loopback address."""
    if host.lower() in ("localhost", "localhost."):
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def host_name(value: str) -> str:
    """The host of a ``Host`` header or an origin's authority, without the port (IPv6 without brackets)."""
    if value.startswith("["):
        return value[1 : value.find("]")] if "]" in value else value
    return value.rsplit(":", 1)[0] if value.count(":") == 1 else value


def _no_duplicates(pairs: list[tuple[str, object]]) -> dict[str, object]:
    seen: dict[str, object] = {}
    for key, value in pairs:
        if key in seen:
            raise RefusedError(422, f"request body: expected each key once in an object, found {key!r} twice")
        seen[key] = value
    return seen


def _no_constant(name: str) -> NoReturn:
    raise RefusedError(422, f"request body: expected a JSON number, found {name}")


def check_json(body: bytes) -> None:
    """Refuses a body that is JSON only to a lenient reader: duplicate keys, ``NaN``, ``Infinity`` (422).

    A body that is not JSON at all is left to the route's model, which names the position.
    """
    try:
        json.loads(body, object_pairs_hook=_no_duplicates, parse_constant=_no_constant)
    except (ValueError, RecursionError):
        return


class Guard:
    """ASGI middleware: Host, Origin, credentials and body checks (see the module's description).

    Args:
        app: The application.
        token: The session token.
        hosts: Names besides ``localhost`` and the loopback addresses the ``Host`` header may give.
    """

    def __init__(self, app: ASGIApp, token: str, hosts: Iterable[str] = ()) -> None:
        self.app = app
        self.token = token
        self.hosts = frozenset(h.lower() for h in hosts)
        self.cookie = secrets.token_urlsafe(32)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Checks an HTTP request, then hands it on with its body read."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope.get("headers", [])}
        try:
            self._check_host(headers)
            self._check_origin(scope, headers)
            if scope["path"] == "/" and self._token_in_query(scope):
                await self._exchange(send)
                return
            if scope["path"].startswith("/api") and not self._authorised(scope, headers):
                raise RefusedError(
                    401, "expected the session token (Bearer T, ?token=T or the page's cookie), found none"
                )
            body = await self._body(receive, headers)
        except RefusedError as refused:
            for message in answer(refused.status, refused.message):
                await send(message)
            return
        await self.app(scope, _replay(body, receive), send)

    def _check_host(self, headers: dict[str, str]) -> None:
        given = headers.get("host", "")
        name = host_name(given).lower()
        if not (is_loopback(name) or name in self.hosts):
            allowed = ", ".join(["localhost", "127.0.0.1", "::1", *sorted(self.hosts)])
            raise RefusedError(
                421, f"expected a request to {allowed} (more with --allow-host), found Host {given[:100]!r}"
            )

    def _check_origin(self, scope: Scope, headers: dict[str, str]) -> None:
        origin = headers.get("origin")
        if scope["method"] not in CHANGING or origin is None:
            return
        own = f"{scope.get('scheme', 'http')}://{headers.get('host', '')}"
        if origin.lower() != own.lower():
            raise RefusedError(
                403, f"expected a request from the pendant's own page ({own}), found Origin {origin[:100]!r}"
            )

    def _token_in_query(self, scope: Scope) -> bool:
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        return any(hmac.compare_digest(t, self.token) for t in query.get("token", []))

    async def _exchange(self, send: Send) -> None:
        """The first page load: the token traded for the session cookie, and the page without it in the URL."""
        cookie = f"{COOKIE}={self.cookie}; HttpOnly; SameSite=Strict; Path=/"
        head = [(b"location", b"/"), (b"set-cookie", cookie.encode()), (b"cache-control", b"no-store")]
        await send({"type": "http.response.start", "status": 303, "headers": [*head, (b"content-length", b"0")]})
        await send({"type": "http.response.body", "body": b""})

    def _authorised(self, scope: Scope, headers: dict[str, str]) -> bool:
        given = headers.get("authorization", "")
        if given.lower().startswith("bearer ") and hmac.compare_digest(given[7:].strip(), self.token):
            return True
        if self._token_in_query(scope):
            return True
        jar = SimpleCookie()
        try:
            jar.load(headers.get("cookie", ""))
        except Exception:  # a malformed cookie header carries no session
            return False
        morsel = jar.get(COOKIE)
        return morsel is not None and hmac.compare_digest(morsel.value, self.cookie)

    async def _body(self, receive: Receive, headers: dict[str, str]) -> bytes:
        """The whole body, at most :data:`MAX_BODY_BYTES`, checked as strict JSON when it says it is JSON."""
        length = headers.get("content-length", "")
        if length.isdigit() and int(length) > MAX_BODY_BYTES:
            raise RefusedError(413, f"expected a request body of at most {MAX_BODY_BYTES} bytes, found {length}")
        parts: list[bytes] = []
        seen = 0
        while True:
            message = await receive()
            if message["type"] == "http.disconnect":
                break
            chunk = message.get("body", b"")
            seen += len(chunk)
            if seen > MAX_BODY_BYTES:
                raise RefusedError(413, f"expected a request body of at most {MAX_BODY_BYTES} bytes, found more")
            parts.append(chunk)
            if not message.get("more_body", False):
                break
        body = b"".join(parts)
        if body and "json" in headers.get("content-type", ""):
            check_json(body)
        return body


def _replay(body: bytes, receive: Receive) -> Receive:
    """A ``receive`` that gives the body read already, then waits on the client (for its disconnect)."""
    given = False

    async def replay() -> Message:
        nonlocal given
        if not given:
            given = True
            return {"type": "http.request", "body": body, "more_body": False}
        return await receive()

    return replay
