"""Domain services: use cases over lots, DUTs, campaigns, runs, analyses, verdicts, reports.

Services take keyword-only arguments, never commit (the caller owns the transaction) and
raise :class:`gyroqual.domain.errors.DomainError` subclasses.
"""

from gyroqual.domain.audit import install as _install_audit

# Every session of the process records changes of qualification records.
_install_audit()
