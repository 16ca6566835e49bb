"""Result cache: an in-memory LRU in front of an on-disk store of ``.npz`` files.

An entry is a dict of NumPy arrays plus a small JSON metadata record, keyed by the SHA-256 of the
canonical JSON of *every input that changes it* (the caller passes those inputs as a plain
dict; the package version is always added). So changing any input misses, and a new release
never reads an old release's numbers.

On disk (directory: ``$BEARING_APP_CACHE_DIR``, else the user cache dir from platformdirs, e.g.
``~/.cache/bearing_app``; ``BEARING_APP_CACHE_DIR=off`` disables the disk layer):

    <dir>/v1/<kind>/<key[:2]>/<key>.npz

* Written atomically: to a temporary file in the same directory, then ``os.replace``'d into
  place — a crash leaves at worst a stray ``*.tmp``, never a half entry under a real name. No
  fsync: a cache needs no durability, and a file torn by a power loss fails the zip CRC or the
  record check below on reading, so it is recomputed (fsync made a cold sweep ~40 % slower).
* Read with ``allow_pickle=False``: a foreign file can't run code. The stored metadata repeats
  the key, the canonical inputs and the names of the arrays; an entry whose record does not
  match (a foreign or colliding file, a member lost) or that fails to load (truncated, corrupt)
  is ignored, deleted, and recomputed.
* Why ``.npz`` and not pickle-based stores such as diskcache: the entries are plain arrays, the
  format is NumPy's own, inspectable with ``np.load``, and safe to load from an untrusted dir.
  The 0-d arrays of an entry (a point's measures) are one member ``__scalars__``, a structured
  scalar with a field per name, so a point costs one zip member rather than twenty. The file is
  built in memory (:mod:`._npz`, the bytes ``np.savez`` writes) and written in one piece.

* Bounded: past ``disk_bytes`` (default 1 GiB, or ``$BEARING_APP_CACHE_MAX_MB``) the least
  recently used files are deleted until 80 % of the budget is left (files that are not zip
  files at all go first: a stray big file must not push out every entry). A read marks its file as
  used (its mtime), so entries in use survive; the app writes one trajectory (~100 kB) per new
  slider position, which without a bound would fill a disk over months of teaching.

Arrays handed out are read-only, so a caller can't corrupt the cached copy in place.
Thread-safe: the sweep's worker threads share one cache.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import threading
import zipfile
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, NamedTuple

import numpy as np

from .._io import atomic_writer
from .._version import __version__
from ._npz import npz_bytes, pack_scalars
from ._npz import unpack_scalars as _unpack_scalars

__all__ = ["ResultCache", "Entry", "EntryKey", "entry_key", "default_cache", "cache_dir",
           "canonical_json", "make_key", "ENV_VAR", "MAX_ENV_VAR"]

ENV_VAR = "BEARING_APP_CACHE_DIR"
MAX_ENV_VAR = "BEARING_APP_CACHE_MAX_MB"
DEFAULT_DISK_BYTES = 2**30
_FORMAT = "v1"
_META = "__meta__"
_SCALARS = "__scalars__"


def cache_dir() -> Path | None:
    """The on-disk cache directory, or None if disabled (``BEARING_APP_CACHE_DIR=off``)."""
    env = os.environ.get(ENV_VAR)
    if env is not None:
        if env.strip().lower() in {"off", "none", "0", ""}:
            return None
        return Path(env).expanduser()
    import platformdirs
    return Path(platformdirs.user_cache_dir("bearing_app", appauthor=False))


def disk_budget() -> int:
    """The disk budget in bytes: ``$BEARING_APP_CACHE_MAX_MB`` (MiB, > 0), else 1 GiB."""
    env = os.environ.get(MAX_ENV_VAR)
    if env is None or not env.strip():
        return DEFAULT_DISK_BYTES
    try:
        mb = float(env)
    except ValueError:
        mb = math.nan
    if not (math.isfinite(mb) and mb > 0):
        raise ValueError(f"{MAX_ENV_VAR} = {env!r} must be a number of MiB in (0, inf)")
    return int(mb * 2**20)


def canonical_json(obj: Any) -> str:
    """Deterministic JSON: sorted keys, no spaces, floats by repr (round-trip exact)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)


class EntryKey(NamedTuple):
    """What addresses an entry and checks its record: made once by :func:`entry_key`, then
    reusable for the lookup and the store of the same entry."""

    kind: str
    inputs_json: str   # canonical_json(inputs)
    digest: str        # make_key(kind, inputs)


def entry_key(kind: str, inputs: Mapping[str, Any]) -> EntryKey:
    """The key of ``(kind, inputs)``; the inputs' canonical JSON is computed once for both the
    digest and the record (the digest's payload is ``canonical_json({"inputs", "kind",
    "version"})`` spelled out in its sorted order)."""
    inputs_json = canonical_json(inputs)
    payload = (f'{{"inputs":{inputs_json},"kind":{json.dumps(kind)},'
               f'"version":{json.dumps(__version__)}}}')
    return EntryKey(kind, inputs_json, hashlib.sha256(payload.encode()).hexdigest())


def make_key(kind: str, inputs: Mapping[str, Any]) -> str:
    """The SHA-256 hex digest of the canonical JSON of ``kind``, the version and ``inputs``."""
    return entry_key(kind, inputs).digest


@dataclass(frozen=True)
class Entry:
    """What the cache returns: read-only arrays and the metadata stored with them."""

    arrays: Mapping[str, np.ndarray]
    meta: Mapping[str, Any]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]


def _readonly(arrays: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    out = {}
    for k, v in arrays.items():
        a = np.array(v, copy=True)
        a.setflags(write=False)
        out[k] = a
    return out


class ResultCache:
    """Memory LRU (bounded in bytes) over an optional ``.npz`` directory.

    Parameters
    ----------
    directory : path, None or "default"
        Where entries live on disk; ``"default"`` = :func:`cache_dir`; None = memory only.
    memory_bytes : int
        Budget of the in-memory layer (array bytes).
    disk_bytes : int or None
        Budget of the disk layer (file bytes); None = :func:`disk_budget`.
    """

    def __init__(self, directory: str | os.PathLike | None = "default",
                 memory_bytes: int = 256 * 2**20, disk_bytes: int | None = None):
        if directory == "default":
            directory = cache_dir()
        self.directory = None if directory is None else Path(directory)
        self.memory_bytes = int(memory_bytes)
        self.disk_bytes = disk_budget() if disk_bytes is None else int(disk_bytes)
        if self.disk_bytes <= 0:
            raise ValueError(f"disk_bytes = {disk_bytes!r} must be > 0")
        self._disk_used: int | None = None   # bytes on disk, scanned at the first write
        self._made: set[str] = set()         # directories this cache created or found
        self._mem: OrderedDict[str, tuple[Entry, int]] = OrderedDict()
        self._mem_used = 0
        self._lock = threading.RLock()
        self.stats = {"memory_hits": 0, "disk_hits": 0, "misses": 0, "corrupt": 0, "writes": 0,
                      "evicted": 0}

    # -- paths -----------------------------------------------------------------------------
    def _path(self, kind: str, key: str) -> Path | None:
        file = self._file(kind, key)
        return None if file is None else Path(file)

    def _file(self, kind: str, key: str) -> str | None:
        # a string: four pathlib joins per lookup and per write cost more than the lookup
        if self.directory is None:
            return None
        return os.path.join(self.directory, _FORMAT, kind, key[:2], f"{key}.npz")

    # -- memory layer ----------------------------------------------------------------------
    def _remember(self, key: str, entry: Entry) -> None:
        size = sum(a.nbytes for a in entry.arrays.values())
        with self._lock:
            if key in self._mem:
                self._mem_used -= self._mem.pop(key)[1]
            self._mem[key] = (entry, size)
            self._mem_used += size
            while self._mem_used > self.memory_bytes and len(self._mem) > 1:
                _, (_, s) = self._mem.popitem(last=False)
                self._mem_used -= s

    # -- public API ------------------------------------------------------------------------
    def get(self, kind: str, inputs: Mapping[str, Any]) -> Entry | None:
        return self.get_keyed(entry_key(kind, inputs))

    def put(self, kind: str, inputs: Mapping[str, Any], arrays: Mapping[str, Any],
            meta: Mapping[str, Any] | None = None) -> Entry:
        return self.put_keyed(entry_key(kind, inputs), arrays, meta)

    def get_keyed(self, key: EntryKey) -> Entry | None:
        """:meth:`get` by a key made with :func:`entry_key`."""
        digest = key.digest
        with self._lock:
            hit = self._mem.get(digest)
            if hit is not None:
                self._mem.move_to_end(digest)
                self.stats["memory_hits"] += 1
                return hit[0]
        entry = self._load(key)
        if entry is None:
            with self._lock:
                self.stats["misses"] += 1
            return None
        with self._lock:
            self.stats["disk_hits"] += 1
        self._remember(digest, entry)
        return entry

    def put_keyed(self, key: EntryKey, arrays: Mapping[str, Any],
                  meta: Mapping[str, Any] | None = None) -> Entry:
        """:meth:`put` by a key made with :func:`entry_key`."""
        record = {"key": key.digest, "kind": key.kind, "version": __version__,
                  "inputs": key.inputs_json, "meta": dict(meta or {}),
                  "arrays": sorted(arrays)}
        entry = Entry(_readonly(arrays), record["meta"])
        self._remember(key.digest, entry)
        self._store(key, entry, record)
        return entry

    def get_or_compute(self, kind: str, inputs: Mapping[str, Any],
                       compute: Callable[[], tuple[Mapping[str, Any], Mapping[str, Any]]]) -> Entry:
        """Return the cached entry, or call ``compute() -> (arrays, meta)``, store and return it."""
        entry = self.get(kind, inputs)
        if entry is None:
            arrays, meta = compute()
            entry = self.put(kind, inputs, arrays, meta)
        return entry

    def clear(self, memory: bool = True, disk: bool = True) -> int:
        """Drop entries; returns the number of files removed from disk."""
        removed = 0
        if memory:
            with self._lock:
                self._mem.clear()
                self._mem_used = 0
        if disk:
            self._disk_used = None
            self._made.clear()
        if disk and self.directory is not None:
            root = self.directory / _FORMAT
            if root.exists():
                for f in root.rglob("*"):
                    if f.is_file() and (f.suffix in {".npz", ".tmp"}):
                        try:
                            f.unlink()
                            removed += 1
                        except OSError:
                            pass
        return removed

    def _disk_entries(self):
        """(path, os.stat_result) of every entry file on disk."""
        if self.directory is None or not (self.directory / _FORMAT).exists():
            return
        for f in (self.directory / _FORMAT).rglob("*.npz"):
            try:
                yield f, f.stat()
            except OSError:   # removed meanwhile by another thread or process
                continue

    def disk_usage(self) -> tuple[int, int]:
        """(number of entries, bytes) on disk."""
        sizes = [st.st_size for _, st in self._disk_entries()]
        return len(sizes), sum(sizes)

    # -- disk layer ------------------------------------------------------------------------
    def _load(self, key: EntryKey) -> Entry | None:
        path = self._file(key.kind, key.digest)
        if path is None or not os.path.isfile(path):
            return None
        try:
            with np.load(path, allow_pickle=False) as z:
                record = json.loads(str(z[_META][()]))
                if (record.get("key") != key.digest or record.get("inputs") != key.inputs_json
                        or record.get("version") != __version__):
                    raise ValueError("foreign cache entry")
                arrays = {name: z[name] for name in z.files if name not in (_META, _SCALARS)}
                if _SCALARS in z.files:
                    arrays.update(_unpack_scalars(z[_SCALARS]))
                if sorted(arrays) != record.get("arrays"):
                    # a member missing or added since the entry was written: its readers
                    # would fail on every later run
                    raise ValueError("cache entry does not hold the arrays it was written with")
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, json.JSONDecodeError):
            with self._lock:
                self.stats["corrupt"] += 1
            try:
                os.unlink(path)
            except OSError:
                pass
            return None
        try:
            os.utime(path)   # mark as recently used, for the disk budget
        except OSError:
            pass
        return Entry(_readonly(arrays), record.get("meta", {}))

    def _store(self, key: EntryKey, entry: Entry, record: dict) -> None:
        path = self._file(key.kind, key.digest)
        if path is None:
            return
        try:
            data = npz_bytes({_META: np.array(canonical_json(record)),
                              **_pack_scalars(entry.arrays)})
            self._write(path, data)
        except (OSError, ValueError):
            # a read-only or full disk degrades the cache to memory only; an object array (no
            # pickle-free file) stays in memory
            return
        with self._lock:
            self.stats["writes"] += 1
            if self._disk_used is not None:
                self._disk_used += len(data)
            used = self._disk_used
        if used is None:   # once per process: what earlier runs left (this file included)
            used = self.disk_usage()[1]
            with self._lock:
                self._disk_used = used
        if used > self.disk_bytes:
            self._prune()

    def _write(self, path: str, data: bytes) -> None:
        """``data`` to ``path`` atomically; its directory is made once per cache, and again if
        it has gone (removed by hand or by another process) since."""
        parent = os.path.dirname(path)
        for attempt in (0, 1):
            if parent not in self._made:   # (two threads may both make it: exist_ok)
                os.makedirs(parent, exist_ok=True)
                self._made.add(parent)
            try:
                with atomic_writer(path, "wb") as f:
                    f.write(data)
                return
            except FileNotFoundError:
                self._made.discard(parent)
                if attempt:
                    raise

    def _prune(self) -> None:
        """Delete what is not an entry at all (not a zip file), then the least recently used
        entries until 80 % of the disk budget is left: a stray big file named like an entry
        must not push every real entry out."""
        files, junk = [], 0
        for f, st in self._disk_entries():
            if zipfile.is_zipfile(f):
                files.append((st.st_mtime, st.st_size, f))
                continue
            try:
                f.unlink()
                junk += 1
            except OSError:
                files.append((st.st_mtime, st.st_size, f))
        with self._lock:
            self.stats["corrupt"] += junk
        files.sort(key=lambda t: t[0])
        total = sum(size for _, size, _ in files)
        evicted = 0
        for _, size, f in files:
            if total <= 0.8 * self.disk_bytes:
                break
            try:
                f.unlink()
            except OSError:
                continue
            total -= size
            evicted += 1
        with self._lock:
            self._disk_used = total
            self.stats["evicted"] += evicted


def _pack_scalars(arrays: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    return pack_scalars(arrays, _SCALARS)


_default: ResultCache | None = None
_default_lock = threading.Lock()


def default_cache() -> ResultCache:
    """The process-wide cache (directory from :func:`cache_dir` at first use)."""
    global _default
    with _default_lock:
        if _default is None:
            _default = ResultCache()
        return _default
