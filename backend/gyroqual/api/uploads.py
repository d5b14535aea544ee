"""Caps on the uploads one API process receives at once (overall and per station token or
signed-in user), so a flood of slow or stalled uploads cannot take every socket, thread and
temp file of the process.

The counts live in the process (``app.state.upload_slots``), as they count what this
process holds: with N API processes a deployment receives at most N times
``max_concurrent_uploads`` at once.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from gyroqual.domain.errors import TooManyRequests, Unavailable

#: Seconds a refused upload is told to wait before it tries again.
RETRY_AFTER_S = 5


class UploadSlots:
    """At most ``overall`` uploads at once, and ``per_key`` of one key (token or user).

    Used from the event loop only (the upload route is async), so no lock is needed.
    """

    def __init__(self, *, overall: int, per_key: int) -> None:
        self.overall = overall
        self.per_key = per_key
        self._held: dict[str, int] = {}
        self._total = 0

    @contextmanager
    def hold(self, key: str) -> Iterator[None]:
        """One slot for ``key`` while the block runs; 429 (the key's cap) or 503 (the
        process's cap) with ``Retry-After`` when there is none."""
        if self._held.get(key, 0) >= self.per_key:
            raise TooManyRequests(
                f"{self.per_key} uploads of this token or user are being received already "
                f"(max_concurrent_uploads_per_token); try again in {RETRY_AFTER_S} s",
                retry_after_s=RETRY_AFTER_S,
            )
        if self._total >= self.overall:
            raise Unavailable(
                f"{self.overall} uploads are being received already (max_concurrent_uploads); "
                f"try again in {RETRY_AFTER_S} s",
                retry_after_s=RETRY_AFTER_S,
            )
        self._held[key] = self._held.get(key, 0) + 1
        self._total += 1
        try:
            yield
        finally:
            self._total -= 1
            left = self._held[key] - 1
            if left:
                self._held[key] = left
            else:
                del self._held[key]
