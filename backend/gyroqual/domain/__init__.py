"""Domain services: use cases over lots, DUTs, campaigns, runs, analyses, verdicts, reports.

Services take keyword-only arguments, never commit (the caller owns the transaction) and
raise :class:`gyroqual.domain.errors.DomainError` subclasses.
"""
