"""Damping laws c̃(RIC) of docs/model.md §4 (RIC in µm, c̃ dimensionless).

A law is a small frozen value, chosen by name in the API::

    >>> from bearing_app.dynamics.damping import as_law
    >>> as_law("stepped").c(12.0)
    0.08

and by an integer code inside kernels (:data:`LAW_CODES`); :meth:`DampingLaw.packed` gives the
``(code, parameters)`` pair that :func:`_c_tilde` evaluates. Laws:

=========  ===================================================================  =============
name       formula                                                              source
=========  ===================================================================  =============
constant   c̃ = value (0.01)                                                     Fig. 2 blue
stepped    c̃ = max(c_min, c_max − step·⌊RIC/width⌋): 0.10 on [0, 5), 0.09 on    Fig. 2 green
           [5, 10), …, 0.01 on [45, 50]
linear     from c_start at RIC_start to c_end at RIC_end, clamped between them  "linearised"
table      piecewise-linear through (RIC_k, c̃_k), constant beyond the ends      what-if
=========  ===================================================================  =============

"stepped" is the paper's variable law and the default "variable" law of the app. Values of the
stepped law are snapped to 12 decimals so that 0.10 − 9·0.01 is exactly 0.01, as printed.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

import numba
import numpy as np

from .._validation import check_choice, check_real
from .params import LAW_NAMES

__all__ = [
    "DampingLaw",
    "ConstantDamping",
    "SteppedDamping",
    "LinearDamping",
    "TableDamping",
    "parse_table",
    "LAW_NAMES",
    "LAW_CODES",
    "as_law",
    "law_from_dict",
    "damping_law",
    "c_tilde",
]

C_MAX = 5.0  #: upper bound of c̃ (ModelParams.c)

LAW_CODES = {name: code for code, name in enumerate(LAW_NAMES)}


def _check_c(name, v):
    return check_real(name, v, 0.0, C_MAX)


def _check_ric_um(name, v):
    return check_real(name, v, 0.0, 1e4, unit="µm")


class DampingLaw:
    """Base of the laws: ``c(ric_um)`` for one value, ``curve(ric_um_array)`` for many."""

    name: ClassVar[str] = ""

    @property
    def code(self) -> int:
        return LAW_CODES[self.name]

    def packed(self) -> tuple[int, np.ndarray]:
        """``(code, float64 parameter array)`` for the kernel :func:`_c_tilde`."""
        raise NotImplementedError

    def c(self, ric_um: float) -> float:
        """c̃ at a clearance given in µm."""
        ric_um = _check_ric_um("ric_um", ric_um)
        code, p = self.packed()
        return float(_c_tilde(code, p, ric_um))

    def curve(self, ric_um) -> np.ndarray:
        """c̃ at each clearance of an array (µm)."""
        r = np.array(ric_um, dtype=np.float64)  # a copy: read-only input is fine
        if r.ndim != 1 or not np.all(np.isfinite(r)) or np.any(r < 0):
            raise ValueError("ric_um must be a 1-D array of finite clearances ≥ 0 µm")
        code, p = self.packed()
        return _c_tilde_curve(code, p, r)

    def describe(self) -> str:
        raise NotImplementedError

    def to_dict(self) -> dict:
        """``{"name": ..., <parameters>}``: JSON-able, and :func:`law_from_dict` inverts it."""
        d = {"name": self.name}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            d[f.name] = list(v) if isinstance(v, tuple) else v
        return d


@dataclass(frozen=True)
class ConstantDamping(DampingLaw):
    value: float = 0.01
    name: ClassVar[str] = "constant"

    def __post_init__(self):
        object.__setattr__(self, "value", _check_c("ConstantDamping.value", self.value))

    def packed(self):
        return 0, np.array([self.value])

    def describe(self):
        return f"constant c̃ = {self.value:g}"


@dataclass(frozen=True)
class SteppedDamping(DampingLaw):
    c_max: float = 0.10
    step: float = 0.01
    width_um: float = 5.0
    c_min: float = 0.01
    name: ClassVar[str] = "stepped"

    def __post_init__(self):
        for f in ("c_max", "step", "c_min"):
            object.__setattr__(self, f, _check_c(f"SteppedDamping.{f}", getattr(self, f)))
        object.__setattr__(self, "width_um", check_real("SteppedDamping.width_um", self.width_um,
                                                        0.0, 1e4, lo_open=True, unit="µm"))
        if self.c_min > self.c_max:
            raise ValueError(f"SteppedDamping.c_min = {self.c_min:g} must not exceed "
                             f"c_max = {self.c_max:g}")

    def packed(self):
        return 1, np.array([self.c_max, self.step, self.width_um, self.c_min])

    def describe(self):
        return (f"stepped: c̃ = max({self.c_min:g}, {self.c_max:g} − {self.step:g}·⌊RIC/"
                f"{self.width_um:g} µm⌋)")


@dataclass(frozen=True)
class LinearDamping(DampingLaw):
    c_start: float = 0.10
    c_end: float = 0.01
    ric_start_um: float = 1.0
    ric_end_um: float = 50.0
    name: ClassVar[str] = "linear"

    def __post_init__(self):
        for f in ("c_start", "c_end"):
            object.__setattr__(self, f, _check_c(f"LinearDamping.{f}", getattr(self, f)))
        for f in ("ric_start_um", "ric_end_um"):
            object.__setattr__(self, f, _check_ric_um(f"LinearDamping.{f}", getattr(self, f)))
        if not self.ric_end_um > self.ric_start_um:
            raise ValueError(f"LinearDamping.ric_end_um = {self.ric_end_um:g} must be greater "
                             f"than ric_start_um = {self.ric_start_um:g}")

    def packed(self):
        return 2, np.array([self.c_start, self.c_end, self.ric_start_um, self.ric_end_um])

    def describe(self):
        return (f"linear: c̃ from {self.c_start:g} at {self.ric_start_um:g} µm to "
                f"{self.c_end:g} at {self.ric_end_um:g} µm, clamped")


@dataclass(frozen=True)
class TableDamping(DampingLaw):
    """Piecewise-linear through ``(ric_um[k], c[k])``; constant beyond the first and last point."""

    ric_um: tuple = (1.0, 50.0)
    c_values: tuple = (0.1, 0.01)
    name: ClassVar[str] = "table"

    def __post_init__(self):
        r = tuple(_check_ric_um(f"TableDamping.ric_um[{k}]", v) for k, v in enumerate(self.ric_um))
        c = tuple(_check_c(f"TableDamping.c_values[{k}]", v) for k, v in enumerate(self.c_values))
        if len(r) < 1 or len(r) != len(c):
            raise ValueError(f"TableDamping needs ≥ 1 point and as many c_values as ric_um "
                             f"(got {len(r)} clearances, {len(c)} values)")
        if any(b <= a for a, b in zip(r, r[1:])):
            raise ValueError(f"TableDamping.ric_um must be strictly increasing, got {r}")
        object.__setattr__(self, "ric_um", r)
        object.__setattr__(self, "c_values", c)

    def packed(self):
        return 3, np.array([float(len(self.ric_um)), *self.ric_um, *self.c_values])

    def describe(self):
        pts = ", ".join(f"({r:g} µm, {c:g})" for r, c in zip(self.ric_um, self.c_values))
        return f"table through {pts}"


def parse_table(text: str) -> TableDamping:
    """``"1:0.10, 25:0.05, 50:0.01"`` (RIC in µm : c̃; ``,`` or ``;`` between the points) →
    :class:`TableDamping`; a ValueError names the faulty item (1-based) and what is wrong
    with it, so every front end can show it as it is."""
    rics, cs = [], []
    for k, item in enumerate(x for x in text.replace(";", ",").split(",") if x.strip()):
        where = f"damping table item {k + 1} ({item.strip()!r})"
        try:
            r, c = item.split(":")
            r, c = float(r), float(c)
        except ValueError:
            raise ValueError(f"{where} must look like 'RIC_µm:c̃', e.g. '25:0.05'") from None
        r, c = _check_ric_um(f"{where}: RIC", r), _check_c(f"{where}: c̃", c)
        if rics and r <= rics[-1]:
            raise ValueError(f"{where}: the clearances must increase, and {r:g} µm follows "
                             f"{rics[-1]:g} µm")
        rics.append(r)
        cs.append(c)
    if not rics:
        raise ValueError("damping table is empty: give points like '1:0.10, 50:0.01'")
    return TableDamping(ric_um=tuple(rics), c_values=tuple(cs))


_CLASSES = {cls.name: cls for cls in (ConstantDamping, SteppedDamping, LinearDamping, TableDamping)}


def damping_law(name: str, **kwargs) -> DampingLaw:
    """The law called ``name`` ("constant", "stepped", "linear", "table"; "variable" = "stepped")."""
    if name == "variable":
        name = "stepped"
    check_choice("damping law", name, LAW_NAMES + ("variable",))
    return _CLASSES[name](**kwargs)


def law_from_dict(d: dict) -> DampingLaw:
    """Inverse of :meth:`DampingLaw.to_dict`."""
    d = dict(d)
    name = d.pop("name", None)
    check_choice("damping law", name, LAW_NAMES)
    kwargs = {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}
    return _CLASSES[name](**kwargs)


def as_law(law) -> DampingLaw:
    """Accept a :class:`DampingLaw` or a law name; return a law."""
    if isinstance(law, DampingLaw):
        return law
    if isinstance(law, str):
        return damping_law(law)
    raise ValueError(f"damping law = {law!r} must be a law name {LAW_NAMES} or a DampingLaw")


def c_tilde(law, ric_um: float) -> float:
    """c̃ for ``law`` (a name or a :class:`DampingLaw`) at a clearance in µm."""
    return as_law(law).c(ric_um)


@numba.njit(numba.float64(numba.int64, numba.float64[::1], numba.float64),
            cache=True, nogil=True)
def _c_tilde(code, p, ric_um):
    """Kernel: c̃ of law ``code`` with parameters ``p`` (see each law's ``packed``)."""
    if code == 0:
        return p[0]
    if code == 1:
        c_max, step, width, c_min = p[0], p[1], p[2], p[3]
        v = c_max - step * math.floor(ric_um / width)
        v = np.rint(v * 1e12) / 1e12
        return max(c_min, v)
    if code == 2:
        c0, c1, r0, r1 = p[0], p[1], p[2], p[3]
        v = c0 + (c1 - c0) * (ric_um - r0) / (r1 - r0)
        lo, hi = min(c0, c1), max(c0, c1)
        return min(hi, max(lo, v))
    # code 3: table
    n = int(p[0])
    xs = p[1:1 + n]
    ys = p[1 + n:1 + 2 * n]
    if ric_um <= xs[0]:
        return ys[0]
    if ric_um >= xs[n - 1]:
        return ys[n - 1]
    k = 0
    while xs[k + 1] < ric_um:
        k += 1
    w = (ric_um - xs[k]) / (xs[k + 1] - xs[k])
    return ys[k] + w * (ys[k + 1] - ys[k])


@numba.njit(numba.float64[::1](numba.int64, numba.float64[::1], numba.float64[::1]),
            cache=True, nogil=True)
def _c_tilde_curve(code, p, ric_um):
    out = np.empty(ric_um.shape[0])
    for i in range(ric_um.shape[0]):
        out[i] = _c_tilde(code, p, ric_um[i])
    return out


def _warm() -> None:
    for law in (ConstantDamping(), SteppedDamping(), LinearDamping(), TableDamping()):
        law.curve(np.array([1.0, 25.0]))
