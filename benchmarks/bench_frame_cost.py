"""What a 3D frame costs, part by part (not a test): one headless Chromium on the running bearing.

With software WebGL (SwiftShader, ``--disable-gpu``, as on a laptop without GPU) a frame of the
3D view is drawn on the CPU by Chromium's GPU process while the page's main thread waits for
it, and viser keeps drawing frames while the scene changes (the rotor turns 30 times a
second). So the figure that matters is **GPU-process CPU per 3D frame**: CPU time, so it
depends much less on what else runs on the machine than frames per second do. Each step
hides (scene node ``visible``) or changes one part of the scene, measures for ``--seconds``,
and puts it back; the page counts its 3D frames (three.js clears the colour buffer once per
frame) and its draw calls and vertices per frame (WebGL calls, counted in the page).

    python benchmarks/bench_frame_cost.py [--seconds 4] [--repeats 1] [--steps baseline,empty]
        [--msaa]     # the page with viser's 4x MSAA (as before app/software_gl.py turned it off)
        [--present]  # presentation mode at 1280x720 (else 1400x1000, plots tab)

Prints one row per step: 3D frames/s, page animation frames/s, share of time in long tasks,
GPU-process and renderer CPU per 3D frame, draw calls and vertices per frame, the canvas size.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_dashboard as B  # noqa: E402
from playwright.sync_api import sync_playwright  # noqa: E402

#: WebGL calls counted in the page (installed before viser's script)
COUNT_JS = """(() => {
  window.__gl = {clear: 0, draw: 0, verts: 0};
  for (const C of [WebGL2RenderingContext, WebGLRenderingContext]) {
    const P = C.prototype;
    const wrap = (n, f) => { const o = P[n]; if (o) P[n] = function (...a) { f(a); return o.apply(this, a); }; };
    wrap('clear', a => { if (a[0] & 0x4000) window.__gl.clear++; });
    wrap('drawElements', a => { window.__gl.draw++; window.__gl.verts += a[1]; });
    wrap('drawArrays', a => { window.__gl.draw++; window.__gl.verts += a[2]; });
    wrap('drawElementsInstanced', a => { window.__gl.draw++; window.__gl.verts += a[1] * a[4]; });
    wrap('drawArraysInstanced', a => { window.__gl.draw++; window.__gl.verts += a[2] * a[3]; });
  }
})();"""
#: viser's default multisampling back (app/software_gl.py turns it off on software WebGL)
MSAA_JS = """(() => { const g = HTMLCanvasElement.prototype.getContext;
  HTMLCanvasElement.prototype.getContext = function (t, a) {
    if (t === 'webgl2' || t === 'webgl') a = Object.assign({}, a || {}, {antialias: true});
    return g.call(this, t, a); }; })();"""
MEASURE_JS = """async (secs) => {
  const g0 = {...window.__gl}, lt0 = window.__lt; let frames = 0, run = true;
  const f = () => { frames++; if (run) requestAnimationFrame(f); }; requestAnimationFrame(f);
  const t0 = performance.now(); await new Promise(r => setTimeout(r, secs * 1000)); run = false;
  const dt = (performance.now() - t0) / 1000, g = window.__gl, n = g.clear - g0.clear;
  const c = [...document.querySelectorAll('canvas')].filter(c => !c.closest('.uplot'))
    .sort((a, b) => b.width * b.height - a.width * a.height)[0];
  return {raf: frames / dt, long: (window.__lt - lt0) / 1000 / dt, f3d: n / dt, n3d: n,
          draws: (g.draw - g0.draw) / Math.max(n, 1), verts: (g.verts - g0.verts) / Math.max(n, 1),
          canvas: c ? [c.width, c.height] : null};
}"""


def steps(root: str):
    """(name, change, undo) for each part of the scene."""
    def nodes(handles, prefixes):
        return [h for n, h in list(handles.items()) if any(n.startswith(root + p) for p in prefixes)]

    def hide(*prefixes):
        def on(h):
            for x in nodes(h, prefixes):
                x.visible = False

        def off(h):
            for x in nodes(h, prefixes):
                x.visible = not x.name.endswith(("push_arrow", "detail/clearance"))
        return on, off

    def opacity(value):
        def set_(h, stator, pm):
            for n, x in h.items():
                if n.startswith(root) and n.endswith("/stator"):
                    x.opacity = stator
                if n.startswith(root) and n.endswith("/pm_ring"):
                    x.opacity = pm
        return (lambda h: set_(h, value, value)), (lambda h: set_(h, 0.3, 0.5))

    nothing = (lambda h: None, lambda h: None)
    return {
        "baseline": nothing,
        "no orbit inset": hide("/orbit_inset"),
        "no orbit detail": hide("/orbit_inset/detail"),
        "no scene labels": hide("/orbit_inset/label", "/orbit_inset/detail/label"),
        "no trails": hide("/orbit_inset/trail", "/orbit_inset/detail/trail"),
        "stator+pm opaque": opacity(None),
        "no stator/pm ring": hide("/left/stator", "/right/stator", "/left/pm_ring", "/right/pm_ring"),
        "no coils": hide("/left/coil", "/right/coil"),
        "no rotor": hide("/rotor"),
        "no stators/poles/coils/sensors/backups": hide("/left", "/right"),
        "empty scene": hide(""),
    }


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--steps", default="")
    ap.add_argument("--msaa", action="store_true")
    ap.add_argument("--present", action="store_true")
    args = ap.parse_args()
    from app.server import shutdown, start

    server, dash = start(port=B.free_port(), present=args.present)
    table = steps("/bearing")
    order = args.steps.split(",") if args.steps else list(table)
    handles = server.scene._handle_from_node_name   # every scene node by name (viser's own map)
    view = {"width": 1280, "height": 720} if args.present else {"width": 1400, "height": 1000}
    print(f"load average {os.getloadavg()[0]:.1f}; {'4x MSAA' if args.msaa else 'MSAA as app/software_gl.py sets it'}; "
          f"{view['width']}x{view['height']}{' presentation mode' if args.present else ''}")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=B.ARGS)
        pg = browser.new_page(viewport=view)
        pg.add_init_script(B.INIT_JS + COUNT_JS + (MSAA_JS if args.msaa else ""))
        pg.goto(f"http://127.0.0.1:{server.get_port()}/")
        pg.get_by_text("· running ·").first.wait_for(timeout=120000)
        if not args.present:
            pg.get_by_role("tab", name="plots").click()
        time.sleep(4.0)
        for _ in range(args.repeats):
            for name in order:
                on, off = table[name]
                on(handles)
                time.sleep(1.0)
                c0 = B.chromium_cpu_s()
                m = pg.evaluate(MEASURE_JS, args.seconds)
                c1 = B.chromium_cpu_s()
                off(handles)
                n = max(m["n3d"], 1)
                gpu = 1000 * (c1.get("gpu", 0) - c0.get("gpu", 0)) / n
                ren = 1000 * (c1.get("renderer", 0) - c0.get("renderer", 0)) / n
                print(f"{name:44s} 3D {m['f3d']:5.1f}/s  rAF {m['raf']:5.1f}/s  long tasks {100 * m['long']:3.0f} %  "
                      f"GPU process {gpu:5.1f} ms/frame  renderer {ren:5.1f} ms/frame  draws {m['draws']:3.0f}  "
                      f"vertices {m['verts']:6.0f}  canvas {m['canvas']}  load {os.getloadavg()[0]:.1f}", flush=True)
                time.sleep(0.3)
        browser.close()
    shutdown(server, dash)
    return 0


if __name__ == "__main__":
    sys.exit(main())
