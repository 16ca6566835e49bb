"""The disk cache shared by server processes (``bearing-app serve --num-procs N``, or several
servers on one cache directory): two OS processes writing and reading the same entry at once,
many times, only ever read a whole entry, and nothing half-written is left."""

import json
import subprocess
import sys
import time

import numpy as np

from bearing_app.study.cache import ResultCache

#: One process: wait for the start file, then ``ROUNDS`` times store the entry (arrays and meta
#: all saying this writer's id) and read it back through a fresh cache (the disk layer only).
#: Prints the write intervals, and every read that was missing or not one writer's whole entry.
CHILD = r"""
import json, os, sys, time
import numpy as np
from bearing_app.study.cache import ResultCache
directory, wid, rounds, n = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
inputs = {"params": {"ric": 0.75}, "sim": {"n": n}}
mine = {"a": np.full(n, float(wid)), "b": np.full(n // 2, wid, dtype=np.int64)}
while not os.path.exists(os.path.join(directory, "go")):
    time.sleep(0.001)
writes, bad, seen = [], [], {}
for i in range(rounds):
    t0 = time.monotonic()
    ResultCache(directory).put("point", inputs, mine, {"writer": wid})
    writes.append((t0, time.monotonic()))
    fresh = ResultCache(directory)
    e = fresh.get("point", inputs)
    if e is None:
        bad.append((i, "missing", fresh.stats))
        continue
    w = e.meta.get("writer")
    whole = (e["a"].shape == (n,) and e["b"].shape == (n // 2,) and np.all(e["a"] == w)
             and np.all(e["b"] == w))
    if not whole or fresh.stats["corrupt"]:
        bad.append((i, "torn", fresh.stats))
    seen[w] = seen.get(w, 0) + 1
print(json.dumps({"writes": writes, "bad": bad, "seen": seen}))
"""


def test_two_processes_writing_one_entry_read_only_whole_entries(tmp_path):
    rounds, n = 150, 100_000                 # 1.2 MB an entry: each write takes a while
    procs = [subprocess.Popen([sys.executable, "-c", CHILD, str(tmp_path), str(wid),
                               str(rounds), str(n)], stdout=subprocess.PIPE, text=True)
             for wid in (1, 2)]
    time.sleep(2.0)                          # both imported and waiting
    (tmp_path / "go").touch()
    out = []
    for p in procs:
        stdout, _ = p.communicate(timeout=300)
        assert p.returncode == 0
        out.append(json.loads(stdout))
    assert [o["bad"] for o in out] == [[], []]
    # they did run at once: writes of one overlap writes of the other, and each read the
    # other's entry at times
    (w1, w2) = (o["writes"] for o in out)
    overlaps = sum(1 for a0, a1 in w1 for b0, b1 in w2 if a0 < b1 and b0 < a1)
    assert overlaps >= 10, overlaps
    assert all(set(o["seen"]) == {"1", "2"} for o in out), [o["seen"] for o in out]
    # nothing half-written left: one entry, no temporary file, and it is one writer's whole
    files = [f for f in tmp_path.rglob("*") if f.is_file() and f.name != "go"]
    assert len(files) == 1 and files[0].suffix == ".npz", files
    e = ResultCache(tmp_path).get("point", {"params": {"ric": 0.75}, "sim": {"n": n}})
    w = e.meta["writer"]
    assert w in (1, 2) and np.all(e["a"] == w) and np.all(e["b"] == w)
