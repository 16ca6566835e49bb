"""What ``map`` and ``bifurcation`` share: grids written ``first:last:step`` or as lists, and
where the points run (local threads, a LocalCluster of N processes, a dask scheduler)."""

from __future__ import annotations

import contextlib
import math

from ._options import CliError

__all__ = ["parse_grid", "is_grid", "add_cluster_args", "open_executor", "checked"]

#: Most values a ``first:last:step`` grid may have (a typo guard: 0.0001 µm steps).
MAX_GRID_POINTS = 10_000
GRID_HELP = "first:last:step (last included if on the grid) or a comma-separated list"


def is_grid(text: str | None) -> bool:
    """A value with ``:`` or ``,`` is a grid; a single number is a fixed value."""
    return text is not None and (":" in text or "," in text)


def parse_grid(option: str, text: str):
    """``first:last:step`` or ``a,b,c`` (or one number) → a float array; CliError naming
    ``option`` otherwise. Order and range are checked by the core (:func:`checked`)."""
    import numpy as np

    text = text.strip()
    if ":" in text:
        parts = text.split(":")
        try:
            lo, hi, step = (float(p) for p in parts)
        except ValueError:
            raise CliError(f"{option} = {text!r}: give first:last:step, three numbers "
                           "(e.g. 1:50:1)") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and math.isfinite(step)) or step <= 0:
            raise CliError(f"{option} = {text!r}: the step must be a finite number > 0")
        if hi < lo:
            raise CliError(f"{option} = {text!r}: last {hi:g} is below first {lo:g}, the grid "
                           "is empty")
        n = int(math.floor((hi - lo) / step + 1e-9)) + 1
        if n > MAX_GRID_POINTS:
            raise CliError(f"{option} = {text!r} has {n} values; at most {MAX_GRID_POINTS}")
        return np.round(lo + step * np.arange(n), 9)   # 0.1 steps give 1.2, not 1.2000000002
    values = []
    for tok in text.split(","):
        tok = tok.strip()
        if not tok:
            continue
        try:
            values.append(float(tok))
        except ValueError:
            raise CliError(f"{option}: {tok!r} is not a number ({GRID_HELP})") from None
    if not values:
        raise CliError(f"{option} is empty: {GRID_HELP}")
    return np.array(values)


def checked(option: str, check, *args, **kwargs):
    """``check(*args, **kwargs)``, its ValueError as a CliError naming ``option``."""
    try:
        return check(*args, **kwargs)
    except ValueError as exc:
        raise CliError(f"{option}: {exc}") from None


def add_cluster_args(group) -> None:
    from .._fields import FieldSpec
    from ._options import number_type, spec_range

    workers = FieldSpec(1, math.inf, integer=True)
    timeout = FieldSpec(0.0, 3600.0, "s", lo_open=True)
    group.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run the points on the dask cluster of this scheduler "
                            "(tcp://host:8786); needs the extra: pip install bearing-app[cluster]")
    group.add_argument("--workers", type=number_type("workers", workers), default=None,
                       metavar="N", help=f"run the points on a local dask cluster of N worker "
                                         f"processes, range {spec_range(workers)} (default: "
                                         "threads on every core, no dask needed)")
    group.add_argument("--timeout", type=number_type("timeout", timeout), default=10.0,
                       metavar="S", help=f"seconds to wait for --scheduler, range "
                                         f"{spec_range(timeout)}, default 10")


@contextlib.contextmanager
def open_executor(args):
    """None (local threads), or a dask Client closed (with its LocalCluster) afterwards."""
    if args.scheduler is not None and args.workers is not None:
        raise CliError("--scheduler and --workers both say where to run; give one of them")
    if args.scheduler is None and args.workers is None:
        yield None
        return
    from ..study.tasks import connect

    try:
        client = connect(scheduler=args.scheduler, workers=args.workers, timeout=args.timeout)
    except ImportError as exc:
        raise CliError(f"{'--scheduler' if args.scheduler else '--workers'}: {exc}") from None
    except ValueError as exc:
        raise CliError(f"--scheduler: {exc}") from None
    try:
        yield client
    finally:
        cluster = client.cluster if args.workers is not None else None
        client.close()
        if cluster is not None:
            cluster.close()
