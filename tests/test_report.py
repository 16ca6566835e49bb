"""The diagnosis report (bearing_app.study.report): the zip's files and names, valid PNGs of
the stated sizes, and a write that is complete or absent."""

import io
import json
import struct
import zipfile
import zlib

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.study import report
from bearing_app.study.cache import ResultCache

SPEED, LOAD = 8060.0, 118.0


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    cache = ResultCache(tmp_path_factory.mktemp("report-cache"))
    m = ba.mystery_signal(3, ric_um=20.0, law="stepped", speed_rpm=SPEED, load_n=LOAD,
                          noise=0.0, duration_s=2.2)
    d = ba.diagnose(m.signal, m.fs_hz, SPEED, LOAD, windows=4, ric_um=np.arange(2.0, 51.0, 2.0),
                    cache=cache)
    return m, d


def _png_size(data: bytes) -> tuple[int, int]:
    """Width and height from the IHDR, after checking the signature, every chunk's CRC and
    that the image data inflates to (3·w + 1)·h bytes (RGB, one filter byte a row)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, size = 8, b"", None
    while pos < len(data):
        n, tag = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        assert struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0] == zlib.crc32(tag + body)
        if tag == b"IHDR":
            size = struct.unpack(">II", body[:8])
        elif tag == b"IDAT":
            idat += body
        pos += 12 + n
    w, h = size
    assert len(zlib.decompress(idat)) == (3 * w + 1) * h
    return w, h


def test_zip_holds_every_file_named_by_bearing_law_and_ric(case):
    m, d = case
    stem = report.report_stem(d)
    assert stem == f"6309_stepped_RIC{d.map_um:g}um" and d.in_range
    z = zipfile.ZipFile(io.BytesIO(report.report_zip(d, m.signal, m.fs_hz, {"app": 1})))
    names = {n.split("/", 1)[1] for n in z.namelist()}
    assert all(n.split("/")[0] == stem for n in z.namelist())
    top = d.measures_by_weight()[0][0]
    expected = {f"{k}_{stem}.{e}" for k, e in (("diagnosis", "json"), ("settings", "json"),
                                              ("rqa_windows", "csv"), ("posterior", "png"),
                                              ("signal", "png"), ("rp", "png"))}
    assert expected | {f"curve_{top.replace('_', '')}_{stem}.png", "README.txt"} <= names
    assert (f"trend_{stem}.png" in names) == bool(d.trend)
    doc = json.loads(z.read(f"{stem}/diagnosis_{stem}.json"))
    assert doc["result"]["map_um"] == d.map_um
    settings = json.loads(z.read(f"{stem}/settings_{stem}.json"))
    assert settings["front_end"] == {"app": 1} and settings["diagnosis_inputs"]["law"]["name"] == "stepped"
    lines = z.read(f"{stem}/rqa_windows_{stem}.csv").decode().splitlines()
    assert lines[0].startswith("#") and lines[2].startswith("window,t_start_s,RR,DET")
    assert len(lines) == 3 + d.n_windows
    for n in names:
        if n.endswith(".png"):
            w, h = _png_size(z.read(f"{stem}/{n}"))
            assert 200 <= w <= 700 and 200 <= h <= 500


def test_out_of_range_is_named_none(case):
    m, d = case
    x = np.random.default_rng(0).standard_normal(25600)
    far = ba.diagnose(x, 25600.0, SPEED, LOAD, windows=4, ric_um=np.arange(2.0, 51.0, 2.0),
                      cache=None)
    assert not far.in_range and report.report_stem(far) == "6309_stepped_RICnoneum"


def test_a_failed_report_leaves_the_previous_file_alone(case, tmp_path, monkeypatch):
    m, d = case
    path = tmp_path / "r.zip"
    report.write_report(path, d, m.signal, m.fs_hz)
    assert zipfile.ZipFile(path).testzip() is None
    before = path.read_bytes()

    def broken(*a, **k):
        raise RuntimeError("disk full")
    monkeypatch.setattr(report, "report_zip", broken)
    with pytest.raises(RuntimeError):
        report.write_report(path, d, m.signal, m.fs_hz)
    assert path.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["r.zip"]
