"""Structure rules: the core never imports panel/holoviews/bokeh; kernels follow the numba rules."""

import importlib
import pkgutil
import subprocess
import sys

import numba

import bearing_app

CORE = sorted(m.name for m in pkgutil.iter_modules(bearing_app.__path__)
              if m.name not in {"ui", "__main__"})


def test_core_imports_no_panel_or_holoviews():
    code = ("import sys, importlib\n"
            f"for m in {CORE!r}: importlib.import_module('bearing_app.' + m)\n"
            "bad = [m for m in ('panel', 'holoviews', 'bokeh') if m in sys.modules]\n"
            "print(','.join(bad))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"core pulled in: {out.stdout.strip()}"
    assert "simulate" in CORE and "params" in CORE


def test_kernels_cache_nogil_single_signature_no_fastmath():
    kernels = []
    for name in CORE:
        mod = importlib.import_module(f"bearing_app.{name}")
        for attr, obj in vars(mod).items():
            if isinstance(obj, numba.core.registry.CPUDispatcher) and obj.__module__ == mod.__name__:
                kernels.append((f"{name}.{attr}", obj))
    assert kernels
    for qual, k in kernels:
        assert type(k._cache).__name__ == "FunctionCache", qual  # cache=True
        assert k.targetoptions.get("nogil") is True, qual
        assert not k.targetoptions.get("fastmath"), qual
        assert len(k.signatures) == 1, (qual, k.signatures)


def test_public_names_resolve():
    for name in ("ModelParams", "SimConfig", "simulate", "Trajectory", "to_model", "to_physical",
                 "damping_law", "characteristic_frequencies"):
        assert getattr(bearing_app, name) is not None
    assert callable(bearing_app.simulate) and not isinstance(bearing_app.simulate, type(sys))


def test_package_and_command_line_load_no_kernel():
    """``import bearing_app`` and building the CLI's parser load no numba: ``bearing-app serve``
    hands over to ``panel serve`` without first paying ~1 s for kernels it would load twice."""
    code = ("import sys, bearing_app, bearing_app.cli\n"
            "bearing_app.cli.build_parser()\n"
            "print('numba' in sys.modules, 'scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_functions_named_like_their_modules_survive_submodule_imports():
    code = ("import types, bearing_app\n"
            "import bearing_app.simulate, bearing_app.rqa, bearing_app.sweep\n"
            "from bearing_app.sweep import SweepResult\n"
            "print([isinstance(getattr(bearing_app, n), types.FunctionType) "
            "for n in ('simulate', 'rqa', 'sweep')])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[True, True, True]"
