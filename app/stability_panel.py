"""The "stability (linear analysis)" panels: badge, k_g root locus, RC speed bands and warning,
and the stable range of each gain (and the speed) on its slider (:class:`TrackBands`, issue 21).

Built once on the main thread inside the view's ``analysis_folder``; from then on only the
sim thread calls :meth:`update` (from the view's publish), which reads the
:class:`~app.analysis_worker.AnalysisWorker`'s newest results and writes the handles when
their text changed. Every number shown is a field of a ``maglev_core.analysis`` result.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import viser

from maglev_core.bearing.params import SPACE as BEARING_SPACE

from .analysis_worker import AnalysisWorker, Result
from .labels import HELP_STYLE, chip, square
from .stability import cache_key, track_kind
from .text import error_line
from .tracks import band_text

_UNSET = object()
WARN = chip("orange", "WARNING")
#: status colours as HTML boxes (app/labels.py): emoji squares need an emoji font
ICON = {"stable": square("green"), "marginal": square("yellow"), "unstable": square("red")}
ANALYSING = "*analysing…* (linear analysis starting: python-control loads in a separate process)"


def badge_line(res: dict) -> str:
    return f"{ICON.get(res['level'], '')} **{res['level']}** — {res['detail']}"


def verdict_text(res: dict) -> str:
    """The bearing's one verdict: level and the reason that decides it, then the clearance
    margin, the warning before a setting or a switch-on touches down, and any note."""
    lines = [badge_line(res)]
    if res.get("clearance"):
        lines.append(f"Clearance: {res['clearance']}.")
    if res.get("warning"):
        lines.append(f"{WARN} **Expect touchdown:** {res['warning']}." if res.get("expect") == "touches down"
                     else f"{WARN} {res['warning']}.")
    elif res.get("forecast"):
        lines.append(f"Switch-on: {res['forecast']}.")
    if res.get("note"):
        lines.append(f"*{res['note']}.*")
    return "  \n".join(lines)


AXIS_NAMES = {"z": "heave z", "roll": "roll b·α", "pitch": "pitch a·β"}


def per_axis_lines(data: dict) -> str:
    return "\n".join(f"* {AXIS_NAMES[a]}: {badge_line(x)}" for a, x in data["axes"].items())


def in_bands(speed_hz: float, bands: list) -> bool:
    return any(lo <= speed_hz <= hi for lo, hi in bands)


def bands_text(bands: list) -> str:
    if not bands:
        speed = BEARING_SPACE["speed_hz"]
        return f"no rotor speed ({speed.low:g}–{speed.high:g} Hz)"
    return ", ".join(f"{_tenths(lo)}–{_tenths(hi)} Hz" for lo, hi in bands)


def _tenths(x: float) -> str:
    """A band edge to 0.1 Hz without a trailing ".0": "65.2", "400" (it read "400.0")."""
    return f"{x:.1f}".removesuffix(".0")


class _Panel:
    def __init__(self, worker: AnalysisWorker, system: str):
        self.worker, self.system = worker, system
        self._written: dict[str, Any] = {}

    def _set(self, handle: Any, attr: str, value: Any, tag: str) -> None:
        """Write a handle only when the value changed (``is`` for arrays: results are new objects)."""
        old = self._written.get(tag, _UNSET)
        same = old is value if isinstance(value, np.ndarray) else (old is not _UNSET and old == value)
        if not same:
            setattr(handle, attr, value)
            self._written[tag] = value

    def _result_text(self, r: Result | None, kind: str, values: dict, render: Any) -> str:
        """The text of a result: unavailable / analysing / error, or ``render(r.data)`` marked
        as updating while it belongs to older values."""
        if self.worker.fatal:
            return f"{chip('red', 'unavailable')} linear analysis unavailable: {self.worker.fatal}"
        restarting = self.worker.restarting
        if restarting:   # the watchdog is replacing a dead or stopped child (analysis_worker)
            return f"{chip('orange', 'analysis restarting')} {restarting}; the result follows in a few seconds"
        if r is None:
            return ANALYSING
        if r.error:
            return f"{chip('red', 'error')} analysis error: {error_line(r.error)}"
        text = render(r.data)
        if r.values_key != cache_key(kind, values):
            text += "\n\n*updating for the new values…*"
        return text

    def _fresh(self, results: dict, kind: str, values: dict) -> Result | None:
        r = results.get(kind)
        return r if r is not None and r.values_key == cache_key(kind, values) else None


class BearingStabilityPanel(_Panel):
    def __init__(self, gui: viser.GuiApi, folder: Any, worker: AnalysisWorker, speed_handle: Any,
                 speed_folder: Any, below: Any = None):
        super().__init__(worker, "bearing")
        with folder:
            self.badge = gui.add_markdown(ANALYSING)
            self.locus_caption = gui.add_markdown("")
            self.locus = gui.add_image(np.full((270, 360, 3), 250, np.uint8), format="png",
                                       label="k_g root locus (× = poles at the current k_g)")
        self.speed_handle = speed_handle
        self._speed_hint = speed_handle.hint
        with speed_folder:   # right below the speed's box (and its slider, ``below``)
            self.speed_line = gui.add_markdown("RC stable speeds: *analysing…*",
                                               order=(below if below is not None else speed_handle).order + 0.5)
        self.warning = self.speed_line    # the same line turns into the warning

    def update(self, values: dict) -> None:
        results, busy = self.worker.snapshot(self.system)
        self._badge(results, busy, values)
        self._locus(results, values)
        self._speed(results, values)

    def _badge(self, results: dict, busy: bool, values: dict) -> None:
        text = self._result_text(results.get("badge"), "badge", values, verdict_text)
        speed = self._speed_state(results, values)
        if speed is not None and speed[0]:
            text = speed[1] + "\n\n" + text
        self._set(self.badge, "content", "**Stability** (the sampled loop exactly as simulated)  \n" + text, "badge")

    def _locus(self, results: dict, values: dict) -> None:
        r = self._fresh(results, "locus", values) or results.get("locus")
        if r is None or r.error or r.data is None:
            return
        d = r.data
        self._set(self.locus, "image", d["image"], "locus_image")
        rng = results.get("kg_range")
        rng_ok = rng is not None and not rng.error and rng.values_key == cache_key("kg_range", values)
        if rng_ok and rng.data["range"] is not None:
            lo, hi = rng.data["range"]
            stable_txt = f"stable for {lo:.0f} < k_g < {hi:.1f}"
        elif d["unstable_from_kg"] is not None:
            stable_txt = f"first unstable grid gain {d['unstable_from_kg']:.0f}"
        else:
            stable_txt = "no unstable gain on the grid"
        kg = d["current_kg"]
        where = "inside" if d["current_stable"] else "**outside**"
        if d.get("drawn", True) and d["current_poles"]:
            slow = max(d["current_poles"], key=lambda p: p[0])
            tail = (f"; its slowest pole s = {slow[0]:.3g} {'+' if slow[1] >= 0 else '−'} "
                    f"j{abs(slow[1]):.3g} 1/s.")
        else:
            tail = (f". The locus is not drawn: {d.get('states', '?')} states at this speed "
                    "(inside/outside is the verdict's count).")
        text = (f"**k_g root locus** ({d['model']}, sampled): {stable_txt} V/(A·s). "
                f"Current k_g = {kg:g} is {where} the stable range{tail}")
        if r.values_key != cache_key("locus", values):
            text += " (updating…)"
        self._set(self.locus_caption, "content", text, "locus_caption")

    def _speed_state(self, results: dict, values: dict) -> tuple[bool, str, str] | None:
        """(warn?, warning text, band line) for the current speed, or None while unknown."""
        r = self._fresh(results, "bands", values)
        if r is None or r.error:
            return None
        bands = r.data["bands_hz"]
        speed = float(values["speed_hz"])
        rc_on = bool(values["enable_rc"])
        if r.data.get("why"):        # RC needs C_g: it is held off, nothing to warn about
            return False, "", f"RC: {r.data['why']}" + (" (RC is held off while C_g is off)" if rc_on else "")
        line = (f"RC (k_rc = {r.data['krc']:g}) is stable for **{bands_text(bands)}**"
                + ("" if rc_on else " (RC is off now)"))
        warn = rc_on and not in_bands(speed, bands)
        where = f"stable only for {bands_text(bands)}" if bands else \
            "stable at no rotor speed with these gains (the loop without RC is not stable either)"
        warning = (f"{WARN} **Warning: repetitive control is unstable at {speed:g} Hz** — {where}. "
                   "The setting is applied; expect the current and the orbit to grow until the backup "
                   "bearing catches the rotor.")
        return warn, warning, line

    def _speed(self, results: dict, values: dict) -> None:
        s = self._speed_state(results, values)
        if s is None:
            r = results.get("bands")
            text = "RC stable speeds: *analysing…*" if r is None or not r.error else \
                f"RC speed sweep failed: {error_line(r.error)}"
            hint = self._speed_hint
        else:
            warn, warning, line = s
            text = warning if warn else line
            hint = f"{self._speed_hint} {line.replace('**', '')}."
        self._set(self.speed_line, "content", text, "speed_line")
        self._set(self.speed_handle, "hint", hint, "speed_hint")

    @property
    def warning_shown(self) -> bool:
        return self.speed_line.content.startswith(WARN)


class TableStabilityPanel(_Panel):
    def __init__(self, gui: viser.GuiApi, folder: Any, worker: AnalysisWorker):
        super().__init__(worker, "table")
        with folder:
            self.badge = gui.add_markdown(ANALYSING)

    def update(self, values: dict) -> None:
        results, busy = self.worker.snapshot(self.system)
        text = self._result_text(results.get("table_badge"), "table_badge", values, per_axis_lines)
        self._set(self.badge, "content", "**Stability per axis** (base-gain PID, sampled; the fuzzy tuner "
                  "varies the gains around these)\n\n" + text, "badge")


def stable_between(unstable: list, low: float, high: float) -> list[list[float]]:
    """The stretches of ``low`` … ``high`` outside the ``unstable`` ones ([[lo, hi], …])."""
    bands, at = [], low
    for a, b in sorted(unstable):
        if a > at:
            bands.append([at, min(a, high)])
        at = max(at, b)
    if at < high:
        bands.append([at, high])
    return [b for b in bands if b[1] > b[0]]


class TrackBands(_Panel):
    """Marks at the edges of the stable range on each tracked slider and one line under it
    ("stable for k_g 0 … 914"), from the analysis child's newest result (:func:`app.stability.
    track_kind`); "updating…" while it belongs to older values. Built on the main thread, updated
    by the sim thread with the view's stability panel."""

    def __init__(self, gui: viser.GuiApi, worker: AnalysisWorker, system: str, controls: Any):
        super().__init__(worker, system)
        from .panels import group_folder

        self.items: dict[str, tuple[str, Any, Any]] = {}     # name -> (job, Track, line)
        for name, track in controls.tracks.items():
            kind = track_kind(system, name)
            if kind is None or name in controls.unavailable:
                continue
            with group_folder(controls, track.p.group):
                line = gui.add_html(self._html("stable range: *analysing…*"), order=track.slider.order + 0.25)
            self.items[name] = (kind, track, line)

    @staticmethod
    def _html(text: str) -> str:
        import html

        return f'<div style="{HELP_STYLE}">{html.escape(text).replace("*analysing…*", "<i>analysing…</i>")}</div>'

    def bands(self, results: dict, name: str, values: dict) -> tuple[list | None, bool]:
        """(stable bands of ``name``'s slider or None while unknown, for the current values?)."""
        kind = self.items[name][0]
        r = results.get(kind)
        if r is None or r.error or r.data is None:
            return None, False
        if "bands" in r.data:
            bands = r.data["bands"]
        elif "unstable_stretches_hz" in r.data:      # the rotor's Campbell grid: the speeds between
            p = self.items[name][1].p
            bands = stable_between(r.data["unstable_stretches_hz"], p.low, p.high)
        else:
            bands = [r.data["range"]] if r.data["range"] else []
        return bands, r.values_key == cache_key(kind, values)

    def update(self, values: dict) -> None:
        results, _ = self.worker.snapshot(self.system)
        for name, (kind, track, line) in self.items.items():
            bands, fresh = self.bands(results, name, values)
            r = results.get(kind)
            if bands is None:
                text = f"stable range not found: {r.error.strip().splitlines()[-1]}" if r is not None and r.error \
                    else "stable range: *analysing…*"
            else:
                text = band_text(track.p, bands) + ("" if fresh else " (updating…)")
                if self._written.get(f"marks:{name}", _UNSET) != bands:
                    track.mark(bands)
                    self._written[f"marks:{name}"] = bands
            self._set(line, "content", self._html(text), f"line:{name}")


__all__ = ["BearingStabilityPanel", "TrackBands", "TableStabilityPanel", "badge_line", "verdict_text", "in_bands", "bands_text"]
