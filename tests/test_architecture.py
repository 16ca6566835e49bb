"""Structure rules: the layers import only downwards, the core loads no plotting or UI library,
subpackage ``__init__``s load no kernel, and the kernels follow the numba rules."""

import ast
import importlib
import pkgutil
import subprocess
import sys
from pathlib import Path

import numba
import pytest

import bearing_app

PKG = Path(bearing_app.__file__).parent
SUBPACKAGES = ("dynamics", "recurrence", "study", "figures", "cli", "ui")

# subpackage -> the subpackages it must never import (directly or in a function body)
FORBIDDEN = {
    "dynamics": {"recurrence", "study", "figures", "cli", "ui"},
    "recurrence": {"dynamics", "study", "figures", "cli", "ui"},
    "study": {"figures", "cli", "ui"},
    "figures": {"cli", "ui"},
    "cli": {"ui", "figures"},
    "ui": {"cli", "figures"},
}
# third-party libraries the core (dynamics, recurrence, study, top-level modules) never imports
PLOTTING = {"panel", "holoviews", "bokeh", "matplotlib"}


def _modules():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG).with_suffix("")
        yield path, ("bearing_app", *rel.parts)


def _imports(path, dotted):
    """Absolute names of every module ``path`` imports, at any depth of its code."""
    package = dotted[:-1]   # the package a relative import starts from (also for __init__)
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                name = ".".join(base + ((node.module,) if node.module else ()))
                if node.module is None:   # from . import x: x may be a module
                    yield from (f"{name}.{a.name}" for a in node.names)
                    continue
            else:
                name = node.module
            yield name


def _layer(dotted_name):
    parts = dotted_name.split(".")
    if parts[0] != "bearing_app":
        return None
    return parts[1] if len(parts) > 1 and parts[1] in SUBPACKAGES else "core"


def test_layers_import_only_downwards():
    crossings = []
    for path, dotted in _modules():
        layer = _layer(".".join(dotted))
        for name in _imports(path, dotted):
            target = _layer(name)
            top = name.split(".")[0]
            if target in FORBIDDEN.get(layer, ()):
                crossings.append(f"{'.'.join(dotted)} imports {name}")
            if layer in ("core", "dynamics", "recurrence", "study") and top in PLOTTING:
                crossings.append(f"{'.'.join(dotted)} (core) imports {name}")
    assert not crossings, "\n".join(crossings)


def test_layer_rule_sees_a_crossing(tmp_path):
    """The checker itself: an import from dynamics into recurrence is reported."""
    bad = tmp_path / "bad.py"
    bad.write_text("def f():\n    from ..recurrence.measures import rqa\n")
    names = list(_imports(bad, ("bearing_app", "dynamics", "bad")))
    assert names == ["bearing_app.recurrence.measures"]
    assert _layer(names[0]) in FORBIDDEN["dynamics"]


def test_core_imports_no_plotting_or_ui_library_at_run_time():
    core = [".".join(d[1:]) for _, d in _modules()
            if d[1] in ("dynamics", "recurrence", "study") or len(d) == 2]
    core = [c.removesuffix(".__init__") for c in core if c not in ("__init__", "__main__")]
    code = ("import sys, importlib\n"
            f"for m in {core!r}: importlib.import_module('bearing_app.' + m)\n"
            f"print(','.join(m for m in {sorted(PLOTTING)!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"core pulled in: {out.stdout.strip()}"
    assert "dynamics.integrator" in core and "recurrence.measures" in core


@pytest.mark.parametrize("sub", SUBPACKAGES)
def test_subpackage_init_is_a_docstring_and_loads_no_kernel(sub):
    tree = ast.parse((PKG / sub / "__init__.py").read_text())
    assert ast.get_docstring(tree), f"bearing_app/{sub}/__init__.py has no docstring"
    code = (f"import sys, bearing_app.{sub}\n"
            "print('numba' in sys.modules, 'scipy' in sys.modules, 'panel' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False", "False"]


def _kernels():
    for path, dotted in _modules():
        name = ".".join(dotted).removesuffix(".__init__")
        if _layer(name) not in ("dynamics", "recurrence", "study"):
            continue
        mod = importlib.import_module(name)
        for attr, obj in vars(mod).items():
            if isinstance(obj, numba.core.registry.CPUDispatcher) and obj.__module__ == name:
                yield f"{name}.{attr}", obj


def test_kernels_cache_nogil_single_signature_no_fastmath():
    kernels = list(_kernels())
    assert len(kernels) > 20
    for qual, k in kernels:
        assert type(k._cache).__name__ == "FunctionCache", qual  # cache=True
        assert k.targetoptions.get("nogil") is True, qual
        assert not k.targetoptions.get("fastmath"), qual
        assert len(k.signatures) == 1, (qual, k.signatures)


def test_public_names_resolve_to_what_the_readme_documents():
    import types
    for name in bearing_app.__all__:
        assert hasattr(bearing_app, name), name
    for fn in ("simulate", "rqa", "sweep", "to_model", "damping_law", "characteristic_frequencies"):
        assert isinstance(getattr(bearing_app, fn), types.FunctionType), fn
    assert isinstance(bearing_app.ModelParams(), bearing_app.ModelParams)


def test_package_and_command_line_load_no_kernel():
    """``import bearing_app`` and building the CLI's parser load no numba: ``bearing-app serve``
    hands over to ``panel serve`` without first paying ~1 s for kernels it would load twice."""
    code = ("import sys, bearing_app, bearing_app.cli\n"
            "bearing_app.cli.build_parser()\n"
            "print('numba' in sys.modules, 'scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_functions_stay_functions_after_every_submodule_import():
    """No module shares a public function's name, so importing all of them leaves
    ``bearing_app.simulate`` / ``.rqa`` / ``.sweep`` the functions."""
    code = ("import types, importlib, pkgutil, bearing_app\n"
            "for m in pkgutil.walk_packages(bearing_app.__path__, 'bearing_app.'):\n"
            "    if not m.name.startswith(('bearing_app.ui', 'bearing_app.figures', "
            "'bearing_app.__main__')): importlib.import_module(m.name)\n"
            "print([isinstance(getattr(bearing_app, n), types.FunctionType) "
            "for n in ('simulate', 'rqa', 'sweep')])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[True, True, True]"
    top = {m.name for m in pkgutil.iter_modules(bearing_app.__path__)}
    assert not top & set(bearing_app.__all__)


def _declared():
    import tomllib
    project = tomllib.loads((PKG.parent / "pyproject.toml").read_text())["project"]
    def names(reqs):
        import re
        return {re.split(r"[<>=!~\[ ;]", r, maxsplit=1)[0].lower() for r in reqs}
    return names(project["dependencies"]), {k: names(v) for k, v in
                                            project["optional-dependencies"].items()}


def test_dependencies_are_what_the_package_imports():
    """Every third-party module the package imports is declared (matplotlib, for figures/, as the
    ``notebooks`` extra; distributed as the ``cluster`` extra), and every declared run-time
    dependency is imported somewhere."""
    std = set(sys.stdlib_module_names)
    used, used_by_figures = set(), set()
    for path, dotted in _modules():
        for name in _imports(path, dotted):
            top = name.split(".")[0]
            if top not in std and top != "bearing_app":
                (used_by_figures if dotted[1] == "figures" else used).add(top)
    core, extras = _declared()
    # the cluster extra (dask, distributed) is imported only when a cluster is asked for
    optional = used - core
    assert optional <= extras["cluster"], f"imported but not declared: {optional - extras['cluster']}"
    assert core <= used | used_by_figures, f"declared, never imported: {core - used - used_by_figures}"
    assert used_by_figures - core <= extras["notebooks"]
    assert used_by_figures - core, "figures/ imports its plotting library"


def test_version_is_written_once():
    text = (PKG.parent / "pyproject.toml").read_text()
    assert 'dynamic = ["version"]' in text and "bearing_app._version.__version__" in text
    from importlib.metadata import version
    assert version("bearing-app") == bearing_app.__version__


# The integrator's kernel is the Dormand–Prince step written out on four scalars (x, y, ẋ, ẏ),
# so that no array is allocated per step: its stages, error norm, step control and dense output
# read top to bottom in the order of scipy's RK45, which the tests compare it with. Cut into
# helpers, it would hand tuples of up to 28 scalars from one to the next.
LONG_FUNCTIONS = {"bearing_app/dynamics/integrator.py::_dopri5"}


def test_modules_and_functions_stay_short():
    long = []
    for path, _ in _modules():
        rel = path.relative_to(PKG.parent).as_posix()
        src = path.read_text()
        if src.count("\n") > 400:
            long.append(f"{rel}: {src.count(chr(10))} lines")
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > 80 and f"{rel}::{node.name}" not in LONG_FUNCTIONS:
                    long.append(f"{rel}::{node.name}: {n} lines")
    assert not long, "\n".join(long)
