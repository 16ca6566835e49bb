"""Figures for the notebooks and the README's assets (matplotlib, from the ``notebooks`` extra),
and HoloViews objects of every result (``hv``, a core dependency).

==============  =====================================================================
``model``       the damping laws over the clearance classes (paper Fig. 2), the Hertz
                contact and the loaded zone (notebook 01)
``recurrence``  acceleration traces (Fig. 3), recurrence plots (Fig. 4), the delay
                embedding and the threshold ε (notebook 02)
``sweep``       quantifiers against RIC per damping law (Figs. 5–8), maps over RIC ×
                speed, load or Δτ (notebooks 03–04)
``hv``          HoloViews elements of a trajectory, a recurrence plot, a sweep, a regime
                map and a bifurcation diagram, composable with ``+`` and ``*`` (notebook 06)
==============  =====================================================================

The numbers the notebooks conclude from are computed in the core, :mod:`bearing_app.study.claims`;
colours and labels, shared with the app, are in :mod:`bearing_app.study.palette`. Without
matplotlib, importing any matplotlib figure module raises an ImportError naming the extra to
install; ``hv`` needs no matplotlib.

The core never imports a plotting library; only this subpackage and :mod:`bearing_app.ui` do.
"""
