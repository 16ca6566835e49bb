"""Output that every layer shares: atomic files and strict JSON.

* :func:`atomic_writer` / :func:`atomic_write_text` — the file appears complete under its name
  or not at all (a temporary file in the same directory, then a rename), so no reader and no
  crash ever leaves a half-written result, cache entry or export;
* :func:`plain` / :func:`json_text` — JSON without NaN: NumPy scalars become Python numbers and
  NaN or ±inf become ``null`` (strict JSON has no NaN; an undefined RQA ratio is NaN).
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import sys
import tempfile

__all__ = ["atomic_writer", "atomic_write_text", "plain", "json_text"]


@contextlib.contextmanager
def atomic_writer(path, mode: str = "w"):
    """Open a temporary file beside ``path`` for writing (``mode`` "w" for text, "wb" for
    bytes); on a clean exit it replaces ``path``, on any error it is removed and an existing
    file at ``path`` is left untouched."""
    path = os.fspath(path)
    d = os.path.dirname(os.path.abspath(path))
    # ".name.XXXX.tmp": hidden, and never taken for a finished file by its extension
    fd, tmp = tempfile.mkstemp(dir=d, prefix=f".{os.path.basename(path)}.", suffix=".tmp")
    try:
        # mkstemp creates the file 0600; a finished file gets the mode open() would give it
        os.chmod(tmp, 0o666 & ~_umask())
        text = {} if "b" in mode else {"encoding": "utf-8", "newline": ""}
        with os.fdopen(fd, mode, **text) as f:
            yield f
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


@functools.cache
def _umask() -> int:
    """The process's umask, read once, without changing it where the system allows (Linux):
    setting and restoring it would open a moment in which another thread's new file is
    world-writable. Once: reading /proc while worker threads run costs ~1 ms a file."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o077)   # elsewhere: set a strict mask for that moment, and put it back
    os.umask(mask)
    return mask


def atomic_write_text(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically; ``path == "-"`` writes to standard output."""
    if path == "-":
        sys.stdout.write(text)
        return
    with atomic_writer(path) as f:
        f.write(text)


def plain(obj):
    """A JSON-able copy: NumPy scalars → Python, NaN/±inf → None, tuples → lists."""
    if isinstance(obj, dict):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if type(obj).__module__ == "numpy" and getattr(obj, "ndim", None) == 0:
        obj = obj.item()   # a NumPy scalar (numpy itself is not imported here: the CLI starts fast)
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def json_text(doc, indent: int | None = 1) -> str:
    """Strict JSON of ``doc`` (through :func:`plain`)."""
    return json.dumps(plain(doc), indent=indent, allow_nan=False)
