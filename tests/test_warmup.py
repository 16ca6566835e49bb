"""What makes the server start fast (bearing_app/warmup.py): bytecode, and numba loaded without
its BLAS probe in the server process."""

import importlib.util
import json
import pkgutil
import subprocess
import sys
from pathlib import Path

import bearing_app
from bearing_app.warmup import compile_bytecode

PKG = Path(bearing_app.__file__).parent

# Every module of the package (so every kernel is compiled), then one point of the app.
_POINT = """
import importlib, json, pkgutil, sys
import bearing_app
from bearing_app.warmup import without_numba_blas_probe
names = sorted(m.name for m in pkgutil.walk_packages(bearing_app.__path__, "bearing_app.")
               if not m.name.startswith(("bearing_app.ui", "bearing_app.__main__")))
with without_numba_blas_probe():
    for name in names:
        importlib.import_module(name)
    from bearing_app.study.point import analyse_point
    from bearing_app.dynamics.params import ModelParams
    res = analyse_point(ModelParams(), cache=None)
import numba.np.arraymath
print(json.dumps({"measures": {k: float(v) for k, v in res.measures.items()},
                  "blas": numba.np.arraymath._HAVE_BLAS,
                  "scipy_linalg_loaded": "scipy.linalg" in sys.modules,
                  "modules": len(names)}))
import scipy.linalg  # the marker is gone: SciPy imports as usual afterwards
"""


def test_compile_bytecode_leaves_every_module_with_a_current_pyc():
    assert compile_bytecode()
    for py in PKG.rglob("*.py"):
        pyc = Path(importlib.util.cache_from_source(str(py)))
        assert pyc.exists() and pyc.stat().st_mtime >= py.stat().st_mtime, py


def test_every_kernel_compiles_from_scratch_without_numba_blas_and_agrees(tmp_path):
    """The server loads numba without its BLAS probe: every kernel must compile that way
    (an empty NUMBA_CACHE_DIR forces a fresh compile of each) and give the same point."""
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "numba"), "PATH": "/usr/bin:/bin",
           "BEARING_APP_CACHE_DIR": str(tmp_path / "results")}
    out = subprocess.run([sys.executable, "-c", _POINT], capture_output=True, text=True,
                         env=env, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["blas"] is False and got["scipy_linalg_loaded"] is False
    assert got["modules"] >= len(list(pkgutil.iter_modules(bearing_app.__path__))) - 2
    assert any((tmp_path / "numba").rglob("*.nbi"))        # compiled here, not loaded

    from bearing_app.study.point import analyse_point
    from bearing_app.dynamics.params import ModelParams
    here = analyse_point(ModelParams(), cache=None).measures   # this process: with BLAS
    for k, v in here.items():
        w = got["measures"][k]
        assert w == float(v) or (w != w and float(v) != float(v)), k


def test_server_setup_initialises_numba_inside_the_block():
    """``ui/_setup.py`` (the ``panel serve --setup`` script) must let numba initialise while
    the probe is skipped, or the 0.3–0.4 s saving silently disappears."""
    code = ("import runpy, sys, panel\n"
            f"runpy.run_path({str(PKG / 'ui' / '_setup.py')!r})\n"
            "import numba.np.arraymath as am\n"
            "print(am._HAVE_BLAS, 'scipy.linalg' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip().splitlines()[-1] == "False False"
