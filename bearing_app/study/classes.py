"""Radial clearance classes of the 6309 (bore 45 mm), the paper's Table II / docs/model.md §6.

The classes overlap (a bearing of RIC 20 µm is both CN and C3), so :func:`classes_containing`
returns every class whose closed interval holds the clearance.
"""

from __future__ import annotations

from dataclasses import dataclass

from .._validation import check_real

__all__ = ["ClearanceClass", "CLEARANCE_CLASSES", "classes_containing", "class_by_name"]


@dataclass(frozen=True)
class ClearanceClass:
    name: str
    lo_um: float
    hi_um: float

    def contains(self, ric_um: float) -> bool:
        return self.lo_um <= ric_um <= self.hi_um

    @property
    def label(self) -> str:
        return f"{self.name} ({self.lo_um:g}–{self.hi_um:g} µm)"


#: C2, CN, C3, C4 with their RIC ranges in µm (paper Table II).
CLEARANCE_CLASSES: tuple[ClearanceClass, ...] = (
    ClearanceClass("C2", 1.0, 11.0),
    ClearanceClass("CN", 6.0, 23.0),
    ClearanceClass("C3", 18.0, 36.0),
    ClearanceClass("C4", 30.0, 51.0),
)


def classes_containing(ric_um: float) -> tuple[str, ...]:
    """Names of the classes whose range holds ``ric_um`` (possibly several, possibly none)."""
    ric_um = check_real("ric_um", ric_um, 0.0, 1e4, unit="µm")
    return tuple(c.name for c in CLEARANCE_CLASSES if c.contains(ric_um))


def class_by_name(name: str) -> ClearanceClass:
    for c in CLEARANCE_CLASSES:
        if c.name == name:
            return c
    raise ValueError(f"clearance class = {name!r} is not one of "
                     f"{', '.join(c.name for c in CLEARANCE_CLASSES)}")
