"""The result cache: round trip, misses on any change, corruption and foreign files survived."""

import threading

import numpy as np
import pytest

from bearing_app.study import cache as cache_mod
from bearing_app.study.cache import ResultCache, make_key


def _inputs(**kw):
    d = {"params": {"ric": 0.75, "c": 0.01}, "sim": {"dt": 0.01, "n": 1500}, "rqa": {"m": 5}}
    d.update(kw)
    return d


def test_round_trip_memory_and_disk(tmp_path):
    c = ResultCache(tmp_path)
    arrays = {"ax": np.linspace(0, 1, 7), "n": np.array(3)}
    c.put("point", _inputs(), arrays, {"note": "x"})
    hit = c.get("point", _inputs())
    np.testing.assert_array_equal(hit["ax"], arrays["ax"])
    assert c.stats["memory_hits"] == 1
    fresh = ResultCache(tmp_path)           # a new process: only the disk layer
    hit2 = fresh.get("point", _inputs())
    np.testing.assert_array_equal(hit2["ax"], arrays["ax"])
    assert int(hit2["n"]) == 3 and hit2.meta == {"note": "x"}
    assert fresh.stats["disk_hits"] == 1


def test_scalars_of_every_dtype_come_back_exactly_from_one_zip_member(tmp_path):
    arrays = {"DET": np.array(np.nan), "L": np.array(0.1 + 0.2), "n": np.array(2**62),
              "success": np.array(True), "label": np.array("15 µm"), "z": np.array(1 - 2j),
              "ax": np.linspace(0, 1, 7), "empty": np.zeros((0, 3))}
    ResultCache(tmp_path).put("point", _inputs(), arrays)
    hit = ResultCache(tmp_path).get("point", _inputs())   # read from disk
    assert set(hit.arrays) == set(arrays)
    for name, want in arrays.items():
        got = hit[name]
        assert got.dtype == want.dtype and got.shape == want.shape, name
        np.testing.assert_array_equal(got, want)
    (path,) = (tmp_path / "v1" / "point").rglob("*.npz")
    with np.load(path, allow_pickle=False) as z:             # plain NumPy reads it as it is
        assert sorted(z.files) == ["__meta__", "__scalars__", "ax", "empty"]
        assert z["__scalars__"].dtype.names == ("DET", "L", "n", "success", "label", "z")


def test_cached_arrays_are_read_only(tmp_path):
    c = ResultCache(tmp_path)
    src = np.arange(5.0)
    e = c.put("point", _inputs(), {"a": src})
    src[0] = 99.0                            # the caller's array is not the cached one
    for got in (e["a"], c.get("point", _inputs())["a"], ResultCache(tmp_path).get("point", _inputs())["a"]):
        assert not got.flags.writeable and got[0] == 0.0
        with pytest.raises(ValueError):
            got[0] = 1.0


@pytest.mark.parametrize("change", [
    {"params": {"ric": 0.75000000001, "c": 0.01}},
    {"params": {"ric": 0.75, "c": 0.02}},
    {"sim": {"dt": 0.01, "n": 1501}},
    {"rqa": {"m": 6}},
    {"extra": 1},
])
def test_any_change_of_input_misses(tmp_path, change):
    c = ResultCache(tmp_path)
    c.put("point", _inputs(), {"a": np.ones(2)})
    assert c.get("point", _inputs(**change)) is None
    assert c.get("sweep", _inputs()) is None          # the kind is part of the key


def test_version_is_part_of_the_key(monkeypatch):
    k1 = make_key("point", _inputs())
    monkeypatch.setattr(cache_mod, "__version__", "999.0")
    assert make_key("point", _inputs()) != k1


def test_corrupt_file_is_ignored_and_recomputed(tmp_path):
    c = ResultCache(tmp_path)
    c.put("point", _inputs(), {"a": np.arange(100.0)})
    (path,) = list(tmp_path.rglob("*.npz"))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])          # truncated, as by a crash mid-copy
    fresh = ResultCache(tmp_path)
    assert fresh.get("point", _inputs()) is None
    assert fresh.stats["corrupt"] == 1 and not path.exists()
    e = fresh.get_or_compute("point", _inputs(), lambda: ({"a": np.arange(100.0)}, {}))
    np.testing.assert_array_equal(e["a"], np.arange(100.0))
    assert path.exists()


def test_garbage_and_foreign_files_are_ignored(tmp_path):
    c = ResultCache(tmp_path)
    c.put("point", _inputs(), {"a": np.zeros(3)})
    c.put("point", _inputs(rqa={"m": 3}), {"a": np.ones(3)})
    p_mine = c._path("point", make_key("point", _inputs()))
    p_other = c._path("point", make_key("point", _inputs(rqa={"m": 3})))
    p_mine.write_bytes(p_other.read_bytes())          # a valid npz, but another key's entry
    fresh = ResultCache(tmp_path)
    assert fresh.get("point", _inputs()) is None
    p_other.write_bytes(b"not a zip file at all")
    assert fresh.get("point", _inputs(rqa={"m": 3})) is None
    assert fresh.stats["corrupt"] == 2


def test_writes_leave_no_temporary_files(tmp_path):
    c = ResultCache(tmp_path)
    for i in range(5):
        c.put("point", _inputs(i=i), {"a": np.full(10, i)})
    assert list(tmp_path.rglob("*.tmp")) == []
    assert c.disk_usage()[0] == 5
    assert c.clear() == 5 and c.disk_usage() == (0, 0)
    assert c.get("point", _inputs(i=1)) is None


def test_memory_only_mode_and_lru_budget():
    c = ResultCache(None, memory_bytes=8 * 100 * 3)
    for i in range(5):
        c.put("point", _inputs(i=i), {"a": np.zeros(100)})
    assert c.get("point", _inputs(i=0)) is None       # evicted (oldest)
    assert c.get("point", _inputs(i=4)) is not None
    assert c.disk_usage() == (0, 0)


def test_environment_variable_sets_or_disables_the_directory(monkeypatch, tmp_path):
    monkeypatch.setenv(cache_mod.ENV_VAR, str(tmp_path / "here"))
    assert cache_mod.cache_dir() == tmp_path / "here"
    monkeypatch.setenv(cache_mod.ENV_VAR, "off")
    assert cache_mod.cache_dir() is None


def test_unwritable_directory_degrades_to_memory(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    c = ResultCache(blocker)                          # a file where a directory should be
    c.put("point", _inputs(), {"a": np.ones(2)})
    assert c.get("point", _inputs()) is not None and c.stats["writes"] == 0


def test_threads_share_one_cache(tmp_path):
    c = ResultCache(tmp_path)
    errors = []

    def work(i):
        try:
            for j in range(20):
                e = c.get_or_compute("point", _inputs(j=j), lambda: ({"a": np.full(50, j)}, {}))
                assert e["a"][0] == j
        except Exception as exc:  # noqa: BLE001 - collected and asserted below
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == [] and c.disk_usage()[0] == 20


def test_disk_layer_stays_within_its_budget_and_keeps_recently_used_entries(tmp_path):
    import time as _time

    from bearing_app.study.cache import ResultCache
    arrays = {"x": np.arange(2000, dtype=np.float64)}          # ~16 kB per file
    ResultCache(tmp_path / "probe", memory_bytes=1).put("t", {"i": 0}, arrays)
    one = ResultCache(tmp_path / "probe").disk_usage()[1]
    budget = 10 * one
    c = ResultCache(tmp_path, memory_bytes=1, disk_bytes=budget)
    for i in range(6):
        c.put("t", {"i": i}, arrays)
        _time.sleep(0.01)                                        # distinct mtimes
    assert c.stats["evicted"] == 0
    assert c.get("t", {"i": 0}) is not None                      # a read marks it as used
    def on_disk(i):
        return c._path("t", make_key("t", {"i": i})).exists()

    first_prune_checked = False
    for i in range(6, 30):
        c.put("t", {"i": i}, arrays)
        _time.sleep(0.01)
        assert c.disk_usage()[1] <= budget                       # pruned at once when over
        if c.stats["evicted"] and not first_prune_checked:      # the read kept 0, 1 went
            assert on_disk(0) and not on_disk(1)
            first_prune_checked = True
    assert first_prune_checked
    assert c.stats["evicted"] >= 30 - 10
    fresh = ResultCache(tmp_path, memory_bytes=1, disk_bytes=budget)
    assert fresh.get("t", {"i": 29}) is not None                 # the newest survive
    assert fresh.get("t", {"i": 1}) is None                      # the least recently used went
    assert fresh.disk_usage()[0] <= 10


def test_disk_budget_from_the_environment(monkeypatch):
    from bearing_app.study.cache import DEFAULT_DISK_BYTES, MAX_ENV_VAR, disk_budget
    monkeypatch.delenv(MAX_ENV_VAR, raising=False)
    assert disk_budget() == DEFAULT_DISK_BYTES == 2**30
    monkeypatch.setenv(MAX_ENV_VAR, "64")
    assert disk_budget() == 64 * 2**20
    for bad in ("-1", "0", "lots", "nan"):
        monkeypatch.setenv(MAX_ENV_VAR, bad)
        with pytest.raises(ValueError, match=r"BEARING_APP_CACHE_MAX_MB = .* must be a number "
                                             r"of MiB in \(0, inf\)"):
            disk_budget()


def test_an_entry_that_lost_an_array_is_dropped_and_recomputed(tmp_path):
    """A file with its own, valid key record but without one of its arrays (a point without
    DET): treated as corrupt, not handed to a reader that would fail on every later run."""
    c = ResultCache(tmp_path)
    c.put("point", _inputs(), {"DET": np.float64(0.5), "RR": np.float64(0.05),
                               "x": np.arange(4.0)})
    path = c._path("point", make_key("point", _inputs()))
    with np.load(path) as z:
        meta = z["__meta__"]                              # the entry's own record, kept
    np.savez(path, __meta__=meta, **cache_mod._pack_scalars(
        {"RR": np.float64(0.05), "x": np.arange(4.0)}))
    fresh = ResultCache(tmp_path)
    assert fresh.get("point", _inputs()) is None
    assert fresh.stats["corrupt"] == 1 and not path.exists()
    e = fresh.get_or_compute("point", _inputs(), lambda: (
        {"DET": np.float64(0.5), "RR": np.float64(0.05), "x": np.arange(4.0)}, {}))
    assert float(e["DET"]) == 0.5 and ResultCache(tmp_path).get("point", _inputs()) is not None


def test_a_point_without_det_on_disk_is_recomputed_by_the_next_run(tmp_path):
    from bearing_app.dynamics.params import Bearing, ModelParams, SimConfig
    from bearing_app.recurrence.measures import RQASettings
    from bearing_app.study.point import analyse_point, point_inputs

    p, sim, rqa = ModelParams(), SimConfig(n_samples=300), RQASettings()
    first = analyse_point(p, sim, rqa, cache=ResultCache(tmp_path))
    path = ResultCache(tmp_path)._path("point", make_key("point", point_inputs(
        p, sim, rqa, Bearing())))
    with np.load(path) as z:
        meta, packed = z["__meta__"], cache_mod._unpack_scalars(z["__scalars__"])
    del packed["DET"]
    np.savez(path, __meta__=meta, **cache_mod._pack_scalars(packed))
    again = analyse_point(p, sim, rqa, cache=ResultCache(tmp_path))
    assert again.measures == first.measures                # recomputed, not a KeyError


def test_a_big_file_named_like_an_entry_does_not_evict_the_real_ones(tmp_path):
    c = ResultCache(tmp_path, memory_bytes=1, disk_bytes=2**20)
    for i in range(3):
        c.put("t", {"i": i}, {"x": np.arange(100.0)})
    junk = c._path("t", "ab" + "0" * 62)
    junk.parent.mkdir(parents=True, exist_ok=True)
    with open(junk, "wb") as f:
        f.truncate(2**22)                                  # 4 MiB of nothing, sparse
    fresh = ResultCache(tmp_path, memory_bytes=1, disk_bytes=2**20)
    fresh.put("t", {"i": 3}, {"x": np.arange(100.0)})
    assert not junk.exists()
    assert all(fresh.get("t", {"i": i}) is not None for i in range(4))
    assert fresh.stats["evicted"] == 0 and fresh.stats["corrupt"] == 1
