"""Live uPlot charts, fed from the trace buffer by the sim thread.

A frame carries many samples (20 kHz simulation, ~30 frames/s): time plots are
decimated with min/max envelopes (every bucket keeps its extremes, so a 200 Hz ripple
never aliases into a slow wave); the spectrum uses a Hann window over a whole window
of samples. The orbit chart is app/orbit_chart.py (its view: :class:`OrbitZoom`, here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import viser
import viser.uplot

from maglev_core.simulator import Traces

from .numbers import RESOLUTION

BUCKETS = 140  # envelope buckets per plot: 280 points, the pixel width of a chart in the side panel (≈ 280 px)
MIN_SPAN = 0.01  # smallest y range of a time plot whose channels' unit has no resolution (app/numbers.py)
#: a time plot's smallest y span, in resolutions of its channels' unit (app/numbers.py RESOLUTION):
#: ticks ≥ 20 resolutions apart, so a table at rest reads a flat line at "−500" (0.1 µm tall),
#: not 5 nm noise ticks "−499.995 … −500.01"; 0.01 A and 0.01 mrad keep the bearing's current
#: ripple and the table's 0.01 mrad tilt spikes filling their charts
SPAN_RESOLUTIONS = 100
#: a channel key's unit suffix ("z_um", "ix_A") → the unit as RESOLUTION names it
_UNIT_OF_SUFFIX = {"um": "µm", "urad": "µrad"}
SHRINK_FRAMES = 15  # a time plot's y range shrinks at most twice a second (frames, ~30/s)
#: simulated seconds whose extremes a time plot's y range keeps: a change (RC switching on, a
#: touchdown ending) is seen against the scale from before it for this long, then the range
#: shrinks towards the newer data in steps (SHRINK_STEP)
KEEP_S = 2.0
#: the range shrinks only when the kept data's range is smaller than this fraction of it (hysteresis)
SHRINK_BELOW = 0.8
#: each shrink keeps at least this fraction of the tick span (a visible step, not a jump to the data)
SHRINK_STEP = 0.4
Y_AXIS_PX = 74  # room for the y tick labels ("-499.995", "-0.0015", "1.5e+3"): uPlot's default 50 px clips them, 62 px cut the heave chart's minus


def envelope(t: np.ndarray, ys: list[np.ndarray], buckets: int = BUCKETS) -> tuple[np.ndarray, list[np.ndarray]]:
    """Min/max decimation to ``2*buckets`` points per series over *every* sample, oldest to
    newest: the buckets are ``n/buckets`` samples long, rounded (their lengths differ by at
    most one sample), so the chart spans the whole window. Each bucket is drawn as its min at
    its first sample's time and its max at its middle sample's time."""
    n = len(t)
    if n <= 2 * buckets:
        return t, ys
    starts = np.round(np.linspace(0, n, buckets + 1)).astype(int)
    first, ends = starts[:-1], starts[1:]
    tx = np.empty(2 * buckets)
    tx[0::2] = t[first]
    tx[1::2] = t[(first + ends) // 2]
    out = []
    for y in ys:
        e = np.empty(2 * buckets)
        e[0::2] = np.minimum.reduceat(y, first)
        e[1::2] = np.maximum.reduceat(y, first)
        out.append(e)
    return tx, out


def nice_step(x: float) -> float:
    """The smallest 1-2-5 × 10^k ≥ ``x`` (any decade)."""
    if x <= 0 or not math.isfinite(x):
        return 1.0
    e = 10.0 ** math.floor(math.log10(x))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * e >= x * (1 - 1e-12):
            return m * e
    return 10.0 * e


def amplitude_spectrum(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided amplitude spectrum (same unit as ``x``), Hann window, mean removed."""
    n = len(x)
    if n < 8:
        return np.zeros(0), np.zeros(0)
    w = np.hanning(n)
    spec = np.fft.rfft((x - x.mean()) * w)
    amp = 2.0 * np.abs(spec) / w.sum()
    return np.fft.rfftfreq(n, dt), amp


HEADROOM = 0.10       # of the y range, above the top tick and below the bottom one (half a 16 px label in a presentation chart's ~117 px plot)
BIG_FONT_PX = 16       # presentation mode (app/presentation.py): tick labels ≥ 16 px


def ghost_series(label: str, color: str):
    """A held reference trace: the live series' colour, faded and dashed."""
    return viser.uplot.Series(label=f"{label} ref", stroke=color + "70", width=2.5, dash=(6.0, 4.0))


def _axes(big: bool = False, x: dict | None = None, **y) -> tuple:
    """x and y axis options (``x``, ``y``: more options of that axis, e.g. fixed splits)."""
    x = x or {}
    if not big:
        return (viser.uplot.Axis(**x), viser.uplot.Axis(size=Y_AXIS_PX, **y))
    font = f"{BIG_FONT_PX}px sans-serif"
    return (viser.uplot.Axis(font=font, size=44, space=90, **x),
            viser.uplot.Axis(font=font, size=96, space=28, **y))   # y: ≥ 3 labelled ticks in a flat presentation chart


def decade_label(v: float) -> str:
    """A decade tick's label as uPlot writes numbers ("0.001", "1", "1,000"), 1e-4 / 1e5 beyond."""
    k = round(math.log10(v))
    if -3 <= k < 0:
        return f"{v:.{-k}f}"
    if 0 <= k <= 4:
        return f"{v:,.0f}"
    return f"1e{k}"


def decade_axis(lo: float, hi: float, most: int = 7) -> dict:
    """y axis options of a log chart from ``lo`` to ``hi`` (decades): a tick and grid line at
    each decade only, a label on every decade (every 2nd, 3rd… when there are more than
    ``most``, always the top one). Static ``splits`` and ``values``: uPlot's own log axis
    draws a tick at 1…9 of every decade (a dense comb) and filters its labels by pixel
    space; with fixed splits that filter dropped labels (the reviewer-audit)."""
    k0, k1 = round(math.log10(lo)), round(math.log10(hi))
    ks = list(range(k0, k1 + 1))
    every = max(1, math.ceil(len(ks) / most))
    splits = tuple(10.0 ** k for k in ks)
    values = tuple(decade_label(10.0 ** k) if (k1 - k) % every == 0 else "" for k in ks)
    return {"splits": splits, "values": values}


def tick_label(v: float, step: float, trim: bool = True) -> str:
    """A linear tick's label: the step's decimals, "−" as the minus sign, "0" for zero (never
    "−0"), thousands with "," (as uPlot writes numbers); ``trim``: trailing zeros dropped (the
    time charts' "0.5, 1, 1.5"; the orbit chart keeps them: "59.98, 60.00, 60.02")."""
    decimals = max(0, -math.floor(math.log10(step) + 1e-9))
    v = round(v, decimals)
    if v == 0:
        return "0"
    text = f"{v:,.{decimals}f}"
    if trim and "." in text:
        text = text.rstrip("0").rstrip(".")
    return text.replace("-", "−")


def span_ticks(lo: float, hi: float, min_span: float) -> tuple[tuple[float, float], tuple[float, ...]]:
    """A time plot's y range and ticks around data in ``[lo, hi]``: at least ``min_span`` tall,
    the ticks at a 1-2-5 step (≥ a third of the span: ≤ 5 ticks, 16 px labels do not touch in a
    flat presentation chart), the bottom and top tick *on* the rounded ends and ``HEADROOM``
    of the range beyond them, so no end label is cut in half. uPlot's own splits (1, 2, 2.5, 5
    steps chosen by pixel space) did not fall on the ends: "0.025" sat 2 px below the top."""
    span = max(hi - lo, min_span)
    step = nice_step(span / 3)
    mid = 0.5 * (lo + hi)
    k0 = math.floor(min(lo, mid - min_span / 2) / step + 1e-9)
    k1 = math.ceil(max(hi, mid + min_span / 2) / step - 1e-9)
    ticks = tuple(k * step for k in range(k0, k1 + 1))
    room = HEADROOM * (ticks[-1] - ticks[0])
    return (ticks[0] - room, ticks[-1] + room), ticks


class YRange:
    """The y range policy of every time plot: the range and ticks (:func:`span_ticks`, at least
    ``min_span`` tall) of the data's extremes over the last :data:`KEEP_S` simulated seconds.

    * grows at once when a frame's data leaves it;
    * shrinks only when the kept extremes' range is below :data:`SHRINK_BELOW` of it, at most
      every :data:`SHRINK_FRAMES` frames, and then by a step (to :data:`SHRINK_STEP` of the span,
      rounded to ticks) towards it: after RC switches on, the ±0.2 A of the ripple before stays
      on the axis for ``KEEP_S`` and the collapse shows, instead of the axis following the ripple
      down to ±0.02 A (it looked unchanged); after a touchdown at −0.15 A the range comes back to the levitating current within a few steps,
      instead of staying two thirds empty;
    * a frame whose time is earlier than the last one (a reset) forgets the kept extremes."""

    def __init__(self, min_span: float):
        self.min_span = min_span
        self.range: tuple[float, float] | None = None
        self.ticks: tuple[float, ...] = ()
        self._kept: list[tuple[float, float, float]] = []   # (t_s, lo, hi) per frame, oldest first
        self._frames_since = 0

    def _kept_extremes(self, lo: float, hi: float, t_s: float | None) -> tuple[float, float]:
        if t_s is None:                     # no time: this frame alone
            return lo, hi
        if self._kept and t_s < self._kept[-1][0]:
            self._kept.clear()
        self._kept.append((t_s, lo, hi))
        while self._kept[0][0] < t_s - KEEP_S:
            self._kept.pop(0)
        return min(k[1] for k in self._kept), max(k[2] for k in self._kept)

    def _set(self, lo: float, hi: float) -> bool:
        y_range, ticks = span_ticks(lo, hi, self.min_span)
        y_range = (float(y_range[0]), float(y_range[1]))
        self._frames_since = 0
        if y_range == self.range:
            return False
        self.range, self.ticks = y_range, ticks
        return True

    def fit(self, lo: float, hi: float, t_s: float | None = None) -> bool:
        """Take one frame's data range ``[lo, hi]`` at simulated time ``t_s``; whether the range changed."""
        if not (math.isfinite(lo) and math.isfinite(hi)):
            return False
        k_lo, k_hi = self._kept_extremes(lo, hi, t_s)
        self._frames_since += 1
        cur = self.range
        if cur is None or lo < cur[0] or hi > cur[1]:
            return self._set(k_lo, k_hi)
        target, ticks = span_ticks(k_lo, k_hi, self.min_span)
        if (target[1] - target[0]) >= SHRINK_BELOW * (cur[1] - cur[0]) or self._frames_since < SHRINK_FRAMES:
            return False
        # a step towards the kept data: at least SHRINK_STEP of the current tick span, around the
        # kept data's middle (span_ticks rounds it out); where that rounds back to the current
        # ticks, all the way
        mid, span = 0.5 * (k_lo + k_hi), SHRINK_STEP * (self.ticks[-1] - self.ticks[0])
        lo_s, hi_s = min(k_lo, mid - span / 2), max(k_hi, mid + span / 2)
        step = span_ticks(lo_s, hi_s, self.min_span)[1]
        if (step[0], step[-1]) == (self.ticks[0], self.ticks[-1]):
            return self._set(k_lo, k_hi)
        return self._set(lo_s, hi_s)


class Styled:
    """Normal / presentation look of a chart (``handle`` is a viser uPlot handle)."""

    handle: object
    _big = False      # the look (axes_for) its later rescales keep
    normal_aspect: float | None = None   # its normal-look aspect, when not presentation.NORMAL_ASPECT

    def style(self, big: bool) -> None:
        from .presentation import NORMAL_ASPECT, PRESENT_ASPECT, PRESENT_CHART_PX  # noqa: PLC0415 - no cycle

        self._big = big
        self.handle.axes = self.axes_for(big)
        self.handle.aspect = PRESENT_ASPECT if big else (self.normal_aspect or NORMAL_ASPECT)
        # presentation: a height of its own, so the chart keeps it where the plots panel narrows
        # (the controls opened at 1280×720, app/presentation.py) instead of 90 px at 4.2:1
        self.handle.height = PRESENT_CHART_PX if big else None

    def axes_for(self, big: bool) -> tuple:
        """The chart's axes in the normal (``big`` False) or presentation look."""
        return _axes(big)


class Held(Styled):
    """A chart that can hold its last drawn data as a faded reference ("compare runs",
    app/reference.py). Subclasses keep ``_last = (x, [y, ...])`` of the last drawn frame and
    build ``handle.series`` in ``_series_specs()`` (with the ghost series while ``reference``)."""

    _last: tuple[np.ndarray, list[np.ndarray]] | None
    reference: tuple[np.ndarray, list[np.ndarray]] | None

    def _series_specs(self) -> tuple:
        raise NotImplementedError

    def hold(self) -> bool:
        """Freeze the last drawn data as ghost traces (drawn until :meth:`clear_reference`)."""
        if self._last is None:
            return False
        x, ys = self._last
        self.reference = (x.copy(), [y.copy() for y in ys])
        self.handle.series = self._series_specs()
        return True

    def clear_reference(self) -> None:
        if self.reference is not None:
            self.reference = None
            self.handle.series = self._series_specs()
            if self._last is not None:
                self.handle.data = (self._last[0], *self._last[1])


@dataclass(frozen=True)
class Series:
    key: str        # trace channel (unit in the name)
    label: str
    color: str


def min_span(series: tuple[Series, ...]) -> float:
    """A time plot's smallest y span: ``SPAN_RESOLUTIONS`` resolutions of its channels' unit
    (the key's suffix, "z_um" → µm), the largest over its channels; ``MIN_SPAN`` without one."""
    spans = [SPAN_RESOLUTIONS * RESOLUTION[u] for s in series
             if (u := _UNIT_OF_SUFFIX.get(k := s.key.rsplit("_", 1)[-1], k)) in RESOLUTION]
    return max(spans, default=MIN_SPAN)


@dataclass(frozen=True)
class TimePlotSpec:
    title: str
    series: tuple[Series, ...]


class TimePlot(Held):
    """One uPlot chart of several channels over the plot window."""

    def __init__(self, gui: viser.GuiApi, spec: TimePlotSpec, available: set[str], window_s: float = 0.2):
        self.spec = spec
        self.window_s = window_s
        self.y_range: tuple[float, float] | None = None
        self.ticks: tuple[float, ...] = ()          # the y axis' splits (with y_range)
        self.series = tuple(s for s in spec.series if s.key in available)
        self.min_span = min_span(self.series)
        self.policy = YRange(self.min_span)
        self.missing = tuple(s.key for s in spec.series if s.key not in available)
        self._last: tuple[np.ndarray, list[np.ndarray]] | None = None
        self.reference: tuple[np.ndarray, list[np.ndarray]] | None = None   # held ghost traces
        empty = np.zeros(2)
        self.handle = gui.add_uplot(
            data=(np.array([-window_s, 0.0]), *[empty] * len(self.series)),
            series=self._series_specs(),
            title=spec.title,
            scales=self._scales(window_s),
            axes=_axes(),
            legend=viser.uplot.Legend(show=True),
            aspect=1.9,
        )

    def _series_specs(self) -> tuple:
        live = [viser.uplot.Series(label=s.label, stroke=s.color, width=1.5) for s in self.series]
        ghosts = [ghost_series(s.label, s.color) for s in self.series] if self.reference is not None else []
        return (viser.uplot.Series(label="t − now [s]"), *live, *ghosts)

    # -- compare runs (app/reference.py; hold / clear_reference: Held) --------------------
    def _ghosts(self, tx: np.ndarray) -> list[np.ndarray]:
        if self.reference is None:
            return []
        rt, rys = self.reference     # on the live time axis (same relative times when the window is)
        return [np.interp(tx, rt, ry) for ry in rys]

    @staticmethod
    def _scales(window_s: float, y_range: tuple[float, float] | None = None) -> dict:
        # a fixed x range: the client then never rescales x on its own; y: see y_range()
        y = viser.uplot.Scale(auto=True) if y_range is None else viser.uplot.Scale(auto=False, range=y_range)
        return {"x": viser.uplot.Scale(time=False, range=(-window_s, 0.0)), "y": y}

    def set_window(self, window_s: float) -> None:
        if window_s != self.window_s:
            self.window_s = window_s
            self.handle.scales = self._scales(window_s, self.y_range)

    def axes_for(self, big: bool) -> tuple:
        if not self.ticks:
            return _axes(big)
        step = self.ticks[1] - self.ticks[0] if len(self.ticks) > 1 else 1.0
        return _axes(big, splits=self.ticks, values=tuple(tick_label(v, step) for v in self.ticks))

    def fit_y(self, lo: float, hi: float, t_s: float | None = None) -> None:
        """Follow the data ``[lo, hi]`` of the frame at simulated time ``t_s`` with the chart's
        :class:`YRange` (sent only on change). uPlot's own auto range follows the data down to
        1e-12 (a table at rest) and labels ticks with at most 3 decimals: every label read "0"."""
        if not self.policy.fit(lo, hi, t_s):
            return
        self.y_range, ticks = self.policy.range, self.policy.ticks
        self.handle.scales = self._scales(self.window_s, self.y_range)
        if ticks != self.ticks:
            self.ticks = ticks
            self.handle.axes = self.axes_for(self._big)

    def update(self, window: Traces) -> None:
        t = window.get("t_s")
        if t is None or len(t) < 2 or not self.series:
            return
        # x is time relative to the newest sample: a rolling oscilloscope whose x range is
        # the same every frame (the client keeps its zoom relative to the data's x extent)
        tx, ys = envelope(t - t[-1], [window[s.key] for s in self.series])
        self._last = (tx, ys)
        shown = ys + self._ghosts(tx)
        self.fit_y(min(float(y.min()) for y in shown), max(float(y.max()) for y in shown), float(t[-1]))
        self.handle.data = (tx, *shown)


class SpectrumPlot(Held):
    """Amplitude spectrum of one channel over the last ``seconds`` (log amplitude).

    The y scale is *held*: it only grows (to the next decade above the largest line seen
    since the last reset or preset), so switching repetitive control on makes the
    200/400/600 Hz lines visibly shorter instead of the axis following them down.
    A held reference (app/reference.py) is drawn as a faded dashed spectrum."""

    LABEL = "amplitude"

    def __init__(self, gui: viser.GuiApi, key: str, label: str, seconds: float, f_max_hz: float):
        self.key, self.seconds, self.f_max_hz = key, seconds, f_max_hz
        # a current's spectrum in mA: uPlot labels log ticks with at most 3 decimals, so
        # 1e-4 A would read "0"; 0.1 mA does not
        self.gain = 1000.0 if key.endswith("_A") else 1.0
        if self.gain != 1.0:
            label = label.replace("[A]", "[mA]")
        self.label = label
        self.floor = 1e-3 if self.gain != 1.0 else 1e-6
        self.top = 10 * self.floor
        self._big = False
        self.reference: tuple[np.ndarray, list[np.ndarray]] | None = None   # held: (f, [amplitude])
        self._last: tuple[np.ndarray, list[np.ndarray]] | None = None
        self.handle = gui.add_uplot(
            data=(np.array([0.0, f_max_hz]), np.array([self.floor, self.floor])),
            series=self._series_specs(),
            title=f"Spectrum of {label} (last {seconds:g} s, Hann; held scale)",
            axes=self.axes_for(False),
            scales=self._scales(),
            legend=viser.uplot.Legend(show=True),
            aspect=1.9,
        )

    def _series_specs(self) -> tuple:
        live = viser.uplot.Series(label=self.label, stroke="#d9480f", width=1.5)
        extra = (ghost_series(self.label, "#d9480f"),) if self.reference is not None else ()
        return (viser.uplot.Series(label="f [Hz]"), live, *extra)

    def _scales(self) -> dict:
        # room above the top decade and below the bottom one (HEADROOM of the log range, as the
        # time plots): a tick label on the chart's top edge is cut in half
        room = 10.0 ** (HEADROOM * math.log10(self.top / self.floor))
        return {"x": viser.uplot.Scale(time=False, range=(0.0, self.f_max_hz)),
                "y": viser.uplot.Scale(distr=3, auto=False, range=(self.floor / room, self.top * room))}

    def axes_for(self, big: bool) -> tuple:
        return _axes(big, **decade_axis(self.floor, self.top))

    def _rescale(self) -> None:
        self.handle.scales = self._scales()
        self.handle.axes = self.axes_for(self._big)

    def reset_scale(self) -> None:
        """Start the held scale again (a reset or a preset)."""
        self.top = 10 * self.floor
        self._rescale()

    def update(self, window: Traces, dt: float) -> None:
        x = window.get(self.key)
        if x is None:
            return
        n = int(round(self.seconds / dt))
        if len(x) < n:
            return
        f, a = amplitude_spectrum(x[-n:], dt)
        keep = (f > 0) & (f <= self.f_max_hz)
        f, a = f[keep], np.maximum(self.gain * a[keep], self.floor)
        self._last = (f, [a])
        data = [f, a]
        if self.reference is not None:
            data.append(np.maximum(np.interp(f, self.reference[0], self.reference[1][0]), self.floor))
        peak = max(float(y.max()) for y in data[1:])
        if peak > self.top:        # the held scale only grows, in decades
            self.top = 10.0 ** math.ceil(math.log10(peak * 1.05))
            self._rescale()
        self.handle.data = tuple(data)


#: orbit scales (µm, half-width of the view): 1-2-5 steps
_NICE_UM = tuple(m * 10.0 ** k for k in range(-2, 5) for m in (1.0, 2.0, 5.0))


def nice_ceil(x: float) -> float:
    """The smallest 1-2-5 step ≥ ``x`` (µm)."""
    for v in _NICE_UM:
        if v >= x:
            return v
    return _NICE_UM[-1]


class OrbitZoom:
    """An auto-scaled view of an orbit (x, y in µm): a half-width in 1-2-5 steps and a centre
    near the orbit, with hysteresis so it does not breathe every frame; once the orbit needs
    more than ``full_um`` the view is ``±full_um`` around 0. Used by the orbit chart (app/orbit_chart.py) and
    by the 3D orbit detail (app/orbit_inset.py)."""

    MIN_HALF_UM = 0.05     # never zoom in further than ±0.05 µm

    def __init__(self, full_um: float):
        self.full_um = float(full_um)
        self.limit_um = self.full_um                 # current half-width of the view
        self.center_um = (0.0, 0.0)

    def _fits(self, x: np.ndarray, y: np.ndarray, margin: float = 1.0) -> bool:
        cx, cy = self.center_um
        lim = margin * self.limit_um
        return bool(np.all(np.abs(x - cx) <= lim) and np.all(np.abs(y - cy) <= lim))

    def fit(self, x_um: np.ndarray, y_um: np.ndarray) -> None:
        """Choose the view for this orbit; keep the current one while the orbit stays
        inside its inner 90 % and fills more than a fifth of it."""
        if not len(x_um):
            return
        half = 0.5 * max(float(np.ptp(x_um)), float(np.ptp(y_um)))
        if self._fits(x_um, y_um, 0.9) and half > self.limit_um / 5:
            return
        mid = (0.5 * (float(x_um.min()) + float(x_um.max())), 0.5 * (float(y_um.min()) + float(y_um.max())))
        lim = nice_ceil(max(1.3 * half, self.MIN_HALF_UM))
        while True:
            if lim >= self.full_um:
                self.limit_um, self.center_um = self.full_um, (0.0, 0.0)
                return
            step = lim / 2                               # the centre moves in half-view steps
            self.limit_um = lim
            self.center_um = (round(mid[0] / step) * step, round(mid[1] / step) * step)
            if self._fits(x_um, y_um, 0.95):
                return
            lim = nice_ceil(lim * 1.01)
