"""What the commands share: the parser and its error handling, the one option type, and the
option groups (operating point, simulation, RQA, cache, output).

Every range, unit and default shown or applied comes from the core: the FieldSpecs of
OperatingPoint, SimConfig, RQASettings, the thresholds and the signal window, the presets (the
default one is the app's default point) and the sweep's default grid and laws. All of these are
numba-free, so building the parser loads no kernel. Options are stored as None and the core's
defaults applied when the command runs, so a command can tell which options were given.
"""

from __future__ import annotations

import argparse
import os
import sys

__all__ = [
    "CliError", "Parser", "Refuse", "EPILOG", "number_type", "spec_range", "check_output",
    "add_output", "add_cache", "open_cache", "run_command", "SWEPT", "add_model_args",
    "add_table_arg", "model_option_names", "given", "preset", "operating_point", "sim_config",
    "model_from_args",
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

#: The damping of a point without --damping-law or --damping-ns-m: the app's default, its
#: "variable" law (which law that is, the core's damping_law says: the paper's stepped one).
DEFAULT_DAMPING = "variable"


def preset(args):
    """The Preset of ``--preset`` (the default one, the app's default point, without it)."""
    from ..study.presets import DEFAULT, PRESETS

    name = getattr(args, "preset", None)
    return PRESETS[DEFAULT.name if name is None else name]


def _add_spec_options(group, specs: dict, defaults, units: bool, default_text=None) -> None:
    default_text = default_text or {}
    for name, spec in specs.items():
        unit = f" [{spec.unit}]" if units and spec.unit else ""
        default = default_text.get(name, f"default {_g(getattr(defaults, name))}")
        group.add_argument(_flag(name), type=number_type(name, spec), default=None,
                           metavar=("N" if spec.integer else "X"),
                           help=_esc(f"{spec.label}{unit}, range {spec_range(spec)}, {default}"))


def _preset_help() -> str:
    from ..study.presets import DEFAULT, PRESETS

    d, paper = DEFAULT, PRESETS["paper"]
    return (f"operating point, sampling and RQA settings: {d.name} is the app's default point "
            f"(Δτ = {d.sim.dt:g}, N = {d.n_rp} RQA vectors, i.e. N + (m − 1)τ samples), paper "
            f"the paper's (Δτ = {paper.sim.dt:g}, N = {paper.n_rp}); options given below "
            f"override it; default {d.name}")


def _damping_help() -> str:
    return (f"damping law evaluated at --ric-um (variable = stepped, the paper's law); default "
            f"{DEFAULT_DAMPING}, as in the app; --damping-ns-m gives a constant c instead")


def add_table_arg(group, needs: str) -> None:
    """``--table``: the points of the table damping law, parsed by the core at parse time."""
    group.add_argument("--table", type=_table, default=None, metavar="POINTS",
                       help="points 'RIC_µm:c̃' of the table law, comma-separated, e.g. "
                            "'1:0.10, 25:0.05, 50:0.01' (linear between them, constant beyond "
                            f"the ends), with {needs}; default: the table law's own points")


def _table(text: str):
    from ..dynamics.damping import parse_table

    try:
        return parse_table(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_model_args(p: argparse.ArgumentParser, exclude: tuple[str, ...] = (),
                   damping_law: bool = True) -> None:
    """Operating-point (engineering units) and SimConfig options, ranges from the field specs,
    defaults from the default preset.

    Defaults are stored as None and filled in by :func:`model_from_args`, so a command can tell
    which options were given (``rqa --signal`` refuses them)."""
    from ..dynamics.params import LAW_NAMES, SimConfig, field_specs
    from ..dynamics.units import OperatingPoint
    from ..study.presets import DEFAULT, PRESETS

    g = p.add_argument_group("operating point (engineering units; defaults: the app's default point)")
    specs = {n: s for n, s in field_specs(OperatingPoint).items() if n not in exclude}
    _add_spec_options(g, specs, DEFAULT.operating, units=True,
                      default_text={"damping_ns_m": "a constant c instead of --damping-law"})
    if damping_law:
        g.add_argument("--damping-law", default=None, choices=LAW_NAMES + ("variable",),
                       help=_damping_help())
        add_table_arg(g, "--damping-law table")
    s = p.add_argument_group("simulation (dimensionless time, τ = ω0·t)")
    s.add_argument("--preset", default=None, choices=tuple(PRESETS), help=_preset_help())
    sim = DEFAULT.sim_for()
    n_default = (f"default N + (m − 1)τ = {sim.n_samples} (N = {DEFAULT.n_rp} RQA vectors, "
                 f"m = {DEFAULT.rqa.m}, τ = {DEFAULT.rqa.tau})")
    _add_spec_options(s, field_specs(SimConfig), sim, units=False,
                      default_text={"n_samples": n_default})


def model_option_names(exclude=()) -> list[str]:
    from ..dynamics.params import SimConfig, field_specs
    from ..dynamics.units import OperatingPoint
    return ([n for n in field_specs(OperatingPoint) if n not in exclude]
            + ["damping_law", "table", "preset"] + list(field_specs(SimConfig)))


def given(args, names) -> list[str]:
    return [_flag(n) for n in names if getattr(args, n, None) is not None]


def operating_point(args, exclude=()):
    from ..dynamics.params import field_specs
    from ..dynamics.units import OperatingPoint

    changes = {n: getattr(args, n) for n in field_specs(OperatingPoint)
               if n not in exclude and getattr(args, n, None) is not None}
    return preset(args).operating.replace(**changes)


def sim_config(args, settings=None):
    """The preset's sampling keeping its N vectors for ``settings`` (the RQA about to run; the
    preset's own without one), or its sampling with --n-samples; then the options given."""
    from ..dynamics.params import SimConfig, field_specs

    p = preset(args)
    if args.n_samples is not None:
        cfg = p.sim
    else:
        rqa = p.rqa if settings is None else settings
        n, most = p.n_rp + (rqa.m - 1) * rqa.tau, field_specs(SimConfig)["n_samples"].hi
        if n > most:
            raise CliError(f"--m {rqa.m} and --tau {rqa.tau} need N + (m − 1)τ = {n} samples "
                           f"for the preset's N = {p.n_rp} RQA vectors, more than the {most:g} "
                           "a simulation keeps; lower --m or --tau")
        cfg = p.sim_for(rqa)
    return cfg.replace(**{n: getattr(args, n) for n in field_specs(SimConfig)
                          if getattr(args, n) is not None})


def damping_from_args(args):
    """The damping law of a point (None: the constant c of --damping-ns-m)."""
    if args.damping_law is not None and args.damping_ns_m is not None:
        raise CliError("--damping-law and --damping-ns-m both set the damping; give one of them")
    name = DEFAULT_DAMPING if args.damping_law is None else args.damping_law
    if args.table is not None and (name != "table" or args.damping_ns_m is not None):
        raise CliError("--table gives the points of the table law; it needs --damping-law table")
    if args.damping_ns_m is not None:
        return None
    from ..dynamics.damping import as_law

    return args.table if args.table is not None else as_law(name)


def model_from_args(args, settings=None):
    """``(OperatingPoint, ModelParams, SimConfig, law)`` of a point's options; ``law`` is None
    when --damping-ns-m sets the damping."""
    from ..dynamics.units import scales, to_model

    law = damping_from_args(args)
    op = operating_point(args)
    params = to_model(op, damping=law)
    if law is not None:      # the damping the law gave, not the operating point's default
        op = op.replace(damping_ns_m=params.c * scales().c0)
    return op, params, sim_config(args, settings), law
