"""The "Diagnose a signal" section's state: its fields, the record, the diagnosis and the
messages, as ``param`` parameters. No panel import: testable without a browser.

* A record comes from an uploaded file (:meth:`DiagnoseState.load_pick`: the page's picker
  refuses a file over :data:`MAX_UPLOAD_BYTES` by its size before reading it; the bytes of
  one taken go through the library's one reader, :func:`bearing_app.study.signals.load_signal`,
  as a temporary file of the same extension, :meth:`DiagnoseState.load_file`) or from :meth:`load_mystery` (``ba.mystery_signal(seed)``, its answer
  sealed until :meth:`reveal`).
* :meth:`run` diagnoses it in a background thread (the first reference at a new operating
  point takes ~15–20 s), publishing progress and the result through :attr:`dispatch` (the
  page's event loop); a newer run supersedes an older one's result.
* Every refusal — of the file, of a field, of the diagnosis — ends as text in :attr:`message`,
  never as an exception in a callback.
* The bearing is one of the table's, with the engineer's own geometry and mass where the table
  has none; the model grid is a rate in kHz and a window in ms, shown as Δτ and N
  (:mod:`bearing_app.dynamics.sampling`).
"""

from __future__ import annotations

import logging
import os
import tempfile
import threading
import time
from typing import Callable

import numpy as np
import param

from .._fields import field_specs
from ..dynamics.params import Bearing
from ..dynamics.sampling import RATE_KHZ, WINDOW_MS, from_model, from_rate
from ..dynamics.units import OperatingPoint
from ..study.bearings import BEARINGS, bearing_type
from ..study.presets import DEFAULT
from ..study.reference import DEFAULT_MEASURES
from ..study.signal_checks import FS_HZ
from ..study.signals import MAX_CSV_BYTES

__all__ = ["DiagnoseState", "MAX_UPLOAD_BYTES", "EXTENSIONS"]

_LOG = logging.getLogger(__name__)
#: Largest upload taken (the library's CSV limit). The page checks a file's size before reading
#: it (:mod:`.diagnose_upload`); one taken travels base64-coded (4/3 of its size) in one
#: websocket message, within the limit ``bearing-app serve`` sets (cli/serve.py).
MAX_UPLOAD_BYTES = MAX_CSV_BYTES
EXTENSIONS = (".csv", ".npy", ".wav")
_OP = field_specs(OperatingPoint)
_BEARING = field_specs(Bearing)
_SETUP_LABELS = {"z": "Balls Z", "ball_diameter_mm": "Ball diameter D [mm]",
                 "pitch_diameter_mm": "Pitch diameter d_p [mm]",
                 "k_b": "Hertz constant K_b [N/m^1.5]", "mass_kg": "Supported mass m [kg]"}


def _default_window():
    st = DEFAULT.rqa
    return from_model(DEFAULT.sim.dt, DEFAULT.n_rp + (st.m - 1) * st.tau)


def _setup_param(name):
    spec = _BEARING[name]
    cls = param.Integer if spec.integer else param.Number
    default = getattr(BEARINGS["6309"], name)
    lo, hi = spec.ui_range
    return cls(default=default, allow_None=True, bounds=(int(lo) if spec.integer else lo, hi),
               inclusive_bounds=(not spec.lo_open, not spec.hi_open), label=_SETUP_LABELS[name])


class DiagnoseState(param.Parameterized):
    """Fields, record and result of the diagnose section."""

    fs_khz = param.Number(25.6, bounds=(FS_HZ.lo / 1e3, FS_HZ.hi / 1e3),
                          inclusive_bounds=(False, True), label="Signal's sampling rate [kHz]")
    speed_rpm = param.Number(8060.0, bounds=_OP["speed_rpm"].ui_range, label="Speed [rpm]")
    load_n = param.Number(118.0, bounds=_OP["load_x_n"].ui_range, label="Vertical load [N]")
    units = param.Selector(default="m/s2", objects=["m/s2", "g"], label="Signal's units")
    law = param.Selector(default="stepped", objects=["stepped", "constant", "linear"],
                         label="Damping law of the reference")
    bearing = param.Selector(default="6309", objects=list(BEARINGS), label="Bearing")
    z = _setup_param("z")
    ball_diameter_mm = _setup_param("ball_diameter_mm")
    pitch_diameter_mm = _setup_param("pitch_diameter_mm")
    k_b = _setup_param("k_b")
    mass_kg = _setup_param("mass_kg")
    rate_khz = param.Number(_default_window().rate_khz, bounds=RATE_KHZ.ui_range,
                            inclusive_bounds=(False, True), label="Model grid rate [kHz]")
    window_ms = param.Number(_default_window().window_ms, bounds=WINDOW_MS.ui_range,
                             inclusive_bounds=(False, True), label="Window [ms]")
    measure = param.Selector(default=DEFAULT_MEASURES[0], objects=list(DEFAULT_MEASURES),
                             label="Measure on the curve")
    seed = param.Integer(1, bounds=(0, 2 ** 31 - 1), label="Mystery seed")

    # --- results (set by the section, read by the view) -------------------------------------
    signal = param.Array(default=None, allow_None=True, doc="The record, in its units")
    signal_fs_hz = param.Number(default=None, allow_None=True)
    source = param.String("", doc="Where the record came from")
    diagnosis = param.Parameter(default=None, doc="The Diagnosis, or None")
    rp = param.Parameter(default=None, doc="The recurrence matrix of the record's first window")
    message = param.String("", doc="What is wrong (empty: nothing)")
    status = param.String("Upload a record (.csv, .npy or .wav) or load a mystery bearing.")
    progress = param.Integer(default=0, bounds=(-1, 100), doc="-1: working, unknown share")
    busy = param.Boolean(False)
    input_error = param.String(default="", precedence=-1,
                               doc="What a typed value was refused for (ui.inputs.apply)")
    mystery = param.Boolean(False, doc="The record is a mystery bearing's")
    answer = param.String("", doc="The revealed answer (empty while sealed)")

    #: At most one progress message per this many seconds.
    PROGRESS_INTERVAL_S = 0.25

    def __init__(self, dispatch: Callable[[Callable[[], None]], None] | None = None, **params):
        super().__init__(**params)
        self.dispatch = dispatch or (lambda fn: fn())
        self._lock = threading.Lock()
        self._generation = 0
        self._sealed = None
        self.param.watch(self._on_bearing, ["bearing"])

    #: The fields a user types or chooses (checked by :func:`.inputs.apply`, refusals said).
    CONTROLS = ("fs_khz", "speed_rpm", "load_n", "units", "law", "bearing", "z",
                "ball_diameter_mm", "pitch_diameter_mm", "k_b", "mass_kg", "rate_khz",
                "window_ms", "seed", "measure")

    @classmethod
    def control_names(cls) -> list[str]:
        return list(cls.CONTROLS)

    # --- the bearing and the sampling ----------------------------------------------------------
    def _on_bearing(self, event):
        b = BEARINGS[event.new]
        self.param.update({n: getattr(b, n) for n in b.SETUP})

    def bearing_type(self):
        """The chosen bearing with the fields' geometry and mass (a ValueError names a field
        that is missing or out of range)."""
        base = bearing_type(self.bearing)
        values = {n: getattr(self, n) for n in base.SETUP}
        missing = [_SETUP_LABELS[n] for n, v in values.items() if v is None]
        if missing:
            raise ValueError(f"the {base.name}'s {', '.join(missing)} must be given: the table "
                             "has its clearance classes, not its geometry or mass")
        changed = {n: v for n, v in values.items() if v != getattr(base, n)}
        return base.given(**changed)

    def sampling(self):
        """The model grid as :class:`~bearing_app.dynamics.sampling.Sampling` (both ways)."""
        return from_rate(self.rate_khz, self.window_ms, self.bearing_type().model())

    def sampling_text(self) -> str:
        try:
            s = self.sampling()
        except ValueError as exc:
            return f"model grid: {exc}"
        return f"model grid: {s.text()}"

    # --- records --------------------------------------------------------------------------------
    def load_file(self, filename: str | None, data: bytes | None) -> bool:
        """Read an uploaded file; True if it is a usable record (then :meth:`run` follows)."""
        from ..study.signals import load_signal, open_signal
        name = os.path.basename(filename or "")
        ext = os.path.splitext(name)[1].lower()
        if not data:
            return self._refuse(f"{name or 'the file'} is empty (no bytes)")
        if len(data) > MAX_UPLOAD_BYTES:
            return self.refuse_size(name, len(data))
        if ext not in EXTENSIONS:
            return self._refuse(f"{name}: a record must be a .csv, .npy or .wav file")
        fd, path = tempfile.mkstemp(suffix=ext)
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            sig = open_signal(path)
            fs = None if sig.fs_hz is not None else self.fs_khz * 1e3
            x, fs, _ = load_signal(path, fs_hz=fs, min_samples=2)
        except ValueError as exc:
            return self._refuse(str(exc).replace(repr(path), repr(name)).replace(path, name))
        finally:
            os.unlink(path)
        self._sealed = None
        self.param.update(signal=x, signal_fs_hz=fs, source=name, mystery=False, answer="",
                          message="", diagnosis=None, rp=None,
                          fs_khz=float(f"{fs / 1e3:.6g}"))
        return True

    def load_mystery(self) -> bool:
        """A mystery bearing of :attr:`seed`: its record, speed and load; the answer sealed."""
        from ..study.mystery import mystery_signal
        m = mystery_signal(self.seed)
        self._sealed = m.answer
        self.param.update(signal=np.asarray(m.signal), signal_fs_hz=m.fs_hz,
                          source=f"mystery bearing {m.seed}", mystery=True, answer="",
                          message="", diagnosis=None, rp=None, fs_khz=m.fs_hz / 1e3,
                          units=m.units,
                          speed_rpm=m.speed_rpm, load_n=m.load_n, bearing="6309")
        return True

    def reveal(self) -> str:
        """The mystery's answer as text (empty when the record is no mystery)."""
        if self._sealed is None:
            return ""
        t = self._sealed.reveal()
        self.answer = (f"The answer: RIC {t['ric_um']:.2f} µm, {t['law']} damping, sensor noise "
                       f"{100 * t['noise_rms_fraction']:.1f} % of the RMS.")
        return self.answer

    def load_pick(self, pick: dict) -> bool:
        """A pick of the page's file picker (``{"name", "bytes", "b64"}``, ``b64`` None when the
        page refused the file by its size or could not read it): refused, or :meth:`load_file`."""
        import base64
        name = os.path.basename(pick.get("name") or "")
        size, b64 = pick.get("bytes"), pick.get("b64")
        if b64 is None and isinstance(size, int) and size > MAX_UPLOAD_BYTES:
            return self.refuse_size(name, size)
        if b64 is None:
            return self._refuse(f"{name or 'the file'} could not be read by the browser "
                                f"({pick.get('error') or 'no data'})")
        return self.load_file(name, base64.b64decode(b64))

    def refuse_size(self, name: str, size: int) -> bool:
        """Refuse a file of ``size`` bytes, over :data:`MAX_UPLOAD_BYTES`, saying both."""
        limit = f"{MAX_UPLOAD_BYTES / 1e6:.3g} MB"
        said = f"{size / 1e9:.3g} GB" if size >= 1e9 else f"{size / 1e6:.3g} MB"
        if said == limit:                       # just over: the bytes tell them apart
            said = f"{size:,} bytes"
        return self._refuse(f"{name or 'the file'} is {said}; the app takes files of at most "
                            f"{limit} (a longer record: bearing-app diagnose on a .npy file)")

    def _refuse(self, text: str) -> bool:
        self.message = text
        return False

    # --- the diagnosis --------------------------------------------------------------------------
    def run(self, wait: bool = False) -> threading.Thread | None:
        """Diagnose the record in a background thread (``wait``: join it)."""
        if self.signal is None:
            self.message = "no record yet: upload a file or load a mystery bearing"
            return None
        try:
            kw = self._diagnose_kwargs()
        except ValueError as exc:
            self.message = str(exc)
            return None
        with self._lock:
            self._generation += 1
            gen = self._generation
        self.param.update(busy=True, progress=-1, message="", status="Diagnosing…")
        t = threading.Thread(target=self._work, args=(gen, kw), daemon=True,
                             name="diagnose")
        t.start()
        if wait:
            t.join()
        return t

    def _diagnose_kwargs(self) -> dict:
        bt = self.bearing_type()
        s = self.sampling()
        st = DEFAULT.rqa
        n_rp = s.n_samples - (st.m - 1) * st.tau
        if abs(s.dt / DEFAULT.sim.dt - 1) < 1e-9 and n_rp == DEFAULT.n_rp:
            dt, n_rp = None, None        # the preset's grid: the references everyone shares
        else:
            dt = s.dt
        return {"signal": self.signal, "fs_hz": self.signal_fs_hz, "speed_rpm": self.speed_rpm,
                "load_n": self.load_n, "units": self.units, "law": self.law, "bearing": bt,
                "dt": dt, "n_rp": n_rp}

    def _work(self, gen: int, kw: dict) -> None:
        from ..study.diagnose import diagnose
        last = [0.0]

        def progress(done, total):
            now = time.monotonic()
            if done < total and now - last[0] < self.PROGRESS_INTERVAL_S:
                return
            last[0] = now
            share = int(100 * done / total) if total else 100
            self.dispatch(lambda: self._publish(gen, progress=share, status=(
                f"Computing the reference: {done} of {total} clearances" if done < total
                else "Comparing the record's windows with the reference…")))
        try:
            d = diagnose(**kw, progress=progress, nice=5)
        except ValueError as exc:
            text = str(exc)
            self.dispatch(lambda: self._publish(gen, busy=False, progress=0, message=text,
                                                status="No diagnosis."))
            return
        except Exception as exc:      # never a traceback in the page; the server log has it
            _LOG.exception("diagnosis failed")
            text = f"the diagnosis failed: {type(exc).__name__}: {exc}"
            self.dispatch(lambda: self._publish(gen, busy=False, progress=0, message=text,
                                                status="No diagnosis."))
            return
        from ..study.diagnose import UNITS
        from ..study.report import first_window_rp
        rp = first_window_rp(d, np.asarray(kw["signal"]) * UNITS[kw["units"]], kw["fs_hz"])
        self.dispatch(lambda: self._publish(gen, busy=False, progress=100, diagnosis=d, rp=rp,
                                            status="Done."))

    def _publish(self, gen: int, **values) -> None:
        if gen == self._generation:
            self.param.update(**values)

    def settings_dict(self) -> dict:
        """The fields, for the report's settings file."""
        names = [n for n in self.param if n not in ("name", "signal", "diagnosis", "rp", "message",
                                                    "status", "progress", "busy", "answer")]
        return {n: getattr(self, n) for n in names}

    def report_bytes(self) -> bytes:
        """The report zip of the current diagnosis (:mod:`bearing_app.study.report`)."""
        from ..study.report import report_zip
        d = self.diagnosis
        if d is None:
            raise ValueError("no diagnosis yet")
        return report_zip(d, self.signal, self.signal_fs_hz,
                          {"front_end": "app", **self.settings_dict()})

    def report_name(self) -> str:
        from ..study.report import report_stem
        return "diagnosis.zip" if self.diagnosis is None else f"{report_stem(self.diagnosis)}.zip"
