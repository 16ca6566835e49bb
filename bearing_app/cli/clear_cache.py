"""``bearing-app clear-cache``: remove the on-disk result cache (or, --dry-run, show it)."""

from __future__ import annotations

import os


def add_parser(sub) -> None:
    from ..study.cache import ENV_VAR

    p = sub.add_parser("clear-cache", help="remove the on-disk result cache",
                       description=f"Remove every cached result from the cache directory "
                                   f"(${ENV_VAR}, else the user cache dir). numba's compiled "
                                   "kernels are not touched.")
    p.add_argument("--dry-run", action="store_true",
                   help="show where the cache is and how big, remove nothing")
    p.set_defaults(func=run)


def _size(n: int) -> str:
    for unit in ("B", "kB", "MB", "GB"):
        if n < 1000 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000.0
    return f"{n} B"  # not reached


def _inventory(store) -> dict[str, tuple[int, int]]:
    """{kind: (entries, bytes)} of the disk cache."""
    from ..study.cache import _FORMAT

    root = store.directory / _FORMAT
    out = {}
    if root.is_dir():
        for kind_dir in sorted(p for p in root.iterdir() if p.is_dir()):
            files = [f for f in kind_dir.rglob("*.npz") if f.is_file()]
            if files:
                out[kind_dir.name] = (len(files), sum(f.stat().st_size for f in files))
    return out


def run(args) -> int:
    from ..study.cache import ENV_VAR, MAX_ENV_VAR, ResultCache, cache_dir

    d = cache_dir()
    if d is None:
        print(f"the disk cache is disabled ({ENV_VAR}={os.environ.get(ENV_VAR)!r}); "
              "nothing to clear")
        return 0
    store = ResultCache(d)
    n, size = store.disk_usage()
    kinds = ", ".join(f"{k} {c}" for k, (c, _) in _inventory(store).items())
    detail = f" ({kinds})" if kinds else ""
    if args.dry_run:
        print(f"{d}: {n} cached entries, {_size(size)}{detail} (budget "
              f"{_size(store.disk_bytes)}, ${MAX_ENV_VAR}); dry run, nothing removed")
        return 0
    removed = store.clear()
    print(f"removed {removed} files: {n} cached entries, {_size(size)}{detail}, from {d}")
    return 0
