"""What a user types or links, checked before it reaches the state, so no value is dropped
silently. Param only (no panel): the widgets and the URL that feed it are in
:mod:`.input_widgets`.

:func:`apply` is the one door from the user to :class:`~bearing_app.ui.state.AppState`: it
checks each value against its control (type, choices, the range of the control's parameter,
which is the core's; the Theiler window also against N − 1), rounds numbers to 12 significant
digits (a slider's 0.01 + 13·0.005 arrives as 0.07500000000000001), sets the good values in one
update and writes one line per refused value to ``state.input_error``: the control's label as
the page shows it, the value, and what is allowed in the control's unit. The refused controls
keep their value, and the callers put it back into the widget and the URL.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping

import param

from .state import AppState, parse_table

__all__ = ["InputError", "apply", "allowed", "check", "from_text", "to_text", "tidy", "unit"]

#: Significant digits kept of a number a user enters: far more than a control can mean, and
#: few enough to drop the binary noise of slider steps.
DIGITS = 12

#: Longest text a control takes (a damping table of 50 points is ~700 characters): a longer
#: one is refused before it is parsed, so a hostile link cannot make the server work for it.
MAX_TEXT = 2000


class InputError(ValueError):
    """A value a control refuses; the text says what the control allows."""


def unit(label: str) -> str:
    """The unit in a label's brackets: "RIC [µm]" → "µm" ("" without brackets)."""
    m = re.search(r"\[([^\]]+)\]", label or "")
    return m.group(1) if m else ""


def tidy(p: param.Parameter, value):
    """A number rounded to :data:`DIGITS` significant digits (integers stay integers)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    if isinstance(p, param.Integer):
        return int(value) if float(value).is_integer() else value
    if isinstance(p, param.Number) and math.isfinite(value):
        rounded = float(f"{float(value):.{DIGITS}g}")
        lo, hi = p.bounds
        # a bound itself (17 digits for the speed's, in rpm) stays a bound, not beyond it
        return float(value) if lo <= value <= hi and not lo <= rounded <= hi else rounded
    return value


def _num(v: float, inward: int = 0) -> str:
    """A bound or value for a message: up to 6 significant digits; a bound is rounded towards
    the inside of its range (``inward`` +1 for a lower, −1 for an upper bound), so every
    number the message names is allowed."""
    if float(v).is_integer() and abs(v) < 1e15:
        return str(int(v))
    text = f"{v:.6g}"
    shown = float(text)
    if inward and (shown - v) * inward < 0:
        digits = 6 - 1 - math.floor(math.log10(abs(v)))
        step = 10.0 ** -digits
        shown = (math.ceil if inward > 0 else math.floor)(v / step) * step
        text = f"{shown:.6g}"
    return text


def allowed(p: param.Parameter, lo=None, hi=None, why: str = "") -> str:
    """What a control takes, in its unit: "from 0 to 100 µm", "an integer from 1 to 200
    samples", "more than 0 and less than 1", "one of variable, constant"."""
    if isinstance(p, param.Boolean):
        return "true or false"
    if isinstance(p, param.ListSelector):
        return "a list of " + ", ".join(map(str, p.objects))
    if isinstance(p, param.Selector):
        return "one of " + ", ".join(map(str, p.objects))
    if isinstance(p, param.Number):
        b_lo, b_hi = p.bounds
        lo = b_lo if lo is None else lo
        hi = b_hi if hi is None else hi
        inc_lo, inc_hi = p.inclusive_bounds
        u = f" {unit(p.label)}" if unit(p.label) else ""
        kind = "an integer " if isinstance(p, param.Integer) else ""
        a, b = _num(lo, +1), _num(hi, -1)
        if inc_lo and inc_hi:
            text = f"{kind}from {a} to {b}{u}"
        elif not inc_lo and not inc_hi:
            text = f"{kind}more than {a} and less than {b}{u}"
        elif inc_lo:
            text = f"{kind}at least {a} and less than {b}{u}"
        else:
            text = f"{kind}more than {a} and at most {b}{u}"
        return text + (f" ({why})" if why else "")
    return "text"


def from_text(p: param.Parameter, raw: str):
    """A URL's text as the control's value (InputError if it is not of the control's kind)."""
    if len(raw) > MAX_TEXT:
        raise InputError(f"{'Table law ' if p.name == 'table' else ''}is {len(raw)} "
                         f"characters long: at most {MAX_TEXT} are taken")
    text = raw.strip()
    if isinstance(p, param.Boolean):
        if text.lower() in ("true", "false"):
            return text.lower() == "true"
        raise InputError(f"is not allowed: it must be {allowed(p)}")
    if isinstance(p, param.Integer):
        try:
            v = float(text)
        except ValueError:
            raise InputError(f"is not a number: it must be {allowed(p)}") from None
        if not (math.isfinite(v) and v.is_integer()):
            raise InputError(f"is not allowed: it must be {allowed(p)}")
        return int(v)
    if isinstance(p, param.Number):
        try:
            v = float(text)
        except ValueError:
            raise InputError(f"is not a number: it must be {allowed(p)}") from None
        if not math.isfinite(v):
            raise InputError(f"is not allowed: it must be {allowed(p)}")
        return v
    if isinstance(p, param.ListSelector):
        try:
            v = json.loads(text)
        except ValueError:
            v = [x.strip() for x in text.split(",") if x.strip()]
        if not (isinstance(v, list) and all(isinstance(x, str) for x in v)):
            raise InputError(f"is not allowed: it must be {allowed(p)}")
        return v
    return raw


def to_text(p: param.Parameter, value) -> str:
    """A control's value as the URL writes it (what :func:`from_text` reads back exactly)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        text = repr(value)   # exact: a shared link must give the very same point
        return text[:-2] if text.endswith(".0") else text
    if isinstance(value, list):
        return json.dumps(value)
    return str(value)


def _shown(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return _num(value)
    if isinstance(value, list):
        return ", ".join(map(str, value)) or "none"
    return repr(value)


def check(state: AppState, name: str, value, values: Mapping | None = None, *,
          cross: bool = True):
    """``value`` for control ``name``, or InputError saying what is allowed; ``values``: the
    other controls' values to check against (default: the state's); ``cross`` False: the
    control's own range only (not the Theiler window against N)."""
    p = state.param[name]
    values = values or {}

    def get(n):
        return values.get(n, getattr(state, n))

    if isinstance(p, param.Boolean):
        if not isinstance(value, bool):
            raise InputError(f"is not allowed: it must be {allowed(p)}")
        return value
    if isinstance(p, param.ListSelector):
        bad = [v for v in (value if isinstance(value, list) else [value]) if v not in p.objects]
        if bad or not isinstance(value, list):
            raise InputError(f"is not allowed: it must be {allowed(p)}")
        twice = sorted({v for v in value if value.count(v) > 1})
        if twice:     # one figure per entry: a link repeating one could make hundreds
            raise InputError(f"names {', '.join(twice)} more than once: each may appear once")
        return list(value)
    if isinstance(p, param.Selector):
        if value not in p.objects:
            raise InputError(f"is not allowed: it must be {allowed(p)}")
        return value
    if isinstance(p, param.Number):
        return _check_number(state, name, value, get if cross else None)
    if isinstance(value, str) and len(value) > MAX_TEXT:
        raise InputError(f"{'Table law ' if name == 'table' else ''}is {len(value)} characters "
                         f"long: at most {MAX_TEXT} are taken")
    if name == "table":
        try:
            parse_table(value)
        except ValueError as exc:
            raise InputError(_table_problem(str(exc))) from None
        return value
    return value


def _check_number(state, name, value, get):
    p = state.param[name]
    integer = isinstance(p, param.Integer)
    if value is None and p.allow_None:     # an emptied box where "none" means something
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value) or (integer and not float(value).is_integer()):
        raise InputError(f"is not allowed: it must be {allowed(p)}")
    value = int(value) if integer else float(value)
    lo, hi = p.bounds
    why = ""
    # the Theiler window must leave pairs to compare: w ≤ N − 1 (recurrence.check_theiler)
    if get and name == "theiler" and get("n_rp") - 1 < hi:
        hi, why = get("n_rp") - 1, f"N − 1, with {state.param.n_rp.label} = {get('n_rp')}"
    if get and name == "n_rp" and get("theiler") + 1 > lo:
        lo, why = get("theiler") + 1, f"more than {state.param.theiler.label} = {get('theiler')}"
    inc_lo, inc_hi = p.inclusive_bounds
    below = value < lo if inc_lo else value <= lo
    above = value > hi if inc_hi else value >= hi
    if below or above:
        raise InputError(f"is not allowed: it must be {allowed(p, lo, hi, why)}")
    return value


def _table_problem(message: str) -> str:
    """The core's words for a bad table, under the control's name ("Table law item 2 …")."""
    for core in ("damping table", "TableDamping"):
        if message.startswith(core):
            return "Table law" + message[len(core):]
    return message


def apply(state: AppState, changes: Mapping, *, text: bool = False, link: bool = False) -> dict:
    """Check ``changes`` (``{control: value}``), set the good ones in one update, and put one
    line per refused value into ``state.input_error`` ("" when none). ``text``: the values as a
    URL writes them, taken exactly (the app wrote them from the state, and a link must give
    the very same point); otherwise a widget's values, numbers rounded by :func:`tidy`.
    Returns the values set, unchanged ones included."""
    prefix = "In the link, " if link else ""
    good, lines = {}, []

    def refuse(name, exc):
        lines.append(_line(prefix, state.param[name], name, _typed(changes[name], text),
                           str(exc), getattr(state, name)))

    for name, raw in changes.items():
        if name not in state.control_names():
            lines.append(f"{prefix}{name} = {_typed(raw, text)} is not a setting of this app, "
                         "so it was ignored.")
            continue
        p = state.param[name]
        try:
            value = from_text(p, raw) if text and isinstance(raw, str) else tidy(p, raw)
            good[name] = check(state, name, value, cross=False)
        except InputError as exc:
            refuse(name, exc)
    # the Theiler window against N, each against the other's new value if it has one; the
    # window first, so a link bringing both is judged by its own N
    for name in ("theiler", "n_rp"):
        if name in good:
            try:
                check(state, name, good[name], good)
            except InputError as exc:
                del good[name]
                refuse(name, exc)
    changed = {n: v for n, v in good.items() if getattr(state, n) != v}
    if changed:
        state.param.update(**changed)
    state.input_error = "\n".join(lines)
    return good


def _typed(raw, text: bool) -> str:
    """A refused value as the user gave it: a URL's number as typed, other text quoted (a
    long one cut, the message says how long it was)."""
    if isinstance(raw, str) and len(raw) > 80:
        return repr(raw[:60]) + "…"
    if text and isinstance(raw, str):
        try:
            float(raw)
            return raw.strip()
        except ValueError:
            return repr(raw)
    return _shown(raw)


def _line(prefix, p, name, shown, problem, kept) -> str:
    if name == "table":
        return f"{prefix}{problem}. Kept {_shown(kept)}."
    return f"{prefix}{p.label} = {shown} {problem}. Kept {_shown(kept)}."
