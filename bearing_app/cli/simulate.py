"""``bearing-app simulate``: one operating point → its trace as CSV."""

from __future__ import annotations

import sys

from ._options import EPILOG, add_model_args, add_output, check_output, model_from_args


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="simulate one operating point, write a CSV",
                       description="Simulate one operating point; CSV columns t, x, y, ax, ay "
                                   "(dimensionless) next to t_s [s], x_um, y_um [µm], ax_m_s2, "
                                   "ay_m_s2 [m/s²], and the number of balls in contact.",
                       epilog=EPILOG)
    add_model_args(p)
    add_output(p, "CSV file ('-' = stdout, the default)")
    p.set_defaults(func=run)


def run(args) -> int:
    from .._io import atomic_write_text
    from .._version import __version__
    from ..dynamics.integrator import simulate
    from ..study.exports import trace_csv

    check_output(args.output)
    op, params, config, law = model_from_args(args)
    tr = simulate(params, config)
    if not tr.success:
        print(f"bearing-app simulate: simulation failed: {tr.message}", file=sys.stderr)
        return 1
    damping = ([] if law is None else
               [f"damping: {law.describe()}, at RIC = {op.ric_um:g} µm c̃ = {params.c:g}"])
    text = trace_csv(tr, [f"bearing_app {__version__} simulate: {params}", config, op,
                          *damping])
    atomic_write_text(args.output, text)
    if args.output != "-":
        print(f"wrote {config.n_samples} samples to {args.output} "
              f"({tr.n_steps} steps, {tr.n_rhs} rhs calls)", file=sys.stderr)
    return 0
