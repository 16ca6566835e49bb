"""``bearing-app sweep``: the RQA measures against clearance for damping laws → CSV/JSON."""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

from ._options import (EPILOG, SWEPT, CliError, Refuse, add_cache, add_model_args, add_output,
                       add_table_arg, check_output, number_type, operating_point, open_cache,
                       sim_config, spec_range)
from ._rqa_options import add_rqa_args, check_vectors, rqa_from_args

#: Most clearances a --ric-min/--ric-max/--ric-step grid may have (a typo guard: 0.0001 µm steps).
MAX_GRID_POINTS = 10_000


def _grid_specs():
    """FieldSpecs of a clearance and of the grid step in µm: ModelParams.ric's bounds times x0
    (the range check_grid applies)."""
    from ..dynamics.params import Bearing, FieldSpec, ModelParams, field_specs

    spec = field_specs(ModelParams)["ric"]
    x0 = Bearing().x0_um
    ric = FieldSpec(spec.lo * x0, spec.hi * x0, "µm", "RIC")
    return ric, FieldSpec(0.0, ric.hi, "µm", "RIC step", lo_open=True)


def _default_grid() -> tuple[float, float, float]:
    """First and last clearance and the step (µm) of the sweep's DEFAULT_GRID_UM."""
    from ..study.presets import DEFAULT_GRID_UM as grid

    return grid[0], grid[-1], (grid[-1] - grid[0]) / (len(grid) - 1)


def _laws_help() -> str:
    from ..dynamics.params import LAW_NAMES
    from ..study.presets import DEFAULT_LAWS

    names = ", ".join(f"{n} (= variable)" if n == "stepped" else n for n in LAW_NAMES)
    return f"comma-separated damping laws: {names}; default {','.join(DEFAULT_LAWS)}"


def add_parser(sub) -> None:
    from ..dynamics.params import FieldSpec

    p = sub.add_parser("sweep", help="RQA measures against clearance for damping laws, "
                                     "write CSV/JSON",
                       description="For each damping law and clearance RIC of the grid, simulate "
                                   "(damping from the law at that RIC), take the vertical "
                                   "acceleration and run the RQA; one row per point. Points run "
                                   "in parallel and are cached.",
                       epilog=EPILOG)
    ric, step = _grid_specs()
    rng = spec_range(ric)
    g = p.add_argument_group("clearance grid (µm) and damping laws")
    first, last, every = _default_grid()
    g.add_argument("--ric-min", type=number_type("RIC", ric), default=None, metavar="UM",
                   help=f"first clearance [µm], range {rng}, default {first:g}")
    g.add_argument("--ric-max", type=number_type("RIC", ric), default=None, metavar="UM",
                   help=f"last clearance [µm] (included if on the grid), range {rng}, "
                        f"default {last:g}")
    g.add_argument("--ric-step", type=number_type("RIC step", step), default=None, metavar="UM",
                   help=f"grid step [µm], range {spec_range(step)}, default {every:g}")
    g.add_argument("--ric", default=None, metavar="LIST",
                   help=f"explicit clearances [µm], comma-separated, strictly increasing, each in "
                        f"{rng} (instead of --ric-min/--ric-max/--ric-step)")
    g.add_argument("--laws", type=_parse_laws, default=None, metavar="LIST", help=_laws_help())
    add_table_arg(g, "table in --laws")
    add_model_args(p, exclude=SWEPT, damping_law=False)
    for opt in ("--ric-um", "--damping-ns-m", "--damping-law"):
        p.add_argument(opt, action=Refuse, dest="_refused",
                       reason="the sweep takes RIC from the grid (--ric-min/--ric-max/--ric-step "
                              "or --ric) and the damping from --laws")
    add_rqa_args(p)
    r = p.add_argument_group("run and output")
    add_output(r, "output file, .csv or .json by extension ('-' = CSV on stdout, the default)")
    workers = FieldSpec(1, math.inf, integer=True)
    r.add_argument("--workers", type=number_type("workers", workers), default=None, metavar="N",
                   help=f"threads, range {spec_range(workers)}, default all cores "
                        f"({os.cpu_count() or 1})")
    _add_window_args(p)
    add_cache(r)
    r.add_argument("--quiet", action="store_true", help="no progress bar or summary on stderr")
    p.set_defaults(func=run)


def _add_window_args(p) -> None:
    from ..recurrence.settings import SURROGATE_SPECS
    from ..study.presets import WINDOWS_SPEC

    g = p.add_argument_group("windows and surrogates (docs/rqa.md §5)")
    sur, seed = SURROGATE_SPECS["n_surrogates"], SURROGATE_SPECS["seed"]
    g.add_argument("--windows", type=number_type("--windows", WINDOWS_SPEC), default=1,
                   metavar="K",
                   help=f"{WINDOWS_SPEC.label}: consecutive windows of --n-samples after one "
                        f"transient, range {spec_range(WINDOWS_SPEC)} with K × n-samples within "
                        f"--n-samples' range, default 1. K > 1 adds the summary over windows and "
                        f"the η² table; a CSV output gets them as NAME.summary.csv and "
                        f"NAME.windows.csv beside it")
    g.add_argument("--surrogates", type=number_type("--surrogates", sur), default=0,
                   metavar="S",
                   help=f"{sur.label} (iAAFT), range {spec_range(sur)}, default 0 (none); "
                        f"19 gives a 5–95 %% band (NAME.surrogates.csv beside a CSV output)")
    g.add_argument("--seed", type=number_type("--seed", seed), default=0, metavar="INT",
                   help=f"{seed.label}, range {spec_range(seed)}, default 0")


def _parse_laws(text: str) -> tuple[str, ...]:
    from ..dynamics.damping import LAW_NAMES, as_law

    names = tuple(t.strip() for t in text.split(",") if t.strip())
    if not names:
        raise argparse.ArgumentTypeError(
            f"give at least one damping law: {', '.join(LAW_NAMES + ('variable',))}")
    for name in names:
        try:
            as_law(name)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    return names


def _laws(args) -> tuple:
    """The laws to sweep, the table law with the points of --table."""
    from ..study.presets import DEFAULT_LAWS

    laws = DEFAULT_LAWS if args.laws is None else args.laws
    if args.table is None:
        return laws
    if "table" not in laws:
        raise CliError("--table gives the points of the table law; it needs table in --laws "
                       f"(now {','.join(laws)})")
    return tuple(args.table if name == "table" else name for name in laws)


def _parse_ric_list(text: str) -> list[float]:
    out = []
    for tok in text.replace(";", ",").split(","):
        tok = tok.strip()
        if not tok:
            continue
        try:
            out.append(float(tok))
        except ValueError:
            raise CliError(f"--ric: {tok!r} is not a number (give clearances in µm, e.g. "
                           "--ric 1,2,5,10)") from None
    return out


def _grid_from_args(args):
    import numpy as np

    from ..study.sweep import check_grid

    allowed = f"allowed range {spec_range(_grid_specs()[0])} µm"
    ranged = [n for n in ("ric_min", "ric_max", "ric_step") if getattr(args, n) is not None]
    if args.ric is not None:
        if ranged:
            raise CliError(f"--ric cannot be combined with "
                           f"{', '.join('--' + n.replace('_', '-') for n in ranged)}")
        grid = _parse_ric_list(args.ric)
        if not grid:
            raise CliError(f"--ric is empty: give at least one clearance in µm ({allowed})")
        try:
            return check_grid(grid)
        except ValueError as exc:
            from ._messages import in_option_terms

            raise CliError(f"--ric: {in_option_terms(str(exc))}") from None
    lo, hi, step = (d if v is None else v for v, d in
                    zip((args.ric_min, args.ric_max, args.ric_step), _default_grid()))
    if hi < lo:
        raise CliError(f"--ric-max = {hi:g} is below --ric-min = {lo:g}: the clearance grid is "
                       f"empty ({allowed})")
    n = int(math.floor((hi - lo) / step + 1e-9)) + 1
    if n > MAX_GRID_POINTS:
        raise CliError(f"--ric-step = {step:g} gives {n} clearances from {lo:g} to {hi:g} µm; "
                       f"at most {MAX_GRID_POINTS} are allowed")
    grid = np.round(lo + step * np.arange(n), 9)      # 0.1 µm steps give 1.2, not 1.2000000002
    return check_grid(grid)


class _ProgressBar:
    """``label [#####-----] done/total  elapsed``, redrawn in place with ``\\r`` on a stream.

    Plain text (no TTY needed); redrawn at most every ``interval`` seconds, and at the end."""

    def __init__(self, stream, label: str = "sweep", width: int = 30, interval: float = 0.1):
        self.stream, self.label, self.width, self.interval = stream, label, width, interval
        self.t0 = time.perf_counter()
        self._last = -math.inf
        self._open = False

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        if done < total and now - self._last < self.interval:
            return
        self._last = now
        k = int(self.width * done / total) if total else self.width
        elapsed = now - self.t0
        eta = f", {elapsed / done * (total - done):.1f} s left" if 0 < done < total else ""
        self.stream.write(f"\r{self.label} [{'#' * k}{'-' * (self.width - k)}] "
                          f"{done}/{total}  {elapsed:.1f} s{eta}   ")
        self._open = True
        if done >= total:
            self.close()
        else:
            self.stream.flush()

    def close(self) -> None:
        if self._open:
            self.stream.write("\n")
            self.stream.flush()
            self._open = False


def run(args) -> int:
    from ..dynamics.units import to_model
    from ..study.sweep import sweep

    ext = check_output(args.output, (".csv", ".json"))
    grid = _grid_from_args(args)
    base = to_model(operating_point(args, SWEPT))     # ric and c are replaced at each point
    settings = rqa_from_args(args)
    config = sim_config(args, settings)
    check_vectors(settings.check_length(config.n_samples), settings,
                  f"--n-samples {config.n_samples}",
                  lambda most: f"give at most --n-samples {most} (each point is one RQA)")
    laws = _laws(args)
    _check_windows(args, config)
    bar = None if args.quiet else _ProgressBar(sys.stderr)
    t0 = time.perf_counter()
    try:
        res = sweep(grid, laws, base, config, settings, workers=args.workers,
                    cache=open_cache(args), progress=bar, windows=args.windows,
                    surrogates=args.surrogates, seed=args.seed)
    finally:
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - t0
    written = _write(res, args.output, ext)
    if not args.quiet:
        failed = int((~res.columns["success"]).sum())
        where = "" if not written else f"; wrote {', '.join(written)}"
        windows = "" if args.windows == 1 else f", {args.windows} windows each"
        print(f"sweep: {len(res)} points ({len(res.laws)} law(s) × {len(grid)} clearances"
              f"{windows}), {failed} failed, {seconds:.2f} s{where}", file=sys.stderr)
        if args.windows > 1:
            _print_explained(res)
    return 0


def _check_windows(args, config) -> None:
    from ..study.windows import check_windows

    try:
        check_windows(args.windows, config.n_samples)
    except ValueError as exc:
        raise CliError(f"--{exc} (with --n-samples {config.n_samples})") from None


def _write(res, output: str, ext: str) -> list[str]:
    """Write the result; a CSV gets the other tables beside it. Returns the files written."""
    if ext == ".json":
        res.to_json(output)
        return [output]
    if ext != ".csv":
        sys.stdout.write(res.to_csv())
        sys.stdout.flush()
        return []
    stem = output[: -len(ext)]
    tables = (["summary", "windows"] if res.n_windows > 1 or res.n_surrogates else []) + \
        (["surrogates"] if res.n_surrogates else [])
    res.to_csv(output)
    for name in tables:
        res.to_csv(f"{stem}.{name}.csv", table=name)
    return [output, *(f"{stem}.{name}.csv" for name in tables)]


def _print_explained(res) -> None:
    """The three measures with the largest η² per law, on stderr."""
    import math

    by_law: dict[str, list] = {}
    for e in res.explained_table():
        by_law.setdefault(e.law, []).append(e)
    for law, rows in by_law.items():
        top = [f"{e.measure} {e.eta2:.2f} [{e.eta2_lo:.2f}, {e.eta2_hi:.2f}]" for e in rows[:3]
               if math.isfinite(e.eta2)]
        floor = f" (window noise alone: {rows[0].eta2_null:.2f})" if top else ""
        print(f"η² (share that is clearance, 90 % interval), {law}: "
              f"{', '.join(top) or 'undefined'}{floor}", file=sys.stderr)
