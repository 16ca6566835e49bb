"""Shared output helpers: atomic files with the user's umask, strict JSON."""

import json
import itertools
import math
import os
import stat
import threading

import numpy as np
import pytest

from bearing_app import _io
from bearing_app._io import atomic_write_text, atomic_writer, json_text, plain


@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
def test_written_files_get_the_mode_open_would_give(tmp_path, mask):
    old = os.umask(mask)
    try:
        atomic_write_text(tmp_path / "a.txt", "x")
        with open(tmp_path / "b.txt", "w") as f:   # what a plain open() does
            f.write("x")
    finally:
        os.umask(old)
    mode = stat.S_IMODE(os.stat(tmp_path / "a.txt").st_mode)
    assert mode == 0o666 & ~mask == stat.S_IMODE(os.stat(tmp_path / "b.txt").st_mode)


def test_an_error_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_writer(target) as f:
            f.write("half")
            raise RuntimeError("disk full")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_threads_writing_one_path_leave_one_whole_file_and_no_temporary(tmp_path):
    target = tmp_path / "entry.bin"
    payloads = [bytes([k]) * 50_000 for k in range(8)]

    def write(k):
        for _ in range(20):
            with atomic_writer(target, "wb") as f:
                f.write(payloads[k])

    threads = [threading.Thread(target=write, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert target.read_bytes() in payloads
    assert sorted(p.name for p in tmp_path.iterdir()) == ["entry.bin"]


def test_a_temporary_name_already_taken_is_skipped_not_reused(tmp_path, monkeypatch):
    """A stale temporary of a crashed process with the same pid is neither overwritten nor
    removed: the writer takes the next name."""
    monkeypatch.setattr(_io, "_serial", itertools.count(7))
    stale = tmp_path / f".out.txt.{os.getpid()}-{threading.get_ident()}-7.tmp"
    stale.write_text("someone else's")
    atomic_write_text(tmp_path / "out.txt", "mine")
    assert (tmp_path / "out.txt").read_text() == "mine"
    assert stale.read_text() == "someone else's"
    assert sorted(p.name for p in tmp_path.iterdir()) == [stale.name, "out.txt"]


def test_binary_mode_and_replacement(tmp_path):
    target = tmp_path / "x.bin"
    with atomic_writer(target, "wb") as f:
        f.write(b"\x00\x01")
    assert target.read_bytes() == b"\x00\x01"


def test_json_has_null_for_nan_and_plain_numbers():
    doc = {"a": np.float64(1.5), "b": math.nan, "c": [np.int64(3), -math.inf], 4: (1, 2)}
    assert plain(doc) == {"a": 1.5, "b": None, "c": [3, None], "4": [1, 2]}
    assert json.loads(json_text(doc)) == {"a": 1.5, "b": None, "c": [3, None], "4": [1, 2]}
    assert json_text({"x": 1}, indent=None) == '{"x": 1}'
