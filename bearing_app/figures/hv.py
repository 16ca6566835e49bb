"""HoloViews objects for every result type, composable with ``+`` and ``*`` and styled with
``.opts`` (Bokeh backend in the notebooks; any backend HoloViews has).

==========================  ===============================================================
:func:`trajectory`          X″ in m/s² against time (hv.Curve)
:func:`orbit`               the shaft centre's path y against x in µm (hv.Path)
:func:`recurrence_plot`     R as an hv.Image; above ``max_px`` vectors the density of
                            recurrent pairs per block (rasterized from the bit-set)
:func:`sweep_curves`        one quantifier against RIC per law over the class bands (hv.VSpan)
:func:`regime_map`          one quantity over RIC × speed or load (hv.QuadMesh), with the
                            bearing's limiting speed drawn on a speed map
:func:`bifurcation`         the section points against RIC (hv.Points)
==========================  ===============================================================

Each function returns a HoloViews element or overlay and draws nothing itself; the numbers come
from the core's result objects. The app's live views stay plain Bokeh figures updated in place
(README, "Which plotting library where", measured by ``benchmarks/hv_vs_bokeh.py``).
"""

from __future__ import annotations

import holoviews as hv
import holoviews.plotting.bokeh  # noqa: F401  (registers the backend the styles below are for)
import numpy as np

if hv.Store.current_backend not in hv.Store.loaded_backends():
    hv.Store.set_current_backend("bokeh")   # without hv.extension (a script, a test), Bokeh

from ..dynamics.params import Bearing
from ..recurrence.matrix import block_density
from ..study.classes import CLEARANCE_CLASSES
from ..study.palette import CLASS_COLORS, LAW_COLORS, MEASURE_LABELS

__all__ = ["trajectory", "orbit", "recurrence_plot", "sweep_curves", "class_spans",
           "regime_map", "bifurcation"]

_RIC = hv.Dimension("ric_um", label="RIC", unit="µm")


def _label(quantity: str) -> str:
    return MEASURE_LABELS.get(quantity, quantity).replace("\n", " ")


def trajectory(tr, bearing: Bearing | None = None) -> hv.Curve:
    """X″ [m/s²] against t [s] of a :class:`~bearing_app.dynamics.integrator.Trajectory`."""
    si = tr.physical(bearing)
    return hv.Curve((si["t_s"], si["ax_m_s2"]), hv.Dimension("t_s", label="t", unit="s"),
                    hv.Dimension("ax_m_s2", label="X″", unit="m/s²"), label="X″")


def orbit(tr, bearing: Bearing | None = None) -> hv.Path:
    """The shaft centre's path, y against x in µm."""
    si = tr.physical(bearing)
    return hv.Path([np.c_[si["x_um"], si["y_um"]]],
                   [hv.Dimension("x_um", label="x", unit="µm"),
                    hv.Dimension("y_um", label="y", unit="µm")])


def recurrence_plot(matrix, max_px: int = 600) -> hv.Image:
    """R (a :class:`~bearing_app.recurrence.matrix.RecurrenceMatrix` or 0/1 array) as an image,
    i along x and j along y; for N > ``max_px`` each pixel is the fraction of recurrent pairs
    in its f×f block (:func:`~bearing_app.recurrence.matrix.block_density`), so a plot of any N
    is at most max_px² pixels."""
    dens, f = block_density(matrix, max_px)
    n = dens.shape[0] * f
    label = "recurrent" if f == 1 else f"recurrent fraction of {f}×{f} pairs"
    return hv.Image(dens.T, bounds=(0, 0, n, n), kdims=["i", "j"],
                    vdims=[hv.Dimension("R", label=label, range=(0, 1))])


def class_spans(alpha: float = 0.12) -> hv.Overlay:
    """The clearance classes C2, CN, C3, C4 as vertical bands over a RIC axis."""
    return hv.Overlay([hv.VSpan(c.lo_um, c.hi_um, label=c.name).opts(
        color=CLASS_COLORS[c.name], alpha=alpha) for c in CLEARANCE_CLASSES])


def sweep_curves(result, measure: str, laws=None, bands: bool = True) -> hv.Overlay:
    """One quantifier of a :class:`~bearing_app.study.sweep.SweepResult` against RIC, a curve
    per law (the law's colour), over the class bands."""
    laws = result.laws if laws is None else tuple(laws)
    dim = hv.Dimension(measure, label=_label(measure))
    curves = [hv.Curve(result.curve(law, measure), _RIC, dim, label=law).opts(
        color=LAW_COLORS.get(law.split("#")[0], "black")) for law in laws]
    layers = ([*class_spans()] if bands else []) + curves
    return hv.Overlay(layers)


def regime_map(result, quantity: str, law: str | None = None,
               bearing: Bearing | None = None, mark=None) -> hv.Overlay:
    """One quantity of a :class:`~bearing_app.study.regime_map.RegimeMap` over RIC (x) and
    speed or load (y), for ``law`` (default: the map's first). On a speed map the bearing's
    limiting speed is a horizontal line; ``mark`` = (RIC, speed or load) draws a point."""
    law = result.laws[0] if law is None else law
    values = np.asarray(result.get(law, quantity), dtype=float)
    axis = hv.Dimension(result.axis, label=result.axis_label.split(" [")[0],
                        unit=result.axis_label.split("[")[-1].rstrip("]"))
    mesh = hv.QuadMesh((result.ric_um, result.axis_values, values), [_RIC, axis],
                       hv.Dimension(quantity, label=_label(quantity)), label=law)
    layers = [mesh]
    if result.axis == "speed_rpm":
        limit = (Bearing() if bearing is None else bearing).limiting_speed_rpm
        layers.append(hv.HLine(limit, label="limiting speed").opts(color="red", line_width=1.5))
    if mark is not None:
        layers.append(hv.Points([tuple(mark)], [_RIC, axis], label="current point").opts(
            color="white", size=9, marker="x", line_width=2))
    return hv.Overlay(layers)


def bifurcation(result, coordinate: str = "x", ric_um: float | None = None) -> hv.Overlay:
    """The section points of a :class:`~bearing_app.study.bifurcation.BifurcationResult`,
    ``coordinate`` ("x" or "y", µm) against RIC; ``ric_um`` draws the current clearance."""
    if coordinate not in ("x", "y"):
        raise ValueError(f"coordinate = {coordinate!r} must be 'x' or 'y'")
    vals = result.x_um if coordinate == "x" else result.y_um
    ric = np.repeat(result.ric_um, vals.shape[1])
    dim = hv.Dimension(f"{coordinate}_um", label=f"{coordinate} once per revolution", unit="µm")
    pts = hv.Points((ric, vals.ravel()), [_RIC, dim], label="section points").opts(
        size=1.5, color="black")
    layers = [pts]
    if ric_um is not None:
        layers.append(hv.VLine(float(ric_um), label="current RIC").opts(color="#8b008b"))
    return hv.Overlay(layers)
