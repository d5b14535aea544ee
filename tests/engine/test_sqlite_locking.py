"""SQLite (the embedded default): a write transaction takes the write lock at its BEGIN
(``BEGIN IMMEDIATE``) and waits for another writer instead of failing with "database is
locked"; a read-only session reads its snapshot (WAL) while a writer holds the lock
(``gyroqual.persistence.db.make_engine``, README "When something fails")."""

from __future__ import annotations

import threading
import time
from pathlib import Path

from sqlalchemy import text

from gyroqual.persistence.db import make_engine, make_session_factory, read_session

#: How long the first writer holds the write lock; the second must wait at least that.
HOLD_S = 1.0


def test_second_writer_waits_and_reader_does_not(tmp_path: Path) -> None:
    engine = make_engine(f"sqlite:///{tmp_path / 'lock.db'}")
    factory = make_session_factory(engine)
    with engine.begin() as conn:
        conn.execute(text("CREATE TABLE t (id INTEGER PRIMARY KEY, v TEXT)"))
        conn.execute(text("INSERT INTO t (v) VALUES ('before')"))
    holding = threading.Event()

    def first_writer() -> None:
        with factory() as s:
            s.execute(text("SELECT count(*) FROM t"))  # its BEGIN took the lock already
            holding.set()
            time.sleep(HOLD_S)
            s.execute(text("INSERT INTO t (v) VALUES ('first')"))
            s.commit()

    t = threading.Thread(target=first_writer)
    t.start()
    assert holding.wait(10)
    # a reader is not blocked by the writer: it sees the last committed rows at once
    start = time.monotonic()
    with read_session(factory) as r:
        assert r.scalar(text("SELECT count(*) FROM t")) == 1
    assert time.monotonic() - start < HOLD_S / 2
    # a second writer (read, then write: the pattern that failed with a plain BEGIN) waits
    start = time.monotonic()
    with factory() as s:
        n = s.scalar(text("SELECT count(*) FROM t"))
        s.execute(text("INSERT INTO t (v) VALUES ('second')"))
        s.commit()
    waited = time.monotonic() - start
    t.join()
    assert n == 2  # it began after the first writer committed, so it read its row
    assert waited >= HOLD_S / 4
    with factory() as s:
        assert s.scalars(text("SELECT v FROM t ORDER BY id")).all() == [
            "before",
            "first",
            "second",
        ]
    engine.dispose()
