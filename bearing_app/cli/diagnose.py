"""``bearing-app diagnose``: which clearance would make a measured vibration (docs/diagnose.md)."""

from __future__ import annotations

import re
import sys

from ._options import EPILOG, CliError, add_cache, check_output, number_type, open_cache, spec_range

#: The core's parameter names → this command's options, for its messages.
_NAMES = {"fs_hz": "--fs-hz", "speed_rpm": "--speed-rpm", "load_n": "--load-n",
          "units": "--units", "windows": "--windows", "column": "--column", "bearing": "--bearing",
          "law": "--law"}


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
    modelled = tuple(n for n, b in BEARINGS.items() if b.k_b is not None and b.mass_kg is not None)
    p.add_argument("--bearing", default="6309", choices=modelled,
                   help="bearing (default 6309; the table's others lack a published Hertz "
                        "constant and mass, see bearing_app.study.bearings)")
    w = specs["windows"]
    p.add_argument("--windows", type=number_type("windows", w), default=None, metavar="K",
                   help=f"{w.label}, range {spec_range(w)}, default {DEFAULT_WINDOWS}")
    add_cache(p)
    p.add_argument("-o", "--output", default=None,
                   help="also write the diagnosis as JSON (every input, the posterior, each "
                        "window's quantifiers) to this file")
    p.set_defaults(func=run)


def _in_option_terms(message: str) -> str:
    for name, flag in _NAMES.items():
        message = re.sub(rf"(^|: |\()({re.escape(name)})\b( =| must| is| disagrees)",
                         rf"\g<1>{flag}\3", message)
    return message


def run(args) -> int:
    from ..study.signals import SignalError, load_signal

    if args.output is not None:
        check_output(args.output, (".json",))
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
                     bearing=args.bearing, windows=args.windows,
                     cache=open_cache(args) if not args.no_cache else None)
    except ValueError as exc:
        text = _in_option_terms(str(exc))
        raise CliError(text if text.startswith("--") else f"FILE: {text}") from None
    d.inputs["file"] = args.file
    print(d.summary())
    if args.output is not None:
        d.to_json(args.output)
        print(f"wrote the diagnosis to {args.output}", file=sys.stderr)
    return 0
