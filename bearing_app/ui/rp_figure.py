"""The recurrence plot's figure: a density image shipped as a small palette PNG, built once and
updated in place (see :mod:`.figures`).

Beyond ``max_px`` vectors the overview shows blocks of f×f pairs, so single recurrence points
are not visible in it. Zoomed in (box zoom, wheel zoom, pan), :meth:`RecurrenceFigure.show_window`
draws the visible window alone, counted from the bit-set: once the window is at most
``max_px`` vectors wide, one pair per pixel (each pair drawn as k×k pixels, because the browser
smooths an image it scales up). The reset tool's full range brings the overview back. A new
point (the slider) redraws what is shown, the overview or the same window.
"""

from __future__ import annotations

import base64
import math
import struct
import zlib
from typing import Callable

import numpy as np
from bokeh.models import ColumnDataSource, HoverTool, Range1d

from ..recurrence.matrix import block_density
from ._bokeh import lean, new_figure

__all__ = ["RP_COLOR", "rp_density", "rp_png", "RecurrenceFigure"]

RP_COLOR = (31, 78, 156)
_RP_PALETTE = ["#%02x%02x%02x" % tuple(int(255 + (c - 255) * k / 255) for c in RP_COLOR)
               for k in range(256)]


def rp_density(matrix, max_px: int = 600, window=None) -> tuple[np.ndarray, int]:
    """The recurrence plot as a uint8 image (0–255) of at most ``max_px`` per side: the block
    fractions of :func:`~bearing_app.recurrence.matrix.block_density` (of the whole plot, or of
    ``window`` = (r0, r1, c0, c1)); N ≤ max_px is shipped at full resolution. Returns (image,
    block size f). Never a float N×N array."""
    dens, f = block_density(matrix, max_px, window)
    return np.round(dens * 255).astype(np.uint8), f


def rp_png(density: np.ndarray) -> bytes:
    """A density image (uint8, row 0 = j = 0) as an 8-bit palette PNG, origin bottom-left.

    A few tens of kB instead of the raw N/f × N/f bytes, decoded natively by the browser, with
    the colour map applied here (no colour mapping of 250 000 values in JavaScript per update).
    """
    img = np.ascontiguousarray(np.flipud(np.asarray(density, dtype=np.uint8)))
    h, w = img.shape
    raw = np.zeros((h, w + 1), dtype=np.uint8)   # each row: filter byte 0, then the pixels
    raw[:, 1:] = img
    palette = b"".join(bytes(int(c[i:i + 2], 16) for i in (1, 3, 5)) for c in _RP_PALETTE)

    def chunk(tag: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + tag + data
                + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 3, 0, 0, 0))
            # level 1: 1.3 ms for a 500×500 plot against 4.0 ms at 6, for 26 kB instead of 18
            + chunk(b"PLTE", palette) + chunk(b"IDAT", zlib.compress(raw.tobytes(), 1))
            + chunk(b"IEND", b""))


class RecurrenceFigure:
    """The recurrence plot as a density image (vector indices i along x, j along y, origin
    bottom-left), shipped as a small palette PNG (:func:`rp_png`).

    ``on_zoom`` is called after the user changed the visible ranges (not after the figure's own
    changes); by default it redraws at once (:meth:`show_window`), the served view debounces it.
    """

    TITLE = "Recurrence plot"
    #: Shortest visible window, in vectors (a narrower one would show a handful of pixels).
    MIN_WINDOW = 10

    def __init__(self, size: int = 450, max_px: int = 600):
        self.max_px = max_px
        self.source = ColumnDataSource({"url": [], "x": [], "y": [], "w": [], "h": []})
        self.fig = new_figure(height=size, width=size + 30, title=self.TITLE,
                              x_range=Range1d(0, 1, min_interval=self.MIN_WINDOW),
                              y_range=Range1d(0, 1, min_interval=self.MIN_WINDOW),
                              x_axis_label="i", y_axis_label="j", sizing_mode="fixed")
        self.fig.image_url(url="url", x="x", y="y", w="w", h="h", anchor="top_left",
                           source=self.source)
        self.fig.add_tools(HoverTool(tooltips=[("i, j", "$x{0}, $y{0}")]))
        self.n = 0
        self.rp = None
        self.png_bytes = 0
        #: The window drawn, (x0, x1, y0, y1) in vectors; None: the whole plot.
        self.window: tuple[int, int, int, int] | None = None
        #: Block size and pixel repeat of the image shown (f pairs per pixel, k pixels per pair).
        self.block, self.repeat = 1, 1
        self.on_zoom: Callable[[], None] = self.show_window
        #: Called after the window drawn changed (a zoom, a pan, a reset, a new size of plot).
        self.on_window: list[Callable[[], None]] = []
        self._ready: tuple | None = None      # (rp, window, view) rendered by prerender
        self._own_change = False
        for rng in (self.fig.x_range, self.fig.y_range):
            rng.on_change("start", self._range_changed)
            rng.on_change("end", self._range_changed)
        lean(self.fig)

    def update(self, rp) -> None:
        """Show a new recurrence matrix (None: nothing): the overview, or the window shown."""
        self.rp = rp
        if rp is None:
            self.source.data = {"url": [], "x": [], "y": [], "w": [], "h": []}
            return
        if rp.n != self.n:
            self.n = rp.n
            self.window = None
            self._set_ranges(rp.n)
        self._draw(self.window)

    def visible_window(self) -> tuple[int, int, int, int] | None:
        """The vectors the ranges show, rounded out to whole pairs; None if that is all of them."""
        n = self.n
        xr, yr = self.fig.x_range, self.fig.y_range
        x0, x1 = _clip(xr.start, xr.end, n)
        y0, y1 = _clip(yr.start, yr.end, n)
        return None if (x0, x1, y0, y1) == (0, n, 0, n) else (x0, x1, y0, y1)

    def show_window(self) -> None:
        """Redraw for the visible ranges (after a zoom or pan; the overview after a reset)."""
        if self.rp is None:
            return
        window = self.visible_window()
        if window != self.window:
            self._draw(window)

    # --- internals ---------------------------------------------------------------------------
    def _range_changed(self, attr, old, new) -> None:
        if not self._own_change:
            self.on_zoom()

    def _set_ranges(self, n: int) -> None:
        self._own_change = True
        try:
            for rng in (self.fig.x_range, self.fig.y_range):
                rng.update(start=0, end=n, reset_start=0, reset_end=n, bounds=(0, n))
        finally:
            self._own_change = False

    def prerender(self, rp) -> None:
        """Render ``rp`` as :meth:`update` will draw it, ahead of time: called in the thread
        that computed the point, so the page's event loop only assigns the result (the density,
        PNG and base64 are ~5–40 ms of a slider move, more on a loaded machine)."""
        window = self.window if rp is not None and rp.n == self.n else None
        self._ready = (rp, window, None if rp is None else _render(rp, window, self.max_px))

    def _draw(self, window) -> None:
        rp = self.rp
        ready = self._ready
        if ready is not None and ready[0] is rp and ready[1] == window:
            view = ready[2]
        else:
            view = _render(rp, window, self.max_px)
        self._ready = None
        self.png_bytes = view["png_bytes"]
        moved = window != self.window
        self.window, self.block, self.repeat = window, view["block"], view["repeat"]
        self.source.data = view["data"]
        if self.fig.title.text != view["title"]:
            self.fig.title.text = view["title"]
        for fn in self.on_window if moved else ():
            fn()


def _render(rp, window, max_px: int) -> dict:
    """What :class:`RecurrenceFigure` shows of ``rp`` in ``window`` (None: all of it): the
    image source's data, title, block size and pixel repeat. No model is touched."""
    n = rp.n
    if window is None:
        img, f = rp_density(rp, max_px)
        x0, y0, w, h = 0, 0, n, n
    else:
        x0, x1, y0, y1 = window
        # rows of the image go up the y axis, its columns along x (R is symmetric)
        img, f = rp_density(rp, max_px, (y0, y1, x0, x1))
        w, h = x1 - x0, y1 - y0
    k = max(1, max_px // max(img.shape)) if window is not None and f == 1 else 1
    if k > 1:
        img = np.repeat(np.repeat(img, k, axis=0), k, axis=1)
    png = rp_png(img)
    url = "data:image/png;base64," + base64.b64encode(png).decode("ascii")
    title = RecurrenceFigure.TITLE if window is None else (
        f"{RecurrenceFigure.TITLE}: i {x0}–{x1}, j {y0}–{y1}, "
        + ("every pair" if f == 1 else f"{f}×{f}-pair blocks"))
    return {"data": {"url": [url], "x": [x0], "y": [y0 + h], "w": [w], "h": [h]},
            "title": title, "block": f, "repeat": k, "png_bytes": len(png)}


def _clip(start, end, n: int) -> tuple[int, int]:
    """A range's [start, end] as whole vectors inside [0, n], at least one wide."""
    lo, hi = sorted((float(start), float(end)))
    lo = min(max(0, math.floor(lo + 1e-6)), n - 1)
    hi = max(min(n, math.ceil(hi - 1e-6)), lo + 1)
    return lo, hi
