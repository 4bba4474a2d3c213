"""The orbit chart of the plots panel: the rotor's x–y orbit in µm with numbered axes.

A raster image drawn at the size it is shown (1:1 in the plots panel at 1280×720, in normal
and in presentation mode), so its text is the size it was drawn at:

* axes with tick numbers in µm, 1-2-5 steps, the view's real numbers (around x = 60 µm when
  the view is zoomed around the bearing's off-centre orbit), axis titles "x [µm]" and "y [µm]";
* the backup-bearing clearance circle (red), where it passes through the view;
* every sample of the plot window as the trail (blue) and the newest one (black);
* a square plotting area; text 14 px (normal) and 18 px (presentation mode, :meth:`OrbitScope.style`);
  the page's light or dark theme (:meth:`OrbitScope.set_dark`: the same indices, another palette).

The view is :class:`app.plots.OrbitZoom` (1-2-5 half-widths, centred near the orbit, with
hysteresis). Why a raster and not vector lines: the trail is every sample of the window (up
to 1 s at 20 kHz, 20 000 points retracing the same orbit), so its cost is the view's pixels,
not the samples. The background (grid, frame, ticks and numbers, titles, clearance circle) is
drawn once per view (Pillow, antialiased text) and cached as palette indices; a frame copies
it, sets the trail's pixels and sends a palette PNG (Pillow). viser's own ``image`` setter
encodes RGB through imageio here (no OpenCV), several times slower at this size (see
``benchmarks/bench_orbit.py``); the bytes go to the handle's ``_data`` property, which is what
that setter writes (:func:`app.viser_private.set_image_bytes`). Drawn by hand: the tick choice and the layout (no plotting library draws
into a cached, frame-cheap raster).
"""

from __future__ import annotations

import functools
import importlib.util
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from . import viser_private
from .plots import OrbitZoom, nice_step, tick_label

MINUS = "\u2212"


@dataclass(frozen=True)
class Look:
    """Size of the chart: text ``font_px``, the image ``width_px`` wide (the plots panel's
    room at 1280×720), the square plotting area at most ``max_plot_px``; trail dots and the
    newest point's square in pixels."""

    font_px: int
    width_px: int
    max_plot_px: int
    dot_px: int
    now_px: int
    circle_px: float       # width of the clearance line


#: normal mode: the plots panel (400 px) has 381 px for an image; presentation: 681 px, and
#: the chart with its label fits in the 720 px tall window
NORMAL = Look(font_px=14, width_px=376, max_plot_px=300, dot_px=1, now_px=6, circle_px=1.6)
BIG = Look(font_px=18, width_px=660, max_plot_px=430, dot_px=2, now_px=9, circle_px=2.4)

# -- the palette: one byte per pixel, the same indices in the light and the dark theme --------
N_GREY = 64                    # background (index 0) to text (63)
RED0, N_RED = N_GREY, 16       # background blended to the clearance's red
BLUE, BLACK = RED0 + N_RED, RED0 + N_RED + 1     # the trail, the newest sample ("black": the text colour)
GRID, ZERO, FRAME = 6, 24, 36  # grey indices


def palette(dark: bool) -> np.ndarray:
    """RGB of each index: on the page's white, or on its dark background (Mantine's #242424)."""
    bg, text, red, trail = (((36, 36, 36), (235, 235, 235), (255, 107, 107), (116, 192, 252)) if dark else
                            ((255, 255, 255), (25, 25, 25), (215, 45, 40), (30, 80, 200)))
    bg, text, red = np.array(bg, float), np.array(text, float), np.array(red, float)
    pal = np.zeros((256, 3), np.uint8)
    pal[:N_GREY] = np.round(bg + np.linspace(0, 1, N_GREY)[:, None] * (text - bg))
    pal[RED0:RED0 + N_RED] = np.round(bg + np.linspace(0, 1, N_RED)[:, None] * (red - bg))
    pal[BLUE], pal[BLACK] = trail, text
    return pal


PALETTES = {False: palette(False), True: palette(True)}
PALETTE = PALETTES[False]
PNG_LEVEL = 3                  # zlib level: a few kB per frame at ~1-3 ms (benchmarks/bench_orbit.py)


@functools.lru_cache(maxsize=4)
def font(px: int) -> ImageFont.FreeTypeFont:
    """DejaVu Sans (shipped with matplotlib, found without importing it) at ``px``; Pillow's
    own scalable default font if it is not there."""
    spec = importlib.util.find_spec("matplotlib")
    for root in (spec.submodule_search_locations or []) if spec else []:
        path = Path(root) / "mpl-data" / "fonts" / "ttf" / "DejaVuSans.ttf"
        if path.exists():
            return ImageFont.truetype(str(path), px)
    return ImageFont.load_default(size=px)


def tick_text(v: float, step: float) -> str:
    """A tick's number: as many decimals as the step needs (kept when zero), a real minus
    sign, never "−0" (:func:`app.plots.tick_label`, untrimmed)."""
    return tick_label(v, step, trim=False)


def tick_values(lo: float, hi: float, step: float) -> list[tuple[float, str]]:
    """The ticks of ``lo``…``hi`` at multiples of ``step``: ``(value, text)`` each."""
    ks = range(math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9) + 1)
    return [(k * step, tick_text(k * step, step)) for k in ks]


def tick_step(ranges, px_per_um: float, width_of, min_px: float, label_gap: float) -> float:
    """The smallest 1-2-5 step (µm) whose ticks are at least ``min_px`` apart and whose labels
    (``width_of(text)`` px wide) are ``label_gap`` px apart on any of ``ranges`` (``(lo, hi)`` each): one
    step for both axes of a square chart."""
    step = nice_step(max(hi - lo for lo, hi in ranges) / 10)
    while True:
        gap = step * px_per_um
        widest = max(width_of(t) for lo, hi in ranges for _, t in tick_values(lo, hi, step))
        if gap >= min_px and gap >= widest + label_gap:
            return step
        step = nice_step(step * 1.01)


class OrbitScope:
    """The orbit chart (see the module docstring). ``fit`` / ``update`` take x, y in µm;
    ``limit_um``, ``center_um``, ``full_um`` are the view's; ``handle`` the viser image;
    :meth:`style` switches between the normal and the presentation size."""

    def __init__(self, gui, limit_um: float, title: str = "Rotor orbit x–y"):
        self.title = title
        self.zoom = OrbitZoom(limit_um)              # the whole clearance view: ±1.2× clearance
        self.clearance_um = self.zoom.full_um / 1.2
        self.look = NORMAL
        self.dark = False
        self._bg_key: tuple | None = None
        self._last: tuple[np.ndarray, np.ndarray] | None = None
        self.pixels = self._background()             # the drawn image (palette indices)
        self.handle = gui.add_image(self.image, label=self._label(), format="png")
        self._label_sent = self.handle.label

    # -- the view (app.plots.OrbitZoom) ---------------------------------------------------
    @property
    def limit_um(self) -> float:
        return self.zoom.limit_um

    @property
    def center_um(self) -> tuple[float, float]:
        return self.zoom.center_um

    @property
    def full_um(self) -> float:
        return self.zoom.full_um

    def fit(self, x_um: np.ndarray, y_um: np.ndarray) -> None:
        self.zoom.fit(x_um, y_um)

    def _label(self) -> str:
        cx, cy = self.center_um
        where = "" if (cx, cy) == (0.0, 0.0) else f" around x = {cx:g}, y = {cy:g} µm"
        return (f"{self.title}: ±{self.limit_um:g} µm{where} (auto scale) · red: backup-bearing "
                f"clearance {self.clearance_um:g} µm · blue: the plot window · square: now")

    # -- layout ----------------------------------------------------------------------------
    def _layout(self) -> None:
        """Margins and the plotting area for ``self.look`` (image pixels)."""
        lk = self.look
        f = font(lk.font_px)
        self._pad = max(3, lk.font_px // 3)
        self._tick = max(4, lk.font_px // 3)
        self._line = sum(f.getmetrics())
        widest = f.getlength(MINUS + f"{self.full_um:.2f}")
        self.left = int(math.ceil(self._pad + widest + self._pad + self._tick))
        right = int(math.ceil(widest / 2 + self._pad))
        self.top = self._line + 2 * self._pad            # the y title above the plot
        self.plot_px = min(lk.max_plot_px, lk.width_px - self.left - right)
        bottom = self._tick + self._pad + self._line + self._pad + self._line + self._pad
        self.size = (self.left + self.plot_px + right, self.top + self.plot_px + bottom)   # width, height

    def px_per_um(self) -> float:
        return self.plot_px / (2 * self.limit_um)

    def to_px(self, x_um, y_um):
        """Image column and row (floats) of the point ``x_um``, ``y_um``."""
        cx, cy = self.center_um
        s = self.px_per_um()
        return (self.left + (np.asarray(x_um) - cx + self.limit_um) * s,
                self.top + (cy + self.limit_um - np.asarray(y_um)) * s)

    # -- drawing ---------------------------------------------------------------------------
    def _background(self) -> np.ndarray:
        """Grid, frame, ticks with their numbers, axis titles, clearance circle (palette
        indices), cached per view and look; ``tick_labels`` lists what was written where."""
        key = (self.limit_um, self.center_um, self.look)
        if key == self._bg_key:
            return self._bg
        self._layout()
        lk, f = self.look, font(self.look.font_px)
        w, h = self.size
        x0, y0, n = self.left, self.top, self.plot_px
        cx, cy, lim = *self.center_um, self.limit_um
        lines = Image.new("L", (w, h), 0)               # grey index per pixel
        text = Image.new("L", (w, h), 0)                # text coverage (antialiased)
        dl, dt = ImageDraw.Draw(lines), ImageDraw.Draw(text)
        xr, yr = (cx - lim, cx + lim), (cy - lim, cy + lim)
        step = tick_step((xr, yr), self.px_per_um(), f.getlength, 2.0 * self._line, lk.font_px / 2)
        xt, yt = tick_values(*xr, step), tick_values(*yr, step)
        written: list[tuple[str, float, str, tuple[float, float, float, float]]] = []   # axis, value, text, box
        for v, t in xt:
            c = int(round(self.to_px(v, cy)[0]))
            dl.line([(c, y0), (c, y0 + n)], fill=ZERO if v == 0 else GRID)
            dl.line([(c, y0 + n), (c, y0 + n + self._tick)], fill=FRAME)
            dt.text((c, y0 + n + self._tick + self._pad), t, font=f, fill=255, anchor="mt")
            written.append(("x", v, t, dt.textbbox((c, y0 + n + self._tick + self._pad), t, font=f, anchor="mt")))
        for v, t in yt:
            r = int(round(self.to_px(cx, v)[1]))
            dl.line([(x0, r), (x0 + n, r)], fill=ZERO if v == 0 else GRID)
            dl.line([(x0 - self._tick, r), (x0, r)], fill=FRAME)
            dt.text((x0 - self._tick - self._pad, r), t, font=f, fill=255, anchor="rm")
            written.append(("y", v, t, dt.textbbox((x0 - self._tick - self._pad, r), t, font=f, anchor="rm")))
        dl.rectangle([x0, y0, x0 + n, y0 + n], outline=FRAME)
        dt.text((x0 + n / 2, h - self._pad), "x [µm]", font=f, fill=255, anchor="md")
        dt.text((self._pad, self._pad), "y [µm]", font=f, fill=255, anchor="lt")
        idx = np.maximum(np.asarray(lines, np.uint8),
                         np.round(np.asarray(text, np.float32) * ((N_GREY - 1) / 255.0)).astype(np.uint8))
        # the clearance circle: antialiased, inside the plotting area only
        j, i = np.mgrid[y0:y0 + n + 1, x0:x0 + n + 1]
        s = self.px_per_um()
        d = np.abs(np.hypot(cx - lim + (i - x0) / s, cy + lim - (j - y0) / s) - self.clearance_um) * s
        a = np.clip(lk.circle_px / 2 + 0.5 - d, 0.0, 1.0)
        on = a > 0.05
        idx[y0:y0 + n + 1, x0:x0 + n + 1][on] = RED0 + np.round(a[on] * (N_RED - 1)).astype(np.uint8)
        self._bg, self._bg_key, self.tick_labels = idx, key, written
        return idx

    def style(self, big: bool) -> None:
        """The normal or the presentation size (app/presentation.py); redrawn at once."""
        look = BIG if big else NORMAL
        if look != self.look:
            self.look = look
            self._draw(*(self._last or (np.zeros(0), np.zeros(0))))

    def set_dark(self, dark: bool) -> None:
        """The page's theme (app/presentation.py): the same picture in the other palette."""
        if dark != self.dark:
            self.dark = dark
            self._send(self.pixels)

    def update(self, x_um: np.ndarray, y_um: np.ndarray) -> None:
        """The window's orbit: the view for it (:meth:`fit`), then the chart (sim thread)."""
        x_um, y_um = np.asarray(x_um, float), np.asarray(y_um, float)
        ok = np.isfinite(x_um) & np.isfinite(y_um)    # a diverged sample is not drawn, nor fitted
        if not ok.all():
            x_um, y_um = x_um[ok], y_um[ok]
        self._last = (x_um, y_um)
        self.fit(x_um, y_um)
        self._draw(x_um, y_um)

    def _draw(self, x_um: np.ndarray, y_um: np.ndarray) -> None:
        img = self._background().copy()
        if len(x_um):
            x0, y0, n = self.left, self.top, self.plot_px
            px, py = self.to_px(x_um, y_um)
            px = np.clip(px, x0, x0 + n)        # outside the view: on its edge
            py = np.clip(py, y0, y0 + n)
            # the trail: the samples joined by 1 px lines (Pillow, in C), widened to dot_px
            # by shifted copies (Pillow's wide lines cost ~10× as much)
            trail = Image.new("1", self.size, 0)
            ImageDraw.Draw(trail).line(np.column_stack((px, py)).ravel().tolist() if len(px) > 1
                                       else [px[0], py[0], px[0], py[0]], fill=1)
            mask = np.asarray(trail)
            wide = mask.copy()
            for k in range(1, self.look.dot_px):
                wide[k:, :] |= mask[:-k, :]
                wide[:, k:] |= mask[:, :-k]
                wide[k:, k:] |= mask[:-k, :-k]
            img[wide] = BLUE
            h = self.look.now_px // 2             # the newest sample: black, ringed in white
            qx, qy = int(px[-1]), int(py[-1])
            rows, cols = slice(max(qy - h - 1, y0), min(qy + h + 2, y0 + n + 1)), \
                slice(max(qx - h - 1, x0), min(qx + h + 2, x0 + n + 1))
            img[rows, cols] = 0
            img[rows, cols][1:-1, 1:-1] = BLACK
        self.pixels = img
        self._send(img)
        label = self._label()
        if label != self._label_sent:          # send only when the scale changed
            self.handle.label = label
            self._label_sent = label

    def _send(self, img: np.ndarray) -> None:
        im = Image.fromarray(img, "P")
        im.putpalette(PALETTES[self.dark].tobytes())
        buf = io.BytesIO()
        im.save(buf, "PNG", compress_level=PNG_LEVEL)
        viser_private.set_image_bytes(self.handle, buf.getvalue())

    @property
    def image(self) -> np.ndarray:
        """The drawn image (RGB, height × width × 3)."""
        return PALETTES[self.dark][self.pixels]
