"""Rate limits of login and upload: a fixed one-minute window per verified key.

The key is what the request has proven, never what it merely claims: the client address on
the public login route (an ``Authorization: Bearer`` header there is ignored, so random
tokens open no new buckets), and on the upload route the station token only after
:class:`gyroqual.api.access.Access` has validated it (its id; a signed-in user's upload
counts against the client address).

The counts are shared by every API process: in Redis in deployment mode (``rate_limit_url``,
default the broker's URL), in process memory in embedded mode (one process). If Redis cannot
be reached the process falls back to its own counts for :data:`REDIS_RETRY_S` (each process
then limits on its own; no request waits on Redis meanwhile) and logs it; login also locks a user name after repeated failures in the database
(:mod:`gyroqual.domain.auth.service`), which holds across processes either way.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from typing import Literal, Protocol

from fastapi import Depends, Request
from fastapi.params import Depends as DependsParam

from gyroqual.domain.errors import TooManyRequests
from gyroqual.settings import Settings

log = logging.getLogger(__name__)

Bucket = Literal["login", "upload"]
WINDOW_S = 60.0
#: Redis key prefix of the windows: ``<prefix><bucket>:<key>:<window number>``
REDIS_PREFIX = "gyroqual:ratelimit:"
#: After Redis failed, this long on the process's own counts before Redis is tried again
REDIS_RETRY_S = 5.0


class RateLimiter(Protocol):
    def hit(self, bucket: str, key: str, limit: int) -> int | None:
        """Count one hit; None if within the limit, else the seconds until the window ends."""


class MemoryRateLimiter:
    """At most ``limit`` hits per key in each ``WINDOW_S`` window, counted in this process."""

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        self._windows: dict[tuple[str, str], tuple[float, int]] = {}

    def hit(self, bucket: str, key: str, limit: int) -> int | None:
        now = self._clock()
        with self._lock:
            start, n = self._windows.get((bucket, key), (now, 0))
            if now - start >= WINDOW_S:
                start, n = now, 0
            if n >= limit:
                return int(WINDOW_S - (now - start)) + 1
            self._windows[(bucket, key)] = (start, n + 1)
            if len(self._windows) > 100_000:  # forget finished windows of one-off clients
                self._windows = {k: v for k, v in self._windows.items() if now - v[0] < WINDOW_S}
        return None


class RedisRateLimiter:
    """The same windows in Redis, shared by every API process: one ``INCR`` per hit on the
    key of the current window (wall-clock minute), which expires with it."""

    def __init__(self, url: str, clock: Callable[[], float] = time.time) -> None:
        import redis

        self._redis = redis.Redis.from_url(url, socket_timeout=1.0, socket_connect_timeout=1.0)
        self._clock = clock
        self._fallback = MemoryRateLimiter()
        self._retry_at = 0.0  # after a failure, process memory until then (no wait per request)

    def hit(self, bucket: str, key: str, limit: int) -> int | None:
        now = self._clock()
        if time.monotonic() < self._retry_at:
            return self._fallback.hit(bucket, key, limit)
        window = int(now // WINDOW_S)
        name = f"{REDIS_PREFIX}{bucket}:{key}:{window}"
        try:
            pipe = self._redis.pipeline()
            pipe.incr(name)
            pipe.expire(name, int(WINDOW_S) + 1, nx=True)
            n = int(pipe.execute()[0])
        except Exception as exc:  # Redis down: this process's own counts, said in the log
            self._retry_at = time.monotonic() + REDIS_RETRY_S
            log.warning(
                "rate limit counts in process memory for %.0f s: Redis unreachable (%s)",
                REDIS_RETRY_S,
                exc,
            )
            return self._fallback.hit(bucket, key, limit)
        if n > limit:
            return int(WINDOW_S - (now - window * WINDOW_S)) + 1
        return None


def make_rate_limiter(settings: Settings) -> RateLimiter:
    """Redis-backed in deployment mode, process memory in embedded mode."""
    if settings.mode == "deployment":
        return RedisRateLimiter(settings.rate_limit_url or settings.broker_url)
    return MemoryRateLimiter()


def _limit_of(settings: Settings, bucket: Bucket) -> int:
    return settings.login_rate_per_min if bucket == "login" else settings.upload_rate_per_min


def client_key(request: Request, bucket: Bucket) -> str:
    """The verified key of a request: the validated station token's id on the upload route,
    else the client address (headers the request merely sends are not used)."""
    if bucket == "upload":
        token = getattr(request.state, "station_token", None)  # set once Access validated it
        if token is not None:
            return f"token:{token.id}"
    return f"addr:{request.client.host if request.client else 'unknown'}"


def rate_limited(bucket: Bucket) -> DependsParam:
    """A route dependency: 429 with ``Retry-After`` past the bucket's per-minute limit.

    List it after the route's access dependency, which validates a station token first.
    """

    def check(request: Request) -> None:
        settings: Settings = request.app.state.settings
        limiter: RateLimiter = request.app.state.rate_limiter
        wait_s = limiter.hit(bucket, client_key(request, bucket), _limit_of(settings, bucket))
        if wait_s is not None:
            raise TooManyRequests(
                f"too many {bucket} requests: at most {_limit_of(settings, bucket)} a minute; "
                f"try again in {wait_s} s",
                retry_after_s=wait_s,
            )

    return Depends(check)
