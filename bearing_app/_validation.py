"""Small named validators shared by every public entry point.

Each raises :class:`ValueError` with a message that names the parameter, the value it got and
the range it allows, e.g. ``ric = -0.1 is outside the allowed range [0, 5] (dimensionless)``.
Kernels never validate; the public function in front of a kernel does, with these.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = [
    "check_real",
    "check_int",
    "check_choice",
    "check_finite_array",
    "format_range",
]


def _fmt(v: float) -> str:
    if v == math.inf:
        return "inf"
    if v == -math.inf:
        return "-inf"
    return f"{v:g}"


def format_range(lo: float, hi: float, lo_open: bool = False, hi_open: bool = False) -> str:
    """The interval in mathematical notation: ``[0, 5]``, ``(0, 1)``, ``[100, inf)``."""
    left = "(" if lo_open or lo == -math.inf else "["
    right = ")" if hi_open or hi == math.inf else "]"
    return f"{left}{_fmt(lo)}, {_fmt(hi)}{right}"


def _unit_suffix(unit: str) -> str:
    return f" ({unit})" if unit else ""


def check_real(
    name: str,
    value,
    lo: float = -math.inf,
    hi: float = math.inf,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> float:
    """Return ``value`` as a float after checking it is a finite real number inside the range."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} = {value!r} must be a real number in "
                         f"{format_range(lo, hi, lo_open, hi_open)}{_unit_suffix(unit)}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} = {v!r} must be finite; allowed range "
                         f"{format_range(lo, hi, lo_open, hi_open)}{_unit_suffix(unit)}")
    below = v <= lo if lo_open else v < lo
    above = v >= hi if hi_open else v > hi
    if below or above:
        raise ValueError(f"{name} = {v:g} is outside the allowed range "
                         f"{format_range(lo, hi, lo_open, hi_open)}{_unit_suffix(unit)}")
    return v


def check_int(name: str, value, lo: int = -(2**62), hi: int = 2**62, *, unit: str = "") -> int:
    """Return ``value`` as an int after checking it is integral and inside ``[lo, hi]``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, numbers.Real) and math.isfinite(float(value)) and float(value).is_integer():
            value = int(value)
        else:
            raise ValueError(f"{name} = {value!r} must be an integer in "
                             f"{format_range(lo, hi)}{_unit_suffix(unit)}")
    v = int(value)
    if v < lo or v > hi:
        raise ValueError(f"{name} = {v} is outside the allowed range "
                         f"{format_range(lo, hi)}{_unit_suffix(unit)}")
    return v


def check_choice(name: str, value, choices) -> str:
    """Return ``value`` if it is one of ``choices`` (strings), else say which ones are allowed."""
    choices = tuple(choices)
    if value not in choices:
        allowed = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} = {value!r} is not one of the allowed values: {allowed}")
    return value


def check_finite_array(name: str, values, *, ndim: int = 1, min_len: int = 1) -> np.ndarray:
    """Return a C-contiguous float64 copy-free view of ``values`` after checking shape and finiteness."""
    try:
        arr = np.ascontiguousarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of real numbers ({exc})") from None
    if arr.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    if arr.shape[0] < min_len:
        raise ValueError(f"{name} has length {arr.shape[0]}; at least {min_len} values are needed")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr.ravel()))[0])
        raise ValueError(f"{name} contains NaN or inf (first at flat index {bad})")
    return arr
