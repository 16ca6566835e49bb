"""``bearing-app diagnose``: which clearance would make a measured vibration (docs/diagnose.md)."""

from __future__ import annotations

import re
import sys

from ._options import EPILOG, CliError, add_cache, check_output, number_type, open_cache, spec_range

#: The core's parameter names → this command's options, for its messages.
_NAMES = {"fs_hz": "--fs-hz", "speed_rpm": "--speed-rpm", "load_n": "--load-n",
          "units": "--units", "windows": "--windows", "column": "--column", "bearing": "--bearing",
          "law": "--law", "rate_khz": "--rate-khz", "window_ms": "--window-ms",
          "z": "--z", "ball_diameter_mm": "--ball-mm", "pitch_diameter_mm": "--pitch-mm",
          "k_b": "--k-b", "mass_kg": "--mass-kg"}
#: The bearing's own setup: option → BearingType field.
_SETUP = (("--z", "z"), ("--ball-mm", "ball_diameter_mm"), ("--pitch-mm", "pitch_diameter_mm"),
          ("--k-b", "k_b"), ("--mass-kg", "mass_kg"))


def _specs():
    from .._fields import field_specs
    from ..dynamics.units import OperatingPoint
    from ..study.presets import DIAGNOSE_WINDOWS as WINDOWS
    from ..study.signal_checks import FS_HZ
    op = field_specs(OperatingPoint)
    return {"fs_hz": FS_HZ, "speed_rpm": op["speed_rpm"], "load_n": op["load_x_n"],
            "windows": WINDOWS}


def add_parser(sub) -> None:
    from ..dynamics.params import LAW_NAMES
    from ..study.bearings import BEARINGS
    from ..study.presets import DEFAULT_DIAGNOSE_WINDOWS as DEFAULT_WINDOWS
    from ..study.signals import MAX_CSV_BYTES

    p = sub.add_parser(
        "diagnose", help="posterior over the clearance of the bearing that made a signal",
        description="Compare the RQA windows of a measured vertical acceleration with simulated "
                    "ones over a fine clearance grid at the same bearing, speed and load; print "
                    "a one-paragraph summary (MAP, 90 % credible interval, class "
                    "probabilities, or that no simulated clearance resembles the signal). The "
                    "method is in docs/diagnose.md.", epilog=EPILOG)
    p.add_argument("file", metavar="FILE",
                   help=".npy (1-D), .wav (fs from the file) or CSV (one column, or named "
                        "columns with a header; a time column t_s/time gives fs; at most "
                        f"{MAX_CSV_BYTES / 1e6:g} MB)")
    specs = _specs()
    for name, required in (("fs_hz", False), ("speed_rpm", True), ("load_n", True)):
        spec = specs[name]
        extra = ", default: the file's (.wav or a CSV time column)" if name == "fs_hz" else ""
        p.add_argument(_NAMES[name], dest=name, type=number_type(name, spec), required=required,
                       metavar="X", help=f"{spec.label} [{spec.unit}], range {spec_range(spec)}"
                                         + extra)
    p.add_argument("--units", default="m/s2", choices=("m/s2", "g"),
                   help="unit of the samples (default m/s2)")
    p.add_argument("--column", default=None,
                   help="CSV column or WAV channel; default: ax if present, else the first "
                        "numeric column that is not time")
    p.add_argument("--law", default="stepped", choices=tuple(n for n in LAW_NAMES if n != "table"),
                   help="damping law of the simulated reference (default stepped)")
    p.add_argument("--bearing", default="6309", choices=tuple(BEARINGS),
                   help="bearing of the table, for its ISO 5753-1 clearance classes and its "
                        "published geometry (default 6309); the options below give what the "
                        "table lacks (bearing_app.study.bearings)")
    _add_setup(p)
    w = specs["windows"]
    p.add_argument("--windows", type=number_type("windows", w), default=None, metavar="K",
                   help=f"{w.label}, range {spec_range(w)}, default {DEFAULT_WINDOWS}")
    add_cache(p)
    p.add_argument("-o", "--output", default=None,
                   help="also write the diagnosis as JSON (every input, the posterior, each "
                        "window's quantifiers) to this file")
    p.add_argument("--report", default=None, metavar="ZIP",
                   help="also write a report zip: the figures as PNG, the settings, the "
                        "windows' RQA as CSV and the diagnosis as JSON, named by bearing, law "
                        "and RIC")
    p.set_defaults(func=run)


def _add_setup(p) -> None:
    from .._fields import field_specs
    from ..dynamics.params import Bearing
    from ..dynamics.sampling import RATE_KHZ, WINDOW_MS
    specs = field_specs(Bearing)
    for flag, name in _SETUP:
        spec = specs[name]
        p.add_argument(flag, dest=name, type=number_type(name, spec), default=None, metavar="X",
                       help=f"{spec.label} [{spec.unit or '-'}], range {spec_range(spec)}; "
                            "default: the table's")
    p.add_argument("--rate-khz", type=number_type("rate_khz", RATE_KHZ), default=None,
                   metavar="F", help="sampling rate of the model grid [kHz], range "
                                     f"{spec_range(RATE_KHZ)}; default: Δτ = 0.2 (≈ 11.1 kHz "
                                     "for the 6309); with --window-ms")
    p.add_argument("--window-ms", type=number_type("window_ms", WINDOW_MS), default=None,
                   metavar="T", help="length of one RQA window [ms], range "
                                     f"{spec_range(WINDOW_MS)}; default: N = 1500 vectors")


def _setup(args):
    """The bearing with the given setup, and the model grid (dt, n_rp, Sampling or None)."""
    from ..dynamics.sampling import from_model, from_rate
    from ..study.bearings import bearing_type
    from ..study.presets import DEFAULT
    bt = bearing_type(args.bearing).given(**{name: getattr(args, name) for _, name in _SETUP})
    if not bt.modelled:
        missing = [flag for flag, name in _SETUP if getattr(bt, name) is None]
        raise CliError(f"--bearing {bt.name}: {', '.join(missing)} must be given (the table "
                       "has its clearance classes but not its geometry, Hertz constant or mass)")
    bearing = bt.model()
    if args.rate_khz is None and args.window_ms is None:
        return bt, None, None, None
    st = DEFAULT.rqa
    base = from_model(DEFAULT.sim.dt, DEFAULT.n_rp + (st.m - 1) * st.tau, bearing)
    s = from_rate(base.rate_khz if args.rate_khz is None else args.rate_khz,
                  base.window_ms if args.window_ms is None else args.window_ms, bearing)
    n_rp = s.n_samples - (st.m - 1) * st.tau
    return bt, s.dt, n_rp, s


def _in_option_terms(message: str) -> str:
    for name, flag in _NAMES.items():
        message = re.sub(rf"(^|: |\()({re.escape(name)})\b( =| must| is| disagrees)",
                         rf"\g<1>{flag}\3", message)
    return message


def run(args) -> int:
    from ..study.signals import SignalError, load_signal

    if args.output is not None:
        check_output(args.output, (".json",))
    if args.report is not None:
        _check_report(args.report)
    try:
        bt, dt, n_rp, sampling = _setup(args)
    except ValueError as exc:
        raise CliError(_in_option_terms(str(exc))) from None
    if sampling is not None:
        print(f"model grid: {sampling.text()} ({n_rp} RQA vectors)", file=sys.stderr)
    try:
        x, fs, _ = load_signal(args.file, args.column, fs_hz=args.fs_hz, min_samples=2)
    except SignalError as exc:
        flag = "--column" if exc.argument == "column" else "FILE"
        raise CliError(f"{flag}: {_in_option_terms(str(exc))}") from None
    except ValueError as exc:
        raise CliError(_in_option_terms(str(exc))) from None
    from ..study.diagnose import diagnose      # numba and scipy: only once the input is good
    try:
        d = diagnose(x, fs, args.speed_rpm, args.load_n, units=args.units, law=args.law,
                     bearing=bt, windows=args.windows, dt=dt, n_rp=n_rp,
                     cache=open_cache(args) if not args.no_cache else None,
                     progress=_reference_bar())
    except ValueError as exc:
        text = _in_option_terms(str(exc))
        raise CliError(text if text.startswith("--") else f"FILE: {text}") from None
    d.inputs["file"] = args.file
    print(d.summary())
    if args.output is not None:
        d.to_json(args.output)
        print(f"wrote the diagnosis to {args.output}", file=sys.stderr)
    if args.report is not None:
        from ..study.report import write_report
        settings = {k: v for k, v in vars(args).items() if k != "func"}
        write_report(args.report, d, x, fs, {"command": "bearing-app diagnose", **settings})
        print(f"wrote the report to {args.report}", file=sys.stderr)
    return 0


def _reference_bar():
    """A progress bar on stderr for a reference that is computed (none for a cached one)."""
    from .sweep import _ProgressBar
    bar = _ProgressBar(sys.stderr, label="reference")
    started = []

    def progress(done: int, total: int) -> None:
        if done < total or started:
            started.append(True)
            bar(done, total)
    return progress


def _check_report(path: str) -> None:
    import os
    if not path.lower().endswith(".zip"):
        raise CliError(f"--report = {path!r} must end in .zip")
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        raise CliError(f"--report = {path!r}: the directory {d!r} does not exist")
