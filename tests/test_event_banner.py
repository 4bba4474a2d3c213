"""Issue 8: the touchdown / saturation banner speaks about the present, in seconds, and clears."""

from app.event_banner import CLEAR_AFTER_S, EventBanner

DT = 5e-5


def _feed(b: EventBanner, t: float, touch: int, sat: int = 0) -> list:
    b.update(t, {"touchdown_samples": touch, "saturated_samples": sat}, DT)
    return b.lines(DT)


def test_now_then_past_then_cleared():
    b = EventBanner()
    assert _feed(b, 1.0, 0) == []
    # 600 samples (0.03 s) of contact arrive by t = 2.44 s
    lines = _feed(b, 2.44, 600)
    assert lines[0][0] == "now" and "in contact" in lines[0][1] and "t = 2.41 s" in lines[0][1]
    lines = _feed(b, 2.47, 600)
    assert lines == [("past", "touched down for 0.03 s at t = 2.41 s, levitating again")]
    assert _feed(b, 2.47 + 0.5 * CLEAR_AFTER_S, 600)[0][0] == "past"
    assert _feed(b, 2.47 + 1.1 * CLEAR_AFTER_S, 600) == []


def test_bounces_within_the_clear_time_are_one_episode():
    b = EventBanner()
    _feed(b, 1.0, 0)
    _feed(b, 1.1, 100)
    _feed(b, 1.2, 100)
    _feed(b, 1.3, 300)
    text = _feed(b, 1.4, 300)[0][1]
    assert f"for {300 * DT:.2f} s at t = 1.10 s" in text   # one episode of 300 samples


def test_saturation_is_reported_separately_and_reset_clears():
    b = EventBanner()
    _feed(b, 1.0, 0, 0)
    lines = _feed(b, 1.1, 0, 2000)
    assert lines == [("now", "amplifier at its current limit now (since t = 1.00 s, 0.10 s so far)")]
    # a reset: counters and time start again
    assert _feed(b, 0.0, 0, 0) == []


def test_brief_items_for_presentation_mode_name_the_event_and_its_time():
    b = EventBanner()
    _feed(b, 1.0, 0, 0)
    _feed(b, 2.44, 600, 2000)
    assert b.brief(DT) == [("now", "touchdown", "since t = 2.41 s"), ("now", "current limit", "since t = 2.34 s")]
    _feed(b, 2.47, 600, 2000)
    assert b.brief(DT) == [("past", "touched down", "for 0.03 s at t = 2.41 s"),
                           ("past", "saturated", "for 0.10 s at t = 2.34 s")]
    _feed(b, 2.47 + 1.1 * CLEAR_AFTER_S, 600, 2000)
    assert b.brief(DT) == []


def test_the_table_touches_its_stops_and_a_run_starts_at_zero():
    """The table has stops, not a backup bearing; contact from the first sample is "since
    t = 0.00 s", not "since t = -0.00 s"."""
    b = EventBanner("table")
    lines = _feed(b, 0.5, int(0.5 / DT) + 3)     # in contact since the run began (a heavy payload)
    assert lines[0] == ("now", "in contact with its stops now (since t = 0.00 s, 0.50 s so far)"), lines
    assert "backup bearing" in EventBanner("bearing").contact.now_text
