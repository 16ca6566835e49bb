"""bearing-app diagnose: the summary on stdout and the JSON against the Python API; bad input
exits 2 naming the option (or FILE) and writes nothing."""

import json

import numpy as np
import pytest
from scipy.io import wavfile

import bearing_app as ba
from bearing_app.cli import main
from bearing_app.study.cache import ResultCache

SPEED, LOAD = 8060.0, 118.0


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("cli-diagnose-cache")


@pytest.fixture(autouse=True)
def env(cache_dir, monkeypatch):
    monkeypatch.setenv("BEARING_APP_CACHE_DIR", str(cache_dir))


@pytest.fixture(scope="module")
def record():
    return ba.mystery_signal(9, ric_um=22.0, law="stepped", speed_rpm=SPEED, load_n=LOAD,
                             noise=0.02)


def test_npy_with_fs_prints_the_summary_and_writes_the_json(tmp_path, record, capsys, cache_dir):
    np.save(tmp_path / "rec.npy", record.signal)
    out = tmp_path / "d.json"
    code = main(["diagnose", str(tmp_path / "rec.npy"), "--fs-hz", "25600", "--speed-rpm",
                 str(SPEED), "--load-n", str(LOAD), "--windows", "4", "-o", str(out)])
    assert code == 0
    text = capsys.readouterr().out.strip()
    api = ba.diagnose(record.signal, 25600.0, SPEED, LOAD, windows=4,
                      cache=ResultCache(cache_dir))
    assert text == api.summary()
    doc = json.loads(out.read_text())
    assert doc["inputs"]["file"] == str(tmp_path / "rec.npy")
    np.testing.assert_allclose(doc["posterior"], api.posterior, rtol=1e-12, atol=1e-15)


def test_wav_gives_fs_and_g_units_are_converted(tmp_path, record, capsys):
    wavfile.write(tmp_path / "rec.wav", 25600, (np.asarray(record.signal) / 9.80665).astype(np.float32))
    code = main(["diagnose", str(tmp_path / "rec.wav"), "--units", "g", "--speed-rpm", str(SPEED),
                 "--load-n", str(LOAD), "--windows", "4"])
    text = capsys.readouterr().out
    assert code == 0 and text.startswith("The record (1 s, 7 windows") and "resembles" in text


@pytest.mark.parametrize("extra, fragment", [
    (["--speed-rpm", "8060", "--load-n", "118"], "--fs-hz is needed"),
    (["--fs-hz", "0", "--speed-rpm", "8060", "--load-n", "118"], "fs_hz = 0 is outside"),
    (["--fs-hz", "8000", "--speed-rpm", "8060", "--load-n", "118"], "--fs-hz = 8000 Hz is below"),
    (["--fs-hz", "25600", "--load-n", "118"], "--speed-rpm"),
    (["--fs-hz", "25600", "--speed-rpm", "8060", "--load-n", "118", "--windows", "1"], "windows = 1"),
    (["--fs-hz", "25600", "--speed-rpm", "8060", "--load-n", "118", "--units", "mm"], "--units"),
])
def test_bad_options_exit_2_and_write_nothing(tmp_path, record, capsys, extra, fragment):
    np.save(tmp_path / "rec.npy", record.signal)
    out = tmp_path / "d.json"
    code = main(["diagnose", str(tmp_path / "rec.npy"), *extra, "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and fragment in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


@pytest.mark.parametrize("name, body, fragment", [
    ("missing.npy", None, "FILE: cannot read"),
    ("text.csv", "name,comment\nbob,hi\n", "FILE: "),
    ("flat.npy", np.zeros(30000), "is constant"),
    ("short.npy", np.sin(np.arange(500.0)), "one RQA window needs"),
])
def test_bad_files_exit_2_naming_the_file(tmp_path, capsys, name, body, fragment):
    path = tmp_path / name
    if isinstance(body, str):
        path.write_text(body)
    elif body is not None:
        np.save(path, body)
    out = tmp_path / "d.json"
    code = main(["diagnose", str(path), "--fs-hz", "25600", "--speed-rpm", "8060", "--load-n",
                 "118", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and fragment in err, err
    assert not out.exists()


def test_report_zip_is_named_by_bearing_law_and_ric(tmp_path, record, capsys):
    import zipfile
    np.save(tmp_path / "rec.npy", record.signal)
    rep = tmp_path / "r.zip"
    code = main(["diagnose", str(tmp_path / "rec.npy"), "--fs-hz", "25600", "--speed-rpm",
                 str(SPEED), "--load-n", str(LOAD), "--windows", "4", "--report", str(rep)])
    assert code == 0 and "wrote the report" in capsys.readouterr().err
    names = zipfile.ZipFile(rep).namelist()
    stem = names[0].split("/")[0]
    assert stem.startswith("6309_stepped_RIC") and stem.endswith("um")
    assert {f"{stem}/posterior_{stem}.png", f"{stem}/diagnosis_{stem}.json",
            f"{stem}/settings_{stem}.json", f"{stem}/rqa_windows_{stem}.csv"} <= set(names)


@pytest.mark.parametrize("extra, fragment", [
    (["--bearing", "6305"], "--bearing 6305: --z, --ball-mm, --pitch-mm, --k-b, --mass-kg must be given"),
    (["--bearing", "6206", "--z", "2"], "--z"),
    (["--rate-khz", "0.1"], "--rate-khz = 0.1 kHz gives Δτ"),
    (["--window-ms", "1"], "--window-ms = 1 ms"),
    (["--report", "r.txt"], "--report = 'r.txt' must end in .zip"),
])
def test_bad_setup_exits_2_naming_the_option(tmp_path, record, capsys, extra, fragment):
    np.save(tmp_path / "rec.npy", record.signal)
    code = main(["diagnose", str(tmp_path / "rec.npy"), "--fs-hz", "25600", "--speed-rpm",
                 str(SPEED), "--load-n", str(LOAD), *extra])
    err = capsys.readouterr().err
    assert code == 2 and fragment in err, err


def test_rate_and_window_are_shown_both_ways_and_used(tmp_path, record, capsys):
    """12 kHz and 120 ms: Δτ = ω0/12 000 and N = 1440 samples, said on stderr and used."""
    np.save(tmp_path / "rec.npy", record.signal)
    out = tmp_path / "d.json"
    code = main(["diagnose", str(tmp_path / "rec.npy"), "--fs-hz", "25600", "--speed-rpm",
                 str(SPEED), "--load-n", str(LOAD), "--windows", "2", "--rate-khz", "12",
                 "--window-ms", "120", "-o", str(out)])
    err = capsys.readouterr().err
    omega0 = ba.scales().omega0
    assert code == 0 and "12 kHz, 120 ms ↔ Δτ = " in err and "N = 1440 samples" in err, err
    doc = json.loads(out.read_text())
    assert doc["inputs"]["model_dt"] == pytest.approx(omega0 / 12000.0)
    assert doc["inputs"]["window_samples"] == 1440
