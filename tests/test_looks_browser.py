"""Issue 22 point 5 in a real browser at 1280×720: presentation mode in a teacher's way. Opening
the controls from their rail leaves the 3D view its width (the plots panel yields), the status
chips stay at the top of the plots panel while the charts scroll, the controls' labels are
≥ 14 px on one line, and every input label has ≥ 4.5:1 contrast (WCAG AA) against its effective
background in the four looks (normal / presentation × light / dark). Everything is read from
the page (bounding boxes, getComputedStyle); every wait polls a condition up to the ceiling."""

from __future__ import annotations

import pytest

from browsers import wait_until   # skips the module without Chromium

from app.presentation import CONTROLS_PX, LABEL_PX, VIEW_MIN_PX

LEFT, RIGHT = '[data-dock-region="left"]', '[data-dock-region="right"]'
#: the right region draws its handle only while its column is open (railed: a 36 px strip)
CONTROLS_OPEN = f"!!document.querySelector('{RIGHT} > [data-dock-region-handle]')"

#: the 3D view (the page's largest canvas) as left uncovered by the two docked regions (they
#: are drawn above it): its box, the regions' boxes and the visible stretch between them
VIEW_JS = f"""() => {{
  const box = e => {{ const r = e.getBoundingClientRect(); return {{left: r.left, right: r.right, width: r.width}}; }};
  const canvases = [...document.querySelectorAll('canvas')].map(c => [c, c.getBoundingClientRect()]);
  const [c, r] = canvases.reduce((a, b) => (b[1].width * b[1].height > a[1].width * a[1].height ? b : a));
  const left = box(document.querySelector('{LEFT}')), right = box(document.querySelector('{RIGHT}'));
  const lo = Math.max(r.left, left.right), hi = Math.min(r.right, right.left);
  return {{canvas: box(c), left, right, visible: Math.max(0, hi - lo)}};
}}"""

#: every input label of the page that is laid out: its text, font size, lines and contrast ratio
#: against the background it is drawn on (the first opaque one up its ancestors, the translucent
#: ones over it composited), WCAG 2 relative luminance
LABELS_JS = """(region) => {
  const rgba = s => { const m = s.match(/[\\d.]+/g).map(Number); return [m[0], m[1], m[2], m.length > 3 ? m[3] : 1]; };
  const over = (top, under) => { const a = top[3]; return [0, 1, 2].map(i => top[i] * a + under[i] * (1 - a)).concat([1]); };
  const lum = c => { const [r, g, b] = c.slice(0, 3).map(v => { v /= 255; return v <= 0.04045 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4; });
                     return 0.2126 * r + 0.7152 * g + 0.0722 * b; };
  const background = e => {
    const layers = [];
    for (let p = e; p; p = p.parentElement) {
      const c = rgba(getComputedStyle(p).backgroundColor);
      if (c[3] > 0) { layers.push(c); if (c[3] >= 1) break; }
    }
    let bg = layers.length && layers[layers.length - 1][3] >= 1 ? layers.pop() : [255, 255, 255, 1];
    while (layers.length) bg = over(layers.pop(), bg);
    return bg;
  };
  const root = region ? document.querySelector(region) : document;
  return [...root.querySelectorAll('[data-dock-region] label[for]')].filter(l => {
      const r = l.getBoundingClientRect(); return r.width > 0 && r.height > 0; }).map(l => {
    const s = getComputedStyle(l), bg = background(l), fg = over(rgba(s.color), bg);
    const [a, b] = [lum(fg), lum(bg)].sort((x, y) => y - x);
    return {text: l.textContent, px: parseFloat(s.fontSize), lines: new Set([...l.getClientRects()].map(q => Math.round(q.top))).size, tops: [...l.getClientRects()].map(q => q.top), width: l.getBoundingClientRect().width, box: l.parentElement.getBoundingClientRect().width,
            contrast: (a + 0.05) / (b + 0.05), color: s.color, background: 'rgb(' + bg.slice(0, 3).map(Math.round).join(',') + ')'};
  });
}"""


@pytest.fixture(scope="module")
def page(page_720):
    return page_720


def look(live, pg, present: bool, dark: bool) -> None:
    """Switch the page to a look (the checkboxes' requests) and wait until the page shows it."""
    server, dash = live
    dash.sim.command("present", present)
    dash.sim.command("dark", dark)
    scheme = "dark" if dark else "light"

    def shown() -> bool:
        width = pg.evaluate(f"() => document.querySelector('{LEFT}').getBoundingClientRect().width")
        return (pg.evaluate("() => document.documentElement.getAttribute('data-mantine-color-scheme')") == scheme
                and (width > 600) == present and pg.evaluate(f"() => {CONTROLS_OPEN}") != present)

    assert wait_until(shown), f"the page never showed present={present}, dark={dark}"


def open_controls(pg) -> None:
    """Open the controls from their rail, as a teacher does (its + button)."""
    pg.locator(f'{RIGHT} [aria-label="Expand column"]').first.click()
    assert wait_until(lambda: pg.evaluate(f"() => {CONTROLS_OPEN}")), "the controls did not open"
    # the column widens over a few frames once its handle is drawn: wait for its full width
    width = f"() => document.querySelector('{RIGHT}').getBoundingClientRect().width"
    assert wait_until(lambda: pg.evaluate(width) >= CONTROLS_PX - 1), pg.evaluate(width)


def close_controls(pg) -> None:
    pg.locator(f"{RIGHT} [data-dock-region-collapse]").first.click()
    assert wait_until(lambda: not pg.evaluate(f"() => {CONTROLS_OPEN}")), "the controls did not close"


def test_controls_opened_in_presentation_mode_leave_the_3d_view_its_width(live, page):
    """Fails on main: the 3D view 188 px wide between the 704 px plots panel and the controls."""
    look(live, page, present=True, dark=False)
    railed = page.evaluate(VIEW_JS)
    assert railed["visible"] >= VIEW_MIN_PX and railed["left"]["width"] > 600, railed   # two big charts
    open_controls(page)
    # the layout settles over a few frames: wait for the 3D view to be as wide as it will get
    assert wait_until(lambda: page.evaluate(VIEW_JS)["visible"] >= VIEW_MIN_PX - 1, 10), page.evaluate(VIEW_JS)
    v = page.evaluate(VIEW_JS)
    assert v["canvas"]["left"] >= v["left"]["right"] - 1 and v["canvas"]["right"] <= v["right"]["left"] + 1, v  # not under a panel
    assert v["right"]["width"] > 300, v                    # the controls really are open
    close_controls(page)
    assert wait_until(lambda: page.evaluate(f"() => document.querySelector('{LEFT}').getBoundingClientRect().width") > 600)


def test_status_chips_stay_in_view_when_the_plots_scroll(live, page):
    """Fails on main: the status line's copy scrolls away with the charts."""
    look(live, page, present=True, dark=False)
    # the status line's copy: the plots panel's paragraph that says "· running ·"
    find = f"""() => [...document.querySelectorAll('{LEFT} p')].find(p => p.textContent.includes('· running ·'))"""
    assert wait_until(lambda: page.evaluate(f"() => !!({find})()")), "no status line in the plots panel"
    # scroll the plots tab to its end (the spectrum, the orbit, the figures)
    scrolled = page.evaluate(f"""() => {{
      const v = ({find})().closest('.mantine-ScrollArea-viewport');
      v.scrollTop = v.scrollHeight; return v.scrollTop; }}""")
    assert scrolled > 500, scrolled
    where = f"""() => {{
      const s = ({find})(), r = s.getBoundingClientRect();
      const v = s.closest('.mantine-ScrollArea-viewport').getBoundingClientRect();
      const hit = document.elementFromPoint(r.left + 20, r.top + r.height / 2);
      return {{top: r.top, bottom: r.bottom, vtop: v.top, vbottom: v.bottom, on_top: !!hit && s.contains(hit)}}; }}"""
    assert wait_until(lambda: (lambda w: w["top"] >= w["vtop"] - 1 and w["bottom"] <= w["vbottom"] and w["on_top"])(
        page.evaluate(where)), 10), page.evaluate(where)
    page.evaluate(f"() => {{ ({find})().closest('.mantine-ScrollArea-viewport').scrollTop = 0; }}")


def test_controls_labels_14px_on_one_line_in_presentation_mode(live, page):
    """Fails on main: 12.95 px in a 7 em column, long labels on two or three lines."""
    look(live, page, present=True, dark=False)
    open_controls(page)
    try:
        # the column opens over a few frames (its width animates): a label measured mid-way wraps,
        # so wait (up to the ceiling) for every label to be laid out on one line, then assert
        wait_until(lambda: all(l["lines"] == 1 for l in page.evaluate(LABELS_JS, RIGHT)), 10)
        labels = page.evaluate(LABELS_JS, RIGHT)
        assert len(labels) >= 20, labels                       # machine, preset, speed, every parameter shown
        small = [(l["text"], l["px"]) for l in labels if l["px"] < LABEL_PX]
        wrapped = [(l["text"], l["lines"], l["tops"], l["width"], l["box"]) for l in labels if l["lines"] != 1]
        assert not small, f"labels under {LABEL_PX} px: {small}"
        assert not wrapped, f"labels on more than one line: {wrapped}"
    finally:
        close_controls(page)


@pytest.mark.parametrize("present", [False, True], ids=["normal", "presentation"])
@pytest.mark.parametrize("dark", [False, True], ids=["light", "dark"])
def test_input_labels_have_aa_contrast_in_every_look(live, page, present, dark):
    """Fails on main: Mantine's dimmed grey, 3.3:1 on the light panels and 4.0:1 on the dark."""
    look(live, page, present=present, dark=dark)
    if present:
        open_controls(page)
    try:
        labels = page.evaluate(LABELS_JS, None)
        assert len(labels) >= 20, labels
        low = [(l["text"], round(l["contrast"], 2), l["color"], l["background"]) for l in labels if l["contrast"] < 4.5]
        assert not low, f"labels under 4.5:1: {low[:5]} (of {len(low)})"
    finally:
        if present:
            close_controls(page)
        look(live, page, present=False, dark=False)
