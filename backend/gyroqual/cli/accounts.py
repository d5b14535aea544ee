"""``gyroqual create-user`` and ``gyroqual access-table``; the demo accounts of ``seed-demo``.

There is no default password anywhere: ``create-user`` reads it from standard input
(``--password-stdin``) or asks for it twice on the terminal; the demo accounts get random
passwords, printed once and written to ``var/demo-accounts.txt`` (not committed).
"""

from __future__ import annotations

import argparse
import getpass
import secrets
import sys
from dataclasses import dataclass
from pathlib import Path

from pydantic import ValidationError
from sqlalchemy.orm import Session

from gyroqual.cli import CliError
from gyroqual.domain.auth import service
from gyroqual.domain.auth.roles import ALL_ROLES, Role
from gyroqual.domain.auth.schemas import UserCreate
from gyroqual.domain.errors import DomainError
from gyroqual.persistence.db import make_engine, make_session_factory, unit_of_work
from gyroqual.persistence.migrate import upgrade_head
from gyroqual.persistence.repositories import users as users_repo
from gyroqual.settings import get_settings

DEMO_ACCOUNTS_FILE = Path("var/demo-accounts.txt")


@dataclass(frozen=True)
class DemoAccount:
    role: Role
    username: str
    password: str | None  # None: the account existed (its password is in the accounts file)


def seed_accounts(*, session: Session) -> list[DemoAccount]:
    """One demo account per role (user name = role), each with a random password."""
    accounts = []
    for role in ALL_ROLES:
        if users_repo.by_username(session, role) is not None:
            accounts.append(DemoAccount(role, role, None))
            continue
        password = secrets.token_urlsafe(12)
        service.create_user(
            session=session,
            data=UserCreate(username=role, role=role, password=password, full_name=f"Demo {role}"),
        )
        accounts.append(DemoAccount(role, role, password))
    return accounts


def write_accounts_file(path: Path, accounts: list[DemoAccount]) -> None:
    """Add the new accounts' ``role username password`` lines to ``path`` (mode 0600)."""
    lines = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip() and not line.startswith("#"):
                lines[line.split()[1]] = line
    for a in accounts:
        if a.password is not None:
            lines[a.username] = f"{a.role} {a.username} {a.password}"
    path.parent.mkdir(parents=True, exist_ok=True)
    text = "# role username password (gyroqual seed-demo; demo only)\n"
    path.write_text(text + "".join(f"{line}\n" for line in lines.values()))
    path.chmod(0o600)


def _read_password(args: argparse.Namespace) -> str:
    if args.password_stdin:
        return sys.stdin.readline().rstrip("\r\n")
    if not sys.stdin.isatty():
        raise CliError("no terminal to ask for the password: give it with --password-stdin")
    first = getpass.getpass("password: ")
    if getpass.getpass("again: ") != first:
        raise CliError("the two passwords differ")
    return first


def _create_user(args: argparse.Namespace) -> int:
    password = _read_password(args)
    try:
        data = UserCreate(
            username=args.username, role=args.role, password=password, full_name=args.full_name
        )
    except ValidationError as exc:
        err = exc.errors()[0]
        raise CliError(f"{'.'.join(str(p) for p in err['loc'])}: {err['msg']}") from None
    url = args.database_url or get_settings().database_url
    upgrade_head(url)
    engine = make_engine(url)
    try:
        with unit_of_work(make_session_factory(engine)) as session:
            user = service.create_user(session=session, data=data)
            print(f"created user {user.username!r} ({user.role})")
    except DomainError as exc:
        raise CliError(exc.detail) from None
    finally:
        engine.dispose()
    return 0


def _access_table(_args: argparse.Namespace) -> int:
    from gyroqual.api.access import access_table
    from gyroqual.api.app import create_app
    from gyroqual.settings import Settings

    app = create_app(Settings(database_url="sqlite://"), frontend_dist=None)
    sys.stdout.write(access_table(app.routes))
    return 0


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("create-user", help="create a local account (no default password)")
    p.add_argument("--username", required=True)
    p.add_argument("--role", required=True, choices=ALL_ROLES)
    p.add_argument("--full-name", default="")
    p.add_argument(
        "--password-stdin",
        action="store_true",
        help="read the password from the first line of standard input (else: asked twice)",
    )
    p.add_argument("--database-url", default=None, help="default: GYROQUAL_DATABASE_URL")
    p.set_defaults(func=_create_user)

    p = sub.add_parser("access-table", help="print docs/access.md: who may call each route")
    p.set_defaults(func=_access_table)
