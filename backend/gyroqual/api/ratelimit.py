"""Rate limits of login and upload: a fixed one-minute window per client.

The counts live in the process (``app.state.rate_limiter``): each API process limits on its
own, so with N processes a client gets at most N times the limit, which still stops a
password-guessing or upload flood. Login also locks a user name after repeated failures
(:mod:`gyroqual.domain.auth.service`), which holds across processes.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Literal

from fastapi import Depends, Request
from fastapi.params import Depends as DependsParam

from gyroqual.domain.errors import TooManyRequests
from gyroqual.settings import Settings

Bucket = Literal["login", "upload"]
WINDOW_S = 60.0


class RateLimiter:
    """At most ``limit`` hits per key in each ``WINDOW_S`` window."""

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        self._windows: dict[tuple[str, str], tuple[float, int]] = {}

    def hit(self, bucket: str, key: str, limit: int) -> int | None:
        """Count one hit; None if within the limit, else the seconds until the window ends."""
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


def _limit_of(settings: Settings, bucket: Bucket) -> int:
    return settings.login_rate_per_min if bucket == "login" else settings.upload_rate_per_min


def rate_limited(bucket: Bucket) -> DependsParam:
    """A route dependency: 429 with ``Retry-After`` past the bucket's per-minute limit.

    The key is the client address, or the station token when the request carries one.
    """

    def check(request: Request) -> None:
        settings: Settings = request.app.state.settings
        limiter: RateLimiter = request.app.state.rate_limiter
        auth = request.headers.get("authorization", "")
        client = request.client.host if request.client else "unknown"
        key = f"token:{auth[7:27]}" if auth[:7].lower() == "bearer " else client
        wait_s = limiter.hit(bucket, key, _limit_of(settings, bucket))
        if wait_s is not None:
            raise TooManyRequests(
                f"too many {bucket} requests: at most {_limit_of(settings, bucket)} a minute; "
                f"try again in {wait_s} s",
                retry_after_s=wait_s,
            )

    return Depends(check)
