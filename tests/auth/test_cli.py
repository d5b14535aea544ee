"""``gyroqual create-user`` (no default password) and the demo accounts of ``seed-demo``."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from sqlalchemy import select
from sqlalchemy.orm import Session

from gyroqual.cli import main
from gyroqual.cli.accounts import seed_accounts, write_accounts_file
from gyroqual.domain.auth.passwords import verify_password
from gyroqual.domain.auth.roles import ALL_ROLES
from gyroqual.persistence.db import make_engine, make_session_factory
from gyroqual.persistence.migrate import upgrade_head
from gyroqual.persistence.models import User


@pytest.fixture
def db(tmp_path: Path) -> str:
    url = f"sqlite:///{tmp_path / 'cli.db'}"
    upgrade_head(url)
    return url


def _users(url: str) -> dict[str, User]:
    engine = make_engine(url)
    try:
        with make_session_factory(engine)() as s:
            return {u.username: u for u in s.scalars(select(User))}
    finally:
        engine.dispose()


def test_create_user_reads_the_password_from_stdin(
    db: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr("sys.stdin", io.StringIO("a very good password\n"))
    args = ["create-user", "--username", "ada", "--role", "admin", "--password-stdin"]
    assert main([*args, "--database-url", db]) == 0
    assert "created user 'ada' (admin)" in capsys.readouterr().out
    user = _users(db)["ada"]
    assert user.role == "admin" and verify_password(user.password_hash, "a very good password")
    # the same name again is refused, in words
    monkeypatch.setattr("sys.stdin", io.StringIO("a very good password\n"))
    assert main([*args, "--database-url", db]) == 2
    assert "exists already" in capsys.readouterr().err


def test_create_user_has_no_default_password(
    db: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr("sys.stdin", io.StringIO(""))  # not a terminal, nothing given
    assert (
        main(["create-user", "--username", "bob", "--role", "operator", "--database-url", db]) == 2
    )
    assert "--password-stdin" in capsys.readouterr().err
    monkeypatch.setattr("sys.stdin", io.StringIO("short\n"))
    assert (
        main(
            [
                "create-user",
                "--username",
                "bob",
                "--role",
                "operator",
                "--password-stdin",
                "--database-url",
                db,
            ]
        )
        == 2
    )
    assert "password" in capsys.readouterr().err
    assert "bob" not in _users(db)


def test_demo_accounts_one_per_role_with_random_passwords(session: Session, tmp_path: Path) -> None:
    first = seed_accounts(session=session)
    assert [a.role for a in first] == list(ALL_ROLES)
    assert all(a.password and len(a.password) >= 12 for a in first)
    assert len({a.password for a in first}) == len(first)
    again = seed_accounts(session=session)
    assert all(a.password is None for a in again)  # kept, not reset
    path = tmp_path / "var" / "demo-accounts.txt"
    write_accounts_file(path, first)
    write_accounts_file(path, again)  # a second seed keeps the first passwords
    lines = [ln.split() for ln in path.read_text().splitlines() if not ln.startswith("#")]
    assert [(r, u, p) for r, u, p in lines] == [(a.role, a.username, a.password) for a in first]
    assert path.stat().st_mode & 0o077 == 0
    users = {u.username: u for u in session.scalars(select(User))}
    for a in first:
        assert verify_password(users[a.username].password_hash, a.password or "")
