"""One module per table; importing this package registers every table on ``Base.metadata``."""

from gyroqual.persistence.db import Base

__all__ = ["Base"]
