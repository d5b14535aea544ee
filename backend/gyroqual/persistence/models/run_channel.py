"""``run_channels``: a run's parsed channels as compressed float64 blocks.

One row per block of one channel (``persistence.channels``: up to 2**20 values, byte-shuffled
and deflated), so a 1 h 1 kHz record is a handful of rows, not 3.6 million. ``vmin``/``vmax``
per block let a plot envelope skip blocks outside a window without decoding them.
"""

from __future__ import annotations

from sqlalchemy import BigInteger, Float, ForeignKey, Integer, LargeBinary, String, UniqueConstraint
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base


class RunChannel(Base):
    __tablename__ = "run_channels"
    __table_args__ = (UniqueConstraint("run_id", "name", "block_index"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("runs.id", ondelete="CASCADE"), index=True)
    name: Mapped[str] = mapped_column(String(16))
    unit: Mapped[str] = mapped_column(String(16))
    block_index: Mapped[int] = mapped_column(Integer)
    start: Mapped[int] = mapped_column(BigInteger)
    n: Mapped[int] = mapped_column(Integer)
    codec: Mapped[str] = mapped_column(String(32))
    vmin: Mapped[float] = mapped_column(Float)
    vmax: Mapped[float] = mapped_column(Float)
    data: Mapped[bytes] = mapped_column(LargeBinary)
