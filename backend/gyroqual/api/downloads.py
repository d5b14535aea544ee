"""``Content-Disposition`` of downloads (RFC 6266 section 4.3, RFC 8187 for ``filename*``).

A stored name (an uploaded run's file name, a lot or campaign code) may hold anything the
uploader sent: ``../../etc/passwd``, quotes, CR/LF, non-ASCII. The header carries it
sanitised, twice: ``filename*=UTF-8''...`` (percent-encoded UTF-8, what current browsers
use) and an ASCII ``filename="..."`` fallback for clients that do not read ``filename*``.
"""

from __future__ import annotations

import re
import unicodedata
from urllib.parse import quote

#: longest file name offered (bytes of UTF-8 stay well under common file system limits)
MAX_NAME_CHARS = 120
_FALLBACK_UNSAFE = re.compile(r"[^A-Za-z0-9._ ()+-]+")


def safe_filename(name: str, default: str = "download") -> str:
    """``name`` made safe to offer as a file name: its last path component only (``/`` and
    ``\\`` separate), no control or format characters, no quotes, no leading dots or spaces
    (no ``..``, no hidden file), at most :data:`MAX_NAME_CHARS` characters (the extension
    kept); ``default`` when nothing is left."""
    name = re.split(r"[/\\]", name)[-1]
    name = "".join(
        c for c in name if unicodedata.category(c)[0] != "C" and c not in "\"'`;"
    ).strip()
    name = name.lstrip(". ")
    if len(name) > MAX_NAME_CHARS:
        _stem, dot, ext = name.rpartition(".")
        keep = ext if dot and 0 < len(ext) <= 16 else ""
        name = (
            name[: MAX_NAME_CHARS - len(keep) - 1] + "." + keep if keep else name[:MAX_NAME_CHARS]
        )
    return name or default


def ascii_fallback(name: str, default: str = "download") -> str:
    """The ASCII form of a :func:`safe_filename` for ``filename=``: accents dropped (NFKD),
    any other character outside letters, digits and ``._ ()+-`` as ``_``."""
    folded = unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode()
    folded = _FALLBACK_UNSAFE.sub("_", folded).strip()
    if folded.startswith("."):  # the whole stem was non-ASCII: keep the extension
        folded = default + folded
    return folded or default


def content_disposition(name: str, *, inline: bool = False, default: str = "download") -> str:
    """The header value offering ``name`` (sanitised) as the download's file name."""
    safe = safe_filename(name, default)
    kind = "inline" if inline else "attachment"
    return f"{kind}; filename=\"{ascii_fallback(safe, default)}\"; filename*=UTF-8''{quote(safe, safe='')}"


def attachment(name: str, *, default: str = "download") -> dict[str, str]:
    """Response headers offering the body as a download named ``name``."""
    return {"Content-Disposition": content_disposition(name, default=default)}
