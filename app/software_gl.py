"""What the page does when its WebGL is software-rendered (a lecture-hall laptop without GPU).

viser's client tells software WebGL by the renderer string (``SwiftShader``, ``llvmpipe``,
``softpipe``, ``software``; its ``BrowserWarning.tsx``) and then shows an orange notification,
"Software WebGL rendering detected", with ``autoClose: false``: it covers the top of the 3D
view, the orbit inset's label with it, until the user closes it. viser has no option for it.
:data:`CLIENT_JS` is a small script the served page runs before viser's own (``app/startup.py``
puts it into the page), and only when the same test finds software WebGL:

* **no multisampling** for WebGL contexts (``antialias: false``). With SwiftShader, a frame of
  this dashboard's 3D view cost 60–79 ms of the GPU process's CPU with viser's default 4×
  MSAA and 39–49 ms without (``benchmarks/bench_dashboard.py``, three runs; docs/dashboard.md,
  *Measured*): the whole page waits for each frame, so this is the largest single saving
  there is. Edges are drawn aliased; on a GPU nothing changes.
* viser's notification is **closed** when first seen (:data:`NOTICE_S`; its own close button, so
  viser's state stays consistent), and a one-line note stays at the bottom of the 3D view,
  clear of the orbit labels at its top: the user still learns that rendering is software.

Written by hand: it is browser-side behaviour viser does not expose; it only reads the same
renderer string viser reads.
"""

from __future__ import annotations

#: seconds viser's "Software WebGL rendering detected" notification stays before it is closed:
#: none (it is closed when first seen, within the 0.25 s poll); for 6 s it covered the orbit
#: inset's label at the top of the 3D view, and the note below says the same
NOTICE_S = 0.0
#: the line left in the 3D view once the notification is closed
NOTE = "software WebGL (no GPU): 3D drawn without antialiasing"

CLIENT_JS = """<script>(() => {
  const getContext = HTMLCanvasElement.prototype.getContext;
  let software = null;     // decided when the page first asks for WebGL (not at its first paint)
  const detect = () => {
    if (software !== null) return software;
    let renderer = "";
    try {
      const c = document.createElement("canvas");
      const gl = getContext.call(c, "webgl2") || getContext.call(c, "webgl");
      const info = gl && gl.getExtension("WEBGL_debug_renderer_info");
      if (info) renderer = String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL) || "");
      const lose = gl && gl.getExtension("WEBGL_lose_context");
      if (lose) lose.loseContext();
    } catch (e) {}
    software = /swiftshader|llvmpipe|softpipe|software/i.test(renderer);
    window.__maglevSoftwareGL = software;
    if (software) watchNotice();
    return software;
  };
  HTMLCanvasElement.prototype.getContext = function (type, attrs) {
    if ((type === "webgl2" || type === "webgl") && detect()) attrs = Object.assign({}, attrs || {}, {antialias: false});
    return getContext.call(this, type, attrs);
  };
  const watchNotice = () => {
    const t0 = performance.now();
    const poll = setInterval(() => {
      const title = [...document.querySelectorAll(".mantine-Notification-title")]
        .find(e => e.textContent.includes("Software WebGL rendering detected"));
      if (!title && performance.now() - t0 > 120000) clearInterval(poll);
      if (!title) return;
      clearInterval(poll);
      window.__maglevNoticeSeen = performance.now();
      setTimeout(() => {
        const root = title.closest(".mantine-Notification-root");
        const left = root ? root.getBoundingClientRect().left : 16;   // viser puts it over the 3D view
        const close = root && root.querySelector("button");
        if (close) close.click();
        window.__maglevNoticeClosed = performance.now();
        const note = document.createElement("div");
        note.id = "maglev-software-gl";
        note.textContent = %(note)s;
        note.style.cssText = `position:fixed;left:${left}px;bottom:0.4em;font:13px system-ui,sans-serif;` +
          "color:rgba(128,128,128,0.95);pointer-events:none;z-index:1";
        document.body.appendChild(note);
      }, %(notice_ms)d);
    }, 250);
  };
})();</script>""" % {"note": repr(NOTE).replace("'", '"'), "notice_ms": int(1000 * NOTICE_S)}
