"""The app's texts as pure functions of plain values: no panel, no bokeh, no state.

Captions of the trace and the recurrence plot, the RQA table, the notes under the controls,
the speed warning and the sweep's status line. Each returns the HTML string a view shows, so
the wording and the number formats are tested without a browser (tests/test_captions.py).
The views compute the values (unit conversions, class look-ups) and call these.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..dynamics.params import ModelParams, field_specs
from ..dynamics.units import sampling_rate_hz, scales
from ..recurrence.measures import MEASURES, NAMES
from ..study.classes import CLEARANCE_CLASSES, classes_containing
from ..study.palette import CLASS_COLORS

__all__ = ["MEASURE_INFO", "band_key", "fmt", "trace_facts", "trace_caption", "trace_text", "rp_caption",
           "rp_text", "zscored", "orbit_caption", "orbit_text", "rqa_rows", "rqa_table_html",
           "law_note", "error_text", "sweep_status", "speed_warning", "ric_note",
           "constant_note", "delay_note", "speed_note", "load_note", "ecc_note",
           "sampling_note", "transient_note"]

#: The name of each RQA measure (the table's and the sweep figures' hover): the core's.
MEASURE_INFO = NAMES

#: The cells of the page's tables: a little room between the columns.
_PAD = "padding:0 8px"

_RIC_PLAIN = field_specs(ModelParams)["ric"].plain
NO_TRACE = "no trajectory"
NO_RP = "no recurrence plot"


def fmt(v) -> str:
    """A measure's value: "—" for None or NaN/inf, whole numbers ≥ 10 without decimals,
    anything else with four significant digits."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    if float(v).is_integer() and abs(v) >= 10:
        return f"{int(v)}"
    return f"{v:.4g}"


# --- the trace ----------------------------------------------------------------------------------

def trace_caption(*, ric_um: float, classes: Sequence[str], c: float, c_si: float, rms: float,
                  peak: float, no_contact: float, n_samples: int, rate_hz: float,
                  window_ms: float) -> str:
    """The caption above the acceleration trace (RMS and peak in m/s², c_si in N·s/m,
    no_contact a fraction of the samples)."""
    cls = ", ".join(classes) or "outside C2–C4"
    return (f"RIC <b>{ric_um:g} µm</b> ({cls}) · c̃ = {c:.3g} ({c_si:.0f} N·s/m) · "
            f"RMS <b>{rms:.3g} m/s²</b> · peak {peak:.3g} m/s² · no ball in contact "
            f"{no_contact:.0%} of the time · {n_samples} samples at {rate_hz / 1e3:.1f} kHz "
            f"({window_ms:.1f} ms)")


def trace_facts(trajectory, bearing) -> dict | None:
    """The values of :func:`trace_caption` for a trajectory of ``bearing`` (None: no
    trajectory, or no valid sample)."""
    if trajectory is None or trajectory.n_valid == 0:
        return None
    sc = scales(bearing)
    n, p, dt = trajectory.n_valid, trajectory.params, trajectory.config.dt
    ric = p.ric * bearing.x0_um
    ax = np.asarray(trajectory.ax)[:n]
    return {"ric_um": ric, "classes": classes_containing(ric), "c": p.c, "c_si": p.c * sc.c0,
            "rms": np.sqrt(np.mean(ax ** 2)) * sc.a0, "peak": np.max(np.abs(ax)) * sc.a0,
            "no_contact": trajectory.contact_loss_fraction, "n_samples": n,
            "rate_hz": sampling_rate_hz(dt, bearing), "window_ms": n * dt / sc.omega0 * 1e3}


def trace_text(facts: Mapping | None) -> str:
    return NO_TRACE if facts is None else trace_caption(**facts)


# --- the recurrence plot and its RQA ------------------------------------------------------------

def rp_caption(n: int, eps: float, rr: float, det: float, lam: float, max_px: int = 600,
               zscored: bool | None = True) -> str:
    """The caption above the recurrence plot; beyond ``max_px`` vectors the plot shows blocks
    of f×f pairs, f = ⌈N / max_px⌉. ``zscored``: whether the series was z-scored before the
    distances, which says what ε is measured in (None: not known, not said)."""
    f = math.ceil(n / max_px)
    units = {True: " (z-scored units)", False: " (in the signal's units: not z-scored)",
             None: ""}[zscored]
    return (f"N = {n}, ε = {eps:.4g}{units}, RR = {rr:.3%}, DET = {det:.4f}, "
            f"LAM = {lam:.4f}"
            + ("" if n <= max_px else f" · shown as {f}×{f}-pair blocks "
                                      "(shade = recurrent fraction)"))


def rp_text(rp, point, max_px: int = 600) -> str:
    """:func:`rp_caption` of a recurrence matrix and its RQA result (either None: none)."""
    if rp is None or point is None:
        return NO_RP
    return rp_caption(rp.n, float(rp.eps), float(point["RR"]), float(point["DET"]),
                      float(point["LAM"]), max_px, zscored(getattr(point, "settings", None)))


def zscored(settings) -> bool | None:
    """Whether RQA ``settings`` z-score the series (the convention's default unless
    ``normalize`` says; "crp" does, "pyunicorn" does not); None without settings."""
    if settings is None:
        return None
    return settings.rules.zscore if settings.normalize is None else bool(settings.normalize)


def rqa_rows(values: Mapping | None) -> list[tuple[str, str, str]]:
    """(name, formatted value, meaning) of the 13 measures, in MEASURES order."""
    return [(k, "—" if values is None else fmt(float(values[k])), MEASURE_INFO[k])
            for k in MEASURES]


def rqa_table_html(values: Mapping | None) -> str:
    """The 13 measures in one row (hover a name for its meaning)."""
    rows = rqa_rows(values)
    head = "".join(f"<th title='{d}' style='{_PAD}'>{k}</th>" for k, _, d in rows)
    vals = "".join(f"<td style='{_PAD};text-align:center'>{v}</td>" for _, v, _ in rows)
    return ("<table style='font-size:13px;border-collapse:collapse'>"
            f"<tr>{head}</tr><tr>{vals}</tr></table>")


# --- the shaft orbit ---------------------------------------------------------------------------

def orbit_caption(ric_um: float, reach_um: float) -> str:
    """Why the orbit leaves the dashed circle: ``reach_um`` is the orbit's largest distance from
    the bearing's centre. A ball is loaded only where the shaft centre has moved more than RIC
    towards it (docs/model.md: δ = x·cos ψ + y·sin ψ − RIC), so beyond the circle of radius RIC
    the balls are compressed, by up to the Hertz deflection reach − RIC."""
    text = (f"Dashed: the clearance circle, radius RIC = {ric_um:g} µm; a ball is loaded only "
            "where the shaft centre has moved more than RIC towards it (waviness aside).")
    over = reach_um - ric_um
    if over > 0:
        return text + (f" The orbit reaches {over:.3g} µm beyond it: the Hertz contact "
                       "deflection of the loaded balls.")
    return text + " The orbit stays inside it: no ball is loaded."


def orbit_text(trajectory, bearing) -> str:
    """:func:`orbit_caption` of a trajectory of ``bearing`` ("" without one)."""
    if trajectory is None or trajectory.n_valid == 0:
        return ""
    n = trajectory.n_valid
    reach = float(np.max(np.hypot(np.asarray(trajectory.x)[:n], np.asarray(trajectory.y)[:n])))
    return orbit_caption(trajectory.params.ric * bearing.x0_um, reach * bearing.x0_um)


# --- the controls' notes ------------------------------------------------------------------------

def error_text(message: str) -> str:
    return f"<span style='color:#b00'>{message}</span>"


def law_note(description: str, c: float, c_si: float) -> str:
    """The damping of this point: its law, its c̃ and c in N·s/m."""
    return f"this point: {description} → c̃ = {c:.4g} ({c_si:.0f} N·s/m)"


def ric_note(ric_um: float, x0_um: float, classes: Sequence[str],
             sweep_um: tuple[float, float] | None = None, plain: bool = False) -> str:
    """ric and the classes of a RIC; ``sweep_um`` (lo, hi): the sweep's clearances, and a
    RIC outside them is said to have no marker on its curves. ``plain``: ric named in words
    (its FieldSpec's plain label), for a class that does not know the symbol."""
    name = _RIC_PLAIN if plain else "ric = RIC/x0"
    text = f"{name} = {ric_um / x0_um:.3f} · class {', '.join(classes) or '—'}"
    if sweep_um is not None and not sweep_um[0] <= ric_um <= sweep_um[1]:
        text += (f" · outside the sweep's {sweep_um[0]:g}–{sweep_um[1]:g} µm: no marker on "
                 "its curves")
    return text


def constant_note(c: float, c0: float) -> str:
    return f"constant law: c = c̃·m·ω0 = {c * c0:.1f} N·s/m"


def delay_note(tau: int, dt: float, omega0: float, plain: bool = False) -> str:
    """The delay in model time and in ms (``plain``: in samples and ms only)."""
    if plain:
        return f"delay = {tau} samples = {tau * dt / omega0 * 1e3:.3g} ms"
    return (f"delay = τ·Δτ = {tau * dt:.3g} time units = {tau * dt / omega0 * 1e3:.3g} ms")


def speed_warning(rpm: float, limit_rpm: float) -> str:
    """The warning above a speed beyond the 6309's limit ("" at or below it)."""
    if rpm <= limit_rpm:
        return ""
    return (f"{rpm:.0f} rpm exceeds the 6309's limiting speed of {limit_rpm:.0f} rpm "
            "(SKF catalogue).")


def speed_note(rpm: float, omega: float) -> str:
    return f"ω̃ = Ω/ω0 = {omega:.4f} · shaft {rpm / 60:.1f} Hz"


def load_note(load_n: float, f0: float, weight_n: float) -> str:
    return f"fx = W_x/F0 = {load_n / f0:.4f} (rotor weight ≈ {weight_n:.0f} N)"


def ecc_note(ecc_um: float, x0_um: float) -> str:
    return f"ecc = e/x0 = {ecc_um / x0_um:.3f}"


def sampling_note(rate_hz: float, n: int, dt: float, omega0: float) -> str:
    return f"sampling {rate_hz / 1e3:.1f} kHz · RQA window {n * dt / omega0 * 1e3:.1f} ms"


def transient_note(t_transient: float, omega0: float) -> str:
    return f"= {t_transient / omega0 * 1e3:.0f} ms integrated and discarded"


# --- the sweep ----------------------------------------------------------------------------------

def pending_changes(changes: dict, labels: dict) -> str:
    """``{name: (shown, now)}`` as "Delay τ = 6, Norm = max" (labels without their unit)."""
    def label(name):
        return labels.get(name, name).split(" [")[0]
    return ", ".join(f"{label(n)} = {now if isinstance(now, str) else fmt(now)}"
                     for n, (_, now) in changes.items())


def sweep_status(running: bool, progress: float, error: str = "", n_points: int | None = None,
                 n_ok: int = 0, laws: Sequence[str] = (), pending: str = "") -> str:
    """The line under the sweep's controls: its failure, its progress or what it holds
    (``n_points`` None: no result yet; ``pending``: the settings the curves shown lack)."""
    stale = " — the dimmed curves are for the previous settings" if pending else ""
    if error:
        return error_text(f"Sweep failed: {error}{stale}")
    if running and pending:
        return f"recomputing for {pending} … {progress:.0%}{stale}"
    if running:
        return f"computing the sweep… {progress:.0%}"
    if n_points is None:
        return "no sweep yet"
    return (f"{n_points} points ({n_ok} succeeded), laws: {', '.join(laws)}; "
            "the dashed line marks the current RIC")


def eta2_table(result, bands_pending: bool = False, running: bool = False) -> str:
    """The table "how much of each quantifier is clearance": η² per law (docs/rqa.md §5),
    the measures sorted by the variable law's η², largest first."""
    head = ("<div class='eta2-table' style='font-size:0.85rem'><b>How much of each quantifier "
            "is clearance</b> — η², the share of its variance over all windows that lies "
            "between clearances (1: all clearance, 0: all window noise)")
    if result is None or (bands_pending or running) and result.n_windows == 1:
        wait = "computing the windows…" if bands_pending or running else "no sweep yet"
        return f"{head}<div class='eta2-status'>{wait}</div></div>"
    if result.n_windows < 2:
        return (f"{head}<div class='eta2-status'>undefined with one window per clearance: "
                "set the windows per point K to 2 or more</div></div>")
    rows = result.explained_table()
    laws = result.laws
    by = {(e.law, e.measure): e for e in rows}
    order = [e.measure for e in rows if e.law == laws[-1]]

    def cell(e):
        if not math.isfinite(e.eta2):
            note = e.note.replace("'", "’")
            return f"<td title='{note}' style='{_PAD}'>—</td>"
        title, band = f"F = {e.f:.3g}, p = {e.p:.2g}", ""
        if math.isfinite(e.eta2_lo):             # none where F is infinite
            title += (f"; clearance share beyond window noise, 90 % interval "
                      f"{e.eta2_lo:.2f}–{e.eta2_hi:.2f}")
            band = (f" <span class='eta2-ci' style='color:#666'>[{e.eta2_lo:.2f}, "
                    f"{e.eta2_hi:.2f}]</span>")
        return f"<td title='{title}' style='{_PAD}'>{e.eta2:.2f}{band}</td>"

    body = "".join(f"<tr><td style='{_PAD}'>{m}</td>{''.join(cell(by[(law, m)]) for law in laws)}"
                   "</tr>"
                   for m in order)
    header = "".join(f"<th style='{_PAD}'>{law}</th>" for law in laws)
    sur = (f", {result.n_surrogates} surrogates per window (grey band)"
           if result.n_surrogates else "")
    floor = next((e.eta2_null for e in rows if math.isfinite(e.eta2_null)), math.nan)
    noise = (f"; pure window noise gives η² ≈ {floor:.2f} here, and [lo, hi] is the 90 % "
             "interval of the share beyond that noise" if math.isfinite(floor) else "")
    return (f"{head}<div class='eta2-status'>{result.n_windows} windows per point{sur}{noise}; "
            "hover a value for F and p</div><table class='eta2-values' style='border-collapse:"
            f"collapse'><tr><th style='{_PAD}'>measure</th>{header}</tr>{body}</table></div>")


def band_key() -> str:
    """The colour key of the clearance bands drawn in the sweep figures (same colours, the
    swatch a little stronger than the bands' 12 % so it reads on white)."""
    # joined by spaces: the line may break between two swatches, never inside one
    items = " ".join(
        f"<span style='background:{CLASS_COLORS[c.name]}38;border-left:3px solid "
        f"{CLASS_COLORS[c.name]};padding:0 5px;margin-left:2px;white-space:nowrap'>"
        f"{c.label}</span>" for c in CLEARANCE_CLASSES)
    return (f"<div style='font-size:0.8rem;font-weight:400;margin-top:4px'><span "
            f"style='white-space:nowrap'>Clearance classes (the bands; they overlap):</span> "
            f"{items}</div>")
