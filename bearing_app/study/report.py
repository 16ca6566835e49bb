"""A diagnosis as one zip: its figures as PNG, the settings, the windows' RQA and the
diagnosis itself, named by bearing, damping law and clearance (docs/diagnose.md §6).

The CLI (``bearing-app diagnose … --report r.zip``) and the app's download write the same
files through :func:`report_zip`:

* ``diagnosis_<stem>.json`` — :meth:`Diagnosis.to_json` (every input, the result, the posterior);
* ``settings_<stem>.json`` — the front end's settings (options or controls) and the diagnosis's
  inputs;
* ``rqa_windows_<stem>.csv`` — one row per window of the record: its start time and its 13
  measures, RMS and peak;
* ``posterior_<stem>.png``, ``signal_<stem>.png``, ``rp_<stem>.png``, ``curve_<measure>_<stem>.png``
  and, for a long record, ``trend_<stem>.png`` — drawn by :mod:`bearing_app._png` (no plotting
  library needed); ``README.txt`` says what each axis is.

``<stem>`` is ``<bearing>_<law>_RIC<MAP>um`` (``RICnone`` when no simulated clearance
resembles the record). The zip is written atomically: complete under its name or not at all.
"""

from __future__ import annotations

import io
import re
import zipfile

import numpy as np

from .._io import atomic_writer, json_text
from .._png import Canvas
from .._version import __version__
from .palette import CLASS_COLORS

__all__ = ["report_stem", "report_files", "report_zip", "write_report", "first_window_rp"]

_BLUE, _RED, _GREY = "#1f4e9c", "#c0392b", "#888888"
W, H = 640, 300


def report_stem(d) -> str:
    """``<bearing>_<law>_RIC<MAP>um`` with characters safe in any file system."""
    ric = f"{d.map_um:g}" if d.in_range else "none"
    raw = f"{d.inputs['bearing']}_{d.inputs['law']['name']}_RIC{ric}um"
    return re.sub(r"[^A-Za-z0-9._-]+", "-", raw)


def _posterior_png(d) -> bytes:
    g, p = d.grid_um, d.posterior
    c = Canvas(W, H, (g[0], g[-1]), (0.0, max(float(np.max(p)), 1e-12) * 1.08))
    for cls in d.classes:
        c.band(cls.lo_um, cls.hi_um, CLASS_COLORS.get(cls.name, _GREY), 0.10)
    if d.in_range:
        c.band(*d.interval_um, _BLUE, 0.18)
    step = float(np.min(np.diff(g))) if g.size > 1 else 1.0
    c.bars(g, p, _BLUE, 0.8 * step)
    if np.isfinite(d.map_um):
        c.vline(d.map_um, _RED)
    return c.png()


def _signal_png(x: np.ndarray, fs_hz: float) -> bytes:
    """The record as a min/max envelope per pixel column (every sample shown)."""
    n = x.size
    t_end = n / fs_hz
    lim = float(np.max(np.abs(x))) or 1.0
    c = Canvas(W, H, (0.0, t_end), (-lim, lim))
    cols = W - Canvas.LEFT - Canvas.RIGHT
    edges = np.linspace(0, n, cols + 1).astype(int)
    for k in range(cols):
        seg = x[edges[k]:max(edges[k + 1], edges[k] + 1)]
        t = (edges[k] + 0.5) / fs_hz
        c.line([t, t], [float(seg.min()), float(seg.max())], _BLUE)
    return c.png()


def first_window_rp(d, x_si: np.ndarray, fs_hz: float):
    """The recurrence matrix of the record's first window (``x_si`` in m/s²), as the diagnosis
    saw it: on the model grid, dimensionless, with its RQA settings; None if there is none."""
    from ..dynamics.params import Bearing
    from ..dynamics.units import scales
    from ..recurrence.matrix import recurrence_matrix
    from ..recurrence.settings import RQASettings
    from .diagnose import to_model_grid
    i = d.inputs
    bearing = Bearing.from_dict(i["bearing_model"])
    s = scales(bearing)
    y, _ = to_model_grid(np.asarray(x_si, dtype=float), fs_hz, s.omega0 / i["model_dt"])
    seg = y[:i["window_samples"]] / s.a0
    if seg.size < i["window_samples"]:
        return None
    st = RQASettings.from_dict(i["rqa"])
    try:
        return recurrence_matrix(seg, st.m, st.tau, st.threshold, st.metric, st.theiler,
                                 st.convention, st.normalize)
    except ValueError:
        return None


def _rp_png(d, x: np.ndarray, fs_hz: float) -> bytes | None:
    """The recurrence plot of the record's first window (:func:`first_window_rp`)."""
    from ..recurrence.matrix import block_density
    rm = first_window_rp(d, x, fs_hz)
    if rm is None:
        return None
    dens, _ = block_density(rm, 300)
    img = np.flipud(dens)[:, :, None]                 # row 0 at the top: i = N − 1
    rgb = np.round(255 + (np.array([31, 78, 156]) - 255) * img).astype(np.uint8)
    side = 360
    c = Canvas(side + Canvas.LEFT + Canvas.RIGHT, side + Canvas.TOP + Canvas.BOTTOM,
               (0, rm.n), (0, rm.n))
    c.image(rgb)
    return c.png()


def _curve_png(d, name: str) -> bytes | None:
    """The reference's curve of ``name`` over RIC (mean ± sd of its windows), the record's
    windows as dots at the MAP."""
    if name not in d.reference or name not in d.windows:
        return None
    mean, sd = (np.asarray(v, dtype=float) for v in d.reference[name])
    y = np.asarray(d.windows[name], dtype=float)
    vals = np.concatenate([mean - sd, mean + sd, y])
    vals = vals[np.isfinite(vals)]
    if vals.size == 0:
        return None
    lo, hi = float(vals.min()), float(vals.max())
    pad = 0.05 * (hi - lo or 1.0)
    g = d.grid_um
    c = Canvas(W, H, (g[0], g[-1]), (lo - pad, hi + pad))
    for cls in d.classes:
        c.band(cls.lo_um, cls.hi_um, CLASS_COLORS.get(cls.name, _GREY), 0.08)
    c.line(g, mean - sd, _GREY)
    c.line(g, mean + sd, _GREY)
    c.line(g, mean, _BLUE, thick=2)
    if np.isfinite(d.map_um):
        c.dots(np.full(y.size, d.map_um), y, _RED)
    return c.png()


def _trend_png(d) -> bytes | None:
    if not d.trend:
        return None
    t = np.array([0.5 * (b["t_start_s"] + b["t_end_s"]) for b in d.trend])
    m = np.array([b["map_um"] for b in d.trend])
    lo = np.array([b["interval_um"][0] for b in d.trend])
    hi = np.array([b["interval_um"][1] for b in d.trend])
    g = d.grid_um
    c = Canvas(W, H, (0.0, d.trend[-1]["t_end_s"]), (g[0], g[-1]))
    for ti, a, b in zip(t, lo, hi):
        c.line([ti, ti], [a, b], _GREY, thick=3)
    c.line(t, m, _BLUE)
    c.dots(t, m, _BLUE, r=3)
    return c.png()


def _windows_csv(d) -> str:
    import pandas as pd
    from .exports import table_csv
    idx = np.arange(d.n_windows)
    cols = {"window": idx, "t_start_s": idx * d.window_s}
    cols.update({k: np.asarray(v, dtype=float) for k, v in d.windows.items()})
    return table_csv("diagnosis windows (RQA per window of the record)",
                     {"inputs": d.inputs}, pd.DataFrame(cols))


def _readme(stem: str, names: list[str], d) -> str:
    i = d.inputs
    lines = [f"bearing_app {__version__}: diagnosis report {stem}", "",
             d.summary(), "", "Files and figure axes:"]
    what = {
        "posterior": "x: RIC [µm] over the reference grid; y: posterior probability per grid "
                     "clearance (bars); shaded: the clearance classes and the 90 % interval; "
                     "red line: the MAP",
        "signal": f"x: time [s]; y: the record [{i['units']}], min/max per pixel column",
        "rp": "the recurrence plot of the record's first window (x, y: vector index)",
        "trend": "x: time [s]; y: RIC [µm]: each block's MAP (dots) and 90 % interval (bars)",
        "curve": "x: RIC [µm]; y: the measure: the reference's mean (blue) ± one standard "
                 "deviation over its windows (grey); red dots: the record's windows at the MAP",
        "diagnosis": "the diagnosis as JSON (every input, the result, the posterior)",
        "settings": "the settings the diagnosis was made with",
        "rqa_windows": "one row per window: start time [s], the 13 RQA measures, RMS and peak "
                       "[m/s²]",
    }
    for n in names:
        key = next((k for k in what if n.startswith(k)), None)
        lines.append(f"* {n}: {what.get(key, '')}")
    return "\n".join(lines) + "\n"


def report_files(d, signal, fs_hz: float, settings: dict | None = None) -> dict[str, bytes]:
    """``{file name: contents}`` of the report of ``d`` on the record ``signal`` (in the
    diagnosis's units) sampled at ``fs_hz``; ``settings`` are the front end's."""
    stem = report_stem(d)
    x = np.asarray(signal, dtype=float)
    files = {f"diagnosis_{stem}.json": d.to_json().encode(),
             f"settings_{stem}.json": json_text({"version": __version__,
                                                 "front_end": settings or {},
                                                 "diagnosis_inputs": d.inputs}).encode(),
             f"rqa_windows_{stem}.csv": _windows_csv(d).encode(),
             f"posterior_{stem}.png": _posterior_png(d),
             f"signal_{stem}.png": _signal_png(x, fs_hz)}
    from .diagnose import UNITS
    rp = _rp_png(d, x * UNITS[d.inputs["units"]], fs_hz)
    if rp is not None:
        files[f"rp_{stem}.png"] = rp
    top = [k for k, _ in d.measures_by_weight()[:1]] or list(d.reference)[:1]
    for name in top:
        png = _curve_png(d, name)
        if png is not None:
            files[f"curve_{re.sub(r'[^A-Za-z0-9]+', '', name)}_{stem}.png"] = png
    trend = _trend_png(d)
    if trend is not None:
        files[f"trend_{stem}.png"] = trend
    files["README.txt"] = _readme(stem, list(files), d).encode()
    return files


def report_zip(d, signal, fs_hz: float, settings: dict | None = None) -> bytes:
    """The report as the bytes of a zip (deflated)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in report_files(d, signal, fs_hz, settings).items():
            z.writestr(f"{report_stem(d)}/{name}", data)
    return buf.getvalue()


def write_report(path, d, signal, fs_hz: float, settings: dict | None = None) -> str:
    """Write the report zip to ``path`` atomically; returns the path."""
    data = report_zip(d, signal, fs_hz, settings)
    with atomic_writer(path, "wb") as f:
        f.write(data)
    return str(path)
