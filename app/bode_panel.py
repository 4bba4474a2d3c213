"""The "Bode / ISO" tab: open-loop Bode diagram of the bearing loop with its margins, and the
sensitivity |S(jω)| with the ISO 14839-3 zone limits, for the current gains and blocks.

Computed in the analysis child process (job ``bode`` → ``maglev_core.analysis.bode``) after
every value change, like the stability badge; the sim thread calls :meth:`BodePanel.update`
at its frames and writes the charts when a new result has arrived. Log frequency axis,
1 Hz … Nyquist.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import viser
import viser.uplot

from maglev_core.iso14839 import ZONES, zones_text

from .labels import chip
from .numbers import fmt
from .plots import BIG_FONT_PX, HEADROOM, Styled, _axes, decade_axis
from .text import error_line

#: the zone limits A|B, B|C, C|D: green, amber, red; |S| blue, its peak purple (two oranges looked alike)
ZONE_COLORS = ("#2b8a3e", "#f59f00", "#c92a2a")
SENS_COLOR, PEAK_COLOR = "#1971c2", "#9c36b5"
#: the |S| chart's y axis: ticks every 10 dB from −20 dB (ISO 14839-3 judges the peak; below −20 dB
#: the low-frequency end leaves the chart) to 20 dB or the decade above the peak: the zone lines
#: 2–2.5 dB apart are ≥ 10 px apart in its taller chart (SENS_ASPECT), labelled on its right axis
SENS_STEP_DB, SENS_FLOOR_DB, SENS_TOP_DB = 10.0, -20.0, 20.0
SENS_ASPECT = 1.0
ZONE_AXIS_PX = 62
ZONE_CHIP = {"A": "green", "B": "green", "C": "yellow", "D": "red"}
#: the phase chart: (−360°, 0°] with room above and below, so the end ticks are not cut
PHASE_RANGE = (-405.0, 45.0)   # 20° cut the top "0" in presentation mode's flat chart
PHASE_TICKS = (-360.0, -270.0, -180.0, -90.0, 0.0)


#: the frequency axis before the first result: 1 Hz … 10 kHz (the bearing's Nyquist at 20 kHz)
DECADES_HZ = (1.0, 1e4)


class BodeChart(Styled):
    """A uPlot chart over f [Hz] on a log axis with a tick at each decade only
    (:func:`app.plots.decade_axis`, as the spectrum's amplitude axis; uPlot's own log axis drew
    a comb of 2…9 minor ticks), the x range the decades around the data; y auto-ranged, or
    fixed to ``y_range`` with ticks ``y_ticks``."""

    def __init__(self, gui: viser.GuiApi, title: str, *series: viser.uplot.Series, y_range: tuple | None = None,
                 y_ticks: tuple = (), right: tuple = (), aspect: float | None = None):
        self.y_range, self.y_ticks, self.decades = y_range, y_ticks, DECADES_HZ
        self.right = right            # ((value, label), ...): labels on a right-hand axis, at those values
        self.normal_aspect = aspect
        self.handle = gui.add_uplot(
            data=(np.array([1.0, 10.0]), *[np.zeros(2)] * len(series)),
            series=(viser.uplot.Series(label="f [Hz]"), *series), title=title,
            scales=self._scales(), aspect=aspect or 1.9, axes=self.axes_for(False), legend=viser.uplot.Legend(show=True))

    def _scales(self) -> dict:
        y = viser.uplot.Scale(auto=True) if self.y_range is None else viser.uplot.Scale(auto=False, range=self.y_range)
        return {"x": viser.uplot.Scale(time=False, distr=3, auto=False, range=self.decades), "y": y}

    def axes_for(self, big: bool) -> tuple:
        axes = _axes(big, x=decade_axis(*self.decades), **({"splits": self.y_ticks} if self.y_ticks else {}))
        if not self.right:
            return axes
        font = f"{BIG_FONT_PX if big else 12}px sans-serif"
        return (*axes, viser.uplot.Axis(side=1, scale="y", size=ZONE_AXIS_PX * (1.3 if big else 1.0), font=font,
                                        splits=tuple(v for v, _ in self.right),
                                        values=tuple(t for _, t in self.right), grid={"show": False}))

    def set_y(self, y_range: tuple, y_ticks: tuple) -> None:
        """A fixed y range and ticks (sent only on change)."""
        if (y_range, y_ticks) != (self.y_range, self.y_ticks):
            self.y_range, self.y_ticks = y_range, y_ticks
            self.handle.scales = self._scales()
            self.handle.axes = self.axes_for(self._big)

    def set_data(self, data: tuple) -> None:
        """New curves; the x range (and its decade ticks) follows their first and last frequency."""
        f = data[0]
        decades = (10.0 ** math.floor(math.log10(f[0]) + 1e-9), 10.0 ** math.ceil(math.log10(f[-1]) - 1e-9))
        if decades != self.decades:
            self.decades = decades
            self.handle.scales = self._scales()
            self.handle.axes = self.axes_for(self._big)
        self.handle.data = data


def sens_axis(peak_db: float) -> tuple[tuple[float, float], tuple[float, ...]]:
    """The |S| chart's y range and ticks: every 10 dB from −20 dB to 20 dB, or higher to keep the
    peak (and its marker) 2 dB below the top tick; HEADROOM of the range beyond the end ticks."""
    top = SENS_TOP_DB
    if math.isfinite(peak_db):
        top = max(top, SENS_STEP_DB * math.ceil((peak_db + 2.0) / SENS_STEP_DB))
    ticks = tuple(float(v) for v in np.arange(SENS_FLOOR_DB, top + 1e-9, SENS_STEP_DB))
    room = HEADROOM * (top - SENS_FLOOR_DB)
    return (SENS_FLOOR_DB - room, top + room), ticks


def _line(label: str, color: str, width: float = 1.5) -> viser.uplot.Series:
    return viser.uplot.Series(label=label, stroke=color, width=width)


def _guide(label: str, color: str = "#868e96", width: float = 1.0, dash: tuple = (5.0, 4.0)) -> viser.uplot.Series:
    """A dashed reference line (0 dB, −180°, a zone limit)."""
    return viser.uplot.Series(label=label, stroke=color, width=width, dash=dash)


def _marker(label: str, color: str) -> viser.uplot.Series:
    """A margin marked on a curve: one large dot (the series is NaN elsewhere, which draws
    nothing, and it is left out of the auto range)."""
    return viser.uplot.Series(label=label, stroke=color, width=0.0, auto=False,
                              points=viser.uplot.Series_Points(show=True, size=13.0, width=2.5, stroke=color,
                                                               fill=color + "90"))


def wrap_phase(deg: np.ndarray) -> np.ndarray:
    """Phase in (−360°, 0°]: the −180° line is one line, and a phase margin is the distance to it
    (the unwrapped phase fell to −15 000° by Nyquist through the repetitive controller's delay)."""
    w = -np.mod(-np.asarray(deg, float), 360.0)
    return np.where(w <= -360.0, 0.0, w)


def with_markers(f: np.ndarray, curves: list[np.ndarray], marks: list[tuple[float, int]]
                 ) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
    """``f`` with the marked frequencies inserted (each curve interpolated there, in log f), and
    one marker series per mark: ``(f_hz, curve index)`` → NaN except the curve's value at f_hz.
    A mark outside the grid, or not finite, gets an all-NaN series (nothing drawn)."""
    ok = [(fm, k) for fm, k in marks if np.isfinite(fm) and f[0] <= fm <= f[-1]]
    fx = np.sort(np.concatenate([f, [fm for fm, _ in ok]]))
    lf, lfx = np.log(f), np.log(fx)
    out = [np.interp(lfx, lf, c) for c in curves]
    series = []
    for fm, k in marks:
        m = np.full_like(fx, np.nan)
        if (fm, k) in ok:
            j = int(np.searchsorted(fx, fm))
            m[j] = out[k][j]
        series.append(m)
    return fx, out, series


class BodePanel:
    def __init__(self, gui: viser.GuiApi, tab: Any, worker: Any, system: str = "bearing"):
        self.worker, self.system = worker, system
        self._shown_key: tuple | None = None
        with tab:
            self.text = gui.add_markdown("*Bode / ISO: waiting for the linear analysis…*")
            self.mag = BodeChart(gui, "Open loop |L(jω)| at the amplifier input",
                              _line("|L| [dB]", "#1971c2"), _guide("0 dB"),
                              _marker("gain margin ↑", "#c92a2a"), _marker("gain margin ↓", "#e8590c"))
            self.phase = BodeChart(gui, "Open loop phase ∠L(jω)",
                                _line("∠L [deg]", "#9c36b5"), _guide("−180°"), _marker("phase margin", "#c92a2a"),
                                y_range=PHASE_RANGE, y_ticks=PHASE_TICKS)
            limits = [(f"{a}|{b}", lim) for (a, lim), b in zip(ZONES, "BCD")]
            self.sens = BodeChart(gui, "Sensitivity |S(jω)| with ISO 14839-3 zone limits",
                                  _line("|S| [dB]", SENS_COLOR, 1.8),
                                  *[_guide(f"zone {name} {lim:g} dB", c, 1.4, (6.0, 4.0))
                                    for (name, lim), c in zip(limits, ZONE_COLORS)],
                                  _marker("peak", PEAK_COLOR),
                                  y_range=sens_axis(math.nan)[0], y_ticks=sens_axis(math.nan)[1],
                                  right=tuple((lim, f"{name} {lim:g}") for name, lim in limits), aspect=SENS_ASPECT)
        self.charts = [self.mag, self.phase, self.sens]

    def update(self) -> bool:
        """Sim thread: show the newest result (only when it is new). True when written."""
        results, busy = self.worker.snapshot(self.system)
        r = results.get("bode")
        if r is None or r.values_key == self._shown_key:
            return False
        self._shown_key = r.values_key
        if r.error is not None or not r.data:
            self.text.content = f"{chip('red', 'error')} Bode / ISO: {error_line(r.error)}"
            return True
        d = r.data
        f = np.asarray(d["f_hz"], float)
        mag, phase, sens = (np.asarray(d[k], float) for k in ("mag_db", "phase_deg", "sens_db"))
        m = d["margins"]
        # the margins marked where they are read: |L| = −GM at the phase crossings, the phase
        # at the gain crossover (−180° + PM), the peak of |S|
        fx, (mag, phase), (g_up, g_lo, pm) = with_markers(
            f, [mag, wrap_phase(phase)],
            [(m["gain_f_hz"], 0), (m["gain_lower_f_hz"], 0), (m["phase_f_hz"], 1)])
        fs, (sens,), (peak,) = with_markers(f, [sens], [(m["sensitivity_peak_f_hz"], 0)])
        unstable = d.get("verdict_level") == "unstable"
        if unstable:   # no margins to mark: they read 73° and |S| in zone A for a rotor on its backup bearing
            g_up, g_lo, pm, peak = (np.full_like(g_up, np.nan),) * 3 + (np.full_like(peak, np.nan),)
        self.mag.set_data((fx, mag, np.zeros_like(fx), g_up, g_lo))
        self.phase.set_data((fx, phase, np.full_like(fx, -180.0), pm))
        self.sens.set_y(*sens_axis(float(np.nanmax(sens))))
        self.sens.set_data((fs, sens, *[np.full_like(fs, lim) for lim in d["zones_db"]], peak))
        zone = m["iso_zone"]
        head = (f"**{d['loop']}**, sampled as the kernel runs, loop broken at the amplifier input "
                f"(as `maglev analyze` computes it)\n\n")
        if unstable:
            self.text.content = head + (f"{chip('red', 'unstable')} The closed loop is unstable (see the stability "
                                        "badge): it has no margins and no ISO zone. The curves are the open loop's.")
            return True
        self.text.content = (
            head +
            f"| | |\n|---|---|\n"
            f"| gain margin (up) | {fmt(m['gain_db'], 'dB', 3)} at {fmt(m['gain_f_hz'], 'Hz', 3)} |\n"
            f"| gain margin (down) | {fmt(m['gain_lower_db'], 'dB', 3)} at {fmt(m['gain_lower_f_hz'], 'Hz', 3)} |\n"
            f"| phase margin | {fmt(m['phase_deg'], '°', 3)} at {fmt(m['phase_f_hz'], 'Hz', 3)} |\n"
            f"| peak of \\|S\\| | {fmt(m['sensitivity_peak_db'], 'dB', 3)} at "
            f"{fmt(m['sensitivity_peak_f_hz'], 'Hz', 3)} |\n\n"
            f"ISO 14839-3: {chip(ZONE_CHIP[zone], 'zone ' + zone)} ({zones_text()})")
        return True

    def style(self, big: bool) -> None:
        for c in self.charts:
            c.style(big)
