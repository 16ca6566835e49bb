"""Threshold rules as types: how ε is fixed for a recurrence matrix (docs/rqa.md §1).

* :class:`FixedThreshold` — a given distance ε: R_ij = [d_ij < ε];
* :class:`FixedRecurrenceRate` — ε chosen so that a fraction ``rate`` of the pairs recur (the
  exact rule, and whether d = ε recurs, belong to the convention: :mod:`.conventions`).

Both are small frozen values that validate on construction and round-trip through
:meth:`Threshold.to_dict` / :func:`threshold_from_dict` (the JSON exports and the cache keys).
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass
from typing import ClassVar

from .._fields import field_specs, spec_field
from .._validation import check_choice

__all__ = ["Threshold", "FixedThreshold", "FixedRecurrenceRate", "as_threshold",
           "threshold_from_dict"]


class Threshold:
    """Base of the threshold rules. A subclass names its ``kind`` and holds one ``value``."""

    kind: ClassVar[str]

    @property
    def value(self) -> float:
        raise NotImplementedError

    def to_dict(self) -> dict:
        return {"kind": self.kind, "value": self.value}


@dataclass(frozen=True)
class FixedThreshold(Threshold):
    """R_ij = [d_ij < ε] for a given distance ε > 0."""

    eps: float = spec_field(MISSING, 0.0, math.inf, "", "fixed threshold ε", lo_open=True,
                            hi_open=True)
    kind: ClassVar[str] = "eps"

    def __post_init__(self):
        object.__setattr__(self, "eps", field_specs(self)["eps"].check("eps", self.eps))

    @property
    def value(self) -> float:
        return self.eps


@dataclass(frozen=True)
class FixedRecurrenceRate(Threshold):
    """ε chosen so that a fraction ``rate`` ∈ (0, 1) of the pairs recur (rule per convention)."""

    rate: float = spec_field(MISSING, 0.0, 1.0, "", "fixed recurrence rate q", lo_open=True,
                             hi_open=True)
    kind: ClassVar[str] = "rate"

    def __post_init__(self):
        object.__setattr__(self, "rate", field_specs(self)["rate"].check("rate", self.rate))

    @property
    def value(self) -> float:
        return self.rate


_KINDS = {cls.kind: cls for cls in (FixedThreshold, FixedRecurrenceRate)}


def as_threshold(threshold) -> Threshold:
    if isinstance(threshold, Threshold):
        return threshold
    raise ValueError(f"threshold = {threshold!r} must be FixedThreshold(eps) or "
                     "FixedRecurrenceRate(rate)")


def threshold_from_dict(d: dict) -> Threshold:
    kind = check_choice("threshold kind", d.get("kind"), tuple(_KINDS))
    return _KINDS[kind](d["value"])
