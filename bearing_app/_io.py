"""Output that every layer shares: atomic files and strict JSON.

* :func:`atomic_writer` / :func:`atomic_write_text` — the file appears complete under its name
  or not at all (a temporary file in the same directory, then a rename), so no reader and no
  crash ever leaves a half-written result, cache entry or export;
* :func:`plain` / :func:`json_text` — JSON without NaN: NumPy scalars become Python numbers and
  NaN or ±inf become ``null`` (strict JSON has no NaN; an undefined RQA ratio is NaN).
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
import sys
import threading

__all__ = ["atomic_writer", "atomic_write_text", "plain", "json_text"]


_FLAGS = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0) | getattr(os, "O_CLOEXEC", 0)
_serial = itertools.count()


def _create_temporary(directory: str, name: str) -> tuple[int, str]:
    """A new file ``.name.<pid>-<thread>-<n>.tmp`` in ``directory``, open for writing. Created
    with mode 0666 through O_EXCL, so the OS applies the umask exactly as for a plain open();
    hidden, and never taken for a finished file by its extension. The name is unique within
    this process; O_EXCL keeps another process (or host) from ever sharing one."""
    for _ in range(1000):
        tmp = os.path.join(directory, f".{name}.{os.getpid()}-{threading.get_ident()}-"
                                      f"{next(_serial)}.tmp")
        try:
            return os.open(tmp, _FLAGS, 0o666), tmp
        except FileExistsError:   # left by a crashed process of the same pid
            continue
    raise FileExistsError(f"no free temporary name beside {name} in {directory}")


@contextlib.contextmanager
def atomic_writer(path, mode: str = "w"):
    """Open a temporary file beside ``path`` for writing (``mode`` "w" for text, "wb" for
    bytes); on a clean exit it replaces ``path``, on any error it is removed and an existing
    file at ``path`` is left untouched."""
    directory, name = os.path.split(os.path.abspath(os.fspath(path)))
    fd, tmp = _create_temporary(directory, name)
    replaced = False
    try:
        text = {} if "b" in mode else {"encoding": "utf-8", "newline": ""}
        with os.fdopen(fd, mode, **text) as f:
            yield f
        os.replace(tmp, path)
        replaced = True
    finally:
        if not replaced:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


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
