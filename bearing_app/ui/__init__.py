"""The Panel/HoloViews user interface — the only part of bearing_app that imports them.

``BearingApp`` is a ``pn.viewable.Viewer``: serve it with ``bearing-app serve`` (``panel serve``
underneath) or display it in Jupyter. ``AppState`` is its state (param only), usable alone.
"""


def __getattr__(name):
    if name == "BearingApp":
        from .app import BearingApp
        return BearingApp
    if name == "AppState":
        from .state import AppState
        return AppState
    raise AttributeError(name)


__all__ = ["BearingApp", "AppState"]
