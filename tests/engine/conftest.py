"""Fixtures of the engine tests."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.domain.queue import Dispatcher
from gyroqual.settings import Settings


@pytest.fixture
def analyse_now(settings: Settings, session_factory: sessionmaker[Session]) -> Callable[[], object]:
    """``analyse_now()`` runs the queued jobs at once on the test's connection, as the
    embedded dispatcher does on its own (docs/jobs.md)."""
    return Dispatcher(settings, session_factory).drain
