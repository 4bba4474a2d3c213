"""The "Bode / ISO" tab: open-loop Bode diagram of the bearing loop with its margins, and the
sensitivity |S(jω)| with the ISO 14839-3 zone limits, for the current gains and blocks.

Computed in the analysis child process (job ``bode`` → ``maglev_core.analysis.bode``) after
every value change, like the stability badge; the sim thread calls :meth:`BodePanel.update`
at its frames and writes the charts when a new result has arrived. Log frequency axis,
1 Hz … Nyquist.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import viser
import viser.uplot

from .labels import chip
from .numbers import fmt

ZONE_COLORS = ("#2b8a3e", "#f59f00", "#e8590c")      # limits A|B, B|C, C|D
ZONE_CHIP = {"A": "green", "B": "green", "C": "yellow", "D": "red"}


def _chart(gui: viser.GuiApi, title: str, *series: viser.uplot.Series):
    """A uPlot chart over f [Hz] on a log axis (placeholder data until the first result)."""
    return gui.add_uplot(
        data=(np.array([1.0, 10.0]), *[np.zeros(2)] * len(series)),
        series=(viser.uplot.Series(label="f [Hz]"), *series), title=title,
        scales={"x": viser.uplot.Scale(time=False, distr=3), "y": viser.uplot.Scale(auto=True)}, aspect=1.9,
        axes=(viser.uplot.Axis(), viser.uplot.Axis(size=62)), legend=viser.uplot.Legend(show=True))


def _line(label: str, color: str, width: float = 1.5) -> viser.uplot.Series:
    return viser.uplot.Series(label=label, stroke=color, width=width)


def _guide(label: str, color: str = "#868e96", width: float = 1.0, dash: tuple = (5.0, 4.0)) -> viser.uplot.Series:
    """A dashed reference line (0 dB, −180°, a zone limit)."""
    return viser.uplot.Series(label=label, stroke=color, width=width, dash=dash)


class BodePanel:
    def __init__(self, gui: viser.GuiApi, tab: Any, worker: Any, system: str = "bearing"):
        self.worker, self.system = worker, system
        self._shown_key: tuple | None = None
        with tab:
            self.text = gui.add_markdown("*Bode / ISO: waiting for the linear analysis…*")
            self.mag = _chart(gui, "Open loop |L(jω)| at the amplifier input",
                              _line("|L| [dB]", "#1971c2"), _guide("0 dB"))
            self.phase = _chart(gui, "Open loop phase ∠L(jω)",
                                _line("∠L [deg]", "#9c36b5"), _guide("−180° (+k·360°)"))
            self.sens = _chart(gui, "Sensitivity |S(jω)| with ISO 14839-3 zone limits",
                               _line("|S| [dB]", "#d9480f", 1.8),
                               *[_guide(f"zone {a}|{b} {lim:g} dB", c, 1.2, (6.0, 4.0))
                                 for (a, b), lim, c in zip((("A", "B"), ("B", "C"), ("C", "D")), (9.5, 12.0, 14.0),
                                                           ZONE_COLORS)])
        self.charts = [self.mag, self.phase, self.sens]

    def update(self) -> bool:
        """Sim thread: show the newest result (only when it is new). True when written."""
        results, busy = self.worker.snapshot(self.system)
        r = results.get("bode")
        if r is None or r.values_key == self._shown_key:
            return False
        self._shown_key = r.values_key
        if r.error is not None or not r.data:
            self.text.content = f"{chip('red', 'error')} Bode / ISO: `{(r.error or 'no result').strip().splitlines()[-1]}`"
            return True
        d = r.data
        f = np.asarray(d["f_hz"], float)
        mag, phase, sens = (np.asarray(d[k], float) for k in ("mag_db", "phase_deg", "sens_db"))
        ref = -180.0 + 360.0 * np.round((phase + 180.0) / 360.0)       # the nearest −180° + k·360°
        self.mag.data = (f, mag, np.zeros_like(f))
        self.phase.data = (f, phase, ref)
        self.sens.data = (f, sens, *[np.full_like(f, lim) for lim in d["zones_db"]])
        m = d["margins"]
        zone = m["iso_zone"]
        self.text.content = (
            f"**{d['loop']}**, sampled as the kernel runs, loop broken at the amplifier input "
            f"(maglev_core.analysis.bode; {r.seconds * 1000:.0f} ms in the analysis process)\n\n"
            f"| | |\n|---|---|\n"
            f"| gain margin (up) | {fmt(m['gain_db'], 'dB', 3)} at {fmt(m['gain_f_hz'], 'Hz', 3)} |\n"
            f"| gain margin (down) | {fmt(m['gain_lower_db'], 'dB', 3)} at {fmt(m['gain_lower_f_hz'], 'Hz', 3)} |\n"
            f"| phase margin | {fmt(m['phase_deg'], '°', 3)} at {fmt(m['phase_f_hz'], 'Hz', 3)} |\n"
            f"| peak of \\|S\\| | {fmt(m['sensitivity_peak_db'], 'dB', 3)} at "
            f"{fmt(m['sensitivity_peak_f_hz'], 'Hz', 3)} |\n\n"
            + (f"{chip('red', 'unstable')} The closed loop is unstable (see the stability badge): the margins "
               "and the ISO zone of an unstable loop do not apply." if d.get("verdict_level") == "unstable" else
               f"ISO 14839-3: {chip(ZONE_CHIP[zone], 'zone ' + zone)} (A < 9.5 dB, B < 12 dB, C < 14 dB, D above)"))
        return True

    def style(self, big: bool) -> None:
        from .plots import _axes  # noqa: PLC0415
        from .presentation import NORMAL_ASPECT, PRESENT_ASPECT  # noqa: PLC0415

        for c in self.charts:
            c.axes = _axes(big)
            c.aspect = PRESENT_ASPECT if big else NORMAL_ASPECT
