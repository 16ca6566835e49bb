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

import numpy as np
from bokeh.models import ColumnDataSource, DataRange1d, HoverTool, Label, LabelSet, Range1d

from ..study.classes import CLEARANCE_CLASSES
from ..study.palette import CLASS_COLORS, LAW_COLORS
from ..dynamics.frequencies import characteristic_frequencies_dimless
from ..dynamics.units import scales
from ._bokeh import lean, new_figure as _fig, steady_axis
from .rp_figure import _RP_PALETTE, RP_COLOR, RecurrenceFigure, rp_density, rp_png  # noqa: F401

__all__ = ["CLASS_COLORS", "LAW_COLORS", "rp_density", "rp_png", "TraceFigure", "RecurrenceFigure",
           "PhaseFigure", "OrbitFigure", "SpectrumFigure", "DampingFigure", "bands_source",
           "band_labels", "legend_above", "lean"]


def bands_source() -> ColumnDataSource:
    """The C2/CN/C3/C4 clearance bands (they overlap) for a ``vstrip`` glyph, and where their
    names go (``label_x``: the middle of the part of a band no other band covers)."""
    classes = CLEARANCE_CLASSES
    label_x = []
    for k, c in enumerate(classes):
        lo = max([c.lo_um] + [o.hi_um for o in classes[:k] if o.hi_um < c.hi_um])
        hi = min([c.hi_um] + [o.lo_um for o in classes[k + 1:] if o.lo_um > c.lo_um])
        label_x.append(0.5 * (lo + hi) if lo < hi else 0.5 * (c.lo_um + c.hi_um))
    return ColumnDataSource({
        "x0": [c.lo_um for c in classes], "x1": [c.hi_um for c in classes],
        "name": [c.name for c in classes], "label_x": label_x,
        "color": [CLASS_COLORS[c.name] for c in classes]})


def band_labels(fig, source: ColumnDataSource, font_size: str = "9px") -> LabelSet:
    """The class names at the top of their bands, whatever the y range: the labels sit in a
    fixed 0–1 range of their own."""
    fig.extra_y_ranges = {**fig.extra_y_ranges, "bands": Range1d(0, 1)}
    labels = LabelSet(x="label_x", y=1, y_range_name="bands", text="name", source=source,
                      text_color={"field": "color"}, text_font_size=font_size,
                      text_font_style="bold", text_align="center", text_baseline="top", y_offset=-2,
                      background_fill_color="white", background_fill_alpha=0.6)
    fig.add_layout(labels)
    return labels


def legend_above(fig, font_size: str = "10px"):
    """Move the figure's legend above the plot area, in one row: it never covers data."""
    legend = fig.legend[0]
    legend.orientation, legend.location = "horizontal", "top_left"
    legend.label_text_font_size, legend.glyph_width, legend.glyph_height = font_size, 14, 12
    legend.padding, legend.margin, legend.spacing = 0, 2, 8
    legend.label_height, legend.border_line_alpha = 12, 0
    fig.add_layout(legend, "above")
    return legend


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
        legend_above(self.fig).click_policy = "hide"
        steady_axis(self.fig.yaxis[0])
        self.units = "SI"
        self._ready: tuple | None = None      # ((trajectory, units, show_y), data): prerender
        lean(self.fig)

    def update(self, trajectory, units: str = "SI", show_y: bool = False) -> None:
        if units != self.units:
            self.fig.xaxis.axis_label, self.fig.yaxis.axis_label = self.LABELS[units]
            self.units = units
        self.ay.visible = bool(show_y)
        ready, self._ready = self._ready, None
        key = (trajectory, units, bool(show_y))
        if ready is not None and ready[0] == key:
            self.source.data = ready[1]
        else:
            self.source.data = _trace_data(*key)

    def prerender(self, trajectory, units: str = "SI", show_y: bool = False) -> None:
        """Convert ``trajectory`` for :meth:`update` ahead of time, in the thread that computed
        it (off the page's event loop)."""
        self._ready = ((trajectory, units, bool(show_y)), _trace_data(trajectory, units, show_y))


def _trace_data(trajectory, units: str, show_y: bool) -> dict:
    if trajectory is None:
        return {"t": [], "ax": [], "ay": []}
    s = scales()
    t = np.asarray(trajectory.t)
    ax, ay = np.asarray(trajectory.ax), np.asarray(trajectory.ay)
    if units == "SI":
        t, ax, ay = t / s.omega0 * 1e3, ax * s.a0, ay * s.a0
    # Y″ is sent only when shown: a slider move then carries two columns, not three
    return {"t": _f32(t), "ax": _f32(ax),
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
        steady_axis(self.fig.yaxis[0])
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


def nearest_mark(f: float, marks: dict, max_order: int) -> tuple[str, int, float]:
    """The characteristic frequency or harmonic nearest to ``f``: (name, order k, k·f0) over
    ``marks`` {name: f0} and k = 1 … max_order."""
    return min(((name, k, k * f0) for name, f0 in marks.items() if f0 > 0
                for k in range(1, max_order + 1)), key=lambda c: abs(c[2] - f))


def peak_text(f: float, amp: float, name: str, k: int, fk: float) -> str:
    """The largest peak's label: its frequency and amplitude and the mark it is nearest."""
    mark = name.upper() if name != "shaft" else "shaft"
    return (f"largest peak {f:.3g} kHz ({amp:.3g} m/s²) ≈ "
            f"{'' if k == 1 else f'{k}×'}{mark} = {fk:.3g} kHz")


class SpectrumFigure:
    """Amplitude spectrum of X″ (Hann window, kHz, m/s²) with the shaft, FTF, BPFO and BPFI
    marks (and harmonics), keyed by a legend above the plot so no label sits on another, and
    the largest peak marked and named after the mark it is nearest."""

    MARKS = {"shaft": "#7f7f7f", "ftf": "#8c564b", "bpfo": "#d62728", "bpfi": "#9467bd"}
    #: Harmonics of the marks considered when naming the largest peak.
    PEAK_ORDERS = 12

    def __init__(self, height: int = 420, harmonics: int = 3):
        self.harmonics = harmonics
        self.source = ColumnDataSource({"f": [], "amp": []})
        self.fig = _fig(height=height, title="Spectrum of the vertical acceleration",
                        x_axis_label="f (kHz)", y_axis_label="|ẍ| (m/s²)",
                        x_range=Range1d(0, 1))
        r = self.fig.line("f", "amp", source=self.source, color="#333333", line_width=1)
        self.fig.add_tools(HoverTool(renderers=[r], tooltips=[("f", "@f{0.000} kHz"),
                                                              ("|ẍ|", "@amp{0.0000} m/s²")]))
        self.marks: dict[str, ColumnDataSource] = {}
        for name, color in self.MARKS.items():
            n = 1 if name == "shaft" else harmonics
            label = "shaft" if name == "shaft" else f"{name.upper()} ×1–{n}"
            self.marks[name] = src = ColumnDataSource({"x": []})
            self.fig.vspan(x="x", source=src, line_color=color, line_dash="dotted",
                           line_width=1.3, legend_label=label)
        self.peak = ColumnDataSource({"f": [], "amp": []})
        self.fig.scatter("f", "amp", source=self.peak, size=10, fill_alpha=0,
                         line_color="#000000", line_width=1.5)
        self.peak_label = Label(x=0, y=0, text="", text_font_size="11px", x_offset=8,
                                text_baseline="middle", background_fill_color="white",
                                background_fill_alpha=0.8, visible=False)
        self.fig.add_layout(self.peak_label)
        legend_above(self.fig)
        lean(self.fig)

    def update(self, trajectory) -> None:
        if trajectory is None or trajectory.n_valid < 8:
            self.source.data = {"f": [], "amp": []}
            self.peak.data = {"f": [], "amp": []}
            self.peak_label.visible = False
            return
        s = scales()
        a = np.nan_to_num(np.asarray(trajectory.ax, dtype=float))
        a = a - a.mean()
        w = np.hanning(len(a))
        amp = 2.0 * np.abs(np.fft.rfft(a * w)) / w.sum() * s.a0
        f = np.fft.rfftfreq(len(a), d=trajectory.config.dt / s.omega0) / 1e3
        self.source.data = {"f": _f32(f), "amp": _f32(amp)}
        cf = characteristic_frequencies_dimless(trajectory.params).scaled(s.omega0 / 1e3)
        for name, src in self.marks.items():
            f0 = getattr(cf, name)
            src.data = {"x": [f0 * k for k in range(1, (1 if name == "shaft" else
                                                         self.harmonics) + 1)]}
        f_end = float(min(f[-1], max(4 * cf.bpfi, 8 * cf.bpfo)))
        self.fig.x_range.update(start=0, end=f_end)
        self._mark_peak(f, amp, {n: getattr(cf, n) for n in self.MARKS}, f_end)

    def _mark_peak(self, f, amp, marks: dict, f_end: float) -> None:
        # from the third bin: the Hann window leaks what is left of the mean into the first two
        k = 2 + int(np.argmax(amp[2:])) if len(amp) > 2 else int(np.argmax(amp))
        fp, ap = float(f[k]), float(amp[k])
        self.peak.data = {"f": [fp], "amp": [ap]}
        right = fp > 0.6 * f_end       # near the right edge the text goes to the peak's left
        self.peak_label.update(x=fp, y=ap, text=peak_text(fp, ap, *nearest_mark(
            fp, marks, self.PEAK_ORDERS)), text_align="right" if right else "left",
            x_offset=-8 if right else 8, visible=True)


class DampingFigure:
    """The damping laws c̃(RIC) over the class bands (the paper's Fig. 2) and the current point."""

    def __init__(self, height: int = 420):
        self.fig = _fig(height=height, title="Damping vs clearance (paper Fig. 2)",
                        x_axis_label="RIC (µm)", y_axis_label="c̃ (dimensionless)",
                        x_range=Range1d(0, 52))
        bands = bands_source()
        self.fig.vstrip(x0="x0", x1="x1", source=bands, fill_color="color",
                        fill_alpha=0.12, line_alpha=0)
        band_labels(self.fig, bands, "11px")
        self.const = ColumnDataSource({"ric": [], "c": [], "c_si": []})
        self.var = ColumnDataSource({"ric": [], "c": [], "c_si": []})
        self.point = ColumnDataSource({"ric": [], "c": [], "c_si": []})
        r1 = self.fig.line("ric", "c", source=self.const, color=LAW_COLORS["constant"],
                           line_width=2.5, legend_label="constant")
        self.var_line = self.fig.line("ric", "c", source=self.var, color=LAW_COLORS["stepped"],
                                      line_width=2.5, legend_label="variable")
        # open, so it reads on either law's line
        self.fig.scatter("ric", "c", source=self.point, size=11, fill_color="white",
                         line_color="black", line_width=2, legend_label="this point")
        self.fig.add_tools(HoverTool(renderers=[r1, self.var_line], tooltips=[
            ("RIC", "@ric{0.00} µm"), ("c̃", "@c{0.0000}"), ("c", "@c_si{0} N·s/m")]))
        legend_above(self.fig)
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
