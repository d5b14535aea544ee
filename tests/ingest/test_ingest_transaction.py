"""ingest_run leaves the transaction to its caller: a rollback (a failed commit) removes the
raw file it stored; after a commit, the file stays."""

from __future__ import annotations

from pathlib import Path

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from gyroqual.domain.runs.service import ingest_run, raw_store
from gyroqual.persistence.db import make_engine
from gyroqual.persistence.migrate import upgrade_head
from gyroqual.persistence.models import Dut, GyroModel, Run
from gyroqual.settings import Settings

CSV = b"t,out\n0,1.5\n1,2.5\n"


def _upload(settings: Settings, name: str, content: bytes) -> Path:
    incoming = raw_store(settings).incoming_dir
    incoming.mkdir(parents=True, exist_ok=True)
    path = incoming / name
    path.write_bytes(content)
    return path


def test_rollback_removes_the_new_raw_file_commit_keeps_it(tmp_path: Path) -> None:
    url = f"sqlite:///{tmp_path / 'tx.db'}"
    upgrade_head(url)
    settings = Settings(database_url=url, data_dir=tmp_path / "data")
    engine = make_engine(url)
    store = raw_store(settings)
    try:
        with Session(engine) as s:
            model = GyroModel(part_number="P", manufacturer="M", iec_category=1, output_kind="dps")
            s.add(model)
            s.flush()
            s.add(Dut(model_id=model.id, serial_number="SN-TX"))
            s.commit()

        with Session(engine) as s:
            run, created = ingest_run(
                session=s,
                settings=settings,
                upload_path=_upload(settings, "a", CSV),
                filename="a.csv",
                meta={"dut": "SN-TX", "kind": "static"},
            )
            assert created and store.exists(run.sha256)
            digest = run.sha256
            s.rollback()  # what the request does when its commit fails
            assert not store.exists(digest)
            assert s.scalar(select(func.count(Run.id))) == 0

        with Session(engine) as s:
            run, created = ingest_run(
                session=s,
                settings=settings,
                upload_path=_upload(settings, "b", CSV),
                filename="a.csv",
                meta={"dut": "SN-TX", "kind": "static"},
            )
            s.commit()
            s.rollback()  # a later rollback in the same session must not touch it
            assert store.exists(run.sha256)
            assert store.get(run.sha256).read_bytes() == CSV
        assert not any(store.incoming_dir.iterdir())  # no temp file left either
    finally:
        engine.dispose()
