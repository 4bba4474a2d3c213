"""Live uPlot charts, fed from the trace buffer by the sim thread.

A frame carries many samples (20 kHz simulation, ~30 frames/s): time plots are
decimated with min/max envelopes (every bucket keeps its extremes, so a 200 Hz ripple
never aliases into a slow wave); the spectrum uses a Hann window over a whole window
of samples; the orbit is a small raster image of every sample of the window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser
import viser.uplot

from maglev_core.simulator import Traces

BUCKETS = 300  # envelope buckets per plot: about one per pixel column of the side panel


def envelope(t: np.ndarray, ys: list[np.ndarray], buckets: int = BUCKETS) -> tuple[np.ndarray, list[np.ndarray]]:
    """Min/max decimation to at most ``2*buckets`` points per series, aligned to the newest sample."""
    n = len(t)
    if n <= 2 * buckets:
        return t, ys
    m = n // buckets
    k = buckets * m
    tt = t[n - k:].reshape(buckets, m)
    tx = np.empty(2 * buckets)
    tx[0::2] = tt[:, 0]
    tx[1::2] = tt[:, m // 2]
    out = []
    for y in ys:
        yy = y[n - k:].reshape(buckets, m)
        e = np.empty(2 * buckets)
        e[0::2] = yy.min(axis=1)
        e[1::2] = yy.max(axis=1)
        out.append(e)
    return tx, out


def amplitude_spectrum(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided amplitude spectrum (same unit as ``x``), Hann window, mean removed."""
    n = len(x)
    if n < 8:
        return np.zeros(0), np.zeros(0)
    w = np.hanning(n)
    spec = np.fft.rfft((x - x.mean()) * w)
    amp = 2.0 * np.abs(spec) / w.sum()
    return np.fft.rfftfreq(n, dt), amp


@dataclass(frozen=True)
class Series:
    key: str        # trace channel (unit in the name)
    label: str
    color: str


@dataclass(frozen=True)
class TimePlotSpec:
    title: str
    series: tuple[Series, ...]


class TimePlot:
    """One uPlot chart of several channels over the plot window."""

    def __init__(self, gui: viser.GuiApi, spec: TimePlotSpec, available: set[str], window_s: float = 0.2):
        self.spec = spec
        self.window_s = window_s
        self.series = tuple(s for s in spec.series if s.key in available)
        self.missing = tuple(s.key for s in spec.series if s.key not in available)
        empty = np.zeros(2)
        self.handle = gui.add_uplot(
            data=(np.array([-window_s, 0.0]), *[empty] * len(self.series)),
            series=(viser.uplot.Series(label="t − now [s]"),
                    *[viser.uplot.Series(label=s.label, stroke=s.color, width=1.5) for s in self.series]),
            title=spec.title,
            scales=self._scales(window_s),
            legend=viser.uplot.Legend(show=True),
            aspect=1.9,
        )

    @staticmethod
    def _scales(window_s: float) -> dict:
        # a fixed x range: the client then never rescales x on its own
        return {"x": viser.uplot.Scale(time=False, range=(-window_s, 0.0)), "y": viser.uplot.Scale(auto=True)}

    def set_window(self, window_s: float) -> None:
        if window_s != self.window_s:
            self.window_s = window_s
            self.handle.scales = self._scales(window_s)

    def update(self, window: Traces) -> None:
        t = window.get("t_s")
        if t is None or len(t) < 2 or not self.series:
            return
        # x is time relative to the newest sample: a rolling oscilloscope whose x range is
        # the same every frame (the client keeps its zoom relative to the data's x extent)
        tx, ys = envelope(t - t[-1], [window[s.key] for s in self.series])
        self.handle.data = (tx, *ys)


class SpectrumPlot:
    """Amplitude spectrum of one channel over the last ``seconds`` (log amplitude)."""

    def __init__(self, gui: viser.GuiApi, key: str, label: str, seconds: float, f_max_hz: float):
        self.key, self.seconds, self.f_max_hz = key, seconds, f_max_hz
        self.handle = gui.add_uplot(
            data=(np.array([0.0, f_max_hz]), np.array([1e-6, 1e-6])),
            series=(viser.uplot.Series(label="f [Hz]"), viser.uplot.Series(label=label, stroke="#d9480f", width=1.5)),
            title=f"Spectrum of {label} (last {seconds:g} s, Hann)",
            scales={"x": viser.uplot.Scale(time=False, range=(0.0, f_max_hz)),
                    "y": viser.uplot.Scale(distr=3, auto=True)},
            legend=viser.uplot.Legend(show=True),
            aspect=1.9,
        )

    def update(self, window: Traces, dt: float) -> None:
        x = window.get(self.key)
        if x is None:
            return
        n = int(round(self.seconds / dt))
        if len(x) < n:
            return
        f, a = amplitude_spectrum(x[-n:], dt)
        keep = (f > 0) & (f <= self.f_max_hz)
        self.handle.data = (f[keep], np.maximum(a[keep], 1e-6))


class OrbitScope:
    """The rotor orbit (x, y in µm) as a raster image, ±``limit_um`` across, with the
    backup-bearing clearance drawn as a circle. Every sample of the window is drawn."""

    SIZE = 180

    def __init__(self, gui: viser.GuiApi, limit_um: float):
        self.limit_um = limit_um
        n = self.SIZE
        yy, xx = np.mgrid[0:n, 0:n]
        c = (n - 1) / 2
        r = np.hypot(xx - c, yy - c) * (2 * limit_um / n)
        self._bg = np.full((n, n, 3), 250, np.uint8)
        self._bg[(np.abs(xx - c) < 0.6) | (np.abs(yy - c) < 0.6)] = (200, 200, 200)
        self._bg[np.abs(r - limit_um / 1.2) < limit_um / n * 1.2] = (220, 60, 50)  # clearance circle
        self.clearance_um = limit_um / 1.2
        self.handle = gui.add_image(self._bg, label="Rotor orbit x–y (red circle: backup-bearing clearance)",
                                    format="png")

    def update(self, x_um: np.ndarray, y_um: np.ndarray) -> None:
        n = self.SIZE
        img = self._bg.copy()
        if len(x_um):
            scale = n / (2 * self.limit_um)
            px = np.clip(((x_um + self.limit_um) * scale).astype(int), 0, n - 1)
            py = np.clip(((self.limit_um - y_um) * scale).astype(int), 0, n - 1)
            img[py, px] = (30, 80, 200)
            cx, cy = px[-1], py[-1]
            img[max(cy - 2, 0):cy + 3, max(cx - 2, 0):cx + 3] = (0, 0, 0)
        self.handle.image = img
