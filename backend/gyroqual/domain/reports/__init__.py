"""Qualification reports of a lot or a campaign: one content,
JSON, PDF and CSV.

:func:`gyroqual.domain.reports.service.build_report` builds the content of a scope (a lot or
a campaign; a frozen :class:`~gyroqual.domain.reports.service.QualificationReport`),
:func:`report_document` its JSON with the SHA-256 of that content,
:mod:`gyroqual.domain.reports.pdf` renders the same content and
:mod:`gyroqual.domain.reports.bundle` its CSV and evidence bundle.
"""
