"""Parameter fields that carry their own domain: a :class:`FieldSpec` (range, unit, label) in
the metadata of a dataclass field.

Every layer's parameter sets use it (ModelParams, SimConfig, Bearing, OperatingPoint,
RQASettings, the threshold types), so the validation, the command line's options and the app's
widgets all read one range per parameter and never disagree.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from ._validation import check_int, check_real

__all__ = ["FieldSpec", "spec_field", "field_specs"]


@dataclass(frozen=True)
class FieldSpec:
    """Allowed range, unit and human label of one parameter (``hi`` may be inf)."""

    lo: float
    hi: float
    unit: str = ""
    label: str = ""
    integer: bool = False
    lo_open: bool = False
    hi_open: bool = False
    doc: str = ""
    #: Largest value an interactive front end offers where the range itself has no end (``hi``
    #: inf): the core computes beyond it, a slider or an input box has to stop somewhere, and
    #: the reason for the number is written next to the field. None: ``hi`` is the limit.
    ui_hi: float | None = None
    #: The label in plain words, for a reader who does not know the model's symbols (the app's
    #: projector mode): "" where :attr:`label` is plain already.
    plain: str = ""

    @property
    def ui_range(self) -> tuple[float, float]:
        """``(lo, ui_hi or hi)``: what an interactive front end accepts."""
        return self.lo, self.hi if self.ui_hi is None else self.ui_hi

    def check(self, name: str, value):
        """``value`` validated against this spec (a ValueError names ``name`` and the range)."""
        if self.integer:
            hi = int(self.hi) if math.isfinite(self.hi) else math.inf
            return check_int(name, value, int(self.lo), hi, unit=self.unit)
        return check_real(name, value, self.lo, self.hi,
                          lo_open=self.lo_open, hi_open=self.hi_open, unit=self.unit)


def spec_field(default, lo, hi, unit="", label="", *, integer=False, lo_open=False,
               hi_open=False, doc="", ui_hi=None, plain=""):
    """A dataclass field whose metadata holds its FieldSpec (``default`` may be
    ``dataclasses.MISSING`` for a required field)."""
    spec = FieldSpec(lo, hi, unit, label, integer, lo_open, hi_open, doc, ui_hi, plain)
    return field(default=default, metadata={"spec": spec})


def field_specs(cls_or_obj) -> dict[str, FieldSpec]:
    """``{field name: FieldSpec}`` of a parameter dataclass (class or instance)."""
    return {f.name: f.metadata["spec"] for f in dataclasses.fields(cls_or_obj)
            if "spec" in f.metadata}
