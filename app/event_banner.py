"""The touchdown and saturation banner: about the present, in seconds (issue 8).

A simulator's status counts samples in contact with the backup bearing / stop
(``touchdown_samples``) and samples with the amplifier at its current limit
(``saturated_samples``) since the last reset. :class:`EpisodeTracker` turns such a counter,
read at every status update, into episodes: *now* while the counter grows, then *past*
("touched down for 0.03 s at t = 2.41 s, levitating again") until the run has been free of
it for :data:`CLEAR_AFTER_S` simulated seconds, then nothing. Episodes that follow one
another within that time are one episode (a rotor bouncing on the backup bearing).
No viser here; the dashboard turns the text into its status line.
"""

from __future__ import annotations

from dataclasses import dataclass

#: a past episode is shown until the run has been free of it this long (simulated s)
CLEAR_AFTER_S = 2.0


@dataclass
class Episode:
    start_t_s: float
    last_t_s: float
    samples: int


class EpisodeTracker:
    """One counter (contact or saturation samples) → the present state, in seconds."""

    def __init__(self, now_text: str, past_text: str, after_text: str, clear_after_s: float = CLEAR_AFTER_S):
        self.now_text, self.past_text, self.after_text = now_text, past_text, after_text
        self.clear_after_s = clear_after_s
        self.reset()

    def reset(self) -> None:
        self._count: int | None = None
        self._t: float | None = None
        self.episode: Episode | None = None
        self.active = False

    def update(self, t_s: float, count: int | None, dt_s: float) -> None:
        """The counter's value at simulated time ``t_s`` (sample period ``dt_s``)."""
        if count is None:
            return
        if self._count is None or count < self._count or (self._t is not None and t_s < self._t):
            # first reading, or the run was reset: start afresh
            self._count, self._t, self.episode, self.active = count, t_s, None, False
            if count > 0:
                self.episode = Episode(max(0.0, t_s - count * dt_s), t_s, count)   # a run starts at 0
                self.active = True
            return
        grew = count - self._count
        if grew > 0:
            ep = self.episode
            if ep is None or t_s - ep.last_t_s > self.clear_after_s:
                # started at most `grew` samples ago, after the previous reading
                self.episode = Episode(max(self._t, t_s - grew * dt_s), t_s, grew)
            else:
                ep.samples += grew
                ep.last_t_s = t_s
            self.active = True
        else:
            self.active = False
            if self.episode is not None and t_s - self.episode.last_t_s > self.clear_after_s:
                self.episode = None
        self._count, self._t = count, t_s

    def text(self, dt_s: float) -> str | None:
        """The banner text, or None when there is nothing to say."""
        when = self.when(dt_s)
        if when is None:
            return None
        if self.active:
            return f"{self.now_text} ({when})"
        return f"{self.past_text} {when}, {self.after_text}"

    def when(self, dt_s: float, brief: bool = False) -> str | None:
        """"since t = 2.41 s, 30.0 ms so far" (``brief``: "since t = 2.41 s") while it lasts,
        then "for 0.03 s at t = 2.41 s"."""
        ep = self.episode
        if ep is None:
            return None
        if brief and self.active:
            return f"since t = {ep.start_t_s:.2f} s"
        secs = ep.samples * dt_s
        dur = f"{secs * 1e3:.1f} ms" if secs < 0.01 else f"{secs:.2f} s"
        return f"since t = {ep.start_t_s:.2f} s, {dur} so far" if self.active else f"for {dur} at t = {ep.start_t_s:.2f} s"


#: what a machine touches down on (the table has stops, not a backup bearing)
CONTACT_WITH = {"table": "its stops"}


class EventBanner:
    """Contact and saturation of one run of ``system``, from its simulator's status counters."""

    def __init__(self, system: str = "bearing"):
        where = CONTACT_WITH.get(system, "the backup bearing")
        self.contact = EpisodeTracker(f"in contact with {where} now", "touched down",
                                      "levitating again")
        self.saturation = EpisodeTracker("amplifier at its current limit now", "amplifier saturated",
                                         "within its limit again")

    def reset(self) -> None:
        self.contact.reset()
        self.saturation.reset()

    def update(self, t_s: float, status: dict, dt_s: float) -> None:
        self.contact.update(t_s, status.get("touchdown_samples"), dt_s)
        self.saturation.update(t_s, status.get("saturated_samples"), dt_s)

    def brief(self, dt_s: float) -> list[tuple[str, str, str]]:
        """[(kind, what, when)], one short item per episode, contact first (presentation mode)."""
        out = []
        for tr, now, past in ((self.contact, "touchdown", "touched down"),
                              (self.saturation, "current limit", "saturated")):
            when = tr.when(dt_s, brief=True)
            if when is not None:
                out.append(("now", now, when) if tr.active else ("past", past, when))
        return out

    def lines(self, dt_s: float) -> list[tuple[str, str]]:
        """[(kind, text)] with kind "now" or "past", contact first."""
        out = []
        for tr in (self.contact, self.saturation):
            t = tr.text(dt_s)
            if t is not None:
                out.append(("now" if tr.active else "past", t))
        return out
