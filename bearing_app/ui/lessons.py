"""Lessons: named views a lecturer clicks through, each a state of the app as data, with two or
three sentences shown in the page. Param only (no panel).

A lesson is a set of control values on top of the default point (:data:`.state.PRESETS`
``"default"``) and of the teaching controls' defaults; choosing one sets all of them, so the
page's URL afterwards carries the lesson's name and exactly its values (a shared link shows the
same view and text). The texts say what this model shows at these settings, measured as
written in ``docs/lessons.md`` (where they differ from the paper, the model is followed).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .state import PRESETS

__all__ = ["Lesson", "LESSONS", "apply_lesson"]


@dataclass(frozen=True)
class Lesson:
    title: str
    text: str
    #: AppState controls, on top of the default point.
    app: dict = field(default_factory=dict)
    #: TeachState controls (compare mode and its sides), on top of their defaults.
    teach: dict = field(default_factory=dict)


LESSONS: dict[str, Lesson] = {
    "regular-15": Lesson(
        "Regular motion: 15 µm",
        "At 15 µm (class CN) with the variable damping law every sample has a ball in "
        "contact: the shaft vibrates regularly (RMS ≈ 2.3 m/s²), driven by the shaft speed "
        "and the ball passage. The recurrence plot is long parallel diagonal lines (L ≈ 18 "
        "samples): the motion comes back to where it was and stays close for a while. Two "
        "forcing frequencies that are not multiples of each other make it quasi-periodic, "
        "not strictly periodic (the Poincaré section is a closed curve, not one point).",
        app={"ric_um": 15.0}),
    "impacts-42": Lesson(
        "Impacts and contact loss: 42 µm",
        "At 42 µm (class C4) the shaft loses contact with all balls in ≈ 39 % of the samples "
        "and hits them again: the trace has sharp peaks (≈ 45 m/s², RMS ≈ 13 m/s², 6× the "
        "15 µm point). The diagonal lines of the recurrence plot get shorter (L ≈ 9 instead of "
        "18) and the vertical ones longer (TT ≈ 6 instead of 4), while DET stays ≈ 0.99: at "
        "this sampling DET alone does not tell 15 and 42 µm apart.",
        app={"ric_um": 42.0}),
    "damping-laws": Lesson(
        "Constant vs variable damping",
        "Both sides are at 15 µm; A has the constant damping c̃ = 0.01, B the paper's variable "
        "(stepped) law, which gives c̃ = 0.07 at this clearance. Seven times the damping "
        "halves the vibration (RMS ≈ 4.5 → 2.3 m/s²). Try 42 µm on both sides: there the "
        "variable law's c̃ = 0.02 still lets the shaft lose contact (≈ 39 % of the samples, "
        "against ≈ 17 % with the constant law): the motion, not only the damping, changes.",
        teach={"compare": True, "ric_a": 15.0, "damping_a": "constant", "ric_b": 15.0,
               "damping_b": "variable"}),
    "delay-tau": Lesson(
        "What the delay τ does",
        "The recurrence plot compares embedded vectors of m = 5 samples taken τ samples apart. "
        "At τ = 1 those samples are almost equal, the vectors are nearly the signal itself and "
        "the plot shows thick blocks (TT ≈ 10 at 42 µm). Move τ to 5 (the default, about one "
        "time unit) and on to 20: the lines get shorter (L ≈ 7.6 → 8.7 → 4.0) and DET falls "
        "from 0.98 to 0.94 — the measures depend on τ as much as on the clearance.",
        app={"ric_um": 42.0, "tau": 1}),
    "paper-vs-default": Lesson(
        "Paper settings vs the default point",
        "The paper samples at Δτ = 0.01 (222 kHz): its 1500 samples last 6.8 ms, less than one "
        "shaft revolution (7.4 ms at 8060 rpm). Then DET = 1.00 and LAM ≈ 1.00 at 15 and at "
        "42 µm alike: every measure of line counts is saturated. The app's default Δτ = 0.2 "
        "(11 kHz) covers 137 ms, 18 revolutions; press Default point to go back to it.",
        app={**PRESETS["paper"], "ric_um": 42.0}),
}


def apply_lesson(app, teach, name: str) -> None:
    """Set ``app`` (AppState) and ``teach`` (TeachState) to lesson ``name`` ("" leaves the
    lesson: the text goes, the controls stay as they are)."""
    if name == "":
        teach.lesson = ""
        return
    if name not in LESSONS:
        raise ValueError(f"lesson = {name!r} is not one of {', '.join(LESSONS)}")
    lesson = LESSONS[name]
    defaults = {n: teach.param[n].default for n in ("compare", "ric_a", "damping_a", "ric_b",
                                                    "damping_b")}
    teach.param.update(**{**defaults, **lesson.teach}, lesson=name)
    app.param.update(**{**PRESETS["default"], **lesson.app})
