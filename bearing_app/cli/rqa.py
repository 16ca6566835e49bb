"""``bearing-app rqa``: the 13 RQA measures (or those of --measures) of a simulated point or of
a signal file → JSON; refused before it starts if it would need more memory than the machine
has or more time than --max-seconds (docs/rqa.md §6)."""

from __future__ import annotations

import sys

from ._options import (EPILOG, CliError, add_cache, add_model_args, add_output, check_output,
                       given, model_from_args, model_option_names, number_type, open_cache,
                       spec_range)
from ._rqa_cost import add_cost_args, check_cost, progress
from ._rqa_options import add_rqa_args, rqa_from_args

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
                          "to the end; an RQA is refused if it would take more memory than the "
                          "machine has, or longer than --max-seconds")
    add_model_args(p)
    add_rqa_args(p)
    add_cost_args(p)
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
    cost = check_cost(length, settings, args.measures, args.max_seconds,
                      _window_text(args.signal, sig, start, length))
    try:
        x, info = sig.read(start, length)     # only the window is read from a .npy file
    except SignalError as exc:
        raise _signal_error(exc) from None
    from ..recurrence.measures import rqa    # numba: only once the input is known to be good

    with progress(cost.seconds):
        res = rqa(x, settings=settings, measures=args.measures)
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
    cost = check_cost(config.n_samples, settings, None, args.max_seconds,
                      f"--n-samples {config.n_samples}")
    with progress(cost.seconds):             # a point is analysed (and cached) in full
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
    from ..recurrence.measures import MEASURES
    from ..study.exports import rqa_document, rqa_json

    check_output(args.output)
    settings = rqa_from_args(args)
    zscore = settings.rules.zscore if settings.normalize is None else settings.normalize
    result = (_signal if args.signal is not None else _simulation)(args, settings)
    if result is None:
        return 1
    n_vec, measures, eps, source = result
    asked = args.measures or MEASURES
    doc = rqa_document("rqa", source, settings, zscore, n_vec, eps,
                       {k: measures.get(k) for k in MEASURES})
    if len(asked) < len(MEASURES):           # absent, and listed: not NaN (docs/rqa.md §6)
        doc["measures"] = {k: doc["measures"][k] for k in asked}
        doc["not_computed"] = [k for k in MEASURES if k not in asked]
    atomic_write_text(args.output, rqa_json(doc))
    if args.output != "-":
        what = "the 13 measures" if len(asked) == len(MEASURES) else ", ".join(asked)
        print(f"wrote {what} to {args.output}", file=sys.stderr)
    return 0
