"""A small table of deep-groove ball bearings and the radial clearance classes of ISO 5753-1.

Data only. Two sources, cited next to the numbers:

* **Clearance groups** — ISO 5753-1:2009, radial internal clearance of deep-groove ball
  bearings (groups 2, N, 3, 4, 5, named C2, CN, C3, C4, C5), by nominal bore d: a row applies
  to d over its lower bound up to and including its upper bound. The same values are printed in
  the SKF and NSK catalogues' deep-groove chapters. The 6309 row (40 < d ≤ 50) equals the
  paper's Table II (:mod:`bearing_app.study.classes`), which is how the two are checked.
* **Internal geometry** (number of balls Z, ball diameter D, pitch diameter d_p) is rarely
  published; it is given only where a source states it: the 6309 of the paper
  (docs/model.md §1), and the SKF 6205-2RS JEM and 6203-2RS JEM of the Case Western Reserve
  University Bearing Data Center (drive-end and fan-end bearings of its test rig, dimensions in
  inches converted at 25.4 mm). The 6206 (d = 30 mm) and the 6305 (d = 25 mm), common motor
  bearings, are listed by bore (ISO 15 boundary dimensions) for their clearance classes; their
  makers do not publish Z, D and d_p, so the engineer gives them (from the bearing's datasheet
  or by counting and measuring) with :meth:`BearingType.given`.

The model also needs the Hertz contact constant K_b and the supported mass, which depend on the
groove curvatures and on the machine; only the 6309's (the paper's) are known here, so
:meth:`BearingType.model` asks for them for any other bearing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..dynamics.params import Bearing
from .classes import ClearanceClass

__all__ = ["BearingType", "BEARINGS", "ISO_5753_1", "iso_clearance_classes", "bearing_type"]

#: ISO 5753-1 radial internal clearance of deep-groove ball bearings, µm:
#: (d over [mm], d incl. [mm], {group: (min, max)}).
ISO_5753_1: tuple[tuple[float, float, dict[str, tuple[float, float]]], ...] = (
    (2.5, 10, {"C2": (0, 7), "CN": (2, 13), "C3": (8, 23), "C4": (14, 29), "C5": (20, 37)}),
    (10, 18, {"C2": (0, 9), "CN": (3, 18), "C3": (11, 25), "C4": (18, 33), "C5": (25, 45)}),
    (18, 24, {"C2": (0, 10), "CN": (5, 20), "C3": (13, 28), "C4": (20, 36), "C5": (28, 48)}),
    (24, 30, {"C2": (1, 11), "CN": (5, 20), "C3": (13, 28), "C4": (23, 41), "C5": (30, 53)}),
    (30, 40, {"C2": (1, 11), "CN": (6, 20), "C3": (15, 33), "C4": (28, 46), "C5": (40, 64)}),
    (40, 50, {"C2": (1, 11), "CN": (6, 23), "C3": (18, 36), "C4": (30, 51), "C5": (45, 73)}),
    (50, 65, {"C2": (1, 15), "CN": (8, 28), "C3": (23, 43), "C4": (38, 61), "C5": (55, 90)}),
    (65, 80, {"C2": (1, 15), "CN": (10, 30), "C3": (25, 51), "C4": (46, 71), "C5": (65, 105)}),
    (80, 100, {"C2": (1, 18), "CN": (12, 36), "C3": (30, 58), "C4": (53, 84), "C5": (75, 120)}),
)


def iso_clearance_classes(bore_mm: float, groups=("C2", "CN", "C3", "C4")) -> tuple[ClearanceClass, ...]:
    """The ISO 5753-1 clearance classes of a deep-groove ball bearing of bore ``bore_mm``."""
    if not (isinstance(bore_mm, (int, float)) and math.isfinite(bore_mm)):
        raise ValueError(f"bore_mm = {bore_mm!r} must be a finite number of mm")
    for lo, hi, row in ISO_5753_1:
        if lo < bore_mm <= hi:
            return tuple(ClearanceClass(g, float(row[g][0]), float(row[g][1])) for g in groups)
    raise ValueError(f"bore_mm = {bore_mm:g} is outside the table's range "
                     f"({ISO_5753_1[0][0]:g}, {ISO_5753_1[-1][1]:g}] (mm)")


@dataclass(frozen=True)
class BearingType:
    """One catalogue bearing: designation, bore, internal geometry and where it comes from."""

    name: str
    bore_mm: float
    z: int | None                      #: None where the geometry is not published
    ball_diameter_mm: float | None
    pitch_diameter_mm: float | None
    source: str
    k_b: float | None = None           #: Hertz constant [N/m^1.5], where published
    mass_kg: float | None = None       #: supported mass of the source's rig, where published

    #: The fields :meth:`model` needs, in the order front ends ask for them.
    SETUP = ("z", "ball_diameter_mm", "pitch_diameter_mm", "k_b", "mass_kg")

    @property
    def modelled(self) -> bool:
        """Whether every field the model needs is known."""
        return all(getattr(self, f) is not None for f in self.SETUP)

    def given(self, **setup) -> "BearingType":
        """This bearing with the engineer's own geometry, Hertz constant or mass (any of
        :attr:`SETUP`; None leaves a value as it is), each checked against
        :class:`~bearing_app.dynamics.params.Bearing`'s range."""
        from dataclasses import replace
        from .._fields import field_specs
        specs = field_specs(Bearing)
        bad = [k for k in setup if k not in self.SETUP]
        if bad:
            raise ValueError(f"{bad[0]} is not a bearing setting; those are {', '.join(self.SETUP)}")
        new = {k: specs[k].check(k, v) for k, v in setup.items() if v is not None}
        if not new:
            return self
        return replace(self, **new, source=self.source + "; " + ", ".join(
            f"{k} = {v:g}" for k, v in new.items()) + " given by the user")

    @property
    def classes(self) -> tuple[ClearanceClass, ...]:
        """C2, CN, C3, C4 of ISO 5753-1 for this bore."""
        return iso_clearance_classes(self.bore_mm)

    def model(self, *, k_b: float | None = None, mass_kg: float | None = None) -> Bearing:
        """The :class:`~bearing_app.dynamics.params.Bearing` of the model; ``k_b`` and
        ``mass_kg`` default to the published ones and are required where there are none."""
        k_b = self.k_b if k_b is None else k_b
        mass_kg = self.mass_kg if mass_kg is None else mass_kg
        geometry = [n for n in self.SETUP[:3] if getattr(self, n) is None]
        if geometry:
            raise ValueError(f"{', '.join(geometry)} must be given for the {self.name}: its "
                             "internal geometry is not published (BearingType.given)")
        missing = [n for n, v in (("k_b", k_b), ("mass_kg", mass_kg)) if v is None]
        if missing:
            raise ValueError(f"{' and '.join(missing)} must be given for the {self.name}: its "
                             "Hertz constant and the supported mass are not published with "
                             "its geometry (the model needs both)")
        return Bearing(z=self.z, ball_diameter_mm=self.ball_diameter_mm,
                       pitch_diameter_mm=self.pitch_diameter_mm, k_b=k_b, mass_kg=mass_kg)


_CWRU = ("Case Western Reserve University Bearing Data Center, bearing specifications "
         "(https://engineering.case.edu/bearingdatacenter)")
_ISO15 = ("bore from ISO 15:2017 boundary dimensions (d × D × B: 6206 30 × 62 × 16 mm, 6305 "
          "25 × 62 × 17 mm); internal geometry not published")
_D = Bearing()

BEARINGS: dict[str, BearingType] = {b.name: b for b in (
    BearingType("6309", 45.0, _D.z, _D.ball_diameter_mm, _D.pitch_diameter_mm,
                "the paper's 6309 (docs/model.md §1)", k_b=_D.k_b, mass_kg=_D.mass_kg),
    BearingType("6205", 25.0, 9, 0.3126 * 25.4, 1.537 * 25.4, _CWRU + ", SKF 6205-2RS JEM"),
    BearingType("6203", 17.0, 8, 0.2656 * 25.4, 1.122 * 25.4, _CWRU + ", SKF 6203-2RS JEM"),
    BearingType("6206", 30.0, None, None, None, _ISO15),
    BearingType("6305", 25.0, None, None, None, _ISO15),
)}


def bearing_type(name) -> BearingType:
    """A bearing of :data:`BEARINGS` by designation (``"6309"``)."""
    if isinstance(name, BearingType):
        return name
    try:
        return BEARINGS[str(name)]
    except KeyError:
        raise ValueError(f"bearing = {name!r} is not one of {', '.join(BEARINGS)}") from None
