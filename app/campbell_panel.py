"""The whole rotor's live Campbell panel: the diagram (picture) and what it says at the set speed.

Built once on the main thread inside the rotor view's analysis folder; from then on only the
sim thread calls :meth:`CampbellPanel.update` (from the view's publish), which reads the
:class:`~app.analysis_worker.AnalysisWorker`'s newest ``campbell`` result (job in
app/campbell_job.py, run in the analysis child process) and writes the handles when they
changed. Every number shown is a field of ``maglev_core.analysis.rotor.campbell``'s result.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import viser

from .campbell_job import IMAGE_PX
from .labels import chip, square
from .stability_panel import ANALYSING, _Panel

WHAT = ("Every rotor mode of the sampled closed loop at 31 speeds 0–400 Hz; forward / backward whirl by "
        "the mode's shape.")
WITH_RC = ("With RC the stability of each speed is the whole loop's, repetitive controller included "
           "(argument principle, no delay-line states); the modes drawn pale are the loop's without RC "
           "(not the cause of anything), the black one the growing RC-loop pole where there is one.")


def _mode_text(m: dict) -> str:
    return (f"{'RC-loop ' if m.get('source') == 'RC loop' else ''}{m['shape']} {m['whirl']} whirl {m['freq_hz']:.1f} Hz (ζ {m['damping']:.3f}, "
            f"{'grows' if m['growth_per_s'] > 0 else 'decays'} {abs(m['growth_per_s']):.3g} /s)")


def caption(d: dict, seconds: float) -> str:
    """What the diagram says: the set speed's verdict and worst mode, the unstable speeds."""
    now = d["at_speed"]
    # the loop's own modes: with RC on, the RC-off loop's modes are not the loop's (never the cause)
    modes = [m for m in now["modes"] if m.get("in_loop", True)]
    failing = now.get("failing_mode")
    if now["stable"]:
        head = f"{square('green')} **stable at {now['speed_hz']:g} Hz**"
    else:
        head = f"{square('red')} **unstable at {now['speed_hz']:g} Hz**"
    if failing:
        worst = failing
    elif now["stable"]:   # the least damped whirl (a mode below 1 Hz is a slow real pair, not a whirl)
        worst = min((m for m in modes if m["freq_hz"] >= 1.0), key=lambda m: m["damping"], default=None)
    else:
        worst = None
    lines = [head + (f": {'unstable' if failing else 'least damped'} mode {_mode_text(worst)}" if worst else
                     (": the growing RC-loop pole was not located" if not now["stable"] else ""))]
    stretches = d["unstable_stretches_hz"]
    if stretches:
        lines.append(chip("red", "UNSTABLE SPEEDS") + " on the grid: "
                     + ", ".join(f"{lo:.0f}–{hi:.0f} Hz" for lo, hi in stretches)
                     + (" (shaded)" if stretches else ""))
    else:
        lines.append(f"No unstable speed on the grid 0–{d['speeds_hz'][-1]:.0f} Hz.")
    if d.get("rc_held_off"):
        lines.append(chip("orange", "RC HELD OFF") + f" {d['rc_held_off']}; the set speed's verdict is the loop's "
                     "without RC, as it runs.")
    lines.append(f"Blocks in the diagram (as switched): **{d['blocks']}**." + (f" {d['note']}." if d.get("note") else ""))
    lines.append(f"*{WHAT}{' ' + WITH_RC if d['rc'] else ''} {d['n_modes']} mode points; "
                 f"{'recomputed' if d['recomputed'] else 'kept, marker moved'} in "
                 f"{seconds * 1000:.0f} ms in the analysis process.*")
    return "  \n".join(lines)


def rc_decision(panel: "_Panel", values: dict) -> tuple[bool, str | None]:
    """(known, reason): the RC guard's decision in the panel's newest result for exactly ``values``
    (``known`` False while it is for other values or not there yet)."""
    results, _busy = panel.worker.snapshot(panel.system)
    r = panel._fresh(results, "campbell", values)
    if r is None or r.error is not None or r.data is None:
        return False, None
    return True, r.data.get("rc_held_off")


class CampbellPanel(_Panel):
    def __init__(self, gui: viser.GuiApi, folder: Any, worker: Any):
        super().__init__(worker, "rotor")
        with folder:
            self.caption = gui.add_markdown(ANALYSING)
            self.image = gui.add_image(np.full((*IMAGE_PX, 3), 250, np.uint8), format="png",
                                       label="Campbell diagram: mode frequency vs rotor speed (red: conical, "
                                             "blue: cylindrical; o forward, × backward whirl; dashed: 1×, 2×, 3×)")
        self.shown_key: tuple | None = None

    def update(self, values: dict) -> None:
        results, _busy = self.worker.snapshot(self.system)
        r = results.get("campbell")
        self._set(self.caption, "content",
                  "**Campbell diagram** (as `maglev analyze` computes it)  \n"
                  + self._result_text(r, "campbell", values, lambda d: caption(d, r.seconds)), "caption")
        if r is not None and r.error is None and r.data is not None:
            self._set(self.image, "image", r.data["image"], "image")
            self.shown_key = r.values_key


__all__ = ["CampbellPanel", "caption"]
