"""The paper's figures (bearing_app.figures) draw from package results; the statistics of the
claims (bearing_app.study.claims) are right; without matplotlib the figures say what to install."""

import math
import pkgutil
import subprocess
import sys

import numpy as np
import pytest

import bearing_app as ba
import bearing_app.figures
from bearing_app.dynamics.params import ModelParams, SimConfig
from bearing_app.recurrence.measures import RQASettings
from bearing_app.study import claims
from bearing_app.study.sweep import SweepResult, sweep

RQA = RQASettings(m=3, tau=2)
SIM = SimConfig(dt=0.2, n_samples=204, t_transient=50.0)


def _fake_sweep(values: dict, grid=np.arange(1.0, 51.0)) -> SweepResult:
    """A SweepResult with given curves {(law, measure): array}, for the statistics."""
    laws = sorted({law for law, _ in values})
    cols = {"law": np.repeat(laws, len(grid)), "ric_um": np.tile(grid, len(laws))}
    measures = sorted({m for _, m in values})
    for m in measures:
        cols[m] = np.concatenate([values[(law, m)] for law in laws])
    return SweepResult(cols, {})


@pytest.fixture(scope="module")
def small_sweep():
    return sweep([5.0, 15.0, 25.0, 42.0], ["constant", "stepped"], base=ModelParams(),
                 sim=SIM, rqa=RQA, cache=None, workers=1)


def test_pure_zones_match_table_ii():
    assert claims.pure_zones() == {"C2": (1.0, 5.0), "CN": (12.0, 17.0), "C3": (24.0, 29.0),
                               "C4": (37.0, 51.0)}


def test_replicate_agreement_signal_and_noise():
    grid = np.arange(1.0, 51.0)
    rng = np.random.default_rng(1)
    signal = np.sin(grid / 8.0)
    a = _fake_sweep({("constant", "DET"): signal + 0.01 * rng.standard_normal(50),
                     ("constant", "L"): rng.standard_normal(50)})
    b = _fake_sweep({("constant", "DET"): signal + 0.01 * rng.standard_normal(50),
                     ("constant", "L"): rng.standard_normal(50)})
    df = claims.replicate_agreement(a, b, measures=("DET", "L")).set_index("measure")
    assert df.loc["DET", "reproducibility"] > 0.99
    assert df.loc["L", "reproducibility"] < 0.5          # pure noise: ≈ 0 on average
    assert df.loc["DET", "noise"] == pytest.approx(0.01, rel=0.4)
    # identical runs: perfectly reproducible
    same = claims.replicate_agreement(a, a, measures=("DET",))
    assert same["reproducibility"].iloc[0] == 1.0 and same["noise"].iloc[0] == 0.0


def test_level_changes_need_both_runs():
    grid = np.arange(1.0, 51.0)
    step = np.where(grid < 20, 0.0, 1.0) + 0.01 * np.cos(grid)
    a = _fake_sweep({("stepped", "LAM"): step})
    flipped = _fake_sweep({("stepped", "LAM"): -step})
    lc = claims.level_changes(a, a, measures=("LAM",)).set_index("step")
    assert lc.loc["CN→C3", "robust"] and not lc.loc["C2→CN", "robust"]
    assert lc.loc["CN→C3", "CN_a"] == pytest.approx(0.0, abs=0.02)
    assert not claims.level_changes(a, flipped, measures=("LAM",))["robust"].any()
    assert claims.level_changes(a, None, measures=("LAM",))["robust"].sum() == 1


def test_roughness_stops_at_44um():
    grid = np.arange(1.0, 51.0)
    y = np.where(grid > 44, (-1.0) ** grid * 10, grid * 0.1)
    a = _fake_sweep({("constant", "DET"): y})
    assert claims.roughness(a, "DET", "constant") == pytest.approx(0.1)
    assert claims.roughness(a, "DET", "constant", ric_max_um=50) == pytest.approx(0.1)  # median


@pytest.fixture(scope="module")
def mpl():
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    return mpl


def test_figures_draw_from_package_results(mpl, small_sweep, tmp_path):
    import matplotlib.pyplot as plt
    from bearing_app.figures import model, recurrence
    from bearing_app.figures import sweep as sweep_figs
    f2 = model.fig2_damping()
    trs = {f"{r:g} µm": ba.simulate(ModelParams(ric=r / 20), SIM) for r in (15.0, 42.0)}
    f3 = recurrence.fig3_time_series(trs)
    res = {k: ba.rqa(t.ax, m=3, tau=2) for k, t in trs.items()}
    f4 = recurrence.fig4_recurrence_plots(res, max_px=100)
    f5 = sweep_figs.fig_rqa_vs_clearance(small_sweep, ("DET", "LAM"), replicate=small_sweep,
                                         title="test")
    df = small_sweep.to_pandas().assign(speed_rpm=1000.0)
    df2 = small_sweep.to_pandas().assign(speed_rpm=2000.0)
    import pandas as pd
    f6 = sweep_figs.fig_map(pd.concat([df, df2]), ("DET", "contact_loss"), y="speed_rpm",
                            hlines={"limit": 1800.0}, mark=1000.0)
    import matplotlib.image as mpimg
    for k, f in enumerate((f2, f3, f4, f5, f6)):
        w_in, h_in = f.get_size_inches()
        n_axes = sum(ax.has_data() for ax in f.axes)
        p = sweep_figs.save(f, tmp_path / f"f{k}.png", dpi=40)
        img = mpimg.imread(p)[..., :3]
        # the PNG is this figure at 40 dpi (the tight box trims margins or takes in titles)
        assert 0.6 < img.shape[0] / (h_in * 40) < 1.3, (p, img.shape, h_in)
        assert 0.6 < img.shape[1] / (w_in * 40) < 1.3, (p, img.shape, w_in)
        # something was drawn: every figure has data in its axes and the PNG is not blank
        assert n_axes >= 1 and (img < 0.9).any(axis=-1).mean() > 0.02, p
        plt.close(f)
    assert len(f5.axes) == 4


def test_contrast_rows(small_sweep):
    c = claims.contrast(small_sweep, "stepped", (15.0, 42.0))
    assert list(c.index) == [15.0, 42.0]
    assert c.loc[15.0, "c"] == pytest.approx(0.07)
    assert math.isfinite(c.loc[42.0, "DET"])


# the matplotlib figure modules; figures.hv is HoloViews (a core dependency), whose Bokeh
# backend borrows matplotlib's colour maps when matplotlib is there and needs none otherwise
FIGURE_MODULES = sorted(m.name for m in pkgutil.iter_modules(bearing_app.figures.__path__,
                                                             "bearing_app.figures.")
                        if m.name != "bearing_app.figures.hv")


def test_figure_modules_are_found():
    assert {"bearing_app.figures.model", "bearing_app.figures.recurrence",
            "bearing_app.figures.sweep", "bearing_app.figures._mpl"} <= set(FIGURE_MODULES)


@pytest.mark.parametrize("module", FIGURE_MODULES)
def test_import_does_not_pull_matplotlib(mpl, module):
    """matplotlib is imported when a figure is drawn, not when its module is imported."""
    code = (f"import sys, bearing_app, {module}\n"
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_holoviews_figures_need_no_matplotlib():
    code = ("import sys\n"
            "sys.modules['matplotlib'] = None\n"
            "import bearing_app.figures.hv as h\n"
            "print(type(h.class_spans()).__name__)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "Overlay"


@pytest.mark.parametrize("module", FIGURE_MODULES)
def test_without_matplotlib_the_import_names_the_extra(module):
    """matplotlib is an optional dependency: a figure module imported without it raises an
    ImportError that says which extra to install (not a bare ModuleNotFoundError)."""
    code = ("import sys\n"
            "sys.modules['matplotlib'] = None      # as if it were not installed\n"
            "import bearing_app.study.claims       # the statistics do not need it\n"
            "try:\n"
            f"    import {module}\n"
            "except ImportError as e:\n"
            "    print(type(e).__name__, '|', e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    kind, _, message = out.stdout.strip().partition(" | ")
    assert kind == "ImportError", out.stdout
    assert "pip install 'bearing-app[notebooks]'" in message
