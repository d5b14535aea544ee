"""Request dependencies: settings and the request's unit of work."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, Request
from sqlalchemy.orm import Session

from gyroqual.persistence.db import read_session
from gyroqual.settings import Settings


def get_app_settings(request: Request) -> Settings:
    return request.app.state.settings  # type: ignore[no-any-return]


def get_session(request: Request) -> Iterator[Session]:
    """The request owns the transaction: commit at the end, roll back on error.

    Work to run after the commit (enqueueing jobs) is collected in
    ``session.info["after_commit"]`` and run only once the commit succeeded. A GET, HEAD or
    OPTIONS request only reads (on SQLite a deferred BEGIN that never takes the write lock,
    ``gyroqual.persistence.db.make_engine``); every other request's transactions take the
    write lock up front and wait for it.
    """
    factory = request.app.state.session_factory
    if request.method.upper() in ("GET", "HEAD", "OPTIONS"):
        session: Session = read_session(factory)
    else:
        session = factory()
    session.info["after_commit"] = []
    try:
        yield session
        session.commit()
    except BaseException:
        session.rollback()
        raise
    else:
        for job in session.info.pop("after_commit", []):
            job()
    finally:
        session.close()


def release_connection(session: Session) -> None:
    """Commit what the request did so far (the credential check) and give the connection
    back to the pool, before a long wait that needs no database (an upload's body streaming
    in). The session's next statement starts a new transaction; objects stay loaded
    (``expire_on_commit=False``); the after-commit jobs wait for the request's own commit.
    """
    session.commit()


SettingsDep = Annotated[Settings, Depends(get_app_settings)]
# scope="function": commit (and the after-commit jobs) before the response is sent, so a
# client that got 201 can read the row at once and a failed commit is answered as an error.
SessionDep = Annotated[Session, Depends(get_session, scope="function")]
