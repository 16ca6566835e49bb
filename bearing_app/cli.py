"""The ``bearing-app`` command line.

Bad input exits with status 2 and one line on stderr that names the parameter and its range;
nothing is written half-way (outputs are written to a temporary file and renamed).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile

__all__ = ["main"]


class _CliError(Exception):
    """A user error: printed without traceback, exit status 2."""


def _atomic_write_text(path: str, text: str) -> None:
    if path == "-":
        sys.stdout.write(text)
        return
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".tmp-", suffix=os.path.basename(path))
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _add_model_args(p: argparse.ArgumentParser) -> None:
    from .params import SimConfig, field_specs
    from .units import OperatingPoint

    g = p.add_argument_group("operating point (engineering units; defaults: the app's default point)")
    op = OperatingPoint()
    for name, spec in field_specs(OperatingPoint).items():
        typ = int if spec.integer else float
        unit = f" [{spec.unit}]" if spec.unit else ""
        g.add_argument(f"--{name.replace('_', '-')}", type=typ, default=getattr(op, name),
                       help=f"{spec.label}{unit}, default %(default).6g")
    g.add_argument("--damping-law", default=None,
                   help="damping law evaluated at --ric-um instead of --damping-ns-m: "
                        "constant | stepped | linear")
    s = p.add_argument_group("simulation (dimensionless time)")
    cfg = SimConfig()
    for name, spec in field_specs(SimConfig).items():
        typ = int if spec.integer else float
        s.add_argument(f"--{name.replace('_', '-')}", type=typ, default=getattr(cfg, name),
                       help=f"{spec.label}, range {_range(spec)}, default %(default)s")


def _range(spec) -> str:
    from ._validation import format_range
    return format_range(spec.lo, spec.hi, spec.lo_open, spec.hi_open)


def _model_from_args(args):
    from .params import SimConfig, field_specs
    from .units import OperatingPoint, to_model

    op = OperatingPoint(**{n: getattr(args, n) for n in field_specs(OperatingPoint)})
    params = to_model(op, damping=args.damping_law)
    config = SimConfig(**{n: getattr(args, n) for n in field_specs(SimConfig)})
    return op, params, config


def _cmd_simulate(args) -> int:
    import numpy as np

    from .simulate import simulate

    op, params, config = _model_from_args(args)
    tr = simulate(params, config)
    if not tr.success:
        print(f"bearing-app simulate: simulation failed: {tr.message}", file=sys.stderr)
        return 1
    si = tr.physical()
    cols = {"t": tr.t, "t_s": si["t_s"], "x": tr.x, "x_um": si["x_um"], "y": tr.y,
            "y_um": si["y_um"], "ax": tr.ax, "ax_m_s2": si["ax_m_s2"], "ay": tr.ay,
            "ay_m_s2": si["ay_m_s2"], "contacts": tr.contacts}
    header = ",".join(cols)
    data = np.column_stack([np.asarray(v, dtype=float) for v in cols.values()])
    import io
    buf = io.StringIO()
    buf.write(f"# bearing_app simulate: {params}\n# {config}\n")
    np.savetxt(buf, data, delimiter=",", header=header, comments="", fmt="%.10g")
    _atomic_write_text(args.output, buf.getvalue())
    if args.output != "-":
        print(f"wrote {config.n_samples} samples to {args.output} "
              f"({tr.n_steps} steps, {tr.n_rhs} rhs calls)", file=sys.stderr)
    return 0


def _cmd_warmup(args) -> int:
    from .warmup import warm_up

    if not args.quiet:
        print("compiling / loading numba kernels:", file=sys.stderr)
    times = warm_up(verbose=not args.quiet)
    if not args.quiet:
        print(f"done in {sum(times.values()):.2f} s", file=sys.stderr)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bearing-app",
        description="Radial internal clearance vs. vibration of a 6309 ball bearing: "
                    "simulate the 2-DOF Hertzian model, compute recurrence quantifiers.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="simulate one operating point, write a CSV",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    _add_model_args(p)
    p.add_argument("-o", "--output", default="-", help="CSV file ('-' = stdout)")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("warmup", help="compile and cache every numba kernel")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_warmup)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, _CliError) as exc:
        print(f"bearing-app {args.command}: error: {exc}", file=sys.stderr)
        return 2
