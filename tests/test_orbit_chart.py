"""The plots panel's orbit chart (app/orbit_chart.py): its tick numbers are the view's, the
clearance circle is drawn where it is, the trail and the newest point are in the view, its
text is large enough, and bad samples never reach the picture."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from app import orbit_chart as oc

T = np.arange(0, 0.2, 5e-5)        # a 0.2 s window at 20 kHz


class _Handle:
    def __init__(self, image, label):
        self.image, self.label, self._data = image, label, None


class _Gui:
    def add_image(self, image, label, format):  # noqa: A002 - viser's name
        assert format == "png"
        return _Handle(image, label)


def circle(cx, cy, r, f_hz=200.0):
    return cx + r * np.cos(2 * np.pi * f_hz * T), cy + r * np.sin(2 * np.pi * f_hz * T)


def chart(**kw):
    return oc.OrbitScope(_Gui(), limit_um=1.2 * 150.0, **kw)


TEXT = oc.FRAME + 4          # palette indices from here on are text (the frame and ticks are lighter)


def ink_box(orbit, box, around=2):
    """The box of the text-coloured pixels near a label's box (``around`` px more each side)."""
    x0, y0, x1, y1 = (int(round(v)) for v in box)
    region = orbit.pixels[y0 - around:y1 + around + 1, x0 - around:x1 + around + 1]
    rows, cols = np.nonzero((region >= TEXT) & (region < oc.N_GREY))
    return x0 - around + cols.min(), y0 - around + rows.min(), x0 - around + cols.max(), y0 - around + rows.max()


def ink_rows(orbit, box) -> int:
    """Rows of text-coloured pixels inside a label's box: the drawn glyphs' height (the box
    holds greys only: text, nothing of the trail or the circle)."""
    x0, y0, x1, y1 = (int(round(v)) for v in box)
    region = orbit.pixels[y0:y1 + 1, x0:x1 + 1]
    assert (region < oc.N_GREY).all()
    return int((region >= TEXT).any(axis=1).sum())


def labels(orbit, axis):
    return [(v, t, box) for a, v, t, box in orbit.tick_labels if a == axis]


@pytest.mark.parametrize("big", [False, True])
def test_tick_numbers_are_the_views_numbers_around_an_off_centre_orbit(big):
    """A 5 µm orbit around x = y = 70 µm: the view is ±10 µm around 70, and the ticks read
    60 … 80 in a 1-2-5 step, each written under (beside) the pixel of its value."""
    orbit = chart()
    orbit.style(big)
    orbit.update(*circle(70.0, 70.0, 5.0))
    assert orbit.center_um == (70.0, 70.0) and orbit.limit_um == 10.0
    for axis in "xy":
        ticks = labels(orbit, axis)
        values = [v for v, _, _ in ticks]
        assert "70" in [t for _, t, _ in ticks] and min(values) >= 60 and max(values) <= 80
        assert len(values) >= 3
        step = values[1] - values[0]
        assert step / 10 ** np.floor(np.log10(step)) in (1.0, 2.0, 5.0)
        for v, t, box in ticks:
            assert float(t.replace(oc.MINUS, "-")) == pytest.approx(v)
            x0, y0, x1, y1 = ink_box(orbit, box)             # where the number was drawn
            col, row = orbit.to_px(v, v)
            if axis == "x":          # centred under its tick, below the plotting area
                assert abs((x0 + x1) / 2 - col) <= 1.5 and y0 > orbit.top + orbit.plot_px
            else:                    # beside its tick, left of the plotting area
                assert abs((y0 + y1) / 2 - row) <= 1.5 and x1 < orbit.left
            assert 0 <= x0 and x1 <= orbit.size[0] and 0 <= y0 and y1 <= orbit.size[1]   # not clipped
    # the trail is drawn in the view where the orbit is: its leftmost pixel at x = 65 µm
    blue = np.argwhere(orbit.pixels == oc.BLUE)
    assert blue[:, 1].min() == pytest.approx(orbit.to_px(65.0, 0)[0], abs=2)
    assert (orbit.pixels == oc.BLACK).sum() > 0                   # the newest point


@pytest.mark.parametrize("big, font_px, digit_px", [(False, 13, 9), (True, 16, 11)])
def test_text_is_large_enough(big, font_px, digit_px):
    """Tick numbers and axis titles at ≥ 13 px (normal) / ≥ 16 px (presentation); the drawn
    digits are as tall as those of a CSS font of that size (≈ 0.73 em)."""
    orbit = chart()
    orbit.style(big)
    orbit.update(*circle(60.0, 60.0, 5.0))
    assert orbit.look.font_px >= font_px
    for _, _, t, box in orbit.tick_labels:
        assert ink_rows(orbit, box) >= digit_px, t
    assert orbit.size[0] <= (381 if not big else 681)       # shown 1:1 in the plots panel at 1280×720


def test_a_tiny_view_has_decimals_and_a_full_view_round_numbers():
    orbit = chart()
    orbit.update(*circle(60.0, 60.0, 0.02))                 # ±0.05 µm around 60
    xs = [t for _, t, _ in labels(orbit, "x")]
    assert orbit.limit_um == pytest.approx(0.05) and "60.00" in xs and all(t.startswith(("59.9", "60.0")) for t in xs)
    orbit.update(*circle(0.0, 0.0, 400.0))                  # touchdown-size: the whole clearance
    xs = [t for _, t, _ in labels(orbit, "x")]
    assert orbit.limit_um == pytest.approx(180.0) and orbit.center_um == (0.0, 0.0)
    assert "0" in xs and oc.MINUS + "100" in xs and "100" in xs
    assert oc.tick_text(-1e-13, 0.02) == "0" and oc.tick_text(-0.5, 0.5) == oc.MINUS + "0.5"


def red_radii(orbit):
    """World radius (µm) of every pixel of the clearance colour."""
    rows, cols = np.nonzero((orbit.pixels >= oc.RED0 + oc.N_RED // 2) & (orbit.pixels < oc.RED0 + oc.N_RED))
    cx, cy = orbit.center_um
    s = orbit.px_per_um()
    x = cx - orbit.limit_um + (cols + 0.5 - orbit.left) / s
    y = cy + orbit.limit_um - (rows + 0.5 - orbit.top) / s
    return np.hypot(x, y), s


@pytest.mark.parametrize("big", [False, True])
def test_the_clearance_circle_is_drawn_at_its_radius(big):
    orbit = chart()
    orbit.style(big)
    orbit.update(*circle(0.0, 0.0, 400.0))                  # the whole clearance in view
    r, s = red_radii(orbit)
    assert len(r) > 0.9 * 2 * np.pi * 150.0 * s             # all the way round
    assert np.all(np.abs(r - 150.0) * s <= 2.0)             # at 150 µm, within 2 px
    orbit.update(*circle(105.0, 105.0, 3.0))                # zoomed where the circle passes (106, 106)
    assert orbit.center_um == (105.0, 105.0) and orbit.limit_um == 5.0
    r, s = red_radii(orbit)
    assert len(r) > 0.8 * orbit.plot_px and np.all(np.abs(r - 150.0) * s <= 2.0)
    orbit.update(*circle(60.0, 60.0, 1.0))                  # ±2 µm around 60: the circle is far away
    assert orbit.limit_um <= 2.0 and orbit.center_um == (60.0, 60.0)
    assert len(red_radii(orbit)[0]) == 0


def test_the_view_keeps_still_and_the_label_says_the_scale():
    orbit = chart()
    orbit.update(*circle(60.0, 60.0, 1.0))
    assert "±2 µm" in orbit.handle.label and "x = 60" in orbit.handle.label and "clearance 150 µm" in orbit.handle.label
    label, ticks = orbit.handle.label, orbit.tick_labels
    orbit.update(*circle(60.2, 60.0, 1.1))                  # small change: the view stays (no breathing)
    assert orbit.handle.label == label and orbit.tick_labels == ticks


def test_the_sent_png_is_the_drawn_image_and_presentation_mode_redraws_it_larger():
    orbit = chart()
    orbit.update(*circle(60.0, 60.0, 5.0))
    sent = np.asarray(Image.open(io.BytesIO(orbit.handle._data)).convert("RGB"))
    assert np.array_equal(sent, orbit.image) and sent.shape[:2] == orbit.size[::-1]
    small = orbit.size
    orbit.style(True)                                       # redrawn at once, from the last window
    big = np.asarray(Image.open(io.BytesIO(orbit.handle._data)).convert("RGB"))
    assert big.shape[1] > 1.4 * small[0] and (orbit.pixels == oc.BLUE).any()


def test_bad_samples_are_not_drawn_and_never_reach_the_numbers():
    orbit = chart()
    x, y = circle(60.0, 60.0, 5.0)
    x[::7] = np.nan
    y[::11] = np.inf
    orbit.update(x, y)
    assert orbit.center_um == (60.0, 60.0) and np.isfinite(orbit.limit_um)
    texts = [t for _, _, t, _ in orbit.tick_labels] + [orbit.handle.label]
    assert not [t for t in texts if "nan" in t.lower() or "inf" in t.lower()]
    orbit.update(np.full(10, np.nan), np.full(10, np.nan))  # nothing finite: the view, no trail
    assert not (orbit.pixels == oc.BLUE).any() and np.isfinite(orbit.limit_um)
    orbit.update(np.zeros(0), np.zeros(0))


def test_the_dark_theme_is_the_same_picture_in_the_dark_palette():
    orbit = chart()
    orbit.update(*circle(60.0, 60.0, 5.0))
    light, pixels = orbit.image, orbit.pixels.copy()
    orbit.set_dark(True)                                    # app/presentation.py, on the theme's change
    sent = np.asarray(Image.open(io.BytesIO(orbit.handle._data)).convert("RGB"))
    assert np.array_equal(orbit.pixels, pixels) and np.array_equal(sent, orbit.image)
    assert tuple(sent[0, 0]) == (36, 36, 36) and tuple(light[0, 0]) == (255, 255, 255)
    _, _, _, box = orbit.tick_labels[0]
    x0, y0, x1, y1 = (int(round(v)) for v in box)
    assert sent[y0:y1 + 1, x0:x1 + 1].max() > 200          # the numbers light on dark
