"""The diagnose section's state (bearing_app.ui.diagnose_state), no browser: files through the
library's reader with refusals as messages, the mystery's sealed answer, the background run,
the bearing's setup and the model grid, the report."""

import base64
import io
import zipfile

import numpy as np
import panel as pn
import pytest
from scipy.io import wavfile

import bearing_app as ba
from bearing_app.study.cache import ResultCache
from bearing_app.ui import diagnose_state as ds
from bearing_app.ui.diagnose_state import DiagnoseState

SPEED, LOAD = 8060.0, 118.0


@pytest.fixture(scope="module")
def record():
    return ba.mystery_signal(5, ric_um=30.0, law="stepped", speed_rpm=SPEED, load_n=LOAD,
                             noise=0.0)


@pytest.fixture
def state(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("BEARING_APP_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "ds-cache"))
    return DiagnoseState(speed_rpm=SPEED, load_n=LOAD)


def _npy(x) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.asarray(x))
    return buf.getvalue()


@pytest.mark.parametrize("name, data, fragment", [
    ("r.csv", b"", "r.csv is empty"),
    ("r.txt", b"1\n2\n", "must be a .csv, .npy or .wav file"),
    ("r.csv", b"name,comment\nbob,hi\n", "'r.csv' has no numeric column"),
    ("r.csv", b"ax\n1\nnan\n2\n", "'r.csv' column 'ax' contains NaN"),
    ("r.npy", b"not an array at all", "'r.npy' is not a readable .npy array"),
    ("r.npy", None, "is constant"),
    ("r.wav", b"RIFF....WAVE", "'r.wav' is not a readable WAV file"),
    ("r.npy", "clipped", "is clipped"),
    ("r.npy", "all-nan", "contains NaN or inf (1000 of 1000"),
])
def test_bad_files_are_messages_naming_the_file(state, name, data, fragment):
    made = {None: np.zeros(1000), "clipped": np.clip(np.sin(np.arange(3000) / 7.0), -0.5, 0.5),
            "all-nan": np.full(1000, np.nan)}
    data = _npy(made[data]) if data in made else data
    assert not state.load_file(name, data)
    assert fragment in state.message and "/tmp" not in state.message, state.message
    assert state.signal is None


def test_a_huge_file_is_refused_with_the_limit(state, monkeypatch):
    monkeypatch.setattr(ds, "MAX_UPLOAD_BYTES", 1000)
    assert not state.load_file("big.npy", _npy(np.arange(500.0)))
    assert "at most 0.001 MB" in state.message


def test_a_pick_refused_by_its_size_names_the_size_and_the_limit(state):
    # the page sends only the name and the size of a file over the limit
    assert not state.load_pick({"name": "long.npy", "bytes": 180_000_000, "n": 1, "b64": None})
    assert state.message.startswith("long.npy is 180 MB; the app takes files of at most 100 MB")
    assert not state.load_pick({"name": "x.npy", "bytes": 2_500_000_000, "b64": None})
    assert state.message.startswith("x.npy is 2.5 GB;")
    assert not state.load_pick({"name": "y.npy", "bytes": ds.MAX_UPLOAD_BYTES + 1, "b64": None})
    assert state.message.startswith(f"y.npy is {ds.MAX_UPLOAD_BYTES + 1:,} bytes;")
    assert not state.load_pick({"name": "z.npy", "bytes": 10, "b64": None, "error": "NotReadable"})
    assert "could not be read" in state.message and "NotReadable" in state.message
    assert state.signal is None


def test_a_pick_read_by_the_page_is_the_file(state):
    data = _npy(np.sin(np.arange(3000) / 7.0))
    assert state.load_pick({"name": "r.npy", "bytes": len(data), "n": 2,
                            "b64": base64.b64encode(data).decode()})
    assert state.message == "" and state.source == "r.npy"
    np.testing.assert_array_equal(state.signal, np.sin(np.arange(3000) / 7.0))


def test_the_served_websocket_holds_the_largest_upload():
    from bearing_app.cli.serve import WEBSOCKET_MAX_BYTES
    base64_bytes = 4 * -(-ds.MAX_UPLOAD_BYTES // 3)
    assert base64_bytes + 1_000_000 < WEBSOCKET_MAX_BYTES     # + the message's JSON around it


def test_a_wav_gives_its_rate_and_the_run_gives_a_diagnosis(state, record, tmp_path):
    path = tmp_path / "r.wav"
    wavfile.write(path, 25600, np.asarray(record.signal, dtype=np.float32))
    assert state.load_file("r.wav", path.read_bytes()) and state.message == ""
    assert state.signal_fs_hz == 25600.0 and state.fs_khz == 25.6 and state.source == "r.wav"
    seen = []
    state.param.watch(lambda e: seen.append(e.new), ["progress"])
    state.run(wait=True)
    d = state.diagnosis
    assert state.message == "" and not state.busy and d is not None and seen[-1] == 100
    api = ba.diagnose(np.asarray(record.signal, dtype=np.float32).astype(float), 25600.0,
                      SPEED, LOAD, cache=ResultCache())
    np.testing.assert_allclose(d.posterior, api.posterior, rtol=1e-9, atol=1e-15)
    assert state.rp is not None and state.rp.n == 1500
    z = zipfile.ZipFile(io.BytesIO(state.report_bytes()))
    stem = state.report_name().removesuffix(".zip")
    assert f"{stem}/posterior_{stem}.png" in z.namelist() and stem.startswith("6309_stepped_RIC")


def test_refusals_of_the_diagnosis_are_messages(state, record):
    assert state.run() is None and "no record yet" in state.message
    state.load_file("r.npy", _npy(record.signal[:2000]))       # shorter than one window
    state.run(wait=True)
    assert "one RQA window needs" in state.message and state.diagnosis is None
    assert not state.busy


def test_the_mystery_answer_is_sealed_until_reveal(state):
    state.load_mystery()
    m = ba.mystery_signal(state.seed)
    assert state.mystery and state.speed_rpm == m.speed_rpm and state.load_n == m.load_n
    assert state.answer == "" and "RIC" not in repr(state._sealed)
    text = state.reveal()
    truth = m.answer.reveal()
    assert f"RIC {truth['ric_um']:.2f} µm" in text and state.answer == text


def test_a_bearing_without_geometry_asks_for_it_and_the_grid_shows_both_ways(state):
    assert "Δτ = 0.2, N = 1520 samples" in state.sampling_text()
    state.bearing = "6305"
    assert state.z is None and "Balls Z" in state.sampling_text()
    state.signal, state.signal_fs_hz = np.sin(np.arange(30000.0)), 25600.0
    state.run()
    assert "the 6305's Balls Z" in state.message
    state.param.update(z=8, ball_diameter_mm=10.0, pitch_diameter_mm=44.0, k_b=9e9, mass_kg=4.0)
    bt = state.bearing_type()
    assert bt.modelled and bt.classes[1].name == "CN" and "given by the user" in bt.source
    state.param.update(rate_khz=20.0, window_ms=100.0)
    s = state.sampling()
    assert s.n_samples == 2000 and s.dt == pytest.approx(ba.scales(bt.model()).omega0 / 20000)
    assert "20 kHz, 100 ms ↔ Δτ" in state.sampling_text()


def test_the_view_is_built_when_opened_and_shows_the_result(state):
    """The section's Bokeh sources, without a browser: nothing before the Card opens; then the
    posterior, the class table, the windows at the MAP on the reference curve and the trend."""
    from bearing_app.ui._page import Page
    from bearing_app.ui.diagnose_view import DiagnoseView
    view = DiagnoseView(Page(), state)
    assert not view.built and view.card.collapsed
    view.card.collapsed = False
    assert view.built
    m = ba.mystery_signal(6, ric_um=12.0, law="stepped", speed_rpm=SPEED, load_n=LOAD,
                          noise=0.0, duration_s=2.2)
    state.param.update(signal=np.asarray(m.signal), signal_fs_hz=m.fs_hz, source="test")
    state.run(wait=True)
    d = state.diagnosis
    assert list(view.post_src.data["p"]) == list(d.posterior)
    assert "Class probabilities" in view.classes.object.text
    assert set(view.win_src.data["r"]) == {d.map_um}
    assert len(view.win_src.data["y"]) == d.n_windows and view.trend_fig.visible
    assert len(view.trend_src.data["t"]) == len(d.trend) == 2
    assert view.download.filename == state.report_name() and not view.download.disabled
    state.measure = "RTE"
    assert list(view.win_src.data["y"]) == list(d.windows["RTE"])


def test_a_number_typed_out_of_range_is_said_and_not_clamped(state):
    """The section's number boxes go through the app's checks (ui.inputs): a speed beyond the
    bearing's range is refused with the field, the value and the range, and the state keeps its
    own; a good value clears the message."""
    from bearing_app.ui._page import Page
    from bearing_app.ui.diagnose_view import DiagnoseView
    view = DiagnoseView(Page(), state)
    view.card.collapsed = False
    [box] = [w for w in view.card.select(pn.widgets.FloatInput)
             if getattr(w, "_param_name", None) == "speed_rpm"]
    lo, hi = state.param.speed_rpm.bounds
    box.value = hi * 10
    assert state.speed_rpm == SPEED and box.value == SPEED
    msg = view.input_box.object.text
    assert f"Speed [rpm] = {hi * 10:g} is not allowed: it must be from {lo:g} to " in msg
    assert msg.endswith(f"rpm. Kept {SPEED:g}.")
    assert view.input_box.object.visible
    box.value = 6000.0
    assert state.speed_rpm == 6000.0 and state.input_error == ""
