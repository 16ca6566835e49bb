"""``bearing-app map``: RQA, vibration and the section's distinct points over clearance × shaft
speed or clearance × load → long CSV / JSON."""

from __future__ import annotations

import sys
import time

from ._grid_options import (GRID_HELP, add_cluster_args, checked, is_grid, open_executor,
                            parse_grid)
from ._options import (EPILOG, SWEPT, CliError, Refuse, add_cache, add_model_args, add_output,
                       check_output, open_cache, operating_point, sim_config)
from ._rqa_options import add_rqa_args, check_vectors, rqa_from_args

#: Operating-point options the map sets itself: the clearance and speed or load are its axes.
MAPPED = (*SWEPT, "speed_rpm", "load_x_n")


def add_parser(sub) -> None:
    from ..study.presets import WINDOWS_SPEC
    from ._options import number_type, spec_range
    from .sweep import _laws_help, _parse_laws

    p = sub.add_parser("map", help="RQA, vibration and Poincaré points over clearance × speed "
                                   "or load, write CSV/JSON",
                       description="For each damping law, clearance and speed (or load) of the "
                                   "grids: the 13 RQA measures of the vertical acceleration, its "
                                   "RMS and peak, the fraction of samples with no ball in "
                                   "contact, and the number of distinct points of the "
                                   "shaft-period section. Points are cached; a sweep's points "
                                   "are reused.", epilog=EPILOG)
    g = p.add_argument_group("grids and damping laws")
    g.add_argument("--ric-um", required=True, metavar="GRID", help=f"clearances [µm]: {GRID_HELP}")
    g.add_argument("--speed-rpm", default=None, metavar="GRID|RPM",
                   help=f"shaft speeds [rpm]: {GRID_HELP}; or one speed, with a --load-n grid "
                        "(default: the preset's)")
    g.add_argument("--load-n", default=None, metavar="GRID|N",
                   help=f"vertical loads W_x [N]: {GRID_HELP}; or one load, with a "
                        "--speed-rpm grid (default: the preset's)")
    g.add_argument("--laws", type=_parse_laws, default=None, metavar="LIST", help=_laws_help())
    g.add_argument("--revolutions", type=int, default=None, metavar="N",
                   help="shaft revolutions of each point's section, default 32")
    g.add_argument("--tol-um", type=float, default=None, metavar="UM",
                   help="two section points closer than this in x and y are one, default 0.02")
    g.add_argument("--windows", type=number_type("--windows", WINDOWS_SPEC), default=1,
                   metavar="K",
                   help=f"{WINDOWS_SPEC.label}: consecutive windows of --n-samples after one "
                        f"transient, range {spec_range(WINDOWS_SPEC)} with K × n-samples within "
                        "--n-samples' range, default 1. K > 1: each cell is the mean over the "
                        "windows, and the output carries each quantity's spread (QUANTITY_std)")
    add_model_args(p, exclude=MAPPED, damping_law=False)
    for opt in ("--damping-ns-m", "--damping-law", "--load-x-n"):
        p.add_argument(opt, action=Refuse, dest="_refused",
                       reason="the map takes RIC, speed and load from its grids (--ric-um, "
                              "--speed-rpm, --load-n) and the damping from --laws")
    add_rqa_args(p)
    r = p.add_argument_group("run and output")
    add_output(r, "output file, .csv or .json by extension ('-' = CSV on stdout, the default)")
    add_cluster_args(r)
    add_cache(r)
    r.add_argument("--quiet", action="store_true", help="no progress bar or summary on stderr")
    p.set_defaults(func=run)


def _axes(args, bearing):
    """(ric grid, axis name, axis grid, fixed speed or load or None)."""
    from ..study.regime_map import check_axis
    from ..study.sweep import check_grid

    ric = checked("--ric-um", check_grid, parse_grid("--ric-um", args.ric_um), bearing)
    grids = [o for o, v in (("--speed-rpm", args.speed_rpm), ("--load-n", args.load_n))
             if is_grid(v)]
    if len(grids) != 1:
        raise CliError("give exactly one of --speed-rpm and --load-n as a grid "
                       f"({GRID_HELP}); now {'both are' if grids else 'neither is'}")
    axis = "speed_rpm" if grids[0] == "--speed-rpm" else "load_n"
    text, other = (args.speed_rpm, args.load_n) if axis == "speed_rpm" else (args.load_n, args.speed_rpm)
    values = checked(grids[0], check_axis, axis, parse_grid(grids[0], text), bearing)
    fixed = None if other is None else float(parse_grid("--load-n" if axis == "speed_rpm"
                                                        else "--speed-rpm", other)[0])
    return ric, axis, values, fixed


def run(args) -> int:
    from ..dynamics.params import Bearing
    from ..dynamics.units import to_model
    from ..study.presets import DEFAULT_LAWS
    from ..study.regime_map import DEFAULT_MAP_REVOLUTIONS, DEFAULT_TOL_UM, regime_map
    from .sweep import _ProgressBar

    ext = check_output(args.output, (".csv", ".json"))
    bearing = Bearing()
    ric, axis, values, fixed = _axes(args, bearing)
    op = operating_point(args, MAPPED)
    if fixed is not None:
        op = checked("--load-n" if axis == "speed_rpm" else "--speed-rpm", op.replace,
                     **{("load_x_n" if axis == "speed_rpm" else "speed_rpm"): fixed})
    base = to_model(op)
    settings = rqa_from_args(args)
    config = sim_config(args, settings)
    check_vectors(settings.check_length(config.n_samples), settings,
                  f"--n-samples {config.n_samples}",
                  lambda most: f"give at most --n-samples {most} (each point is one RQA)")
    from .sweep import _check_windows
    _check_windows(args, config)
    n = DEFAULT_MAP_REVOLUTIONS if args.revolutions is None else args.revolutions
    tol = DEFAULT_TOL_UM if args.tol_um is None else args.tol_um
    laws = DEFAULT_LAWS if args.laws is None else args.laws
    grid_kw = {axis: values}
    bar = None if args.quiet else _ProgressBar(sys.stderr, label="map")
    t0 = time.perf_counter()
    try:
        with open_executor(args) as executor:
            res = _run_map(regime_map, ric, grid_kw, laws, base, config, settings, executor,
                           bar, open_cache(args), n, tol, args.windows)
    finally:
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - t0
    _write(res, ext, args.output)
    if not args.quiet:
        cells = len(ric) * len(values) * len(res.laws)
        where = "" if args.output == "-" else f"; wrote {args.output}"
        print(f"map: {cells} points ({len(res.laws)} law(s) × {len(values)} {axis} × "
              f"{len(ric)} clearances), {seconds:.2f} s{where}", file=sys.stderr)
    return 0


def _run_map(regime_map, ric, grid_kw, laws, base, config, settings, executor, bar, cache, n,
             tol, windows):
    try:
        return regime_map(ric, **grid_kw, laws=laws, base=base, sim=config, rqa=settings,
                          executor=executor, progress=bar, cache=cache, n_revolutions=n,
                          tol_um=tol, windows=windows)
    except ValueError as exc:
        msg = str(exc)
        for api, opt in (("n_revolutions", "--revolutions"), ("tol_um", "--tol-um")):
            if msg.startswith(api):
                raise CliError(msg.replace(api, opt, 1)) from None
        raise


def _write(res, ext: str, output: str) -> None:
    if ext == ".json":
        res.to_json(output)
    elif ext == ".csv":
        res.to_csv(output)
    else:
        sys.stdout.write(res.to_csv())
        sys.stdout.flush()
