"""``bearing-app rqa``: the 13 RQA measures of a simulated point or of a signal file → JSON."""

from __future__ import annotations

import sys

from ._options import (EPILOG, CliError, add_cache, add_model_args, add_output, add_rqa_args,
                       check_output, given, model_from_args, model_option_names, open_cache,
                       rqa_from_args)


def add_parser(sub) -> None:
    p = sub.add_parser("rqa", help="RQA of a simulated point or of a signal file, write JSON",
                       description="The 13 RQA measures, ε and all settings as JSON, of the "
                                   "steady-state vertical acceleration of a simulated point, or "
                                   "of a signal file (--signal). NaN is written as null.",
                       epilog=EPILOG)
    src = p.add_argument_group("signal file (instead of a simulation)")
    src.add_argument("--signal", metavar="FILE", default=None,
                     help="a .npy file holding a 1-D array, or a CSV with a header line (lines "
                          "starting with # are comments)")
    src.add_argument("--column", default=None,
                     help="CSV column to analyse; default: ax if present, else the first "
                          "numeric column")
    add_model_args(p)
    add_rqa_args(p)
    add_cache(p)
    add_output(p, "JSON file ('-' = stdout, the default)")
    p.set_defaults(func=run)


def _signal(args, settings):
    """``(n_vectors, measures, eps, source)`` of the --signal file."""
    from ..recurrence.measures import rqa
    from ..study.signals import SignalError, read_signal

    given_ = given(args, model_option_names())
    if given_:
        raise CliError(f"--signal cannot be combined with {', '.join(given_)} (those "
                       "options describe a simulated point)")
    try:
        x, info = read_signal(args.signal, args.column)
    except SignalError as exc:       # name the option at fault, as everywhere in the CLI
        raise CliError(f"--{exc}" if exc.argument == "column" else f"--signal: {exc}") from None
    n_vec = settings.check_length(x.size)
    res = rqa(x, settings=settings)
    return n_vec, res.to_dict(), res.eps, {"kind": "signal", **info}


def _simulation(args, settings):
    """``(n_vectors, measures, eps, source)`` of the simulated point, or None if it failed."""
    from ..study.point import analyse_point
    from ._messages import in_option_terms

    if args.column is not None:
        raise CliError("--column needs --signal (it picks the column of a CSV signal)")
    op, params, config = model_from_args(args, settings)
    n_vec = settings.check_length(config.n_samples)
    point = analyse_point(params, config, settings, cache=open_cache(args))
    if not point.success:
        print(f"bearing-app rqa: {in_option_terms(point.message)}", file=sys.stderr)
        return None
    source = {"kind": "simulation", "signal": "ax (vertical acceleration X″, dimensionless)",
              "operating_point": op.to_dict(), "damping_law": args.damping_law,
              "params": params.to_dict(), "sim": config.to_dict(),
              "n_samples": config.n_samples, "stats": point.stats}
    return n_vec, point.measures, point.eps, source


def run(args) -> int:
    from .._io import atomic_write_text
    from ..study.exports import rqa_document, rqa_json

    check_output(args.output)
    settings = rqa_from_args(args)
    zscore = settings.rules.zscore if settings.normalize is None else settings.normalize
    result = (_signal if args.signal is not None else _simulation)(args, settings)
    if result is None:
        return 1
    n_vec, measures, eps, source = result
    doc = rqa_document("rqa", source, settings, zscore, n_vec, eps, measures)
    atomic_write_text(args.output, rqa_json(doc))
    if args.output != "-":
        print(f"wrote the 13 measures to {args.output}", file=sys.stderr)
    return 0
