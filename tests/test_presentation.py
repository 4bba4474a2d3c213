"""Presentation mode's restyling (app/presentation.py), without a browser: what is registered
while the mode is on (a machine's view built when it is first shown) takes its look at once."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

viser = pytest.importorskip("viser")

from app.presentation import Presentation, build_plot_panel  # noqa: E402


class _Requests:
    def command(self, kind, value=None):
        pass


@dataclass
class _Handle:
    order: float


class _Chart:
    def __init__(self, order: float):
        self.handle, self.big = _Handle(order), None

    def style(self, big: bool) -> None:
        self.big = big


def test_charts_and_figures_registered_in_presentation_mode_take_its_look():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        panel, plots, *_ = build_plot_panel(server)
        p = Presentation.build(server, panel, plots, _Requests(), present=False, dark=False)
        early, early_fig = _Chart(1.0), _Handle(0.5)
        p.register([early], [early_fig])
        p.apply(True)
        assert early.big is True and early_fig.order > 1.0
        late, late_fig = _Chart(7.0), _Handle(6.5)          # built later: higher orders
        p.register([late], [late_fig])
        assert late.big is True
        assert early_fig.order > 7.0 and late_fig.order > 7.0   # every figure below every chart
        p.apply(False)
        assert (early.big, late.big) == (False, False)
        assert (early_fig.order, late_fig.order) == (0.5, 6.5)   # back where they were
    finally:
        server.stop()
