"""bearing_app — radial internal clearance and ball-bearing vibration, through recurrence analysis.

The public API is re-exported here and imported lazily (PEP 562): ``import bearing_app`` loads no
numba kernel, so the command line starts fast (``bearing-app serve`` hands over to ``panel serve``
without paying for the kernels twice) and using one part does not load the others' kernels.
Three functions share their module's name (``simulate``, ``rqa``, ``sweep``). Importing a
submodule normally sets the package attribute to the module, which would shadow the function;
the package's module class keeps the function instead. In code, import such modules' contents
with ``from bearing_app.simulate import ...``. Nothing in the core imports panel or holoviews; only
:mod:`bearing_app.ui` does.
"""

from __future__ import annotations

import importlib
import sys
import types

from ._version import __version__

# public name -> module that defines it
_EXPORTS = {
    # parameters and units
    "ModelParams": "params", "SimConfig": "params", "Bearing": "params",
    "OperatingPoint": "units", "to_model": "units", "to_physical": "units", "scales": "units",
    # damping laws
    "damping_law": "damping", "as_law": "damping", "c_tilde": "damping",
    "ConstantDamping": "damping", "SteppedDamping": "damping", "LinearDamping": "damping",
    "TableDamping": "damping",
    # simulator
    "simulate": "simulate", "Trajectory": "simulate",
    "characteristic_frequencies": "frequencies", "CharacteristicFrequencies": "frequencies",
    # recurrence analysis
    "embed": "embedding",
    "FixedThreshold": "recurrence", "FixedRecurrenceRate": "recurrence",
    "recurrence_matrix": "recurrence", "RecurrenceMatrix": "recurrence",
    "rqa": "rqa", "rqa_from_matrix": "rqa", "RQAResult": "rqa", "MEASURES": "rqa",
    "Convention": "conventions", "CRP": "conventions", "PYUNICORN": "conventions",
    # sweep, classes, cache
    "sweep": "sweep", "SweepResult": "sweep", "RQASettings": "rqa",
    "CLEARANCE_CLASSES": "classes", "ClearanceClass": "classes", "classes_containing": "classes",
}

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


# Functions named like their modules (see the module docstring).
_SAME_NAME = frozenset({"simulate", "rqa", "sweep"})


class _Package(types.ModuleType):
    def __setattr__(self, name, value):
        # the import system binds every imported submodule as an attribute of its package
        if name in _SAME_NAME and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
