"""The ``bearing-app`` command line.

Commands: ``simulate`` (one point → CSV), ``rqa`` (RQA of a point or of a signal file → JSON),
``sweep`` (RQA against clearance → CSV/JSON), ``clear-cache``, ``warmup`` and ``serve``.

Bad input exits with status 2 and one line on stderr that names the parameter and its range;
everything is validated before any computation starts, and nothing is written half-way
(outputs are written to a temporary file in the target directory and renamed).
A simulation that fails (e.g. the step budget runs out) exits with status 1, also writing nothing.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time

from .._io import atomic_write_text

__all__ = ["main", "build_parser", "read_signal"]

#: Most clearances a --ric-min/--ric-max/--ric-step grid may have (a typo guard: 0.0001 µm steps).
MAX_GRID_POINTS = 10_000


class _CliError(ValueError):
    """A user error: printed without traceback, exit status 2."""


class _Refuse(argparse.Action):
    """A hidden option that only explains why it does not apply (instead of 'unrecognized')."""

    def __init__(self, option_strings, dest, reason="", **kw):
        self.reason = reason
        super().__init__(option_strings, dest, nargs="?", help=argparse.SUPPRESS, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        parser.error(f"{option_string} is not an option of this command: {self.reason}")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (status 2), so every bad input reads the same way."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


# ----------------------------------------------------------------------------------------------
# Output
# ----------------------------------------------------------------------------------------------


def _check_output(path: str, extensions: tuple[str, ...] = ()) -> str:
    """Validate -o before any work: '-' or a file in an existing directory (with an allowed
    extension, if any are given). Returns the extension (lower case) or '-'."""
    if path == "-":
        return "-"
    ext = os.path.splitext(path)[1].lower()
    if extensions and ext not in extensions:
        raise _CliError(f"-o/--output = {path!r} must end in {' or '.join(extensions)} "
                        "(or be '-' for CSV on stdout)")
    if os.path.isdir(path):
        raise _CliError(f"-o/--output = {path!r} is a directory; give a file name")
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        raise _CliError(f"-o/--output = {path!r}: directory {d!r} does not exist")
    if not os.access(d, os.W_OK):
        raise _CliError(f"-o/--output = {path!r}: directory {d!r} is not writable")
    return ext


# ----------------------------------------------------------------------------------------------
# Option types: parse and range-check at parse time, so the message names the option
# ----------------------------------------------------------------------------------------------


def _range(spec) -> str:
    from .._validation import format_range
    return format_range(spec.lo, spec.hi, spec.lo_open, spec.hi_open)


def _unit(spec) -> str:
    return f" {spec.unit}" if spec.unit else ""


def _spec_type(name: str, spec):
    """An argparse type checking a value against a FieldSpec (range and integrality)."""
    def convert(text: str):
        try:
            value = int(text) if spec.integer else float(text)
        except ValueError:
            kind = "an integer" if spec.integer else "a number"
            raise argparse.ArgumentTypeError(
                f"{text!r} is not {kind}; allowed range {_range(spec)}{_unit(spec)}") from None
        try:
            return spec.check(name, value)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    convert.__name__ = name
    return convert


def _bounded(name: str, integer: bool, lo: float, hi: float = math.inf, *,
             lo_open: bool = False, hi_open: bool = False, unit: str = "", percent: bool = False):
    from .._validation import check_int, check_real
    from ..dynamics.params import FieldSpec
    spec = FieldSpec(lo, hi, unit, name, integer, lo_open, hi_open)

    def convert(text: str):
        t = text.strip()
        scale = 1.0
        if percent and t.endswith("%"):
            t, scale = t[:-1], 0.01
        try:
            value = int(t) if integer else float(t) * scale
        except ValueError:
            kind = "an integer" if integer else "a number"
            raise argparse.ArgumentTypeError(
                f"{text!r} is not {kind}; allowed range {_range(spec)}{_unit(spec)}") from None
        try:
            if integer:      # not spec.check: that takes int(hi), and hi may be inf
                return check_int(name, value, lo, hi, unit=unit)
            return check_real(name, value, lo, hi, lo_open=lo_open, hi_open=hi_open, unit=unit)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    convert.__name__ = name
    return convert


def _esc(text: str) -> str:
    """Escape % for argparse help strings."""
    return text.replace("%", "%%")


def _g(v) -> str:
    return f"{v:.6g}" if isinstance(v, float) else str(v)


# ----------------------------------------------------------------------------------------------
# Model, simulation and RQA options
# ----------------------------------------------------------------------------------------------

#: OperatingPoint fields a sweep sets itself (RIC from the grid, damping from the law).
_SWEPT = ("ric_um", "damping_ns_m")


def _add_model_args(p: argparse.ArgumentParser, exclude: tuple[str, ...] = (),
                    damping_law: bool = True) -> None:
    """Operating-point (engineering units) and SimConfig options, ranges from the field specs.

    Defaults are stored as None and filled in by :func:`_model_from_args`, so a command can tell
    which options were given (``rqa --signal`` refuses them)."""
    from ..dynamics.params import LAW_NAMES
    from ..dynamics.params import SimConfig, field_specs
    from ..dynamics.units import OperatingPoint

    g = p.add_argument_group("operating point (engineering units; defaults: the app's default point)")
    op = OperatingPoint()
    for name, spec in field_specs(OperatingPoint).items():
        if name in exclude:
            continue
        unit = f" [{spec.unit}]" if spec.unit else ""
        g.add_argument(f"--{name.replace('_', '-')}", type=_spec_type(name, spec), default=None,
                       metavar=("N" if spec.integer else "X"),
                       help=_esc(f"{spec.label}{unit}, range {_range(spec)}, "
                                 f"default {_g(getattr(op, name))}"))
    if damping_law:
        g.add_argument("--damping-law", default=None, choices=LAW_NAMES + ("variable",),
                       help="damping law evaluated at --ric-um instead of --damping-ns-m "
                            "(variable = stepped, the paper's law)")
    s = p.add_argument_group("simulation (dimensionless time, τ = ω0·t)")
    s.add_argument("--preset", choices=("default", "paper"), default=None,
                   help="sampling of the app's default point (Δτ, transient, N + (m − 1)τ "
                        "samples for N RQA vectors) or of the paper (Δτ = 0.01, N = 1500); "
                        "options given below override it; without it, SimConfig's defaults")
    cfg = SimConfig()
    for name, spec in field_specs(SimConfig).items():
        s.add_argument(f"--{name.replace('_', '-')}", type=_spec_type(name, spec), default=None,
                       metavar=("N" if spec.integer else "X"),
                       help=_esc(f"{spec.label}, range {_range(spec)}, "
                                 f"default {_g(getattr(cfg, name))}"))


def _model_option_names(exclude=()) -> list[str]:
    from ..dynamics.params import SimConfig, field_specs
    from ..dynamics.units import OperatingPoint
    return ([n for n in field_specs(OperatingPoint) if n not in exclude] + ["damping_law"]
            + ["preset"] + list(field_specs(SimConfig)))


def _given(args, names) -> list[str]:
    return [f"--{n.replace('_', '-')}" for n in names if getattr(args, n, None) is not None]


def _operating_point(args, exclude=()):
    from ..dynamics.params import field_specs
    from ..dynamics.units import OperatingPoint

    op = OperatingPoint()
    changes = {n: getattr(args, n) for n in field_specs(OperatingPoint)
               if n not in exclude and getattr(args, n, None) is not None}
    return op.replace(**changes)


def _sim_config(args):
    from ..dynamics.params import SimConfig, field_specs

    cfg = SimConfig()
    if getattr(args, "preset", None) is not None:
        from ..study.presets import PRESETS
        preset = PRESETS[args.preset]
        m = getattr(args, "m", preset.rqa.m)
        tau = getattr(args, "tau", preset.rqa.tau)
        cfg = preset.sim.replace(n_samples=preset.n_rp + (m - 1) * tau)
    return cfg.replace(**{n: getattr(args, n) for n in field_specs(SimConfig)
                          if getattr(args, n) is not None})


def _model_from_args(args):
    from ..dynamics.units import to_model

    if args.damping_law is not None and args.damping_ns_m is not None:
        raise _CliError("--damping-law and --damping-ns-m both set the damping; give one of them")
    op = _operating_point(args)
    params = to_model(op, damping=args.damping_law)
    return op, params, _sim_config(args)


def _add_rqa_args(p: argparse.ArgumentParser) -> None:
    from ..recurrence.conventions import CONVENTIONS, METRICS

    g = p.add_argument_group("recurrence analysis (docs/rqa.md; defaults: the paper's m = 5, τ = 5, "
                             "RR = 5 %)")
    g.add_argument("--m", type=_bounded("m", True, 1), default=5, metavar="N",
                   help="embedding dimension m, range [1, inf), default %(default)s")
    g.add_argument("--tau", type=_bounded("tau", True, 1), default=5, metavar="N",
                   help="embedding delay τ [samples], range [1, inf), default %(default)s")
    th = g.add_mutually_exclusive_group()
    th.add_argument("--rr", type=_bounded("rr", False, 0.0, 1.0, lo_open=True, hi_open=True,
                                          percent=True), default=None, metavar="Q",
                    help="fixed recurrence rate q (ε chosen per convention), range (0, 1), "
                         "as a fraction or a percentage (0.05 or 5%%); default 0.05")
    th.add_argument("--eps", type=_bounded("eps", False, 0.0, lo_open=True), default=None,
                    metavar="X",
                    help="fixed threshold ε instead of a fixed rate, range (0, inf), in units of "
                         "the series after z-scoring (if any)")
    g.add_argument("--metric", choices=METRICS, default="euclidean",
                   help="distance between embedded vectors, default %(default)s")
    g.add_argument("--theiler", type=_bounded("theiler", True, 0), default=1, metavar="N",
                   help="Theiler window w [samples], range [0, inf), default %(default)s")
    g.add_argument("--lmin", type=_bounded("lmin", True, 1), default=2, metavar="N",
                   help="shortest diagonal line, range [1, inf), default %(default)s")
    g.add_argument("--vmin", type=_bounded("vmin", True, 1), default=2, metavar="N",
                   help="shortest vertical line, range [1, inf), default %(default)s")
    g.add_argument("--convention", choices=tuple(CONVENTIONS), default="crp",
                   help="rule set: crp (CRP Toolbox crqa) or pyunicorn (pyunicorn 1.0), "
                        "default %(default)s")
    z = g.add_mutually_exclusive_group()
    z.add_argument("--zscore", dest="normalize", action="store_const", const=True, default=None,
                   help="z-score the series first (default for crp)")
    z.add_argument("--no-zscore", dest="normalize", action="store_const", const=False,
                   help="use the series as it is (default for pyunicorn)")


def _rqa_from_args(args):
    from ..recurrence.thresholds import FixedRecurrenceRate, FixedThreshold
    from ..recurrence.measures import RQASettings

    if args.eps is not None:
        threshold = FixedThreshold(args.eps)
    else:
        threshold = FixedRecurrenceRate(0.05 if args.rr is None else args.rr)
    return RQASettings(m=args.m, tau=args.tau, threshold=threshold, metric=args.metric,
                       theiler=args.theiler, lmin=args.lmin, vmin=args.vmin,
                       convention=args.convention, normalize=args.normalize)


def _open_cache(args):
    """A ResultCache on the configured directory, or None with --no-cache (a fresh object per
    command, so $BEARING_APP_CACHE_DIR is read when the command runs)."""
    if getattr(args, "no_cache", False):
        return None
    from ..study.cache import ResultCache
    return ResultCache()


# ----------------------------------------------------------------------------------------------
# Signal files
# ----------------------------------------------------------------------------------------------


def _float_or_none(cell: str):
    try:
        return float(cell)
    except ValueError:
        return None


def read_signal(path: str, column: str | None = None):
    """A 1-D float signal from a ``.npy`` file or a CSV with a header line.

    CSV: lines starting with ``#`` and blank lines are skipped; the first remaining line is the
    header; ``column`` names the column (default ``ax`` if present, else the first column whose
    cells are all numbers). Returns ``(x, info)``. Raises ValueError with the file and the line
    for unreadable, empty or NaN-containing input.
    """
    import numpy as np

    if path.lower().endswith(".npy"):
        if column is not None:
            raise _CliError("--column applies to CSV signals; a .npy signal is one 1-D array")
        try:
            x = np.load(path, allow_pickle=False)
        except OSError as exc:
            raise _CliError(f"--signal: cannot read {path!r}: {exc.strerror or exc}") from None
        except (ValueError, EOFError) as exc:
            why = ("it holds pickled data or is no .npy file at all; pickles are never loaded"
                   if "pickle" in str(exc) else str(exc))
            raise _CliError(f"--signal: {path!r} is not a readable .npy array ({why})") from None
        if not isinstance(x, np.ndarray):
            raise _CliError(f"--signal: {path!r} is not a single .npy array")
        if x.dtype.kind not in "biuf":
            raise _CliError(f"--signal: {path!r} holds {x.dtype} values; a real-valued "
                            "array is needed")
        if x.ndim != 1:
            raise _CliError(f"--signal: {path!r} has shape {x.shape}; a 1-D array is needed")
        x = x.astype(np.float64)
        info = {"file": path, "format": "npy", "column": None}
        where = lambda i: f"index {i}"  # noqa: E731
        what = "NaN or inf"
    else:
        x, info, where = _read_csv_signal(path, column)
        what = "NaN, inf or an empty cell"
    if x.size == 0:
        raise _CliError(f"--signal: {path!r} contains no samples")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        col = f" column {info['column']!r}" if info["column"] else ""
        raise _CliError(f"--signal: {path!r}{col} contains {what} "
                        f"({bad.size} of {x.size} samples, first at {where(int(bad[0]))}); "
                        "every sample must be a finite number")
    info["n_samples"] = int(x.size)
    return x, info


def _read_csv_signal(path: str, column: str | None):
    import numpy as np

    try:
        with open(path, encoding="utf-8", newline="") as f:
            text = f.read()
    except OSError as exc:
        raise _CliError(f"--signal: cannot read {path!r}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise _CliError(f"--signal: {path!r} is not a UTF-8 text (CSV) file; NumPy arrays "
                        "must be saved as .npy") from None
    numbered = [(no, line) for no, line in enumerate(text.splitlines(), 1)
                if line.strip() and not line.lstrip().startswith("#")]
    if not numbered:
        raise _CliError(f"--signal: {path!r} is empty (no header line and no samples)")
    rows = list(csv.reader([line for _, line in numbered]))
    header = [h.strip() for h in rows[0]]
    if all(_float_or_none(h) is not None for h in header):
        raise _CliError(f"--signal: {path!r} has no header line (line {numbered[0][0]} is "
                        "numbers); start the CSV with column names such as 'ax'")
    data = rows[1:]
    if not data:
        raise _CliError(f"--signal: {path!r} has a header but contains no samples")
    for (no, _), row in zip(numbered[1:], data):
        if len(row) != len(header):
            raise _CliError(f"--signal: {path!r} line {no} has {len(row)} fields, the header "
                            f"has {len(header)}")
    if column is not None:
        if column not in header:
            raise _CliError(f"--column = {column!r} is not a column of {path!r}; columns: "
                            f"{', '.join(header)}")
        k = header.index(column)
    elif "ax" in header:
        k = header.index("ax")
    else:
        numeric = [j for j in range(len(header))
                   if all(c.strip() == "" or _float_or_none(c) is not None
                          for c in (row[j] for row in data))]
        if not numeric:
            raise _CliError(f"--signal: {path!r} has no numeric column (columns: "
                            f"{', '.join(header)})")
        k = numeric[0]
    values = []
    for (no, _), row in zip(numbered[1:], data):
        cell = row[k].strip()
        v = math.nan if cell == "" else _float_or_none(cell)
        if v is None:
            raise _CliError(f"--signal: {path!r} line {no}, column {header[k]!r}: {cell!r} is "
                            "not a number")
        values.append(v)
    lines = [no for no, _ in numbered[1:]]
    info = {"file": path, "format": "csv", "column": header[k]}
    return np.array(values, dtype=np.float64), info, lambda i: f"line {lines[i]}"


# ----------------------------------------------------------------------------------------------
# Commands
# ----------------------------------------------------------------------------------------------


def _cmd_simulate(args) -> int:
    from .._version import __version__
    from ..dynamics.integrator import simulate
    from ..study.exports import trace_csv

    _check_output(args.output)
    op, params, config = _model_from_args(args)
    tr = simulate(params, config)
    if not tr.success:
        print(f"bearing-app simulate: simulation failed: {tr.message}", file=sys.stderr)
        return 1
    text = trace_csv(tr, [f"bearing_app {__version__} simulate: {params}", config, op])
    atomic_write_text(args.output, text)
    if args.output != "-":
        print(f"wrote {config.n_samples} samples to {args.output} "
              f"({tr.n_steps} steps, {tr.n_rhs} rhs calls)", file=sys.stderr)
    return 0


def _cmd_rqa(args) -> int:
    from ..study.exports import rqa_document, rqa_json

    _check_output(args.output)
    settings = _rqa_from_args(args)
    zscore = settings.rules.zscore if settings.normalize is None else settings.normalize
    if args.signal is not None:
        given = _given(args, _model_option_names())
        if given:
            raise _CliError(f"--signal cannot be combined with {', '.join(given)} (those "
                            "options describe a simulated point)")
        from ..recurrence.measures import rqa

        x, info = read_signal(args.signal, args.column)
        n_vec = settings.check_length(x.size)
        res = rqa(x, settings=settings)
        measures, eps = res.to_dict(), res.eps
        source = {"kind": "signal", **info}
    else:
        if args.column is not None:
            raise _CliError("--column needs --signal (it picks the column of a CSV signal)")
        from ..study.point import analyse_point

        op, params, config = _model_from_args(args)
        n_vec = settings.check_length(config.n_samples)
        point = analyse_point(params, config, settings, cache=_open_cache(args))
        if not point.success:
            print(f"bearing-app rqa: {point.message}", file=sys.stderr)
            return 1
        measures, eps = point.measures, point.eps
        source = {"kind": "simulation", "signal": "ax (vertical acceleration X″, "
                         "dimensionless)", "operating_point": op.to_dict(),
                         "damping_law": args.damping_law, "params": params.to_dict(),
                         "sim": config.to_dict(), "n_samples": config.n_samples,
                         "stats": point.stats}
    doc = rqa_document("rqa", source, settings, zscore, n_vec, eps, measures)
    atomic_write_text(args.output, rqa_json(doc))
    if args.output != "-":
        print(f"wrote the 13 measures to {args.output}", file=sys.stderr)
    return 0


def _parse_ric_list(text: str) -> list[float]:
    out = []
    for tok in text.replace(";", ",").split(","):
        tok = tok.strip()
        if not tok:
            continue
        try:
            out.append(float(tok))
        except ValueError:
            raise _CliError(f"--ric: {tok!r} is not a number (give clearances in µm, e.g. "
                            "--ric 1,2,5,10)") from None
    return out


def _grid_from_args(args):
    import numpy as np

    from ..dynamics.params import Bearing, ModelParams, field_specs
    from ..study.sweep import check_grid

    spec = field_specs(ModelParams)["ric"]
    x0 = Bearing().x0_um
    allowed = f"allowed range [{spec.lo * x0:g}, {spec.hi * x0:g}] µm"
    ranged = [n for n in ("ric_min", "ric_max", "ric_step") if getattr(args, n) is not None]
    if args.ric is not None:
        if ranged:
            raise _CliError(f"--ric cannot be combined with "
                            f"{', '.join('--' + n.replace('_', '-') for n in ranged)}")
        grid = _parse_ric_list(args.ric)
        if not grid:
            raise _CliError(f"--ric is empty: give at least one clearance in µm ({allowed})")
        try:
            return check_grid(grid)
        except ValueError as exc:
            raise _CliError(f"--ric: {exc}") from None
    lo = 1.0 if args.ric_min is None else args.ric_min
    hi = 50.0 if args.ric_max is None else args.ric_max
    step = 1.0 if args.ric_step is None else args.ric_step
    if hi < lo:
        raise _CliError(f"--ric-max = {hi:g} is below --ric-min = {lo:g}: the clearance grid is "
                        f"empty ({allowed})")
    n = int(math.floor((hi - lo) / step + 1e-9)) + 1
    if n > MAX_GRID_POINTS:
        raise _CliError(f"--ric-step = {step:g} gives {n} clearances from {lo:g} to {hi:g} µm; "
                        f"at most {MAX_GRID_POINTS} are allowed")
    grid = np.round(lo + step * np.arange(n), 9)      # 0.1 µm steps give 1.2, not 1.2000000002
    return check_grid(grid)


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


def _cmd_sweep(args) -> int:
    from ..study.sweep import sweep

    ext = _check_output(args.output, (".csv", ".json"))
    grid = _grid_from_args(args)
    exclude = _SWEPT
    op = _operating_point(args, exclude)
    from ..dynamics.units import to_model
    base = to_model(op)          # ric and c are replaced at each point
    config = _sim_config(args)
    settings = _rqa_from_args(args)
    bar = None if args.quiet else _ProgressBar(sys.stderr)
    t0 = time.perf_counter()
    try:
        res = sweep(grid, args.laws, base, config, settings, workers=args.workers,
                    cache=_open_cache(args), progress=bar)
    finally:
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - t0
    if ext == ".json":
        res.to_json(args.output)
    elif ext == ".csv":
        res.to_csv(args.output)
    else:
        sys.stdout.write(res.to_csv())
        sys.stdout.flush()
    if not args.quiet:
        failed = int((~res.columns["success"]).sum())
        where = "" if args.output == "-" else f"; wrote {args.output}"
        print(f"sweep: {len(res)} points ({len(res.laws)} law(s) × {len(grid)} clearances), "
              f"{failed} failed, {seconds:.2f} s{where}", file=sys.stderr)
    return 0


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


def _cmd_clear_cache(args) -> int:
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


def _cmd_warmup(args) -> int:
    from ..warmup import compile_bytecode, warm_up

    compile_bytecode()
    if not args.quiet:
        print("compiling / loading numba kernels:", file=sys.stderr)
    times = warm_up(verbose=not args.quiet)
    if not args.quiet:
        print(f"done in {sum(times.values()):.2f} s", file=sys.stderr)
    return 0


def _cmd_serve(args) -> int:
    from pathlib import Path

    from ..warmup import compile_bytecode

    compile_bytecode()   # the server imports every module: from .pyc, ~0.15 s sooner

    ui = Path(__file__).resolve().parent.parent / "ui"
    cmd = ["panel", "serve", str(ui / "serve_app.py"),
           "--port", str(args.port), "--address", args.address,
           "--num-threads", str(args.num_threads), "--setup", str(ui / "_setup.py"),
           "--index", "serve_app", "--liveness"]
    for origin in args.allow_websocket_origin or []:
        cmd += ["--allow-websocket-origin", origin]
    if args.show:
        cmd.append("--show")
    print(f"bearing-app serve: http://{args.address}:{args.port}/serve_app", file=sys.stderr)
    # `panel serve` in this process, not exec'ed: a second interpreter would start from
    # scratch and import NumPy again (~0.2 s of the server's start)
    from panel.command import main as panel_main

    sys.argv = cmd
    panel_main()
    return 0


# ----------------------------------------------------------------------------------------------
# Parser
# ----------------------------------------------------------------------------------------------

_EPILOG = ("Bad input (out-of-range values, empty or unsorted grids, unknown laws, unreadable "
           "signal files, conflicting options) exits with status 2 and writes nothing.")


def build_parser() -> argparse.ArgumentParser:
    from ..study.cache import ENV_VAR
    from ..dynamics.params import Bearing, ModelParams, field_specs

    parser = _Parser(
        prog="bearing-app",
        description="Radial internal clearance vs. vibration of a 6309 ball bearing: "
                    "simulate the 2-DOF Hertzian model, compute recurrence quantifiers.",
        epilog=_EPILOG)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("simulate", help="simulate one operating point, write a CSV",
                       description="Simulate one operating point; CSV columns t, x, y, ax, ay "
                                   "(dimensionless) next to t_s [s], x_um, y_um [µm], ax_m_s2, "
                                   "ay_m_s2 [m/s²], and the number of balls in contact.",
                       epilog=_EPILOG)
    _add_model_args(p)
    p.add_argument("-o", "--output", default="-", help="CSV file ('-' = stdout, the default)")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("rqa", help="RQA of a simulated point or of a signal file, write JSON",
                       description="The 13 RQA measures, ε and all settings as JSON, of the "
                                   "steady-state vertical acceleration of a simulated point, or "
                                   "of a signal file (--signal). NaN is written as null.",
                       epilog=_EPILOG)
    src = p.add_argument_group("signal file (instead of a simulation)")
    src.add_argument("--signal", metavar="FILE", default=None,
                     help="a .npy file holding a 1-D array, or a CSV with a header line (lines "
                          "starting with # are comments)")
    src.add_argument("--column", default=None,
                     help="CSV column to analyse; default: ax if present, else the first "
                          "numeric column")
    _add_model_args(p)
    _add_rqa_args(p)
    p.add_argument("--no-cache", action="store_true",
                   help=f"do not read or write the result cache (${ENV_VAR})")
    p.add_argument("-o", "--output", default="-", help="JSON file ('-' = stdout, the default)")
    p.set_defaults(func=_cmd_rqa)

    spec = field_specs(ModelParams)["ric"]
    x0 = Bearing().x0_um
    ric_range = f"[{spec.lo * x0:g}, {spec.hi * x0:g}]"
    um = _bounded("RIC", False, spec.lo * x0, spec.hi * x0, unit="µm")
    p = sub.add_parser("sweep", help="RQA measures against clearance for damping laws, "
                                     "write CSV/JSON",
                       description="For each damping law and clearance RIC of the grid, simulate "
                                   "(damping from the law at that RIC), take the vertical "
                                   "acceleration and run the RQA; one row per point. Points run "
                                   "in parallel and are cached.",
                       epilog=_EPILOG)
    g = p.add_argument_group("clearance grid (µm) and damping laws")
    g.add_argument("--ric-min", type=um, default=None, metavar="UM",
                   help=f"first clearance [µm], range {ric_range}, default 1")
    g.add_argument("--ric-max", type=um, default=None, metavar="UM",
                   help=f"last clearance [µm] (included if on the grid), range {ric_range}, "
                        "default 50")
    g.add_argument("--ric-step", type=_bounded("RIC step", False, 0.0, spec.hi * x0,
                                               lo_open=True, unit="µm"),
                   default=None, metavar="UM",
                   help=f"grid step [µm], range (0, {spec.hi * x0:g}], default 1")
    g.add_argument("--ric", default=None, metavar="LIST",
                   help=f"explicit clearances [µm], comma-separated, strictly increasing, each in "
                        f"{ric_range} (instead of --ric-min/--ric-max/--ric-step)")
    g.add_argument("--laws", type=_parse_laws, default=("constant", "stepped"), metavar="LIST",
                   help="comma-separated damping laws: constant, stepped (= variable), linear, "
                        "table; default constant,stepped")
    _add_model_args(p, exclude=_SWEPT, damping_law=False)
    for opt in ("--ric-um", "--damping-ns-m", "--damping-law"):
        p.add_argument(opt, action=_Refuse, dest="_refused",
                       reason="the sweep takes RIC from the grid (--ric-min/--ric-max/--ric-step "
                              "or --ric) and the damping from --laws")
    _add_rqa_args(p)
    r = p.add_argument_group("run and output")
    r.add_argument("-o", "--output", default="-",
                   help="output file, .csv or .json by extension ('-' = CSV on stdout, the "
                        "default)")
    r.add_argument("--workers", type=_bounded("workers", True, 1), default=None, metavar="N",
                   help=f"threads, range [1, inf), default all cores ({os.cpu_count() or 1})")
    r.add_argument("--no-cache", action="store_true",
                   help=f"do not read or write the result cache (${ENV_VAR})")
    r.add_argument("--quiet", action="store_true", help="no progress bar or summary on stderr")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("clear-cache", help="remove the on-disk result cache",
                       description=f"Remove every cached result from the cache directory "
                                   f"(${ENV_VAR}, else the user cache dir). numba's compiled "
                                   "kernels are not touched.")
    p.add_argument("--dry-run", action="store_true",
                   help="show where the cache is and how big, remove nothing")
    p.set_defaults(func=_cmd_clear_cache)

    p = sub.add_parser("serve", help="serve the app with panel serve (kernels warmed at start)")
    p.add_argument("--port", type=int, default=5006, help="port, default %(default)s")
    p.add_argument("--address", default="localhost", help="address to bind, default %(default)s")
    p.add_argument("--num-threads", type=int, default=4,
                   help="threads for session callbacks (kernels release the GIL), default %(default)s")
    p.add_argument("--allow-websocket-origin", action="append",
                   help="extra host[:port] allowed to connect (repeatable)")
    p.add_argument("--show", action="store_true", help="open a browser")
    p.set_defaults(func=_cmd_serve)

    p = sub.add_parser("warmup", help="compile and cache every numba kernel")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_warmup)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:        # --help (0) or a usage error (2; its line is printed)
        return exc.code if isinstance(exc.code, int) else 2
    try:
        return args.func(args)
    except (ValueError, _CliError) as exc:
        print(f"bearing-app {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\nbearing-app {args.command}: interrupted; nothing written", file=sys.stderr)
        return 130
    except OSError as exc:
        print(f"bearing-app {args.command}: error: {exc}", file=sys.stderr)
        return 1
