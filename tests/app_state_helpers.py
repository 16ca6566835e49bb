"""What the tests of the app's state share: a small, fast state and a private result cache."""

import pytest

from bearing_app.study.cache import ResultCache
from bearing_app.ui.state import AppState

#: A four-clearance grid: a sweep of two laws is eight points.
GRID = (5.0, 15.0, 30.0, 42.0)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    """Each test its own result cache (a module importing this fixture gets it for all tests)."""
    from bearing_app.study import cache
    monkeypatch.setattr(cache, "_default", ResultCache(tmp_path / "cache"))


def small_state(**kw):
    """An AppState of N = 300 vectors after a short transient, over :data:`GRID`."""
    kw.setdefault("n_rp", 300)
    kw.setdefault("t_transient", 200.0)
    return AppState(grid_um=GRID, **kw)


def two_point_state(**kw):
    """An AppState that never sweeps by itself, over two clearances (the input and page tests)."""
    return AppState(auto_sweep=False, grid_um=(5.0, 15.0), n_rp=300, t_transient=200.0, **kw)


@pytest.fixture
def app():
    """A BearingApp of :func:`two_point_state` with every advanced section built."""
    from bearing_app.ui.app import BearingApp

    a = BearingApp(two_point_state(), sync_url=False)
    for card in a.controls.advanced_cards:
        card.collapsed = False
    return a
