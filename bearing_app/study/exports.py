"""The file formats of one point, shared by the command line and the app's downloads.

* :func:`trace_csv` — a simulated trace: ``# `` comment lines with every input, a header line,
  then one row per sample with each quantity dimensionless and in SI units
  (:meth:`Trajectory.table`), ``%.10g``;
* :func:`rqa_document` / :func:`rqa_json` — the 13 measures with ε, the RQA settings, the
  number of vectors and where the signal came from; strict JSON with NaN as ``null``.

* :func:`table_csv` — a long table (sweep, regime map, bifurcation diagram): ``# `` lines with
  the tool, the kind of table and every input as JSON, then the table, ``%.12g``.

The sweep's CSV and JSON are :meth:`SweepResult.to_csv` / :meth:`SweepResult.to_json`.
"""

from __future__ import annotations

import io

import numpy as np

from .._io import atomic_write_text, json_text
from .._version import __version__
from ..recurrence.measures import MEASURES

__all__ = ["trace_csv", "rqa_document", "rqa_json"]


def table_csv(title: str, meta: dict, frame, path=None) -> str:
    """``frame`` (a pandas DataFrame) as CSV after two comment lines, the title and ``meta`` as
    JSON (pandas reads it back with ``comment='#'``); written atomically to ``path`` if given."""
    buf = io.StringIO()
    buf.write(f"# bearing_app {__version__} {title}\n")
    buf.write(f"# {json_text(dict(meta), indent=None)}\n")
    frame.to_csv(buf, index=False, float_format="%.12g")
    text = buf.getvalue()
    if path is not None:
        atomic_write_text(path, text)
    return text


def trace_csv(trajectory, comments=(), bearing=None) -> str:
    """The trace as CSV text; each of ``comments`` becomes one ``# `` line above the header."""
    cols = trajectory.table(bearing)
    data = np.column_stack([np.asarray(v, dtype=float) for v in cols.values()])
    buf = io.StringIO()
    for line in comments:
        buf.write(f"# {line}\n")
    np.savetxt(buf, data, delimiter=",", header=",".join(cols), comments="", fmt="%.10g")
    return buf.getvalue()


def rqa_document(command: str, source: dict, settings, zscore: bool, n_vectors: int,
                 eps: float, measures) -> dict:
    """The RQA export as a dict (keys in the order they are written)."""
    return {"version": __version__, "command": command, "source": source,
            "settings": settings.to_dict(), "zscore": bool(zscore), "n_vectors": int(n_vectors),
            "eps": eps, "measures": {k: measures[k] for k in MEASURES}}


def rqa_json(doc: dict) -> str:
    return json_text(doc) + "\n"
