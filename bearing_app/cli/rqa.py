"""``bearing-app rqa``: the 13 RQA measures of a simulated point or of a signal file → JSON."""

from __future__ import annotations

import sys

from ._options import (EPILOG, CliError, add_cache, add_model_args, add_output, check_output,
                       given, model_from_args, model_option_names, number_type, open_cache,
                       spec_range)
from ._rqa_options import MAX_RQA_VECTORS, add_rqa_args, check_vectors, rqa_from_args

#: Options that only apply to a signal file.
_SIGNAL_ONLY = ("column", "start", "length")


def add_parser(sub) -> None:
    from ..study.signals import LENGTH, MAX_CSV_BYTES, START

    p = sub.add_parser("rqa", help="RQA of a simulated point or of a signal file, write JSON",
                       description="The 13 RQA measures, ε and all settings as JSON, of the "
                                   "steady-state vertical acceleration of a simulated point, or "
                                   "of a signal file (--signal). NaN is written as null.",
                       epilog=EPILOG)
    src = p.add_argument_group("signal file (instead of a simulation)")
    src.add_argument("--signal", metavar="FILE", default=None,
                     help="a .npy file holding a 1-D array, or a CSV with a header line (lines "
                          "starting with # are comments; delimiter , ; or tab; at most "
                          f"{MAX_CSV_BYTES / 1e6:g} MB)")
    src.add_argument("--column", default=None,
                     help="CSV column to analyse; default: ax if present, else the first "
                          "numeric column")
    src.add_argument("--start", type=number_type("start", START), default=None, metavar="N",
                     help=f"{START.label} [{START.unit}], range {spec_range(START)}, default 0")
    src.add_argument("--length", type=number_type("length", LENGTH), default=None,
                     metavar="N",
                     help=f"{LENGTH.label} [{LENGTH.unit}], range {spec_range(LENGTH)}, default "
                          f"to the end; one RQA takes at most {MAX_RQA_VECTORS} vectors, i.e. "
                          f"{MAX_RQA_VECTORS} + (m − 1)τ samples")
    add_model_args(p)
    add_rqa_args(p)
    add_cache(p)
    add_output(p, "JSON file ('-' = stdout, the default)")
    p.set_defaults(func=run)


def _signal_error(exc) -> CliError:
    """A SignalError under the name of the option at fault, as everywhere in the CLI."""
    if exc.argument in _SIGNAL_ONLY:
        return CliError(f"--{exc}")
    return CliError(f"--signal: {exc}")


def _window_text(path, sig, start, length) -> str:
    if start == 0 and length == sig.n_samples:
        return f"--signal {path!r} has {length} samples"
    return (f"the window of {length} samples from --start {start} of --signal {path!r} "
            f"({sig.n_samples} samples)")


def _signal(args, settings):
    """``(n_vectors, measures, eps, source)`` of the --signal file (or of its window)."""
    from ..study.signals import SignalError, open_signal

    given_ = given(args, model_option_names())
    if given_:
        raise CliError(f"--signal cannot be combined with {', '.join(given_)} (those "
                       "options describe a simulated point)")
    try:
        sig = open_signal(args.signal, args.column)
        start, length = sig.window(args.start or 0, args.length)
    except SignalError as exc:
        raise _signal_error(exc) from None
    n_vec = settings.check_length(length)
    check_vectors(n_vec, settings, _window_text(args.signal, sig, start, length),
                  lambda most: f"select a window with --start and --length (e.g. --start "
                               f"{start} --length {most})")
    try:
        x, info = sig.read(start, length)     # only the window is read from a .npy file
    except SignalError as exc:
        raise _signal_error(exc) from None
    from ..recurrence.measures import rqa    # numba: only once the input is known to be good

    res = rqa(x, settings=settings)
    return n_vec, res.to_dict(), res.eps, {"kind": "signal", **info}


def _simulation(args, settings):
    """``(n_vectors, measures, eps, source)`` of the simulated point, or None if it failed."""
    from ..study.point import analyse_point
    from ._messages import in_option_terms

    only = given(args, _SIGNAL_ONLY)
    if only:
        verb = "needs" if len(only) == 1 else "need"
        raise CliError(f"{', '.join(only)} {verb} --signal (they select the samples of a "
                       "signal file)")
    op, params, config, law = model_from_args(args, settings)
    n_vec = settings.check_length(config.n_samples)
    check_vectors(n_vec, settings, f"--n-samples {config.n_samples}",
                  lambda most: f"give at most --n-samples {most}")
    point = analyse_point(params, config, settings, cache=open_cache(args))
    if not point.success:
        print(f"bearing-app rqa: {in_option_terms(point.message)}", file=sys.stderr)
        return None
    source = {"kind": "simulation", "signal": "ax (vertical acceleration X″, dimensionless)",
              "operating_point": op.to_dict(),
              "damping_law": None if law is None else law.to_dict(),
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
