"""bearing_app — radial internal clearance and ball-bearing vibration, through recurrence analysis.

The package is built in layers, each a subpackage that imports only the layers below it:

* :mod:`bearing_app.dynamics` — the 2-DOF Hertzian bearing model and its integrator;
* :mod:`bearing_app.recurrence` — recurrence plots and RQA of any 1-D signal (no bearing inside);
* :mod:`bearing_app.study` — the paper's experiment: one point, the clearance sweep, the cache;
* :mod:`bearing_app.figures` — matplotlib figures for the notebooks;
* :mod:`bearing_app.cli` and :mod:`bearing_app.ui` — the command line and the Panel app.

The public API is re-exported here and imported lazily (PEP 562): ``import bearing_app`` loads no
numba kernel, so the command line starts fast (``bearing-app serve`` hands over to ``panel serve``
without paying for the kernels twice) and using one part does not load the others' kernels.
"""

from __future__ import annotations

import importlib

from ._version import __version__

# module (under bearing_app) -> the public names it defines
_MODULES = {
    "dynamics.params": ("ModelParams", "SimConfig", "Bearing"),
    "dynamics.units": ("OperatingPoint", "to_model", "to_physical", "scales"),
    "dynamics.damping": ("damping_law", "as_law", "c_tilde", "ConstantDamping", "SteppedDamping",
                         "LinearDamping", "TableDamping"),
    "dynamics.integrator": ("simulate", "Trajectory"),
    "dynamics.poincare": ("poincare_section", "PoincareSection"),
    "dynamics.frequencies": ("characteristic_frequencies", "CharacteristicFrequencies"),
    "recurrence.embedding": ("embed",),
    "recurrence.thresholds": ("FixedThreshold", "FixedRecurrenceRate"),
    "recurrence.matrix": ("recurrence_matrix", "RecurrenceMatrix"),
    "recurrence.measures": ("rqa", "rqa_from_matrix", "RQAResult", "MEASURES", "RQASettings"),
    "recurrence.conventions": ("Convention", "CRP", "PYUNICORN"),
    "recurrence.surrogates": ("iaaft",),
    "recurrence.structures": ("line_segments", "triangle_sample"),
    "recurrence.cost": ("rqa_cost",),
    "recurrence._parallel": ("set_threads",),
    "study.sweep": ("sweep", "SweepResult"),
    "study.bifurcation": ("bifurcation", "BifurcationResult"),
    "study.regime_map": ("regime_map", "RegimeMap"),
    "study.classes": ("CLEARANCE_CLASSES", "ClearanceClass", "classes_containing"),
    "study.mystery": ("mystery_signal", "MysterySignal"),
    "study.diagnose": ("diagnose",),
    "study.diagnosis": ("Diagnosis",),
    "study.bearings": ("BEARINGS", "BearingType", "iso_clearance_classes"),
    "study.signals": ("load_signal",),
}

#: public name -> module that defines it
_EXPORTS = {name: module for module, names in _MODULES.items() for name in names}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str):
    try:
        module = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'bearing_app' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)
