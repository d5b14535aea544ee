"""CPU time of a task by phase (where a worker's seconds go).

:func:`measuring` collects, for the code run inside it on this thread, the thread's CPU
seconds (``time.thread_time``: the worker's own work, not the database's or the time spent
waiting for it) per :func:`phase`. Phases are exclusive: a nested phase pauses the one
around it, and time in no phase counts as ``other``. Outside :func:`measuring` a phase costs
one context-variable read.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field


@dataclass
class _Meter:
    seconds: dict[str, float] = field(default_factory=dict)
    current: str = "other"
    prefix: str = ""
    since: float = field(default_factory=time.thread_time)

    def switch(self, name: str) -> str:
        """Charge the time since the last switch to the current phase; make ``name`` current;
        the phase it replaced."""
        now = time.thread_time()
        self.seconds[self.current] = self.seconds.get(self.current, 0.0) + now - self.since
        self.since = now
        previous, self.current = self.current, name
        return previous


_meter: ContextVar[_Meter | None] = ContextVar("gyroqual_cpu_meter", default=None)


@contextmanager
def measuring() -> Iterator[dict[str, float]]:
    """Measure the phases of the code inside; the dict (phase -> CPU seconds) is filled on exit."""
    meter = _Meter()
    token = _meter.set(meter)
    out: dict[str, float] = {}
    try:
        yield out
    finally:
        meter.switch("other")
        _meter.reset(token)
        out.update(meter.seconds)


@contextmanager
def phase(name: str, *, scope: bool = False) -> Iterator[None]:
    """Count the CPU time of the code inside as ``name`` (inside :func:`measuring`).
    ``scope``: phases nested inside are named ``name/theirs`` (a re-analysis's own read,
    analysis and store, apart from the run's)."""
    meter = _meter.get()
    if meter is None:
        yield
        return
    if meter.prefix:
        name = f"{meter.prefix}/{name}"
    previous = meter.switch(name)
    prefix = meter.prefix
    if scope:
        meter.prefix = name
    try:
        yield
    finally:
        meter.switch(previous)
        meter.prefix = prefix


def summary(seconds: dict[str, float]) -> str:
    """``name=0.123s ...``, largest first, and the total (a log line's tail)."""
    parts = [f"{k}={v:.3f}s" for k, v in sorted(seconds.items(), key=lambda kv: -kv[1])]
    return " ".join([*parts, f"total={sum(seconds.values()):.3f}s"])
