"""The signal reader's formats beyond .npy and named CSV columns (.wav, one headerless column,
a time column giving fs) and the checks of a usable record (bearing_app.study.signal_checks),
each refusal naming what is wrong."""

import numpy as np
import pytest
from scipy.io import wavfile

from bearing_app.study.signal_checks import check_signal, clipped_fraction, resolve_fs
from bearing_app.study.signals import SignalError, load_signal, read_signal

FS = 25600.0


def _sine(n=2000, f=440.0):
    return np.sin(2 * np.pi * f * np.arange(n) / FS) + 0.1 * np.sin(2 * np.pi * 97.0 * np.arange(n) / FS)


def test_float_wav_gives_samples_and_fs(tmp_path):
    x = _sine().astype(np.float32)
    wavfile.write(tmp_path / "a.wav", int(FS), x)
    y, fs, info = load_signal(tmp_path / "a.wav")
    assert fs == FS and info["format"] == "wav"
    np.testing.assert_array_equal(y, x.astype(np.float64))


def test_int16_wav_is_scaled_to_full_scale(tmp_path):
    x = np.array([0, 16384, -32768, 32767, 100] * 100, dtype=np.int16)
    wavfile.write(tmp_path / "a.wav", 48000, x)
    y, info = read_signal(tmp_path / "a.wav")
    np.testing.assert_allclose(y[:5], [0.0, 0.5, -1.0, 32767 / 32768, 100 / 32768])
    assert info["fs_hz"] == 48000.0


def test_stereo_wav_needs_a_channel(tmp_path):
    x = np.stack([_sine(), 2 * _sine()], axis=1).astype(np.float32)
    wavfile.write(tmp_path / "s.wav", int(FS), x)
    with pytest.raises(SignalError, match="has 2 channels; choose one with column = 0 to 1"):
        read_signal(tmp_path / "s.wav")
    y, _ = read_signal(tmp_path / "s.wav", column="1")
    np.testing.assert_array_equal(y, x[:, 1].astype(np.float64))
    with pytest.raises(SignalError, match="column = '5' is not a channel"):
        read_signal(tmp_path / "s.wav", column="5")


def test_a_file_called_wav_that_is_not_one(tmp_path):
    (tmp_path / "n.wav").write_text("hello, this is text\n")
    with pytest.raises(SignalError, match="is not a readable WAV file"):
        read_signal(tmp_path / "n.wav")


def test_one_headerless_column(tmp_path):
    (tmp_path / "c.csv").write_text("0.5\n-1.25\n2\n")
    x, info = read_signal(tmp_path / "c.csv")
    np.testing.assert_array_equal(x, [0.5, -1.25, 2.0])
    assert info["column"] is None and info["fs_hz"] is None


def test_time_column_gives_fs_from_printed_times(tmp_path):
    t = np.arange(3000) / FS
    x = _sine(3000)
    # six significant digits, as many loggers print them
    lines = ["time_s,accel"] + [f"{a:.6g},{b:.6g}" for a, b in zip(t, x)]
    (tmp_path / "t.csv").write_text("\n".join(lines) + "\n")
    y, fs, info = load_signal(tmp_path / "t.csv")
    assert info["column"] == "accel"
    assert fs == pytest.approx(FS, rel=1e-5)
    with pytest.raises(ValueError, match="disagrees with the file's sampling rate"):
        load_signal(tmp_path / "t.csv", fs_hz=20000.0)
    assert load_signal(tmp_path / "t.csv", fs_hz=FS)[1] == FS


@pytest.mark.parametrize("times, fragment", [
    ([0.0, 1e-3, 1e-3, 3e-3], "does not increase at row 2"),
    ([0.0, 1e-3, 2e-3, 6e-3, 7e-3], "has a gap of 0.004 s at row 3"),
])
def test_a_bad_time_column(tmp_path, times, fragment):
    (tmp_path / "t.csv").write_text("t_s,ax\n" + "".join(f"{t},{k % 3}\n" for k, t in enumerate(times)))
    with pytest.raises(SignalError, match=fragment):
        read_signal(tmp_path / "t.csv")


def test_text_and_binary_files_are_not_signals(tmp_path):
    (tmp_path / "a.csv").write_text("name,comment\nbob,hello\n")
    with pytest.raises(SignalError, match="has no numeric column"):
        read_signal(tmp_path / "a.csv")
    (tmp_path / "b.csv").write_bytes(bytes(range(256)) * 4)
    with pytest.raises(SignalError, match="is not a UTF-8 text"):
        read_signal(tmp_path / "b.csv")
    (tmp_path / "c.npy").write_bytes(b"\x00\x01garbage" * 10)
    with pytest.raises(SignalError, match="is not a readable .npy array"):
        read_signal(tmp_path / "c.npy")


def test_fs_is_needed_and_checked(tmp_path):
    np.save(tmp_path / "x.npy", _sine())
    with pytest.raises(ValueError, match="fs_hz is needed"):
        load_signal(tmp_path / "x.npy")
    for bad in (0.0, -5.0, 1e9, float("nan")):
        with pytest.raises(ValueError, match="fs_hz"):
            load_signal(tmp_path / "x.npy", fs_hz=bad)
    assert resolve_fs(None, 1000.0) == 1000.0


@pytest.mark.parametrize("x, fragment", [
    (np.array([]), "is empty"),
    (np.full(100, np.nan), "has no finite sample (all 100 are NaN or inf)"),
    (np.r_[np.ones(50), np.nan, np.zeros(49)], "contains NaN or inf (1 of 100 samples, first at index 50)"),
    (np.full(100, 3.0), "is constant (every sample is 3)"),
    (np.arange(5.0), "has 5 samples; at least 10 are needed"),
    (np.zeros((10, 2)), "has shape (10, 2)"),
])
def test_check_signal_refusals(x, fragment):
    with pytest.raises(ValueError) as err:
        check_signal(x, "rec", min_samples=10)
    assert str(err.value).startswith("rec ") and fragment in str(err.value)


def test_clipping_is_counted_in_flat_runs_at_the_extremes():
    x = np.sin(2 * np.pi * np.arange(10000) / 200.0)
    assert clipped_fraction(x) == 0.0            # a sampled sine touches its peak, never sits
    clipped = np.clip(1.3 * x, -1.0, 1.0)
    # naive count: samples equal to ±1 (every one is inside a long run here)
    naive = np.mean(np.abs(clipped) == 1.0)
    assert clipped_fraction(clipped) == pytest.approx(np.mean(clipped == 1.0), rel=1e-12)
    assert 0.2 < 2 * clipped_fraction(clipped) / naive < 2.01
    with pytest.raises(ValueError, match="is clipped"):
        check_signal(clipped, "rec")
    check_signal(x, "rec")


def test_a_clipped_file_is_refused_by_load_signal(tmp_path):
    x = np.clip(1.5 * _sine(5000), -1, 1)
    np.save(tmp_path / "c.npy", x)
    with pytest.raises(ValueError, match="c.npy.* is clipped"):
        load_signal(tmp_path / "c.npy", fs_hz=FS)
