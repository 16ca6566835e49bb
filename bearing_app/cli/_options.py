"""What the commands share: the parser and its error handling, the one option type, and the
option groups (operating point, simulation, RQA, cache, output).

Every range, unit and default shown or applied comes from the core: the FieldSpecs of
OperatingPoint, SimConfig, RQASettings and the thresholds, the defaults of RQASettings, the
presets and the sweep's default grid. All of these are numba-free, so building the parser loads
no kernel. Options are stored as None and the core's defaults applied when the command runs, so
a command can tell which options were given.
"""

from __future__ import annotations

import argparse
import os
import sys

__all__ = [
    "CliError", "Parser", "Refuse", "EPILOG", "number_type", "spec_range", "check_output", "add_output", "add_cache", "open_cache", "run_command",
    "SWEPT", "add_model_args", "model_option_names", "given", "operating_point", "sim_config",
    "model_from_args", "add_rqa_args", "rqa_from_args",
]

EPILOG = ("Bad input (out-of-range values, empty or unsorted grids, unknown laws, unreadable "
          "signal files, conflicting options) exits with status 2 and writes nothing.")


# ----------------------------------------------------------------------------------------------
# Parser and errors
# ----------------------------------------------------------------------------------------------


class CliError(ValueError):
    """A user error: printed without traceback, exit status 2."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (status 2), so every bad input reads the same way,
    and no abbreviated options: ``simulate --m 5`` would silently mean ``--max-steps 5``.
    Subparsers are of this class too (argparse's default), so the rule holds for every one."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class Refuse(argparse.Action):
    """A hidden option that only explains why it does not apply (instead of 'unrecognized')."""

    def __init__(self, option_strings, dest, reason="", **kw):
        self.reason = reason
        super().__init__(option_strings, dest, nargs="?", help=argparse.SUPPRESS, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        parser.error(f"{option_string} is not an option of this command: {self.reason}")


def run_command(args) -> int:
    """Run the parsed command; user errors exit 2, interrupts 130, I/O errors 1."""
    from ._messages import in_option_terms

    try:
        return args.func(args)
    except ValueError as exc:        # CliError and the core's validation errors
        text = str(exc) if isinstance(exc, CliError) else in_option_terms(str(exc))
        print(f"bearing-app {args.command}: error: {text}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\nbearing-app {args.command}: interrupted; nothing written", file=sys.stderr)
        return 130
    except OSError as exc:
        print(f"bearing-app {args.command}: error: {exc}", file=sys.stderr)
        return 1


# ----------------------------------------------------------------------------------------------
# The option type: parse and range-check at parse time, so the message names the option
# ----------------------------------------------------------------------------------------------


def spec_range(spec) -> str:
    from .._validation import format_range
    return format_range(spec.lo, spec.hi, spec.lo_open, spec.hi_open)


def _unit(spec) -> str:
    return f" {spec.unit}" if spec.unit else ""


def number_type(name: str, spec, *, percent: bool = False):
    """An argparse type checking a number against a FieldSpec (range, integrality, unit).

    ``percent``: "5%" means 0.05. An integer spec may have ``hi = inf``."""
    def convert(text: str):
        t, scale = text.strip(), 1.0
        if percent and t.endswith("%"):
            t, scale = t[:-1], 0.01
        try:
            value = int(t) if spec.integer else float(t) * scale
        except ValueError:
            kind = "an integer" if spec.integer else "a number"
            raise argparse.ArgumentTypeError(
                f"{text!r} is not {kind}; allowed range {spec_range(spec)}{_unit(spec)}") from None
        try:
            return spec.check(name, value)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    convert.__name__ = name
    return convert


def _esc(text: str) -> str:
    """Escape % for argparse help strings."""
    return text.replace("%", "%%")


def _g(v) -> str:
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def _flag(name: str) -> str:
    return f"--{name.replace('_', '-')}"


# ----------------------------------------------------------------------------------------------
# Output and cache
# ----------------------------------------------------------------------------------------------


def add_output(group, help: str) -> None:
    group.add_argument("-o", "--output", default="-", help=help)


def check_output(path: str, extensions: tuple[str, ...] = ()) -> str:
    """Validate -o before any work: '-' or a file in an existing directory (with an allowed
    extension, if any are given). Returns the extension (lower case) or '-'."""
    if path == "-":
        return "-"
    ext = os.path.splitext(path)[1].lower()
    if extensions and ext not in extensions:
        raise CliError(f"-o/--output = {path!r} must end in {' or '.join(extensions)} "
                       "(or be '-' for CSV on stdout)")
    if os.path.isdir(path):
        raise CliError(f"-o/--output = {path!r} is a directory; give a file name")
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        raise CliError(f"-o/--output = {path!r}: directory {d!r} does not exist")
    if not os.access(d, os.W_OK):
        raise CliError(f"-o/--output = {path!r}: directory {d!r} is not writable")
    return ext


def add_cache(group) -> None:
    from ..study.cache import ENV_VAR
    group.add_argument("--no-cache", action="store_true",
                       help=f"do not read or write the result cache (${ENV_VAR})")


def open_cache(args):
    """A ResultCache on the configured directory, or None with --no-cache (a fresh object per
    command, so $BEARING_APP_CACHE_DIR is read when the command runs)."""
    if getattr(args, "no_cache", False):
        return None
    from ..study.cache import ResultCache
    return ResultCache()


# ----------------------------------------------------------------------------------------------
# Operating point and simulation
# ----------------------------------------------------------------------------------------------

#: OperatingPoint fields a sweep sets itself (RIC from the grid, damping from the law).
SWEPT = ("ric_um", "damping_ns_m")


def _add_spec_options(group, specs: dict, defaults, units: bool) -> None:
    for name, spec in specs.items():
        unit = f" [{spec.unit}]" if units and spec.unit else ""
        group.add_argument(_flag(name), type=number_type(name, spec), default=None,
                           metavar=("N" if spec.integer else "X"),
                           help=_esc(f"{spec.label}{unit}, range {spec_range(spec)}, "
                                     f"default {_g(getattr(defaults, name))}"))


def _preset_help() -> str:
    from ..study.presets import PRESETS

    paper = PRESETS["paper"]
    return (f"sampling of the app's default point (Δτ, transient, N + (m − 1)τ samples for N "
            f"RQA vectors) or of the paper (Δτ = {paper.sim.dt:g}, N = {paper.n_rp}); options "
            "given below override it; without it, SimConfig's defaults")


def add_model_args(p: argparse.ArgumentParser, exclude: tuple[str, ...] = (),
                   damping_law: bool = True) -> None:
    """Operating-point (engineering units) and SimConfig options, ranges from the field specs.

    Defaults are stored as None and filled in by :func:`model_from_args`, so a command can tell
    which options were given (``rqa --signal`` refuses them)."""
    from ..dynamics.params import LAW_NAMES, SimConfig, field_specs
    from ..dynamics.units import OperatingPoint

    g = p.add_argument_group("operating point (engineering units; defaults: the app's default point)")
    specs = {n: s for n, s in field_specs(OperatingPoint).items() if n not in exclude}
    _add_spec_options(g, specs, OperatingPoint(), units=True)
    if damping_law:
        g.add_argument("--damping-law", default=None, choices=LAW_NAMES + ("variable",),
                       help="damping law evaluated at --ric-um instead of --damping-ns-m "
                            "(variable = stepped, the paper's law)")
    s = p.add_argument_group("simulation (dimensionless time, τ = ω0·t)")
    from ..study.presets import PRESETS

    s.add_argument("--preset", default=None, choices=tuple(PRESETS), help=_preset_help())
    _add_spec_options(s, field_specs(SimConfig), SimConfig(), units=False)


def model_option_names(exclude=()) -> list[str]:
    from ..dynamics.params import SimConfig, field_specs
    from ..dynamics.units import OperatingPoint
    return ([n for n in field_specs(OperatingPoint) if n not in exclude] + ["damping_law"]
            + ["preset"] + list(field_specs(SimConfig)))


def given(args, names) -> list[str]:
    return [_flag(n) for n in names if getattr(args, n, None) is not None]


def operating_point(args, exclude=()):
    from ..dynamics.params import field_specs
    from ..dynamics.units import OperatingPoint

    op = OperatingPoint()
    changes = {n: getattr(args, n) for n in field_specs(OperatingPoint)
               if n not in exclude and getattr(args, n, None) is not None}
    return op.replace(**changes)


def sim_config(args, settings=None):
    """SimConfig's defaults, or the preset's sampling keeping N vectors for ``settings`` (the
    RQA about to run; the preset's own without one), then the options given."""
    from ..dynamics.params import SimConfig, field_specs

    cfg = SimConfig()
    if getattr(args, "preset", None) is not None:
        from ..study.presets import PRESETS
        cfg = PRESETS[args.preset].sim_for(settings)
    return cfg.replace(**{n: getattr(args, n) for n in field_specs(SimConfig)
                          if getattr(args, n) is not None})


def model_from_args(args, settings=None):
    """``(OperatingPoint, ModelParams, SimConfig)`` of a point's options."""
    from ..dynamics.units import to_model

    if args.damping_law is not None and args.damping_ns_m is not None:
        raise CliError("--damping-law and --damping-ns-m both set the damping; give one of them")
    op = operating_point(args)
    params = to_model(op, damping=args.damping_law)
    return op, params, sim_config(args, settings)


# ----------------------------------------------------------------------------------------------
# Recurrence analysis
# ----------------------------------------------------------------------------------------------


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
    return (f"recurrence analysis (docs/rqa.md; defaults: the paper's m = {d.m}, τ = {d.tau}, "
            f"RR = {d.threshold.rate * 100:g} %)")


def _rr_help(spec, d) -> str:
    q = d.threshold.rate
    return _esc(f"{spec.label} (ε chosen per convention), range {spec_range(spec)}, as a fraction "
                f"or a percentage ({q:g} or {q * 100:g}%); default {q:g}")


def add_rqa_args(p: argparse.ArgumentParser) -> None:
    """RQA options; defaults stored as None, RQASettings' own applied by :func:`rqa_from_args`."""
    from ..recurrence.conventions import CONVENTIONS, METRICS

    from ..recurrence.settings import RQASettings

    specs, d = _rqa_specs(), RQASettings()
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
    """RQASettings of the options given, RQASettings' defaults for the others."""
    from ..recurrence.settings import RQASettings
    from ..recurrence.thresholds import FixedRecurrenceRate, FixedThreshold

    changes = {n: getattr(args, n) for n in _RQA_FIELDS if getattr(args, n) is not None}
    if args.eps is not None:
        changes["threshold"] = FixedThreshold(args.eps)
    elif args.rr is not None:
        changes["threshold"] = FixedRecurrenceRate(args.rr)
    return RQASettings(**changes)
