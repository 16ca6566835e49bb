"""docs/rqa.md §4: Marwan's stand-alone rp/rqa test case, reproduced to 1e-7 (all nine values)."""

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.recurrence.measures import rqa

# x = sin(linspace(0, 2π·10, 1000)), m = 2, τ = 25 (N = 975), Euclidean, fixed ε = 0.1,
# no normalisation, Theiler w = 1, lmin = vmin = 2 ("crp").
PUBLISHED = {
    "RR": 0.030091086, "DET": 1.0, "L": 492.68966, "Lmax": 974, "LAM": 0.93120101,
    "TT": 3.1086449, "Vmax": 4, "Clust": 0.72373327, "Trans": 0.69912882,
}


@pytest.fixture(scope="module")
def result():
    x = np.sin(np.linspace(0.0, 2 * np.pi * 10, 1000))
    return rqa(x, m=2, tau=25, threshold=ba.FixedThreshold(0.1), metric="euclidean",
                  theiler=1, lmin=2, vmin=2, convention="crp", normalize=False)


def test_setup(result):
    assert result.recurrence.n == 975
    assert result.eps == 0.1


@pytest.mark.parametrize("key", list(PUBLISHED))
def test_published_value(result, key):
    want = PUBLISHED[key]
    # the published values carry 8 significant digits: agreement to 1e-7 relative
    assert result[key] == pytest.approx(want, rel=1e-7, abs=0.0), key


def test_integral_values_exact(result):
    assert result["Lmax"] == 974.0 and result["Vmax"] == 4.0 and result["DET"] == 1.0
