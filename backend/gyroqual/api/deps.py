"""Request dependencies: settings and the request's unit of work."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, Request
from sqlalchemy.orm import Session

from gyroqual.settings import Settings


def get_app_settings(request: Request) -> Settings:
    return request.app.state.settings  # type: ignore[no-any-return]


def get_session(request: Request) -> Iterator[Session]:
    """The request owns the transaction: commit at the end, roll back on error.

    Work to run after the commit (enqueueing jobs) is collected in
    ``session.info["after_commit"]`` and run only once the commit succeeded.
    """
    session: Session = request.app.state.session_factory()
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


SettingsDep = Annotated[Settings, Depends(get_app_settings)]
# scope="function": commit (and the after-commit jobs) before the response is sent, so a
# client that got 201 can read the row at once and a failed commit is answered as an error.
SessionDep = Annotated[Session, Depends(get_session, scope="function")]
