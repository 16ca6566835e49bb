"""The core's error messages in the command line's words.

The core names its API parameters (``normalize=False``, ``theiler = …``, ``ModelParams.ric``);
the user of the command line typed options. :func:`in_option_terms` rewrites those names into
the options that set them and leaves the rest of the message (values, ranges, reasons) as the
core wrote it. Messages the command line writes itself already name options.
"""

from __future__ import annotations

import re

__all__ = ["in_option_terms"]

#: ModelParams fields (dimensionless) → the option that sets each, in engineering units.
_MODEL_OPTIONS = {"omega": "--speed-rpm", "fx": "--load-x-n", "fy": "--load-y-n",
                  "ecc": "--ecc-um", "ric": "--ric-um", "c": "--damping-ns-m or --damping-law",
                  "a_in": "--a-in-um", "n_in": "--n-in", "a_out": "--a-out-um",
                  "n_out": "--n-out", "ric_rate": "--ric-rate-um-s"}


def _model_field(match: re.Match) -> str:
    name = match[1]
    option = _MODEL_OPTIONS.get(name)
    return f"{name} (dimensionless, set by {option})" if option else match[0]


#: (pattern, replacement): the API's name → the option's, most specific first.
_RULES = [
    (r"\bpass normalize=False\b", "give --no-zscore"),
    (r"\bnormalize=False\b", "--no-zscore"),
    (r"\bnormalize=True\b", "--zscore"),
    (r"\(normalize the series\)", "(z-score it: --zscore)"),
    (r"\bnormalize = ", "--zscore/--no-zscore = "),
    (r"(^|: )x (is|spans)\b", r"\1the series \2"),
    (r"embedded with m = (\d+), tau = (\d+)", r"embedded with --m \1 and --tau \2"),
    (r"\(shorten the window or lengthen x\)", "(lower --m or --tau, or analyse more samples)"),
    (r"(^|: )theiler = ", r"\1--theiler = "),
    (r"(^|: )rate = ", r"\1--rr = "),
    (r"(^|: )eps = ", r"\1--eps = "),
    (r"(^|: )threshold = ", r"\1--rr or --eps: threshold = "),
    (r"(^|: )workers = ", r"\1--workers = "),
    (r"(^|: )laws ", r"\1--laws "),
    (r"(^|: )ric_um must be strictly increasing", r"\1the clearances must be strictly increasing"),
    (r"(^|: )ric_um = ", r"\1RIC = "),
    (r"\bModelParams\.(\w+)", _model_field),
    (r"\bSimConfig\.(\w+)", lambda m: "--" + m[1].replace("_", "-")),
]
_COMPILED = [(re.compile(p), r) for p, r in _RULES]


def in_option_terms(message: str) -> str:
    """``message`` with every API parameter name the core used replaced by its option."""
    for pattern, repl in _COMPILED:
        message = pattern.sub(repl, message)
    return message
