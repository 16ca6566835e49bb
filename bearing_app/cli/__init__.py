"""The ``bearing-app`` command line.

Commands: ``simulate`` (one point → CSV), ``rqa`` (RQA of a point or of a signal file → JSON),
``sweep`` (RQA against clearance → CSV/JSON), ``diagnose`` (a signal's clearance), ``map`` (RQA,
vibration and Poincaré points over clearance × speed or load), ``bifurcation`` (the shaft-period
section per clearance), ``clear-cache``, ``warmup`` and ``serve``; one
module each, with ``add_parser(sub)`` and ``run(args) -> int``. The options they share are in
:mod:`._options` and :mod:`._rqa_options`; no option may be abbreviated.

Bad input exits with status 2 and one line on stderr that names the option and its range (the
core's messages with its parameter names put in option names, :mod:`._messages`);
everything is validated before any computation starts, and nothing is written half-way
(outputs are written to a temporary file in the target directory and renamed).
A simulation that fails (e.g. the step budget runs out) exits with status 1, also writing nothing.
Building the parser loads no numba or scipy: every heavy import is inside a ``run``.
"""

from __future__ import annotations

from . import bifurcation, clear_cache, diagnose, map, rqa, serve, simulate, sweep, warmup
from ._options import EPILOG, Parser, run_command

__all__ = ["main", "build_parser"]

#: The commands, in the order ``bearing-app --help`` lists them.
COMMANDS = (simulate, rqa, sweep, diagnose, map, bifurcation, clear_cache, serve, warmup)


def build_parser() -> Parser:
    parser = Parser(
        prog="bearing-app",
        description="Radial internal clearance vs. vibration of a 6309 ball bearing: "
                    "simulate the 2-DOF Hertzian model, compute recurrence quantifiers.",
        epilog=EPILOG)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:        # --help (0) or a usage error (2; its line is printed)
        return exc.code if isinstance(exc.code, int) else 2
    return run_command(args)
