"""Domain errors; the API turns them into RFC 9457 problem+json responses."""

from __future__ import annotations

from typing import Any


class DomainError(Exception):
    """Base of every domain error. ``status`` is the HTTP status the API answers with."""

    status = 400
    title = "Bad request"

    def __init__(self, detail: str, **extra: Any) -> None:
        super().__init__(detail)
        self.detail = detail
        self.extra = extra


class NotFound(DomainError):
    status = 404
    title = "Not found"


class Conflict(DomainError):
    status = 409
    title = "Conflict"


class InvalidInput(DomainError):
    """Bad input; ``extra`` may name ``file``, ``row``, ``column``, ``field``."""

    status = 422
    title = "Invalid input"


class PayloadTooLarge(DomainError):
    status = 413
    title = "Payload too large"
