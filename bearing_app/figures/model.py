"""Figures of the model (notebook 01): the damping laws over the clearance classes (paper
Fig. 2) and the Hertz contact with the loaded zone of the balls.

Each function returns a ``matplotlib.figure.Figure``; nothing is shown or saved unless asked
(:func:`save`).
"""

from __future__ import annotations

from ._mpl import pyplot  # first: without matplotlib, fails with the install hint

from collections.abc import Sequence

import numpy as np

from ._style import class_bands, law_color, save
from ..dynamics.damping import as_law
from ..dynamics.params import Bearing
from ..dynamics.units import scales

__all__ = ["fig2_damping", "fig_hertz_contact", "class_bands", "save"]


def fig2_damping(laws: Sequence = ("constant", "stepped", "linear"), *, ric_max_um: float = 50.0,
                 bearing: Bearing | None = None, figsize=(7.0, 3.6)):
    """c̃(RIC) of each law over the clearance classes; right axis in N·s/m (c = c̃·m·ω0)."""
    plt = pyplot()
    c0 = scales(Bearing() if bearing is None else bearing).c0
    r = np.linspace(0.0, ric_max_um, 2001)
    fig, ax = plt.subplots(figsize=figsize)
    class_bands(ax)
    for law in laws:
        law = as_law(law)
        ax.plot(r, law.curve(r), color=law_color(law.name), lw=2, label=law.describe())
    ax.set_xlim(0, ric_max_um)
    ax.set_ylim(0, 0.115)
    ax.set_xlabel("radial internal clearance RIC [µm]")
    ax.set_ylabel("damping c̃ (dimensionless)")
    sec = ax.secondary_yaxis("right", functions=(lambda c: c * c0, lambda c: c / c0))
    sec.set_ylabel("damping c [N·s/m]")
    ax.legend(loc="upper right", bbox_to_anchor=(1.0, 0.88), fontsize=7, framealpha=0.9)
    ax.set_title("Damping coefficient versus RIC (paper Fig. 2)", fontsize=10)
    fig.tight_layout()
    return fig


def fig_hertz_contact(trajectory, *, sample: int = 0, bearing: Bearing | None = None,
                      delta_max_um: float = 12.0, figsize=(10.0, 4.0)):
    """Left: the Hertz law Q = K_b·δ^(3/2) in engineering units, with the rotor weight marked.
    Right: the balls of ``trajectory`` at one sample — angular position, deflection δ̃_i and
    force (docs/model.md §2), so the loaded zone and the balls out of contact are visible."""
    plt = pyplot()
    b = Bearing() if bearing is None else bearing
    fig = plt.figure(figsize=figsize)
    _hertz_law_panel(fig.add_subplot(1, 2, 1), b, delta_max_um)
    _loaded_zone_panel(fig, trajectory, int(sample), b)
    fig.tight_layout()
    return fig


def _hertz_law_panel(ax, b: Bearing, delta_max_um: float) -> None:
    """Q(δ) of one ball contact, the rotor weight as a dashed line."""
    s = scales(b)
    d_um = np.linspace(0.0, delta_max_um, 400)
    q = b.k_b * (d_um * 1e-6) ** 1.5
    ax.plot(d_um, q, color="#1f4e9c", lw=2, label="Q = K_b·δ^(3/2)")
    w = b.mass_kg * 9.81
    ax.axhline(w, color="0.4", ls="--", lw=1)
    ax.text(0.2, w, f" rotor weight {w:.0f} N", va="bottom", fontsize=8, color="0.3")
    ax.set_xlabel("contact deflection δ [µm]")
    ax.set_ylabel("ball force Q [N]")
    ax.set_title(f"Hertz contact, K_b = {b.k_b:.3g} N/m^1.5\n"
                 f"(force scale F0 = K_b·x0^1.5 = {s.f0:.0f} N at δ = x0 = {b.x0_um:g} µm)",
                 fontsize=9)
    ax.grid(alpha=0.3)


def _loaded_zone_panel(fig, trajectory, k: int, b: Bearing) -> None:
    """A polar panel of the balls at sample ``k``: force (in contact) or gap (out of contact)."""
    from ..dynamics.model import contact_deflections
    p = trajectory.params
    t, x, y = float(trajectory.t[k]), float(trajectory.x[k]), float(trajectory.y[k])
    dl = contact_deflections(p, t, x, y)
    psi = 2 * np.pi * np.arange(p.z) / p.z + p.cage_speed * t
    axp = fig.add_subplot(1, 2, 2, projection="polar")
    axp.set_theta_zero_location("S")      # x (vertical, load direction) points down
    force = b.k_b * (np.clip(dl, 0, None) * b.x0_um * 1e-6) ** 1.5
    fmax = max(float(force.max()), 1e-9)
    for i in range(p.z):
        on = dl[i] > 0
        axp.plot([psi[i], psi[i]], [0, 1], color="0.85", lw=0.8)
        axp.scatter([psi[i]], [1.0], s=60 + 240 * force[i] / fmax,
                    color="#e41a1c" if on else "white", edgecolors="k", zorder=3)
        axp.text(psi[i], 1.28, f"{force[i]:.0f} N" if on else f"gap {-dl[i] * b.x0_um:.1f} µm",
                 ha="center", va="center", fontsize=7)
    axp.set_rmax(1.45)
    axp.set_yticks([])
    axp.set_xticks(np.deg2rad([0, 90, 180, 270]))
    axp.set_xticklabels(["+x (down, load)", "+y", "−x", "−y"], fontsize=7)
    axp.set_title(f"balls at τ = {t:.1f}: RIC {p.ric * b.x0_um:g} µm, shaft at "
                  f"x = {x * b.x0_um:.1f} µm, y = {y * b.x0_um:.1f} µm\n"
                  "red: in contact (size ∝ force), white: out of contact", fontsize=8.5)
