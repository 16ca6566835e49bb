"""The recurrence-analysis options (ranges from RQASettings' and the thresholds' FieldSpecs,
defaults from the preset) and the limit on the size of one RQA."""

from __future__ import annotations

import argparse

from ._options import CliError, _esc, _flag, number_type, preset, spec_range

__all__ = ["MAX_RQA_VECTORS", "check_vectors", "add_rqa_args", "rqa_from_args"]

#: The most RQA vectors N one command analyses (one point, one signal window, each point of a
#: sweep). Time and memory grow like N² (the bit-set matrix alone is N²/8 bytes): measured on
#: this project's 2-core machine, one RQA takes 0.07 s at N = 5000, 0.5 s at 10 000, 4 s and
#: +140 MB at 20 000, 11 s and +300 MB at 30 000, and at 2 million samples it cannot allocate
#: its matrix at all. 20 000 keeps one call within seconds; a longer signal is analysed by
#: window (--start/--length).
MAX_RQA_VECTORS = 20_000


def check_vectors(n_vec: int, settings, what: str, fix) -> None:
    """Refuse more than :data:`MAX_RQA_VECTORS`: ``what`` says where the samples come from,
    ``fix(most)`` how to ask for at most ``most`` samples."""
    if n_vec > MAX_RQA_VECTORS:
        most = MAX_RQA_VECTORS + (settings.m - 1) * settings.tau
        raise CliError(f"{what}, i.e. N = {n_vec} RQA vectors with m = {settings.m}, τ = "
                       f"{settings.tau}; one RQA takes at most {MAX_RQA_VECTORS} vectors "
                       f"({most} samples here), as its time and memory grow like N²: {fix(most)}")


def _rqa_specs() -> dict:
    """The FieldSpecs of the RQA options: RQASettings' counts and the two thresholds."""
    from .._fields import field_specs
    from ..recurrence.settings import RQASettings
    from ..recurrence.thresholds import FixedRecurrenceRate, FixedThreshold

    return {**field_specs(RQASettings), "rr": field_specs(FixedRecurrenceRate)["rate"],
            "eps": field_specs(FixedThreshold)["eps"]}


#: RQASettings fields set by an option of the same name.
_RQA_FIELDS = ("m", "tau", "metric", "theiler", "lmin", "vmin", "convention", "normalize")


def _int_options(g, specs: dict, names, defaults) -> None:
    for name in names:
        spec = specs[name]
        g.add_argument(_flag(name), type=number_type(name, spec), default=None, metavar="N",
                       help=f"{spec.label}, range {spec_range(spec)}, "
                            f"default {getattr(defaults, name)}")


def _rqa_title(d) -> str:
    return (f"recurrence analysis (docs/rqa.md; defaults: the preset's, m = {d.m}, τ = "
            f"{d.tau}, RR = {d.threshold.rate * 100:g} % as in the paper)")


def _rr_help(spec, d) -> str:
    q = d.threshold.rate
    return _esc(f"{spec.label} (ε chosen per convention), range {spec_range(spec)}, as a fraction "
                f"or a percentage ({q:g} or {q * 100:g}%); default {q:g}")


def add_rqa_args(p: argparse.ArgumentParser) -> None:
    """RQA options; defaults stored as None, the preset's applied by :func:`rqa_from_args`."""
    from ..recurrence.conventions import CONVENTIONS, METRICS
    from ..study.presets import DEFAULT

    specs, d = _rqa_specs(), DEFAULT.rqa
    g = p.add_argument_group(_rqa_title(d))
    _int_options(g, specs, ("m", "tau"), d)
    th = g.add_mutually_exclusive_group()
    th.add_argument("--rr", type=number_type("rr", specs["rr"], percent=True), default=None,
                    metavar="Q", help=_rr_help(specs["rr"], d))
    th.add_argument("--eps", type=number_type("eps", specs["eps"]), default=None, metavar="X",
                    help=f"{specs['eps'].label} instead of a fixed rate, range "
                         f"{spec_range(specs['eps'])}, in units of the series after z-scoring "
                         "(if any)")
    g.add_argument("--metric", choices=METRICS, default=None,
                   help=f"distance between embedded vectors, default {d.metric}")
    _int_options(g, specs, ("theiler", "lmin", "vmin"), d)
    g.add_argument("--convention", choices=tuple(CONVENTIONS), default=None,
                   help="rule set: crp (CRP Toolbox crqa) or pyunicorn (pyunicorn 1.0), "
                        f"default {d.convention}")
    z = g.add_mutually_exclusive_group()
    by = {flag: ", ".join(n for n, c in CONVENTIONS.items() if c.zscore is flag)
          for flag in (True, False)}
    z.add_argument("--zscore", dest="normalize", action="store_const", const=True, default=None,
                   help=f"z-score the series first (default for {by[True]})")
    z.add_argument("--no-zscore", dest="normalize", action="store_const", const=False,
                   help=f"use the series as it is (default for {by[False]})")


def rqa_from_args(args):
    """RQASettings of the options given, the preset's for the others."""
    from ..recurrence.thresholds import FixedRecurrenceRate, FixedThreshold

    changes = {n: getattr(args, n) for n in _RQA_FIELDS if getattr(args, n) is not None}
    if args.eps is not None:
        changes["threshold"] = FixedThreshold(args.eps)
    elif args.rr is not None:
        changes["threshold"] = FixedRecurrenceRate(args.rr)
    return preset(args).rqa.replace(**changes)
