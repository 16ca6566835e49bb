"""RQA settings: everything that determines an RQA result besides the series (docs/rqa.md §1).

Numba-free, so the command line can show the defaults and ranges in its ``--help`` and the
presets can be read without loading a kernel. The integer fields carry a
:class:`~bearing_app._fields.FieldSpec` (range and label) that the command line and the app read;
the thresholds' own specs are in :mod:`.thresholds`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .._fields import FieldSpec, field_specs, spec_field
from .._validation import check_choice, check_int
from .conventions import CONVENTIONS, METRICS, Convention, as_convention
from .embedding import check_embedding
from .thresholds import FixedRecurrenceRate, FixedThreshold, as_threshold, threshold_from_dict

__all__ = ["RQASettings", "check_theiler", "SURROGATE_SPECS"]


def _count(default, lo, label, ui_hi=None):
    # the unit stays in the label: validation messages read "tau = 0 is outside [1, inf)"
    return spec_field(default, lo, math.inf, "", label, integer=True, ui_hi=ui_hi)


#: The largest m and τ an interactive front end offers (``FieldSpec.ui_hi``): far beyond the
#: m ≤ 10, τ ≤ 30 samples used in practice, and still one interactive point: at m = 30,
#: τ = 200 (an embedding window of 5800 samples) and N = 5000 vectors, simulating a point of the
#: app and its RQA take ≈ 0.14 s on this project's machine.
UI_MAX_M, UI_MAX_TAU = 30, 200


@dataclass(frozen=True)
class RQASettings:
    """Everything that determines an RQA result besides the series; validated on construction.

    ``convention`` is a preset name ("crp", "pyunicorn") or a :class:`Convention`;
    ``normalize`` None means the convention's default (crp: z-score, pyunicorn: none).
    """

    m: int = _count(5, 1, "embedding dimension m", UI_MAX_M)
    tau: int = _count(5, 1, "embedding delay τ [samples]", UI_MAX_TAU)
    threshold: FixedThreshold | FixedRecurrenceRate = FixedRecurrenceRate(0.05)
    metric: str = "euclidean"
    theiler: int = _count(1, 0, "Theiler window w [samples]")
    lmin: int = _count(2, 1, "shortest diagonal line")
    vmin: int = _count(2, 1, "shortest vertical line")
    convention: str | Convention = "crp"
    normalize: bool | None = None

    def __post_init__(self):
        def put(name, value):
            object.__setattr__(self, name, value)

        specs = _SPECS
        put("m", specs["m"].check("m", self.m))
        put("tau", specs["tau"].check("tau", self.tau))
        put("threshold", as_threshold(self.threshold))
        put("metric", check_choice("metric", self.metric, METRICS))
        for name in ("theiler", "lmin", "vmin"):
            put(name, specs[name].check(name, getattr(self, name)))
        conv = as_convention(self.convention)
        preset = next((name for name, c in CONVENTIONS.items() if c == conv), None)
        put("convention", preset if preset is not None else conv)
        if self.normalize is not None:
            if not isinstance(self.normalize, (bool, np.bool_)):
                raise ValueError(f"normalize = {self.normalize!r} must be None, True or False")
            put("normalize", bool(self.normalize))

    @property
    def rules(self) -> Convention:
        """The Convention object."""
        return as_convention(self.convention)

    def check_length(self, n: int) -> int:
        """Raise ValueError if a series of length n is too short for these settings; return N."""
        n = check_int("len(x)", n, 0)
        _, _, n_vec = check_embedding(n, self.m, self.tau)
        check_theiler(self.theiler, n_vec)
        return n_vec

    def to_dict(self) -> dict:
        """JSON-able dict (a stable cache key); :meth:`from_dict` inverts it."""
        conv = self.convention if isinstance(self.convention, str) else self.convention.to_dict()
        return {"m": self.m, "tau": self.tau, "threshold": self.threshold.to_dict(),
                "metric": self.metric, "theiler": self.theiler, "lmin": self.lmin,
                "vmin": self.vmin, "convention": conv, "normalize": self.normalize}

    @classmethod
    def from_dict(cls, d: dict) -> "RQASettings":
        d = dict(d)
        d["threshold"] = threshold_from_dict(d["threshold"])
        if isinstance(d.get("convention"), dict):
            d["convention"] = Convention.from_dict(d["convention"])
        return cls(**d)

    def replace(self, **changes) -> "RQASettings":
        return dataclasses.replace(self, **changes)


_SPECS = field_specs(RQASettings)


def check_theiler(theiler, n_vec: int) -> int:
    """0 ≤ w ≤ N − 1, so that at least one pair i < j with j − i ≥ w exists."""
    w = check_int("theiler", theiler, 0, math.inf)
    if w > n_vec - 1:
        raise ValueError(f"theiler = {w} leaves no pair of vectors outside the Theiler window: "
                         f"with N = {n_vec} vectors it must be in [0, {n_vec - 1}]")
    return w


#: Ranges of the surrogate front ends (docs/rqa.md §5): surrogates per series (a test at the
#: 5 % level needs 19, at 1 % 99), the seed (numpy's SeedSequence takes any non-negative
#: integer; 63 bits keep it a JSON integer), the rounds of the iAAFT iteration.
SURROGATE_SPECS = {
    "n_surrogates": FieldSpec(0, 10_000, "", "iAAFT surrogates per window S", integer=True,
                              ui_hi=39),
    "seed": FieldSpec(0, 2**63 - 1, "", "surrogates' random seed", integer=True),
    "max_iter": FieldSpec(1, 100_000, "", "iAAFT rounds at most", integer=True),
}
