"""``bearing-app bifurcation``: the shaft-period section at each clearance → long CSV / JSON."""

from __future__ import annotations

import sys
import time

from ._grid_options import GRID_HELP, add_cluster_args, checked, open_executor, parse_grid
from ._options import (EPILOG, SWEPT, Refuse, add_cache, add_model_args, add_output,
                       check_output, open_cache, operating_point, sim_config)


def add_parser(sub) -> None:
    from ..dynamics.params import LAW_NAMES

    p = sub.add_parser("bifurcation", help="Poincaré section once per shaft revolution at each "
                                           "clearance (bifurcation diagram), write CSV/JSON",
                       description="For each clearance of the grid: x and y once per shaft "
                                   "revolution after the transient, the number of distinct "
                                   "points and the regime it suggests (period-n, or "
                                   "quasi-periodic or chaotic). One row per section point. "
                                   "Sections are cached.", epilog=EPILOG)
    g = p.add_argument_group("grid, damping law and section")
    g.add_argument("--ric-um", required=True, metavar="GRID", help=f"clearances [µm]: {GRID_HELP}")
    g.add_argument("--law", default="stepped", choices=LAW_NAMES[:3] + ("variable",),
                   help="damping law, default stepped (= variable)")
    g.add_argument("--revolutions", type=int, default=200, metavar="N",
                   help="shaft revolutions per clearance, default 200")
    g.add_argument("--tol-um", type=float, default=None, metavar="UM",
                   help="two section points closer than this in x and y are one, default 0.02")
    add_model_args(p, exclude=SWEPT, damping_law=False)
    for opt in ("--damping-ns-m", "--damping-law"):
        p.add_argument(opt, action=Refuse, dest="_refused",
                       reason="the diagram takes RIC from --ric-um and the damping from --law")
    r = p.add_argument_group("run and output")
    add_output(r, "output file, .csv or .json by extension ('-' = CSV on stdout, the default)")
    add_cluster_args(r)
    add_cache(r)
    r.add_argument("--quiet", action="store_true", help="no progress bar or summary on stderr")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..dynamics.units import to_model
    from ..study.bifurcation import DEFAULT_TOL_UM, bifurcation
    from ..study.sweep import check_grid
    from ._options import CliError
    from .sweep import _ProgressBar

    ext = check_output(args.output, (".csv", ".json"))
    ric = checked("--ric-um", check_grid, parse_grid("--ric-um", args.ric_um))
    base = to_model(operating_point(args, SWEPT))
    config = sim_config(args)
    tol = DEFAULT_TOL_UM if args.tol_um is None else args.tol_um
    bar = None if args.quiet else _ProgressBar(sys.stderr, label="bifurcation")
    t0 = time.perf_counter()
    try:
        with open_executor(args) as executor:
            try:
                res = bifurcation(ric, args.law, base, config, n_revolutions=args.revolutions,
                                  tol_um=tol, executor=executor, progress=bar,
                                  cache=open_cache(args))
            except ValueError as exc:
                msg = str(exc)
                for api, opt in (("n_revolutions", "--revolutions"), ("tol_um", "--tol-um"),
                                 ("base.omega", "--speed-rpm (as ω̃)")):
                    if msg.startswith(api):
                        raise CliError(msg.replace(api, opt, 1)) from None
                raise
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
        regimes = ", ".join(f"{r}: {int((res.regime == r).sum())}"
                            for r in dict.fromkeys(res.regime.tolist()))
        where = "" if args.output == "-" else f"; wrote {args.output}"
        print(f"bifurcation: {len(ric)} clearances × {args.revolutions} revolutions ({regimes}), "
              f"{seconds:.2f} s{where}", file=sys.stderr)
    return 0
