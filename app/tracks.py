"""Slider tracks beside the typed number boxes: drag to explore, exact when typed (issue 21).

Every float parameter with a finite range gets, under its number box (:mod:`app.number_input`,
parsed on the server), a slider over the *track position* 0 … ``TRACK_STEPS``; the position is
mapped to the value by the parameter's own scale (:meth:`maglev_core.params.Param.track_value`:
linear, or logarithmic as declared or derived from the range), so the CLI, the docs and the
slider read one declaration. The two stay in sync:

* dragging (or an arrow key) moves the position; the value at that position
  (:meth:`~maglev_core.params.Param.at_position`, rounded to read well) goes into the box, and
  the box's callback queues it, exactly what is shown;
* a typed value is taken as typed (``6.2e-4`` → 0.00062) and puts the thumb at the nearest
  position; a refused one never moves either (the guard snaps the box back);
* the server moving a thumb (to mirror the box) is not a user's change: it queues nothing.

viser's slider draws its own number box beside the track; it would show the *position*, so
:data:`TRACK_CSS` hides it for these sliders (they have an empty label, the only sliders that
do). The stable range of a gain (the analysis child's result, :mod:`app.stability`) is drawn
as marks on the track and as one line under it (:func:`band_text`).
"""

from __future__ import annotations

import threading
from typing import Any, Callable

from maglev_core.params import TRACK_STEPS, Param, ParamError

from . import number_input, viser_private

#: the label of a track slider (none: the number box above it carries the label)
TRACK_LABEL = ""
#: viser's slider shows its value in a box beside the track; for a track that is the position,
#: not the value, so it is hidden for the track sliders (empty label). Static CSS through viser's
#: own HTML element: no script.
_TRACK = ".mantine-Flex-root:has(> div > p > label:empty)"
TRACK_CSS = (f"<style>{_TRACK} .mantine-NumberInput-root{{display:none}}"
             f"{_TRACK} .mantine-Slider-root{{margin-bottom:0.9rem}}</style>")   # room for the mark labels
#: a band edge gets a label on the track only this far (positions) from the ends and other labels
LABEL_SPACING = 160


def short(x: float) -> str:
    """A value as a mark or a band line shows it: 3 significant digits, without an exponent
    from 1e-4 to 1e6 (``914``, ``0.00012``, ``20000``), else ``5e8``."""
    n = float(f"{x:.3g}")
    if n == 0 or 1e-4 <= abs(n) < 1e6:
        return f"{n:f}".rstrip("0").rstrip(".")
    mant, exp = f"{n:.3g}".split("e")
    return f"{mant}e{int(exp)}"


def band_edges(bands: list) -> list[float]:
    return [x for lo_hi in bands for x in lo_hi]


def track_marks(p: Param, bands: list | None = None) -> tuple:
    """Marks of ``p``'s track: its range's ends (labelled with their values) and, given the
    stable ``bands`` ([[lo, hi], …]), every edge that is a boundary (not a track end), labelled
    where there is room."""
    marks = [(0, short(p.low)), (TRACK_STEPS, short(p.high))]
    labelled = [0.0, float(TRACK_STEPS)]
    for edge in band_edges(bands or []):
        if edge <= p.low or edge >= p.high:
            continue      # a band that runs to the track's end has no boundary there
        pos = p.track_position(edge)
        if all(abs(pos - q) >= LABEL_SPACING for q in labelled):
            marks.append((pos, short(edge)))
            labelled.append(pos)
        else:
            marks.append(pos)
    return tuple(marks)


def band_text(p: Param, bands: list | None) -> str:
    """One line under the track: where the loop as simulated is stable along this parameter with
    the others as set ("stable for k_g 0 … 914"), or that no boundary is in the slider's range."""
    name = p.symbol or p.name
    unit = f" {p.unit}" if p.unit else ""
    if bands is None:
        return ""
    if not bands:
        return f"unstable for every {name} on the slider ({short(p.low)} … {short(p.high)}{unit})"
    if len(bands) == 1 and bands[0][0] <= p.low and bands[0][1] >= p.high:
        return f"stable for every {name} on the slider: no boundary in its range ({short(p.low)} … {short(p.high)}{unit})"
    parts = ", ".join(f"{short(lo)} … {short(hi)}" for lo, hi in bands)
    ends = [f"none below {short(p.low)}" for lo, _ in bands[:1] if lo <= p.low and p.low > 0]
    ends += [f"no boundary up to the slider's end, {short(p.high)}" for _, hi in bands[-1:] if hi >= p.high]
    return f"stable for {name} {parts}{unit}" + (f" ({'; '.join(ends)})" if ends else "")


def track_check(p: Param) -> Callable[[Any], str | None]:
    """The guard's check for a track: a whole position whose value the parameter takes."""
    def check(position: Any) -> str | None:
        if isinstance(position, bool) or not isinstance(position, (int, float)) or position != int(position):
            return f"{position!r} is not a slider position"
        try:
            p.coerce(p.at_position(int(position)))
        except ParamError as exc:
            return str(exc)
        return None
    return check


class Track:
    """One parameter's slider, tied to its number box ``box`` (whose callback queues the value)."""

    def __init__(self, gui: Any, p: Param, value: Any, box: Any, lock: threading.Lock, hint: str):
        self.p, self.box, self._lock = p, box, lock
        self.slider = gui.add_slider(TRACK_LABEL, 0, TRACK_STEPS, 1, p.nearest_position(value),
                                     marks=track_marks(p), hint=hint)
        self.slider.on_update(self._dragged)
        box.on_update(self._typed)

    def _dragged(self, event: Any) -> None:
        if event.client is None:
            return             # the server put the thumb where the box is: nothing to queue
        with self._lock:       # callbacks run in a thread pool: the newest position wins, in order
            self.box.value = number_input.shown(self.p.at_position(int(self.slider.value)))

    def _typed(self, event: Any) -> None:
        try:
            value = self.p.coerce(self.box.value)
        except ParamError:
            return             # never happens behind the guard; the box keeps what it shows
        self.show(value)

    def show(self, value: Any) -> None:
        """Put the thumb at ``value`` (the server's doing: its callback queues nothing)."""
        pos = self.p.nearest_position(value)
        if int(self.slider.value) != pos:
            self.slider.value = pos

    def mark(self, bands: list | None) -> None:
        """Draw the stable ``bands`` on the track (sim thread)."""
        viser_private.set_slider_marks(self.slider, track_marks(self.p, bands))


__all__ = ["TRACK_CSS", "Track", "band_text", "track_check", "track_marks", "short"]
