"""The app's live figures: plain Bokeh figures built once and updated in place.

Each class owns one ``bokeh.plotting.figure`` and the ``ColumnDataSource`` behind it;
``update(...)`` only assigns new data (and moves spans), so an update costs a data transfer and
a repaint — no new models, no document recomputation — and a user's zoom or pan survives it
(``DataRange1d`` follows new data until the user zooms, then stays; the reset tool returns to
auto-ranging).

Why not HoloViews ``DynamicMap`` here: measured on this app (2 cores, software-rendered
Chromium), each HoloViews plot update ran its plotting pipeline plus a recomputation of the
whole Bokeh document graph (0.15–0.3 s for ~900 models) on every slider move, several times per
move, putting the slider-to-plot latency at 2–3 s. Updating sources in place brings the server
side of a move to the cost of the numerics.

Physical units are on the axes; dimensionless values are in the hover. Every figure has the
Bokeh save tool (PNG export).
"""

from __future__ import annotations

import math

import numpy as np
from bokeh.models import ColumnDataSource, DataRange1d, HoverTool, Label, Range1d, Span

from ..study.classes import CLEARANCE_CLASSES
from ..study.palette import CLASS_COLORS, LAW_COLORS
from ..dynamics.frequencies import characteristic_frequencies_dimless
from ..dynamics.units import scales
from ._bokeh import lean, new_figure as _fig
from .rp_figure import _RP_PALETTE, RP_COLOR, RecurrenceFigure, rp_density, rp_png  # noqa: F401

__all__ = ["CLASS_COLORS", "LAW_COLORS", "rp_density", "rp_png", "TraceFigure",
           "RecurrenceFigure", "PhaseFigure", "OrbitFigure", "SpectrumFigure", "DampingFigure",
           "bands_source", "lean"]


def bands_source() -> ColumnDataSource:
    """The C2/CN/C3/C4 clearance bands (they overlap) for a ``vstrip`` glyph."""
    return ColumnDataSource({
        "x0": [c.lo_um for c in CLEARANCE_CLASSES], "x1": [c.hi_um for c in CLEARANCE_CLASSES],
        "name": [c.name for c in CLEARANCE_CLASSES],
        "color": [CLASS_COLORS[c.name] for c in CLEARANCE_CLASSES]})


def _f32(a) -> np.ndarray:
    """Display data as float32: half the bytes to the browser, 7 digits are plenty to draw."""
    return np.asarray(a, dtype=np.float32)


class TraceFigure:
    """X″ (and optionally Y″) against time; SI (ms, m/s²) or dimensionless (τ, X″)."""

    LABELS = {"SI": ("t (ms)", "ẍ (m/s²)"), "dimensionless": ("τ (dimensionless)",
                                                           "X″ (dimensionless)")}

    def __init__(self, height: int = 260):
        self.source = ColumnDataSource({"t": [], "ax": [], "ay": []})
        self.fig = _fig(height=height, title="Vertical acceleration", x_range=DataRange1d(),
                        y_range=DataRange1d(), x_axis_label="t (ms)",
                        y_axis_label="ẍ (m/s²)")
        self.ax = self.fig.line("t", "ax", source=self.source, color="#1f77b4",
                                line_width=1.2, legend_label="vertical X″")
        self.ay = self.fig.line("t", "ay", source=self.source, color="#ff7f0e",
                                line_width=1.0, legend_label="horizontal Y″", visible=False)
        self.fig.add_tools(HoverTool(renderers=[self.ax], tooltips=[("t", "@t{0.000}"),
                                                                    ("X″", "@ax{0.0000}")]))
        self.fig.legend.location = "top_right"
        self.fig.legend.click_policy = "hide"
        self.units = "SI"
        lean(self.fig)

    def update(self, trajectory, units: str = "SI", show_y: bool = False) -> None:
        if units != self.units:
            self.fig.xaxis.axis_label, self.fig.yaxis.axis_label = self.LABELS[units]
            self.units = units
        self.ay.visible = bool(show_y)
        if trajectory is None:
            self.source.data = {"t": [], "ax": [], "ay": []}
            return
        s = scales()
        t = np.asarray(trajectory.t)
        ax, ay = np.asarray(trajectory.ax), np.asarray(trajectory.ay)
        if units == "SI":
            t, ax, ay = t / s.omega0 * 1e3, ax * s.a0, ay * s.a0
        # Y″ is sent only when shown: a slider move then carries two columns, not three
        self.source.data = {"t": _f32(t), "ax": _f32(ax),
                            "ay": _f32(ay) if show_y else np.full(len(t), np.nan, np.float32)}


class PhaseFigure:
    """Vertical state space: x (µm) against ẋ (mm/s, so the ticks read 1, 2, … not 2.000e−3)."""

    def __init__(self, height: int = 420):
        self.source = ColumnDataSource({"x_um": [], "v": []})
        self.fig = _fig(height=height, title="Phase portrait (vertical)",
                        x_axis_label="x (µm)", y_axis_label="ẋ (mm/s)")
        r = self.fig.line("x_um", "v", source=self.source, color="#444444", line_width=0.9)
        self.fig.add_tools(HoverTool(renderers=[r], tooltips=[("x", "@x_um{0.000} µm"),
                                                              ("ẋ", "@v{0.000} mm/s")]))
        lean(self.fig)

    def update(self, trajectory) -> None:
        if trajectory is None:
            self.source.data = {k: [] for k in self.source.data}
            return
        s = scales()
        x, v = np.asarray(trajectory.x), np.asarray(trajectory.vx)
        self.source.data = {"x_um": _f32(x * s.x0 * 1e6), "v": _f32(v * s.x0 * s.omega0 * 1e3)}


class OrbitFigure:
    """Shaft-centre path (horizontal y, vertical x, µm) inside the clearance circle."""

    def __init__(self, height: int = 420):
        self.source = ColumnDataSource({"y_um": [], "x_um": []})
        self.circle = ColumnDataSource({"y": [], "x": []})
        self.fig = _fig(height=height, title="Shaft orbit in the clearance (dashed: RIC)",
                        x_axis_label="y, horizontal (µm)",
                        y_axis_label="x, vertical, + = load direction (µm)", match_aspect=True)
        self.fig.line("y", "x", source=self.circle, color="#999999", line_dash="dashed")
        self.fig.line("y_um", "x_um", source=self.source, color="#444444", line_width=0.9)
        lean(self.fig)

    def update(self, trajectory, ric_um: float | None) -> None:
        phi = np.linspace(0, 2 * np.pi, 241)
        r = 0.0 if ric_um is None else ric_um
        self.circle.data = {"y": r * np.sin(phi), "x": r * np.cos(phi)}
        if trajectory is None:
            self.source.data = {"y_um": [], "x_um": []}
            return
        um = scales().x0 * 1e6
        self.source.data = {"y_um": _f32(np.asarray(trajectory.y) * um),
                            "x_um": _f32(np.asarray(trajectory.x) * um)}


class SpectrumFigure:
    """Amplitude spectrum of X″ (Hann window, kHz, m/s²) with FTF, BPFO, BPFI, shaft marks."""

    MARKS = {"shaft": "#7f7f7f", "ftf": "#8c564b", "bpfo": "#d62728", "bpfi": "#9467bd"}

    def __init__(self, height: int = 420, harmonics: int = 3):
        self.harmonics = harmonics
        self.source = ColumnDataSource({"f": [], "amp": []})
        self.fig = _fig(height=height, title="Spectrum of the vertical acceleration",
                        x_axis_label="f (kHz)", y_axis_label="|ẍ| (m/s²)",
                        x_range=Range1d(0, 1))
        r = self.fig.line("f", "amp", source=self.source, color="#333333", line_width=1)
        self.fig.add_tools(HoverTool(renderers=[r], tooltips=[("f", "@f{0.000} kHz"),
                                                              ("|ẍ|", "@amp{0.0000} m/s²")]))
        self.spans: dict[str, list[Span]] = {}
        self.labels: dict[str, Label] = {}
        for row, (name, color) in enumerate(self.MARKS.items()):
            n = 1 if name == "shaft" else harmonics
            self.spans[name] = []
            for _ in range(n):
                sp = Span(location=math.nan, dimension="height", line_color=color,
                          line_dash="dotted", line_width=1.3)
                self.fig.add_layout(sp)
                self.spans[name].append(sp)
            # two rows of labels: FTF sits at 0.4× the shaft frequency and BPFI 1.9 shaft
            # orders above BPFO, so neighbours in one row would overprint each other
            lab = Label(x=math.nan, y=0, y_units="screen", y_offset=4 + 13 * (row % 2),
                        x_offset=2, text=name.upper(), text_color=color, text_font_size="10px")
            self.fig.add_layout(lab)
            self.labels[name] = lab
        lean(self.fig)

    def update(self, trajectory) -> None:
        if trajectory is None or trajectory.n_valid < 8:
            self.source.data = {"f": [], "amp": []}
            return
        s = scales()
        a = np.nan_to_num(np.asarray(trajectory.ax, dtype=float))
        a = a - a.mean()
        w = np.hanning(len(a))
        amp = 2.0 * np.abs(np.fft.rfft(a * w)) / w.sum() * s.a0
        f = np.fft.rfftfreq(len(a), d=trajectory.config.dt / s.omega0) / 1e3
        self.source.data = {"f": _f32(f), "amp": _f32(amp)}
        cf = characteristic_frequencies_dimless(trajectory.params).scaled(s.omega0 / 1e3)
        for name, spans in self.spans.items():
            f0 = getattr(cf, name)
            for k, sp in enumerate(spans, start=1):
                sp.location = f0 * k
            self.labels[name].x = f0
        self.fig.x_range.update(start=0, end=float(min(f[-1], max(4 * cf.bpfi, 8 * cf.bpfo))))


class DampingFigure:
    """The damping laws c̃(RIC) over the class bands (the paper's Fig. 2) and the current point."""

    def __init__(self, height: int = 420):
        self.fig = _fig(height=height, title="Damping vs clearance (paper Fig. 2)",
                        x_axis_label="RIC (µm)", y_axis_label="c̃ (dimensionless)",
                        x_range=Range1d(0, 52))
        self.fig.vstrip(x0="x0", x1="x1", source=bands_source(), fill_color="color",
                        fill_alpha=0.12, line_alpha=0)
        self.const = ColumnDataSource({"ric": [], "c": [], "c_si": []})
        self.var = ColumnDataSource({"ric": [], "c": [], "c_si": []})
        self.point = ColumnDataSource({"ric": [], "c": [], "c_si": []})
        r1 = self.fig.line("ric", "c", source=self.const, color=LAW_COLORS["constant"],
                           line_width=2.5, legend_label="constant")
        self.var_line = self.fig.line("ric", "c", source=self.var, color=LAW_COLORS["stepped"],
                                      line_width=2.5, legend_label="variable")
        self.fig.scatter("ric", "c", source=self.point, size=11, color="black",
                         legend_label="this point")
        self.fig.add_tools(HoverTool(renderers=[r1, self.var_line], tooltips=[
            ("RIC", "@ric{0.00} µm"), ("c̃", "@c{0.0000}"), ("c", "@c_si{0} N·s/m")]))
        self.fig.legend.location = "top_right"
        lean(self.fig)

    def update(self, laws, ric_um: float | None, c_now: float | None, rmax: float = 50.0):
        c0 = scales().c0
        r = np.linspace(0.0, rmax, 2001)
        for src, law in zip((self.const, self.var), laws):
            c = law.curve(r)
            src.data = {"ric": r, "c": c, "c_si": c * c0}
        if len(laws) > 1:
            self.var_line.glyph.line_color = LAW_COLORS.get(laws[1].name, "black")
            self.fig.legend.items[1].label = {"value": f"variable ({laws[1].name})"}
        if ric_um is None or c_now is None:
            self.point.data = {"ric": [], "c": [], "c_si": []}
        else:
            self.point.data = {"ric": [ric_um], "c": [c_now], "c_si": [c_now * c0]}
