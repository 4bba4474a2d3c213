"""A tab's timeline logic (app/timeline_panel.py) without a browser: the flags its callbacks set
are applied by the sim thread's update; replay advances the moment at rate × the wall clock;
a new speed continues from where it is; catching up with the present goes live; the slider is
seconds before the pause; the moment's values are the timeline's."""

from __future__ import annotations

import numpy as np
import pytest

from app.buffer import TraceBuffer
from app.timeline import Timeline
from app.timeline_panel import TabTimeline


class Handle:
    def __init__(self, **kw):
        self.__dict__.update(kw)
        self.cb = None

    def on_click(self, cb):
        self.cb = cb

    on_update = on_click

    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False

    def remove(self):
        self.removed = True


class Gui:
    def add_folder(self, *a, **kw):
        return Handle()

    def add_markdown(self, content):
        return Handle(content=content)

    def add_button(self, label, **kw):
        return Handle(label=label)

    def add_slider(self, label, lo, hi, step, value, **kw):
        return Handle(label=label, value=value)

    def add_dropdown(self, label, options, initial_value=None):
        return Handle(label=label, value=initial_value, options=options)

    def add_uplot(self, **kw):
        return Handle(data=kw["data"])


class Client:
    client_id = 1
    gui = Gui()


@pytest.fixture()
def tl():
    dt = 1e-3
    buf = TraceBuffer(5000)
    t = Timeline(buf, dt, span_s=60.0)
    k = np.arange(20_000)
    tr = {"t_s": k * dt, "ix_A": np.sin(k * dt), "iy_A": np.cos(k * dt), "x_um": 2 * k * dt, "y_um": 0 * k,
          "contact": ((k >= 17_000) & (k < 17_010)).astype(float)}
    buf.append(tr)
    t.record(tr)
    return t


def test_pause_jump_replay_and_live(tl):
    tab = TabTimeline(Client(), "bearing")
    tab.update(tl, 100.0)
    assert tab.t_view is None and "live" in tab.status.content
    tab.pause_b.cb(None)
    tab.update(tl, 100.0)
    assert tab.t_view == pytest.approx(19.999) and tab.anchor == tab.t_view
    tab.jump_b.cb(None)
    tab.update(tl, 101.0)
    assert tab.t_view == pytest.approx(17.0)
    assert "t = 17.00000 s" in tab.readout.content and f"ix_A = {np.sin(17.0):.6g}" in tab.readout.content
    assert tab.slider.value == pytest.approx(17.0 - 19.999, abs=1e-3)
    tab.replay_b.cb(None)                                    # at the default 0.1×
    tab.update(tl, 102.0)
    tab.update(tl, 112.0)
    assert tab.t_view == pytest.approx(18.0)                 # 10 s of wall clock at 0.1×
    tab.rate_dd.value = "1×"
    tab.rate_dd.cb(None)
    tab.update(tl, 113.0)
    assert tab.t_view == pytest.approx(18.1)                 # 1 s more at 0.1× until the change is applied
    tab.update(tl, 114.0)
    assert tab.t_view == pytest.approx(19.1)                 # then 1× from where it was
    tab.update(tl, 200.0)                                     # caught up with the present: live
    assert tab.t_view is None and tab.play is None


def test_the_slider_is_seconds_before_the_pause_and_clamped(tl):
    tab = TabTimeline(Client(), "bearing")
    tab.pause_b.cb(None)
    tab.update(tl, 0.0)
    tab.slider.value = -2.5
    tab.slider.cb(None)
    tab.update(tl, 0.0)
    assert tab.t_view == pytest.approx(19.999 - 2.5)
    assert "full rate" in tab.status.content                  # within the newest 5 s
    tab.slider.value = -12.0
    tab.slider.cb(None)
    tab.update(tl, 0.0)
    assert "envelope" in tab.status.content                   # beyond: 1 ms min/max bins
    tab.slider.value = -59.0
    tab.slider.cb(None)
    tab.update(tl, 0.0)
    assert tab.t_view == pytest.approx(0.0)                   # clamped to what is held
    tab.live_b.cb(None)
    tab.update(tl, 0.0)
    assert tab.t_view is None
