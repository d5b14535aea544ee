"""Qualification reports of a lot (issue 6 "Qualification report"): one content, JSON and PDF.

:func:`gyroqual.domain.reports.service.lot_report` builds the content (a frozen
:class:`~gyroqual.domain.reports.service.LotReport`), :func:`report_document` its JSON with
the SHA-256 of that content, :mod:`gyroqual.domain.reports.pdf` renders the same content.
"""
