"""Signal files: a 1-D float series from a ``.npy`` array, a ``.wav`` file or a CSV.

One reader for every front end (``bearing-app rqa --signal``, the Python API, the app), so a
file is accepted or refused the same way everywhere. Every refusal is a :class:`SignalError`
(a ValueError) whose message names the file and, where it applies, the column and the line.

A file may be far longer than anything an RQA can take (its cost grows like N²), so it is
opened first (:func:`open_signal`: its length is known, little is in memory) and a window of
it read afterwards (:meth:`SignalFile.read`):

* ``.npy`` — memory-mapped: only the window is copied, whatever the file's size;
* CSV — read line by line, keeping one float per row of the chosen column; a file above
  :data:`MAX_CSV_BYTES` is refused before reading (``.npy`` is the format for long records).
  The delimiter is the one of ``,`` ``;`` tab that splits the header line into the most
  fields; with ``;`` or tab, a decimal comma (``0,25``) is read as a decimal point, as
  spreadsheets in many locales write it. A UTF-8 byte-order mark is ignored. A file of one
  column may have no header. A time column in seconds (:data:`TIME_COLUMNS`) gives the
  sampling rate: (n − 1)/(t_last − t_first), after checking that time increases without gaps;
* ``.wav`` — scipy.io.wavfile, memory-mapped (PCM or float, not compressed); the sampling rate
  is the file's. Integer PCM is scaled to ±1 full scale; a file of several channels needs
  ``column`` = the channel's number (0, 1, …).

:func:`load_signal` adds what an analysis needs beyond a readable file (the sampling rate and a
signal that is not constant or clipped), :mod:`bearing_app.study.signal_checks`.
"""

from __future__ import annotations

import array
import csv
import math
import os

import numpy as np

from .._fields import FieldSpec

__all__ = ["read_signal", "open_signal", "load_signal", "SignalFile", "SignalError",
           "MAX_CSV_BYTES", "START", "LENGTH", "TIME_COLUMNS"]

#: Largest CSV file read. Parsing costs ~1 µs and keeps 8 bytes a line, so 100 MB (≈ 5
#: million one-column rows) take ~5 s and ~40 MB; longer records belong in a .npy file.
MAX_CSV_BYTES = 100_000_000

#: The window of a signal: its first sample and its number of samples.
START = FieldSpec(0, math.inf, "samples", "first sample of the window", integer=True)
LENGTH = FieldSpec(1, math.inf, "samples", "samples in the window", integer=True)

_DELIMITERS = (",", ";", "\t")

#: Header names (any case) of a CSV column of time in seconds; the first found gives fs.
TIME_COLUMNS = ("t_s", "time_s", "time", "time [s]", "t [s]", "time (s)", "t (s)")


class SignalError(ValueError):
    """A signal file that cannot be used.

    ``argument`` names the argument at fault: ``"path"`` (the file: its message starts with the
    quoted path or with "cannot read"), ``"column"``, ``"start"`` or ``"length"`` (its message
    starts with that word), so a front end can name its own option for it.
    """

    def __init__(self, message: str, argument: str = "path"):
        super().__init__(message)
        self.argument = argument


class SignalFile:
    """An opened signal file: its length and format known, its samples read by window."""

    def __init__(self, path: str, fmt: str, column, data, where, fs_hz=None):
        self.path, self.format, self.column = path, fmt, column
        self._data = data        # a read-only memmap (.npy, .wav) or the column's float64 values
        self._where = where      # sample index -> "index i" / "line n", for messages
        self.fs_hz = fs_hz       # from the file (.wav, a CSV time column), else None

    @property
    def n_samples(self) -> int:
        return int(self._data.shape[0])

    def window(self, start=0, length=None) -> tuple[int, int]:
        """``(start, length)`` validated against the file (``length`` None: to the end)."""
        n = self.n_samples
        start = START.check("start", start)
        if start >= n:
            raise SignalError(f"start = {start} is beyond the last sample of {self.path!r} "
                              f"({n} samples, indices 0 to {n - 1})", "start")
        if length is None:
            return start, n - start
        length = LENGTH.check("length", length)
        if start + length > n:
            raise SignalError(f"length = {length} runs past the end of {self.path!r}: it has "
                              f"{n} samples, {n - start} of them from sample {start} on",
                              "length")
        return start, length

    def read(self, start=0, length=None):
        """``(x, info)``: the window as float64 and ``info`` (see :func:`read_signal`)."""
        start, length = self.window(start, length)
        x = np.array(self._data[start:start + length], dtype=np.float64)
        bad = np.flatnonzero(~np.isfinite(x))
        if bad.size:
            col = f" column {self.column!r}" if self.column else ""
            what = "NaN or inf" if self.format == "npy" else "NaN, inf or an empty cell"
            raise SignalError(f"{self.path!r}{col} contains {what} ({bad.size} of {x.size} "
                              f"samples, first at {self._where(start + int(bad[0]))}); every "
                              "sample must be a finite number")
        if self.format == "wav" and self._data.dtype.kind in "iu":
            x = _pcm_to_float(x, self._data.dtype)
        info = {"file": self.path, "format": self.format, "column": self.column,
                "start": start, "n_samples": int(x.size), "file_samples": self.n_samples,
                "fs_hz": self.fs_hz}
        return x, info


def read_signal(path, column: str | None = None, *, start: int = 0, length: int | None = None):
    """A 1-D float signal from a ``.npy`` file or a CSV with a header line.

    CSV: lines starting with ``#`` and blank lines are skipped; the first remaining line is the
    header (a file of one column needs none); ``column`` names the column (default ``ax`` if
    present, else the first numeric column that is not time). WAV: ``column`` is the channel.
    ``start`` and ``length`` select a window of samples (default: all). Returns ``(x, info)``,
    ``x`` float64 and ``info`` a dict with the ``file``, ``format`` ("npy", "csv" or "wav"),
    ``column`` (None for .npy), ``start``, ``n_samples`` (of the window), ``file_samples`` and
    ``fs_hz`` (the file's sampling rate or None). Raises :class:`SignalError` (a ValueError)
    with the file and the line for unreadable, empty or NaN-containing input, and for a window
    outside the file.
    """
    return open_signal(path, column).read(start, length)


def open_signal(path, column: str | None = None) -> SignalFile:
    """Open a signal file (see :func:`read_signal`) without reading its samples (.npy) or
    keeping more than the chosen column (CSV)."""
    path = os.fspath(path)
    if path.lower().endswith(".wav"):
        return _nonempty(_open_wav(path, column))
    if path.lower().endswith(".npy"):
        if column is not None:
            raise SignalError("column applies to CSV signals; a .npy signal is one 1-D array",
                              "column")
        data = _open_npy(path)
        return _nonempty(SignalFile(path, "npy", None, data, lambda i: f"index {i}"))
    return _nonempty(_open_csv(path, column))


def load_signal(path, column: str | None = None, *, fs_hz: float | None = None,
                start: int = 0, length: int | None = None, min_samples: int = 2):
    """``(x, fs_hz, info)``: :func:`read_signal`, the sampling rate, and the checks of
    :func:`bearing_app.study.signal_checks.check_signal` (not constant, not clipped, at least
    ``min_samples`` samples). ``fs_hz`` is needed unless the file has one (.wav, a CSV time
    column); given for such a file it must agree with it within 0.1 %."""
    from .signal_checks import check_signal, resolve_fs
    sig = open_signal(path, column)
    fs = resolve_fs(fs_hz, sig.fs_hz, sig.path)
    x, info = sig.read(start, length)
    check_signal(x, f"{sig.path!r}" + (f" column {sig.column!r}" if sig.column else ""),
                 min_samples=min_samples)
    info["fs_hz"] = fs
    return x, fs, info


def _pcm_to_float(x: np.ndarray, dtype) -> np.ndarray:
    """Integer PCM → ±1 full scale (8-bit WAV is unsigned, centred on 128)."""
    if dtype == np.uint8:
        return (x - 128.0) / 128.0
    return x / float(2 ** (8 * np.dtype(dtype).itemsize - 1))


def _open_wav(path: str, column) -> SignalFile:
    from scipy.io import wavfile
    try:
        rate, data = wavfile.read(path, mmap=True)
    except OSError as exc:
        raise SignalError(f"cannot read {path!r}: {exc.strerror or exc}") from None
    except (ValueError, EOFError, TypeError) as exc:
        raise SignalError(f"{path!r} is not a readable WAV file ({exc}); PCM or float WAV "
                          "without compression is read") from None
    if data.ndim == 2:
        n_ch = data.shape[1]
        if column is None:
            raise SignalError(f"{path!r} has {n_ch} channels; choose one with column = 0 to "
                              f"{n_ch - 1}", "column")
        try:
            ch = int(column)
        except (TypeError, ValueError):
            ch = -1
        if not 0 <= ch < n_ch:
            raise SignalError(f"column = {column!r} is not a channel of {path!r} (0 to "
                              f"{n_ch - 1})", "column")
        data, column = data[:, ch], str(ch)
    elif column is not None and str(column) != "0":
        raise SignalError(f"column = {column!r}: {path!r} has one channel (0)", "column")
    if data.dtype.kind not in "iuf":
        raise SignalError(f"{path!r} holds {data.dtype} samples; PCM or float WAV is read")
    return SignalFile(path, "wav", column, data, lambda i: f"index {i}", fs_hz=float(rate))


def _nonempty(sig: SignalFile) -> SignalFile:
    if sig.n_samples == 0:
        raise SignalError(f"{sig.path!r} contains no samples")
    return sig


def _open_npy(path: str) -> np.ndarray:
    try:
        x = np.load(path, mmap_mode="r", allow_pickle=False)
    except OSError as exc:
        raise SignalError(f"cannot read {path!r}: {exc.strerror or exc}") from None
    except (ValueError, EOFError) as exc:
        why = ("it holds pickled data or is no .npy file at all; pickles are never loaded"
               if "pickle" in str(exc) or "Python objects" in str(exc) else str(exc))
        raise SignalError(f"{path!r} is not a readable .npy array ({why})") from None
    if not isinstance(x, np.ndarray):
        if hasattr(x, "close"):
            x.close()
        raise SignalError(f"{path!r} is not a single .npy array")
    if x.dtype.kind not in "biuf":
        raise SignalError(f"{path!r} holds {x.dtype} values; a real-valued array is needed")
    if x.ndim != 1:
        raise SignalError(f"{path!r} has shape {x.shape}; a 1-D array is needed")
    return x


# ----------------------------------------------------------------------------------------------
# CSV, streamed
# ----------------------------------------------------------------------------------------------


def _number(cell: str, decimal_comma: bool):
    t = cell.strip()
    if decimal_comma and "," in t and "." not in t:
        t = t.replace(",", ".", 1)
    try:
        return float(t)
    except ValueError:
        return None


def _open_text(path: str):
    try:
        size = os.stat(path).st_size
        if size > MAX_CSV_BYTES:
            raise SignalError(f"{path!r} is {size / 1e6:.3g} MB; a CSV signal may have at "
                              f"most {MAX_CSV_BYTES / 1e6:.3g} MB (parsing text costs about a "
                              "second per million lines): save the samples as .npy "
                              "(numpy.save), from which a window is read without the rest")
        # utf-8-sig: a byte-order mark (Excel writes one) is not part of the first column's name
        return open(path, encoding="utf-8-sig", newline="")
    except OSError as exc:
        raise SignalError(f"cannot read {path!r}: {exc.strerror or exc}") from None


def _content(f):
    """``(line number, line)`` of the lines that are neither blank nor comments."""
    for no, line in enumerate(f, 1):
        if line.strip() and not line.lstrip().startswith("#"):
            yield no, line


def _head(path: str):
    """``(delimiter, header)``: the header is the first line that is neither blank nor a
    comment; the delimiter the one of ``,`` ``;`` tab that splits it into the most fields."""
    with _open_text(path) as f:
        first = next(_content(f), None)
    if first is None:
        raise SignalError(f"{path!r} is empty (no header line and no samples)")
    no, line = first
    line = line.lstrip("\ufeff")           # a byte-order mark after comment lines, too
    split = [[h.strip() for h in next(csv.reader([line], delimiter=d))] for d in _DELIMITERS]
    k = max(range(len(split)), key=lambda j: len(split[j]))       # the first on a tie: comma
    delimiter, header = _DELIMITERS[k], split[k]
    if all(_number(h, delimiter != ",") is not None for h in header):
        if len(header) == 1:
            return delimiter, None         # one column of numbers: no header needed
        raise SignalError(f"{path!r} has no header line (line {no} is numbers); start the "
                          "CSV with column names such as 'ax'")
    return delimiter, header


def _rows(path: str, delimiter: str, width: int, header: bool = True):
    """``(line number, row)`` of each data row (after the header, if there is one), its number
    of fields checked against the header's ``width``."""
    where = [0]

    def data_lines(lines):
        if header:
            next(lines)
        for no, line in lines:
            where[0] = no
            yield line

    with _open_text(path) as f:
        for row in csv.reader(data_lines(_content(f)), delimiter=delimiter):
            if len(row) != width:
                raise SignalError(f"{path!r} line {where[0]} has {len(row)} fields, the header "
                                  f"has {width}" + _delimiter_hint(delimiter, width, row))
            yield where[0], row


def _delimiter_hint(delimiter: str, width: int, row) -> str:
    """Why a row may have the wrong number of fields, if the delimiters suggest a reason."""
    if delimiter == "," and width == 1:
        return " (decimal commas? in a one-column file ',' separates fields: use decimal points)"
    others = [d for d in _DELIMITERS if d != delimiter and any(d in cell for cell in row)]
    name = {",": "','", ";": "';'", "\t": "tab"}
    return (f" (the header is split at {name[delimiter]}; this line also contains "
            f"{' and '.join(name[d] for d in others)})" if others else "")


def _open_csv(path: str, column: str | None) -> SignalFile:
    try:
        delimiter, header = _head(path)
        named = header is not None
        header = header if named else ["0"]
        comma = delimiter != ","
        k = _pick_column(path, delimiter, header, column) if named else _only_column(path, column)
        kt = next((j for j, h in enumerate(header) if h.lower() in TIME_COLUMNS and j != k), None)
        values, times = array.array("d"), array.array("d")  # 8 bytes a row and column kept
        for no, row in _rows(path, delimiter, len(header), named):
            values.append(_cell(path, no, header[k], row[k], comma))
            if kt is not None:
                times.append(_cell(path, no, header[kt], row[kt], comma))
    except UnicodeDecodeError:
        raise SignalError(f"{path!r} is not a UTF-8 text (CSV) file; NumPy arrays must be "
                          "saved as .npy") from None
    if not values:
        raise SignalError(f"{path!r} has a header but contains no samples")
    data = np.frombuffer(values, dtype=np.float64)
    fs = None if kt is None else _fs_from_time(path, header[kt], np.frombuffer(times))
    return SignalFile(path, "csv", header[k] if named else None, data,
                      lambda i: f"line {_line_of(path, delimiter, len(header), i, named)}", fs)


def _cell(path, no, name, cell, comma) -> float:
    cell = cell.strip()
    v = math.nan if cell == "" else _number(cell, comma)
    if v is None:
        raise SignalError(f"{path!r} line {no}, column {name!r}: {cell!r} is not a number")
    return v


def _only_column(path: str, column) -> int:
    if column not in (None, "0"):
        raise SignalError(f"column = {column!r}: {path!r} has one column without a header",
                          "column")
    return 0


def _fs_from_time(path: str, name: str, t: np.ndarray) -> float | None:
    """Sampling rate from a time column: (n − 1)/(t_last − t_first), time increasing with no
    gap (a step above 1.5 times the mean; rounding of printed times stays far below)."""
    if t.size < 2:
        return None
    dt = np.diff(t)
    if not np.all(np.isfinite(t)):
        raise SignalError(f"{path!r} column {name!r} (time) has empty or non-numeric cells")
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise SignalError(f"{path!r} column {name!r} (time) does not increase at row {i + 1}: "
                          f"{t[i]:g} s then {t[i + 1]:g} s")
    mean = (t[-1] - t[0]) / (t.size - 1)
    if np.max(dt) > 1.5 * mean:
        i = int(np.argmax(dt))
        raise SignalError(f"{path!r} column {name!r} (time) has a gap of {dt[i]:g} s at row "
                          f"{i + 1}, {dt[i] / mean:.3g} times the mean step: a signal sampled "
                          "at a constant rate is needed")
    return float(1.0 / mean)


def _pick_column(path: str, delimiter: str, header: list[str], column: str | None) -> int:
    if column is not None:
        if column not in header:
            raise SignalError(f"column = {column!r} is not a column of {path!r}; columns: "
                              f"{', '.join(header)}", "column")
        return header.index(column)
    if "ax" in header:
        return header.index("ax")
    numeric = [True] * len(header)     # one pass more, to find the first all-numeric column
    for _, row in _rows(path, delimiter, len(header)):
        for j, cell in enumerate(row):
            if numeric[j] and cell.strip() and _number(cell, delimiter != ",") is None:
                numeric[j] = False
    if not any(numeric):
        raise SignalError(f"{path!r} has no numeric column (columns: {', '.join(header)})")
    signal = [ok and h.lower() not in TIME_COLUMNS for ok, h in zip(numeric, header)]
    return signal.index(True) if any(signal) else numeric.index(True)


def _line_of(path: str, delimiter: str, width: int, i: int, header: bool = True) -> int:
    """The line number of data row ``i``, found again on demand (only a message needs it)."""
    for k, (no, _) in enumerate(_rows(path, delimiter, width, header)):
        if k == i:
            return no
    raise IndexError(i)   # not reached: the file was read with row i
