"""The figures' one gate to matplotlib, an optional dependency (the ``notebooks`` and ``test``
extras).

Every figure module imports this module first: without matplotlib, importing any of them fails
here with an ImportError that says what to install, not with a bare ModuleNotFoundError from
deep inside a drawing function. The check only looks for the package; matplotlib itself is
imported when a figure is drawn (:func:`pyplot`), not when a figure module is imported.
"""

from __future__ import annotations

import importlib.util

__all__ = ["INSTALL_HINT", "pyplot"]

INSTALL_HINT = "pip install 'bearing-app[notebooks]'"


def _missing(cause: str = "is not installed") -> ImportError:
    return ImportError(f"bearing_app.figures draws with matplotlib, which {cause}; install the "
                       f"optional dependency with: {INSTALL_HINT}", name="matplotlib")


if importlib.util.find_spec("matplotlib") is None:
    raise _missing()


def pyplot():
    """``matplotlib.pyplot``, imported on first use."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise _missing(f"failed to import ({exc})") from exc
    return plt
