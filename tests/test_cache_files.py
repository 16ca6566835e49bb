"""The cache's files and keys: the in-memory .npz is what np.savez writes, member for member,
and the key made once (entry_key) is the SHA-256 of the canonical JSON it always was."""

import hashlib
import io
import json
import math
import shutil
import zipfile

import numpy as np
import pytest

from bearing_app.study import cache as cache_mod
from bearing_app.study._npz import npz_bytes
from bearing_app.study.cache import ResultCache, entry_key, make_key


def _savez(arrays) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def _members(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        assert z.testzip() is None                      # every member's CRC checks
        return {name: z.read(name) for name in z.namelist()}


_POINT = np.zeros((), np.dtype([("DET", "f8"), ("n", "i8"), ("success", "?"), ("z", "c16")]))
ARRAYS = {
    "__meta__": np.array('{"key":"ab","inputs":"{\\"ric\\":0.75}","meta":{"message":"15 µm"}}'),
    "__scalars__": _POINT,
    "ax": np.linspace(0.0, 1.0, 7),
    "contacts": np.arange(12, dtype=np.int64).reshape(3, 4),
    "fortran": np.asfortranarray(np.arange(12.0).reshape(3, 4)),
    "strided": np.arange(20.0)[::3],
    "big_endian": np.arange(4, dtype=">i4"),
    "empty": np.zeros((0, 3)),
    "flags": np.array([True, False, True]),
    "label": np.array(["a", "bc", "µ"]),
    "nan": np.array([math.nan, math.inf, -0.0]),
    "µ-name": np.array(1.5),
}


def test_every_member_is_byte_for_byte_what_np_savez_writes():
    want, got = _members(_savez(ARRAYS)), _members(npz_bytes(ARRAYS))
    assert list(got) == list(want) == [f"{k}.npy" for k in ARRAYS]
    for name in want:
        assert got[name] == want[name], name
    with zipfile.ZipFile(io.BytesIO(_savez(ARRAYS))) as a, \
            zipfile.ZipFile(io.BytesIO(npz_bytes(ARRAYS))) as b:
        for x, y in zip(a.infolist(), b.infolist()):    # what `unzip -l` shows matches too
            assert (x.filename, x.compress_type, x.external_attr, x.create_system,
                    x.file_size) == (y.filename, y.compress_type, y.external_attr,
                                     y.create_system, y.file_size)


def test_np_load_reads_back_exactly_what_np_savez_stored():
    with np.load(io.BytesIO(_savez(ARRAYS)), allow_pickle=False) as a, \
            np.load(io.BytesIO(npz_bytes(ARRAYS)), allow_pickle=False) as b:
        assert a.files == b.files == list(ARRAYS)
        for name in a.files:
            x, y = a[name], b[name]
            assert x.dtype == y.dtype and x.shape == y.shape, name
            assert x.tobytes() == y.tobytes(), name          # NaN, -0.0 and padding included
            assert x.flags.f_contiguous == y.flags.f_contiguous, name


def test_a_reused_header_serves_another_array_of_the_same_dtype_and_shape():
    first = {"__scalars__": _POINT, "x": np.arange(5.0)}
    packed = _POINT.copy()
    packed["DET"], packed["n"] = 0.25, -3
    second = {"__scalars__": packed, "x": np.arange(5.0) * math.pi}
    npz_bytes(first)
    assert _members(npz_bytes(second)) == _members(_savez(second))


def test_object_arrays_are_refused_rather_than_pickled():
    with pytest.raises(ValueError):
        npz_bytes({"o": np.array([{"a": 1}], dtype=object)})


@pytest.mark.parametrize("inputs", [
    {"params": {"ric": 0.75, "c": 0.01}, "sim": {"dt": 0.01, "n_samples": 1500}},
    {"x": math.nan, "y": math.inf, "z": -math.inf, "w": -0.0, "big": 2**70, "f": 1e-300},
    {"b": True, "n": None, "s": "15 µm \"quoted\"", "l": [1, 2.5, [3]], "nested": {"b": 1, "a": 2}},
    {},
])
def test_the_key_made_once_is_the_sha256_of_the_canonical_json(inputs):
    payload = json.dumps({"kind": "point", "version": cache_mod.__version__, "inputs": inputs},
                         sort_keys=True, separators=(",", ":"), allow_nan=True)
    key = entry_key("point", inputs)
    assert key.digest == make_key("point", inputs) == hashlib.sha256(payload.encode()).hexdigest()
    assert key.inputs_json == json.dumps(inputs, sort_keys=True, separators=(",", ":"))
    assert key.kind == "point"
    assert entry_key("p\u00f6int", inputs).digest == hashlib.sha256(
        payload.replace('"kind":"point"', '"kind":"p\\u00f6int"').encode()).hexdigest()


def test_keyed_calls_are_the_plain_ones(tmp_path):
    c = ResultCache(tmp_path)
    inputs = {"i": 1}
    c.put_keyed(entry_key("point", inputs), {"a": np.arange(3.0)}, {"message": "ok"})
    hit = ResultCache(tmp_path).get("point", inputs)
    np.testing.assert_array_equal(hit["a"], np.arange(3.0))
    assert hit.meta == {"message": "ok"}
    c.put("point", {"i": 2}, {"a": np.ones(2)})
    assert ResultCache(tmp_path).get_keyed(entry_key("point", {"i": 2})) is not None


def test_a_directory_removed_while_the_cache_lives_is_made_again(tmp_path):
    c = ResultCache(tmp_path / "cache", memory_bytes=1)
    c.put("point", {"i": 0}, {"a": np.ones(2)})
    shutil.rmtree(tmp_path / "cache")                   # by hand, or by another process
    c.put("point", {"i": 0}, {"a": np.full(2, 7.0)})
    c.put("point", {"i": 1}, {"a": np.zeros(2)})
    fresh = ResultCache(tmp_path / "cache")
    assert fresh.get("point", {"i": 0})["a"][0] == 7.0
    assert fresh.get("point", {"i": 1}) is not None and c.stats["writes"] == 3


def test_counted_disk_use_is_what_the_files_take(tmp_path):
    c = ResultCache(tmp_path)
    for i in range(6):
        c.put("point", {"i": i}, {"a": np.arange(10.0 * i), "n": np.array(i)})
    assert c._disk_used == c.disk_usage()[1] == sum(f.stat().st_size
                                                    for f in tmp_path.rglob("*.npz"))


def test_an_object_array_is_kept_in_memory_and_never_written(tmp_path):
    c = ResultCache(tmp_path)
    c.put("point", {"i": 0}, {"o": np.array([None], dtype=object)})
    assert c.get("point", {"i": 0}) is not None
    assert c.stats["writes"] == 0 and list(tmp_path.rglob("*.npz")) == []
