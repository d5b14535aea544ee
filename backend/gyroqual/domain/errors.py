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


class Unauthorized(DomainError):
    """No valid credentials (not signed in, session expired, bad password or token)."""

    status = 401
    title = "Unauthorized"


class Forbidden(DomainError):
    """Signed in, but the role (or the token's scope) does not allow this."""

    status = 403
    title = "Forbidden"


class TooManyRequests(DomainError):
    """Rate limit or login lockout; ``retry_after_s`` says when to try again."""

    status = 429
    title = "Too many requests"

    def __init__(self, detail: str, *, retry_after_s: int, **extra: object) -> None:
        super().__init__(detail, retry_after_s=retry_after_s, **extra)
        self.retry_after_s = retry_after_s


class RequestTimeout(DomainError):
    """The client stopped sending its request body (an upload that stalled)."""

    status = 408
    title = "Request timeout"


class Unavailable(DomainError):
    """The service cannot answer now (database down or busy, too many uploads at once);
    ``retry_after_s`` says when to try again."""

    status = 503
    title = "Service unavailable"

    def __init__(self, detail: str, *, retry_after_s: int, **extra: object) -> None:
        super().__init__(detail, retry_after_s=retry_after_s, **extra)
        self.retry_after_s = retry_after_s


class InsufficientStorage(DomainError):
    """The data directory's (or the database's) file system is full: nothing was stored."""

    status = 507
    title = "Insufficient storage"
