"""The result of a clearance sweep: the per-point table, the per-window table, the surrogates'
table, their summary and the share of each measure that is clearance; CSV/JSON exports.

``columns`` has one row per (law, RIC) (:data:`COLUMNS`): for one window the window's values,
for K windows the median over the windows of each measure, of ε and of each statistic
(``success`` only if every window succeeded). ``windows`` has one row per (law, RIC, window)
(:data:`WINDOW_COLUMNS`); ``surrogates`` one row per (law, RIC, window, surrogate)
(:data:`SURROGATE_COLUMNS`), empty without surrogates. See :mod:`bearing_app.study.spread` for
:meth:`SweepResult.summary` and :meth:`SweepResult.explained`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from .._io import atomic_write_text, json_text, plain
from ..recurrence.measures import MEASURES
from .exports import table_csv
from .point import STAT_COLUMNS
from .spread import Explained, explained, explained_table, summary

__all__ = ["SweepResult", "COLUMNS", "WINDOW_COLUMNS", "SURROGATE_COLUMNS", "TABLES"]

COLUMNS = ("law", "ric_um", "c", "c_ns_m", *MEASURES, "eps", *STAT_COLUMNS, "success", "message")
WINDOW_COLUMNS = ("law", "ric_um", "window", "c", "c_ns_m", *MEASURES, "eps", *STAT_COLUMNS,
                  "success", "message")
SURROGATE_COLUMNS = ("law", "ric_um", "window", "surrogate", *MEASURES, "eps")
#: The tables a CSV export can hold (``to_csv(table=...)``).
TABLES = ("points", "summary", "windows", "surrogates")


def _rows(cols: Mapping[str, np.ndarray]) -> list[dict]:
    keys = list(cols)
    n = len(cols[keys[0]]) if keys else 0
    return [{k: plain(cols[k][i]) for k in keys} for i in range(n)]


@dataclass(frozen=True, eq=False)
class SweepResult:
    """The sweep's tables plus its inputs (``meta``, with ``windows`` K and ``surrogates`` S)."""

    columns: Mapping[str, np.ndarray]
    meta: Mapping
    #: per-window table; None means one window per point, equal to ``columns``
    window_columns: Mapping[str, np.ndarray] | None = None
    surrogate_columns: Mapping[str, np.ndarray] | None = None

    def __len__(self) -> int:
        return len(self.columns["ric_um"])

    @property
    def n_windows(self) -> int:
        return int(self.meta.get("windows", 1))

    @property
    def n_surrogates(self) -> int:
        return int(self.meta.get("surrogates", 0))

    @property
    def laws(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(str(x) for x in self.columns["law"]))

    @property
    def windows(self) -> Mapping[str, np.ndarray]:
        """The per-window table (:data:`WINDOW_COLUMNS`)."""
        if self.window_columns is not None:
            return self.window_columns
        cols = dict(self.columns)
        return {k: (np.zeros(len(self), dtype=np.int64) if k == "window" else cols[k])
                for k in WINDOW_COLUMNS}

    @property
    def surrogates(self) -> Mapping[str, np.ndarray]:
        """The surrogates' table (:data:`SURROGATE_COLUMNS`), no rows without surrogates."""
        if self.surrogate_columns is not None:
            return self.surrogate_columns
        return {k: np.zeros(0, dtype=float) for k in SURROGATE_COLUMNS}

    def summary(self) -> dict[str, np.ndarray]:
        """One row per (law, RIC): ``{m}_mean/_std/_q10/_q50/_q90`` over the windows, and with
        surrogates ``{m}_surr_q05/_surr_q95`` (:func:`bearing_app.study.spread.summary`)."""
        sur = self.surrogates if self.n_surrogates else None
        return summary(self.columns, self.windows, sur)

    def explained(self, measure: str, law: str) -> Explained:
        """η², F and p of ``measure`` against the clearance for ``law`` (NaN with a note for
        one window)."""
        self._check(measure, law)
        return explained(self.windows, measure, law, self.n_windows)

    def explained_table(self) -> list[Explained]:
        """All 13 measures × laws, each law's measures by η² (largest first)."""
        return list(self._explained_rows)

    @functools.cached_property
    def _explained_rows(self) -> tuple[Explained, ...]:
        # once per result: the intervals take ~0.1 s for a table, and the app shows it often
        return tuple(explained_table(self.windows, self.laws, self.n_windows))

    def _check(self, measure: str, law: str) -> None:
        if measure not in self.columns:
            raise ValueError(f"measure = {measure!r} is not one of {', '.join(COLUMNS[4:-2])}")
        if law not in self.laws:
            raise ValueError(f"law = {law!r} is not in this sweep ({', '.join(self.laws)})")

    def curve(self, law: str, measure: str) -> tuple[np.ndarray, np.ndarray]:
        """(RIC in µm, values) of one measure for one law."""
        self._check(measure, law)
        sel = self.columns["law"] == law
        return self.columns["ric_um"][sel], self.columns[measure][sel]

    def rows(self) -> list[dict]:
        return _rows(self.columns)

    def table(self, name: str = "points") -> Mapping[str, np.ndarray]:
        """One of :data:`TABLES` as columns."""
        if name not in TABLES:
            raise ValueError(f"table = {name!r} is not one of {', '.join(TABLES)}")
        return {"points": lambda: self.columns, "summary": self.summary,
                "windows": lambda: self.windows, "surrogates": lambda: self.surrogates}[name]()

    def to_pandas(self, table: str = "points"):
        import pandas as pd
        return pd.DataFrame({k: np.asarray(v) for k, v in self.table(table).items()})

    def to_json(self, path=None) -> str:
        """JSON with ``meta`` (all inputs, K and S, the package version), ``rows`` (the points),
        ``summary``, ``windows``, ``surrogates`` and ``explained`` (η² table); NaN as null."""
        text = json_text({"meta": dict(self.meta), "rows": self.rows(),
                          "summary": _rows(self.summary()), "windows": _rows(self.windows),
                          "surrogates": _rows(self.surrogates),
                          "explained": [e.to_dict() for e in self.explained_table()]})
        if path is not None:
            atomic_write_text(path, text)
        return text

    def to_csv(self, path=None, table: str = "points") -> str:
        """CSV of one table (:data:`TABLES`; the points by default), the inputs as ``# {json}``
        comment lines first (pandas: ``comment='#'``)."""
        what = "clearance sweep" if table == "points" else f"clearance sweep, {table}"
        return table_csv(what, self.meta, self.to_pandas(table), path)
