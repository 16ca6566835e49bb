"""Signal files: a 1-D float series from a ``.npy`` array or a CSV with a header line.

One reader for every front end (``bearing-app rqa --signal``, the Python API, the app), so a
file is accepted or refused the same way everywhere. Every refusal is a :class:`SignalError`
(a ValueError) whose message names the file and, where it applies, the column and the line.
"""

from __future__ import annotations

import csv
import math
import os

import numpy as np

__all__ = ["read_signal", "SignalError"]


class SignalError(ValueError):
    """A signal file that cannot be used.

    ``argument`` names the :func:`read_signal` argument at fault: ``"path"`` (the file: its
    message starts with the quoted path or with "cannot read") or ``"column"`` (its message
    starts with the word "column"), so a front end can name its own option for it.
    """

    def __init__(self, message: str, argument: str = "path"):
        super().__init__(message)
        self.argument = argument


def _float_or_none(cell: str):
    try:
        return float(cell)
    except ValueError:
        return None


def read_signal(path, column: str | None = None):
    """A 1-D float signal from a ``.npy`` file or a CSV with a header line.

    CSV: lines starting with ``#`` and blank lines are skipped; the first remaining line is the
    header; ``column`` names the column (default ``ax`` if present, else the first column whose
    cells are all numbers). Returns ``(x, info)``, ``x`` float64 and ``info`` a dict with the
    ``file``, ``format`` ("npy" or "csv"), ``column`` (None for .npy) and ``n_samples``.
    Raises :class:`SignalError` (a ValueError) with the file and the line for unreadable, empty
    or NaN-containing input.
    """
    path = os.fspath(path)
    if path.lower().endswith(".npy"):
        if column is not None:
            raise SignalError("column applies to CSV signals; a .npy signal is one 1-D array",
                              "column")
        x = _read_npy(path)
        info = {"file": path, "format": "npy", "column": None}
        where = lambda i: f"index {i}"  # noqa: E731
        what = "NaN or inf"
    else:
        x, info, where = _read_csv(path, column)
        what = "NaN, inf or an empty cell"
    if x.size == 0:
        raise SignalError(f"{path!r} contains no samples")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        col = f" column {info['column']!r}" if info["column"] else ""
        raise SignalError(f"{path!r}{col} contains {what} "
                          f"({bad.size} of {x.size} samples, first at {where(int(bad[0]))}); "
                          "every sample must be a finite number")
    info["n_samples"] = int(x.size)
    return x, info


def _read_npy(path: str) -> np.ndarray:
    try:
        x = np.load(path, allow_pickle=False)
    except OSError as exc:
        raise SignalError(f"cannot read {path!r}: {exc.strerror or exc}") from None
    except (ValueError, EOFError) as exc:
        why = ("it holds pickled data or is no .npy file at all; pickles are never loaded"
               if "pickle" in str(exc) else str(exc))
        raise SignalError(f"{path!r} is not a readable .npy array ({why})") from None
    if not isinstance(x, np.ndarray):
        raise SignalError(f"{path!r} is not a single .npy array")
    if x.dtype.kind not in "biuf":
        raise SignalError(f"{path!r} holds {x.dtype} values; a real-valued array is needed")
    if x.ndim != 1:
        raise SignalError(f"{path!r} has shape {x.shape}; a 1-D array is needed")
    return x.astype(np.float64)


def _csv_rows(path: str):
    """``(header, [(line number, row), ...])`` of a CSV, comments and blank lines skipped."""
    try:
        with open(path, encoding="utf-8", newline="") as f:
            text = f.read()
    except OSError as exc:
        raise SignalError(f"cannot read {path!r}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise SignalError(f"{path!r} is not a UTF-8 text (CSV) file; NumPy arrays must be "
                          "saved as .npy") from None
    numbered = [(no, line) for no, line in enumerate(text.splitlines(), 1)
                if line.strip() and not line.lstrip().startswith("#")]
    if not numbered:
        raise SignalError(f"{path!r} is empty (no header line and no samples)")
    rows = list(csv.reader([line for _, line in numbered]))
    header = [h.strip() for h in rows[0]]
    if all(_float_or_none(h) is not None for h in header):
        raise SignalError(f"{path!r} has no header line (line {numbered[0][0]} is numbers); "
                          "start the CSV with column names such as 'ax'")
    data = [(no, row) for (no, _), row in zip(numbered[1:], rows[1:])]
    if not data:
        raise SignalError(f"{path!r} has a header but contains no samples")
    for no, row in data:
        if len(row) != len(header):
            raise SignalError(f"{path!r} line {no} has {len(row)} fields, the header has "
                              f"{len(header)}")
    return header, data


def _pick_column(path: str, header: list[str], data, column: str | None) -> int:
    if column is not None:
        if column not in header:
            raise SignalError(f"column = {column!r} is not a column of {path!r}; columns: "
                              f"{', '.join(header)}", "column")
        return header.index(column)
    if "ax" in header:
        return header.index("ax")
    numeric = [j for j in range(len(header))
               if all(row[j].strip() == "" or _float_or_none(row[j]) is not None
                      for _, row in data)]
    if not numeric:
        raise SignalError(f"{path!r} has no numeric column (columns: {', '.join(header)})")
    return numeric[0]


def _read_csv(path: str, column: str | None):
    header, data = _csv_rows(path)
    k = _pick_column(path, header, data, column)
    values = []
    for no, row in data:
        cell = row[k].strip()
        v = math.nan if cell == "" else _float_or_none(cell)
        if v is None:
            raise SignalError(f"{path!r} line {no}, column {header[k]!r}: {cell!r} is not a "
                              "number")
        values.append(v)
    lines = [no for no, _ in data]
    info = {"file": path, "format": "csv", "column": header[k]}
    return np.array(values, dtype=np.float64), info, lambda i: f"line {lines[i]}"
