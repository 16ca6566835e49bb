"""An uncompressed ``.npz`` built in memory: the bytes :func:`numpy.savez` would write, as one
buffer, so the cache writes an entry with one ``write`` instead of the ~20 small writes, seeks
and tells of :mod:`zipfile` streaming into a file (each of which hands the GIL to a worker
thread and waits to get it back).

Every member is NumPy's own ``.npy`` serialisation (:func:`numpy.lib.format.write_array`, never
a pickle); the ``.npy`` header of a C-contiguous array, which depends only on its dtype and
shape, is kept and reused, because for a structured scalar (a point's measures) making it costs
~20× copying the data. The zip container is the plain (non-ZIP64) stored layout that
:mod:`zipfile` reads; an archive that would need ZIP64 (≥ 4 GiB) is left to :func:`numpy.savez`.

:func:`pack_scalars` / :func:`unpack_scalars`: an entry's 0-d arrays as the fields of one
structured scalar, one zip member (see :mod:`.cache`).
"""

from __future__ import annotations

import io
import struct
import threading
import time
import zlib
from typing import Mapping

import numpy as np
from numpy.lib import format as npy_format

__all__ = ["npz_bytes", "pack_scalars", "unpack_scalars"]

_LOCAL = struct.Struct("<4s5H3L2H")          # local file header, zipfile's structFileHeader
_CENTRAL = struct.Struct("<4s6H3L5H2L")      # central directory entry, structCentralDir
_END = struct.Struct("<4s4H2LH")             # end of central directory, structEndArchive
_VERSION = 20                                # zip 2.0: what zipfile writes for a stored member
_MADE_BY = 3 << 8 | _VERSION                 # Unix, as zipfile on POSIX
_MODE = 0o600 << 16                          # ?rw-------, zipfile's default for a written member
_UTF8_NAME = 0x800
_LIMIT = 0xFFFF_FFFF - 2**20                 # below the ZIP64 limit, with room for the headers
_MAX_HEADERS = 256

_headers: dict[tuple, bytes] = {}
_records: dict[tuple, np.dtype] = {}
_lock = threading.Lock()


def _npy(a: np.ndarray) -> bytes:
    """``a`` serialised exactly as :func:`numpy.lib.format.write_array` does (no pickle)."""
    if not a.flags.c_contiguous or a.dtype.hasobject:
        buf = io.BytesIO()
        npy_format.write_array(buf, a, allow_pickle=False)
        return buf.getvalue()
    spec = (a.dtype, a.shape)
    header = _headers.get(spec)
    if header is None:
        buf = io.BytesIO()
        npy_format.write_array(buf, a, allow_pickle=False)
        whole = buf.getvalue()
        with _lock:
            if len(_headers) >= _MAX_HEADERS:
                _headers.clear()
            _headers[spec] = whole[:len(whole) - a.nbytes]
        return whole
    return header + a.tobytes()


def _dos_time() -> tuple[int, int]:
    t = time.localtime()
    date = max(t.tm_year - 1980, 0) << 9 | t.tm_mon << 5 | t.tm_mday
    return t.tm_hour << 11 | t.tm_min << 5 | t.tm_sec // 2, date


def npz_bytes(arrays: Mapping[str, np.ndarray]) -> bytes:
    """The ``.npz`` of ``arrays`` (member ``<name>.npy`` each, in order) as bytes: what
    ``np.load(..., allow_pickle=False)`` reads back as ``np.savez(f, **arrays)`` stored it.
    An object array raises ValueError (it would need a pickle)."""
    members = [(f"{name}.npy", _npy(np.asanyarray(a))) for name, a in arrays.items()]
    if sum(len(data) + 2 * len(name) + 76 for name, data in members) > _LIMIT:
        buf = io.BytesIO()
        np.savez(buf, allow_pickle=False, **arrays)
        return buf.getvalue()
    dostime, dosdate = _dos_time()
    parts, central, offset = [], [], 0
    for name, data in members:
        try:
            raw, flags = name.encode("ascii"), 0
        except UnicodeEncodeError:
            raw, flags = name.encode("utf-8"), _UTF8_NAME
        crc, size = zlib.crc32(data), len(data)
        local = _LOCAL.pack(b"PK\x03\x04", _VERSION, flags, 0, dostime, dosdate, crc, size,
                            size, len(raw), 0)
        central.append(_CENTRAL.pack(b"PK\x01\x02", _MADE_BY, _VERSION, flags, 0, dostime,
                                     dosdate, crc, size, size, len(raw), 0, 0, 0, 0, _MODE,
                                     offset) + raw)
        parts += (local, raw, data)
        offset += len(local) + len(raw) + size
    directory = b"".join(central)
    end = _END.pack(b"PK\x05\x06", 0, 0, len(members), len(members), len(directory), offset, 0)
    return b"".join(parts) + directory + end


def pack_scalars(arrays: Mapping[str, np.ndarray], member: str) -> dict[str, np.ndarray]:
    """The 0-d arrays as the fields of one structured scalar ``member``, the others as they
    are: a point's 20 numbers are then one zip member instead of 20, which makes a write ~3×
    cheaper (zip and .npy headers dominate)."""
    scalars = {k: v for k, v in arrays.items() if v.ndim == 0 and v.dtype.kind in "biufcUS"}
    out = {k: v for k, v in arrays.items() if k not in scalars}
    if scalars:
        fields = tuple((k, v.dtype) for k, v in scalars.items())
        dtype = _records.get(fields)
        if dtype is None:      # making the dtype costs as much as the rest of the packing
            with _lock:
                if len(_records) >= _MAX_HEADERS:
                    _records.clear()
                dtype = _records[fields] = np.dtype(list(fields))
        out[member] = np.array(tuple(v[()] for v in scalars.values()), dtype)
    return out


def unpack_scalars(packed: np.ndarray) -> dict[str, np.ndarray]:
    """The inverse of :func:`pack_scalars` for its ``member``."""
    if packed.ndim != 0 or packed.dtype.names is None:
        raise ValueError("malformed scalar record")
    return {name: np.array(packed[name]) for name in packed.dtype.names}
