"""Atomic text output: the file appears complete under its name or not at all."""

from __future__ import annotations

import os
import sys
import tempfile

__all__ = ["atomic_write_text"]


def atomic_write_text(path, text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file in the same directory and a rename.

    ``path == "-"`` writes to standard output. On any error the temporary file is removed and
    an existing file at ``path`` is left untouched.
    """
    if path == "-":
        sys.stdout.write(text)
        return
    path = os.fspath(path)
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".tmp-", suffix=os.path.basename(path))
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
