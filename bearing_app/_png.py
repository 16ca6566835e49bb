"""Small PNG charts without a plotting library: a raster canvas, lines, bands, dots and the
digits of tick labels, encoded with zlib. For files that every front end writes the same way
(the diagnosis report, :mod:`bearing_app.study.report`) where matplotlib, an optional
dependency, and Bokeh's PNG export, which needs a browser, are not to be relied on.

The charts carry numbers on their axes, not words: what each axis is goes in the file's name
and in the text that accompanies it.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

__all__ = ["Canvas", "png_bytes", "hex_rgb"]

# 3 × 5 digits (rows top to bottom, 3 bits each, high bit left)
_GLYPHS = {
    "0": (7, 5, 5, 5, 7), "1": (2, 6, 2, 2, 7), "2": (7, 1, 7, 4, 7), "3": (7, 1, 7, 1, 7),
    "4": (5, 5, 7, 1, 1), "5": (7, 4, 7, 1, 7), "6": (7, 4, 7, 5, 7), "7": (7, 1, 1, 1, 1),
    "8": (7, 5, 7, 5, 7), "9": (7, 5, 7, 1, 7), ".": (0, 0, 0, 0, 2), "-": (0, 0, 7, 0, 0),
    "e": (0, 7, 7, 4, 7), "+": (0, 2, 7, 2, 0), " ": (0, 0, 0, 0, 0),
}


def hex_rgb(color: str) -> tuple[int, int, int]:
    c = color.lstrip("#")
    return tuple(int(c[i:i + 2], 16) for i in (0, 2, 4))


def png_bytes(img: np.ndarray) -> bytes:
    """An RGB image (h × w × 3 uint8, row 0 at the top) as a PNG."""
    img = np.ascontiguousarray(img, dtype=np.uint8)
    h, w, _ = img.shape
    raw = np.zeros((h, 3 * w + 1), dtype=np.uint8)      # filter byte 0 per row
    raw[:, 1:] = img.reshape(h, 3 * w)

    def chunk(tag: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + tag + data
                + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw.tobytes(), 6)) + chunk(b"IEND", b""))


class Canvas:
    """A white chart of ``w`` × ``h`` pixels whose plot area maps ``x_range`` × ``y_range``,
    with a frame and numbered ticks at both ends of each axis."""

    LEFT, BOTTOM, TOP, RIGHT = 44, 22, 8, 10

    def __init__(self, w: int, h: int, x_range, y_range):
        self.img = np.full((h, w, 3), 255, dtype=np.uint8)
        self.w, self.h = w, h
        self.x0, self.x1 = (float(v) for v in x_range)
        self.y0, self.y1 = (float(v) for v in y_range)
        if self.x1 <= self.x0:
            self.x1 = self.x0 + 1.0
        if self.y1 <= self.y0:
            self.y1 = self.y0 + 1.0

    # --- coordinates ------------------------------------------------------------------
    def px(self, x):
        a, b = self.LEFT, self.w - self.RIGHT - 1
        return a + (np.asarray(x, dtype=float) - self.x0) / (self.x1 - self.x0) * (b - a)

    def py(self, y):
        a, b = self.h - self.BOTTOM - 1, self.TOP
        return a + (np.asarray(y, dtype=float) - self.y0) / (self.y1 - self.y0) * (b - a)

    # --- drawing ----------------------------------------------------------------------
    def _set(self, cols, rows, rgb, alpha=1.0):
        cols, rows = np.asarray(cols).astype(int), np.asarray(rows).astype(int)
        ok = (cols >= 0) & (cols < self.w) & (rows >= 0) & (rows < self.h)
        cols, rows = cols[ok], rows[ok]
        if alpha >= 1.0:
            self.img[rows, cols] = rgb
        else:
            old = self.img[rows, cols].astype(float)
            self.img[rows, cols] = np.round(old + alpha * (np.asarray(rgb) - old)).astype(np.uint8)

    def band(self, x_lo, x_hi, color, alpha=0.15):
        """A vertical band over the whole plot height."""
        c0, c1 = sorted((int(round(float(self.px(x_lo)))), int(round(float(self.px(x_hi))))))
        c0, c1 = max(c0, self.LEFT), min(c1, self.w - self.RIGHT - 1)
        r0, r1 = self.TOP, self.h - self.BOTTOM - 1
        if c1 < c0:
            return
        cc, rr = np.meshgrid(np.arange(c0, c1 + 1), np.arange(r0, r1 + 1))
        self._set(cc.ravel(), rr.ravel(), hex_rgb(color), alpha)

    def bars(self, x, y, color, width):
        """Vertical bars from the x axis (y = y0) up to ``y``, ``width`` in data units."""
        rgb = hex_rgb(color)
        base = int(round(float(self.py(self.y0))))
        for xi, yi in zip(np.asarray(x, float), np.asarray(y, float)):
            c0 = int(round(float(self.px(xi - width / 2))))
            c1 = max(c0, int(round(float(self.px(xi + width / 2)))) - 1)
            top = int(round(float(self.py(yi))))
            cc, rr = np.meshgrid(np.arange(c0, c1 + 1), np.arange(min(top, base), base + 1))
            self._set(cc.ravel(), rr.ravel(), rgb)

    def line(self, x, y, color, thick: int = 1):
        """A polyline through the points (NaN breaks it), drawn by dense sampling."""
        px, py = self.px(x), self.py(y)
        rgb = hex_rgb(color)
        for i in range(len(px) - 1):
            a, b = (px[i], py[i]), (px[i + 1], py[i + 1])
            if not np.all(np.isfinite(a + b)):
                continue
            n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) + 2
            t = np.linspace(0.0, 1.0, n)
            cx, cy = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
            for d in range(thick):
                self._set(np.round(cx), np.round(cy) + d - thick // 2, rgb)

    def vline(self, x, color):
        c = int(round(float(self.px(x))))
        self._set(np.full(self.h - self.BOTTOM - self.TOP, c),
                  np.arange(self.TOP, self.h - self.BOTTOM), hex_rgb(color))

    def dots(self, x, y, color, r: int = 2):
        rgb = hex_rgb(color)
        for cx, cy in zip(self.px(x), self.py(y)):
            if np.isfinite(cx) and np.isfinite(cy):
                cc, rr = np.meshgrid(np.arange(-r, r + 1), np.arange(-r, r + 1))
                m = cc ** 2 + rr ** 2 <= r * r
                self._set(np.round(cx) + cc[m], np.round(cy) + rr[m], rgb)

    def image(self, rgb: np.ndarray):
        """An RGB image (rows top to bottom) stretched over the plot area."""
        r0, r1 = self.TOP, self.h - self.BOTTOM
        c0, c1 = self.LEFT, self.w - self.RIGHT
        rows = np.linspace(0, rgb.shape[0] - 1, r1 - r0).round().astype(int)
        cols = np.linspace(0, rgb.shape[1] - 1, c1 - c0).round().astype(int)
        self.img[r0:r1, c0:c1] = rgb[rows][:, cols]

    def text(self, s: str, col: int, row: int, color="#333333", scale: int = 2):
        rgb = hex_rgb(color)
        for k, ch in enumerate(s):
            for r, bits in enumerate(_GLYPHS.get(ch, _GLYPHS[" "])):
                for c in range(3):
                    if bits >> (2 - c) & 1:
                        cc, rr = np.meshgrid(np.arange(scale), np.arange(scale))
                        self._set(col + k * 4 * scale + c * scale + cc.ravel(),
                                  row + r * scale + rr.ravel(), rgb)

    def frame(self):
        """The plot area's frame and the numbers at the ends of both axes."""
        grey = "#444444"
        self.line([self.x0, self.x1, self.x1, self.x0, self.x0],
                  [self.y0, self.y0, self.y1, self.y1, self.y0], grey)
        bottom = self.h - self.BOTTOM + 5
        for x in (self.x0, self.x1):
            s = _num(x)
            c = int(round(float(self.px(x)))) - (0 if x == self.x0 else len(s) * 8 - 2)
            self.text(s, c, bottom)
        for y in (self.y0, self.y1):
            s = _num(y)
            self.text(s, max(0, self.LEFT - 4 - len(s) * 8), int(round(float(self.py(y)))) - 5)

    def png(self) -> bytes:
        self.frame()
        return png_bytes(self.img)


def _num(v: float) -> str:
    s = f"{v:.3g}"
    return s.replace("e+0", "e").replace("e-0", "e-")
