"""The teaching controls: the clearance player, the A/B comparison, the lessons and the projector
mode, as ``param`` parameters beside :class:`~bearing_app.ui.state.AppState` (no panel).

Every control here is URL-visible like the app's own (:class:`~.input_widgets.UrlSync` takes
both states) and goes through :func:`.inputs.apply`, which refuses a value outside a control's
range and says so in :attr:`TeachState.input_error`. Ranges come from the core's FieldSpecs
(the RIC of either side is the operating point's RIC).

* **Play** — :attr:`~TeachState.play_axis` (the clearance, or the shaft speed: :func:`play_grid`),
  :attr:`~TeachState.play_step_um` or :attr:`~TeachState.play_step_rpm`,
  :attr:`~TeachState.play_fps`, :attr:`~TeachState.play_loop`; the player itself is
  :class:`.player.Player`. Whether it is playing is not part of a link (a shared link does not
  start an animation).
* **Compare** — :attr:`~TeachState.compare` and each side's RIC and damping law; every other
  setting is the app's, shared by both sides (:func:`side_inputs`), unless B is unlinked: then
  B keeps the settings the app had at that moment (:attr:`~TeachState.b_settings`) while A
  follows the controls, and the section says where the two differ (:func:`differences`).
* **Lessons** — :attr:`~TeachState.lesson` names one of :data:`.lessons.LESSONS`; choosing one
  sets the app to its state (:func:`.lessons.apply_lesson`).
* **Projector** — larger fonts, thicker lines, plain-language labels (:mod:`.projector`).
"""

from __future__ import annotations

import dataclasses

import param

from ..dynamics.params import SimConfig, field_specs
from ..dynamics.units import OperatingPoint
from ..recurrence.settings import RQASettings
from .lessons import LESSONS

__all__ = ["TeachState", "side_inputs", "compute_side", "settings_of", "differences", "play_grid",
           "PLAY_RANGE_UM", "PLAY_SPEED_LO_RPM"]

_RIC = field_specs(OperatingPoint)["ric_um"]
_SPEED = field_specs(OperatingPoint)["speed_rpm"]
#: The clearances the player runs over (the paper's Figs. 5–8 and the sweep grid).
PLAY_RANGE_UM = (1.0, 50.0)
#: The lowest speed the player plays (the speed slider's low end); the highest is the bearing's
#: limiting speed (:func:`play_grid`).
PLAY_SPEED_LO_RPM = 500.0


def _ric(default: float, label: str) -> param.Number:
    return param.Number(default=default, bounds=_RIC.ui_range, softbounds=PLAY_RANGE_UM,
                        step=0.5, inclusive_bounds=(not _RIC.lo_open, not _RIC.hi_open),
                        label=label)


class TeachState(param.Parameterized):
    """Player, comparison, lesson and projector settings (URL-visible, checked by .inputs)."""

    # --- play ---------------------------------------------------------------------------------
    play_step_um = param.Number(default=1.0, bounds=(0.1, 10.0), step=0.5,
                                label="Play step [µm]")
    # at most 12: above that a frame's paint alone (≈ 0.1 s in software-rendered Chromium)
    # is longer than a frame
    play_fps = param.Number(default=4.0, bounds=(0.5, 12.0), step=1.0,
                            label="Play speed [frames/s]")
    play_loop = param.Boolean(default=True, label="Loop (there and back, again)")
    play_axis = param.Selector(default="ric", objects=["ric", "speed"], label="Play over")
    play_step_rpm = param.Number(default=500.0, bounds=(10.0, 5000.0), step=100.0,
                                 label="Play step [rpm]")

    # --- compare ------------------------------------------------------------------------------
    compare = param.Boolean(default=False, label="Compare two clearances (A/B)")
    ric_a = _ric(15.0, "A: RIC [µm]")
    damping_a = param.Selector(default="variable", objects=["variable", "constant"],
                               label="A: damping")
    ric_b = _ric(42.0, "B: RIC [µm]")
    damping_b = param.Selector(default="variable", objects=["variable", "constant"],
                               label="B: damping")

    # --- lessons and projector ------------------------------------------------------------------
    lesson = param.Selector(default="", objects=["", *LESSONS], label="Lesson")
    projector = param.Boolean(default=False, label="Projector mode")

    # --- not in a link ----------------------------------------------------------------------------
    playing = param.Boolean(default=False, precedence=-1)
    #: B's own settings (:func:`settings_of`) while B is unlinked; None: B shares the app's.
    #: Not in a link: a link carries the controls, not a second set of settings.
    b_settings = param.Parameter(default=None, precedence=-1)
    #: What the last input of these controls refused, one line per value; "" when none.
    input_error = param.String(default="", precedence=-1)

    @classmethod
    def control_names(cls) -> list[str]:
        """The user-facing parameters (the others have negative precedence)."""
        return [n for n, p in cls.param.objects("existing").items()
                if n != "name" and (p.precedence is None or p.precedence >= 0)]

    def side(self, which: str) -> tuple[float, str]:
        """(RIC in µm, "variable" or "constant") of side "a" or "b"."""
        return getattr(self, f"ric_{which}"), getattr(self, f"damping_{which}")


def play_grid(teach: TeachState, app) -> tuple[str, float, float, float]:
    """(the app's control the player moves, low end, high end, step) of the player's axis: the
    RIC over :data:`PLAY_RANGE_UM`, or the shaft speed from :data:`PLAY_SPEED_LO_RPM` up to the
    bearing's limiting speed (its FieldSpec'd ``limiting_speed_rpm``; the speed's own range
    where that is lower)."""
    if teach.play_axis == "ric":
        return ("ric_um", *PLAY_RANGE_UM, teach.play_step_um)
    hi = min(float(app.bearing.limiting_speed_rpm), _SPEED.ui_range[1])
    lo = max(PLAY_SPEED_LO_RPM, _SPEED.ui_range[0])
    if hi <= lo:                    # a bearing rated below the slider's low end
        lo = _SPEED.ui_range[0]
    return "speed_rpm", lo, hi, teach.play_step_rpm


def settings_of(app) -> tuple:
    """(OperatingPoint, (constant law, variable law), SimConfig, RQASettings): every setting of
    the app a side shares (ValueError as the app's own point would raise)."""
    return app.operating_point(), app.laws(), app.sim_config(), app.rqa_settings()


def side_inputs(app, ric_um: float, damping: str, settings: tuple | None = None, **changes):
    """(ModelParams, SimConfig, RQASettings) of the app's settings (or of ``settings``, from
    :func:`settings_of`) at another RIC and damping law (and other operating-point
    ``changes``, e.g. ``speed_rpm``): built as :meth:`AppState.model_params` builds the current
    point's, so the same clearance gives the same cache key (ValueError as the app's own point
    would raise)."""
    from ..dynamics.units import to_model

    op, (const, var), sim, rqa = settings_of(app) if settings is None else settings
    op = op.replace(ric_um=float(ric_um), **{k: float(v) for k, v in changes.items()})
    params = to_model(op, app.bearing, damping=const if damping == "constant" else var)
    return params, sim, rqa


def compute_side(app, ric_um: float, damping: str, settings: tuple | None = None) -> dict:
    """Trajectory, recurrence matrix and RQA of one side of the comparison (the app's settings,
    or ``settings``, at ``ric_um`` and ``damping``), as the current point's are computed
    (:func:`.state.point_results`); a failure is a message in ``error``, never an exception."""
    from .state import point_results

    return point_results(lambda: side_inputs(app, ric_um, damping, settings))


_SHARED = ((0, OperatingPoint), (2, SimConfig), (3, RQASettings))


def differences(a: tuple, b: tuple) -> list[str]:
    """The settings (other than the RIC) in which two :func:`settings_of` differ, as
    "label: a → b" lines."""
    out = []
    for i, cls in _SHARED:
        specs = field_specs(cls)
        for f in dataclasses.fields(cls):
            va, vb = getattr(a[i], f.name), getattr(b[i], f.name)
            if f.name != "ric_um" and va != vb:
                label = specs[f.name].label if f.name in specs else f.name
                out.append(f"{label or f.name}: {va:g} → {vb:g}" if isinstance(va, float)
                           else f"{label or f.name}: {va} → {vb}")
    for law_a, law_b, which in zip(a[1], b[1], ("constant", "variable")):
        if law_a != law_b:
            out.append(f"{which} damping law: {law_a} → {law_b}")
    return out
