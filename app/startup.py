"""The first thing a browser sees: theme, title and "starting the simulator…".

Two layers, because viser's client itself needs 1.5–3 s of a core (its 0.8 MB script is
unpacked and run, then the page's whole state is replayed) before it draws anything, even
from an idle server (measured in headless Chromium, software WebGL, this 2-core machine):

* :class:`Splash` -- the page's HTML as the server sends it: viser's ``index.html`` with the
  Maglev Lab title and the current start-up state already in its ``<body>``, in the theme's
  colours, so the first paint (~0.1 s after the request) shows them. A few lines of script
  remove it as soon as viser's own panel shows the title. It is served in front of viser's
  static file server through the same ``process_request`` hook as the Origin checks
  (:mod:`app.origin_guard`); every other path is viser's.
* :func:`page_head` runs right after the viser server listens, before the models, trimesh and
  the numba kernels are imported (≈ 2 s warm, more cold): theme first, then the title and the
  status line in its starting state. The :class:`~app.dashboard.Dashboard` then reuses the
  status line.

The page also carries :data:`app.software_gl.CLIENT_JS` (what it does on software WebGL).
"""

from __future__ import annotations

import html
import http
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import viser
from websockets.datastructures import Headers
from websockets.http11 import Response

from .software_gl import CLIENT_JS as SOFTWARE_GL_JS

TITLE = "## Maglev Lab\nXu 2017 magnetic bearing · Hu 2009 maglev table — live simulation"
STARTING = "**starting the simulator…** (loading the models and compiled kernels; a few seconds)"
#: what the splash says once the simulator runs (the page is then only loading its own script)
LOADING = "**loading the page…** (the simulator is running)"

#: viser's client page (one self-contained file)
CLIENT_HTML = Path(viser.__file__).resolve().parent / "client" / "build" / "index.html"
#: page background and text of viser's light and dark themes (Mantine's defaults)
COLORS = {False: ("#ffffff", "#212529"), True: ("#1a1b1e", "#c1c2c5")}

_SPLASH = """<div id="maglev-splash" role="status" style="position:fixed;inset:0;z-index:2147483647;
pointer-events:none;background:{bg};color:{fg};font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;
display:flex;flex-direction:column;align-items:flex-end;padding:1.2em 2em;box-sizing:border-box">
<h1 style="margin:0 0 .3em;font-size:32px">Maglev Lab</h1>
<p style="margin:0 0 1em;font-size:18px">{subtitle}</p>
<p style="margin:0;font-size:20px">{status}</p></div>
<script>(() => {{
  const splash = document.getElementById("maglev-splash"), root = document.getElementById("root");
  const done = () => {{ if (root.textContent.includes("Maglev Lab")) {{
    splash.remove(); obs.disconnect(); window.__maglevSplashGone = performance.now(); }} }};
  const obs = new MutationObserver(done);
  obs.observe(root, {{subtree: true, childList: true, characterData: true}});
}})();</script>"""


def _markdown_inline(text: str) -> str:
    """``**bold** rest`` -> HTML (the only markdown the status lines above use)."""
    out, bold = [], False
    for k, part in enumerate(html.escape(text).split("**")):
        if k:
            out.append("</b>" if bold else "<b>")
            bold = not bold
        out.append(part)
    return "".join(out)


class Splash:
    """viser's page with the title and the start-up state in it (see the module docstring).

    :meth:`respond` is a websockets ``process_request`` hook: the page for ``/`` and
    ``/index.html``, None (viser serves it) for anything else. :meth:`show` changes the state
    a page loaded from now on starts with; the page bytes are built there, never while a
    browser waits. Not gzipped: viser's page is zstd-packed already (gzip gains 18 % and costs
    30-80 ms of the start-up on this machine; the page comes over loopback)."""

    def __init__(self, dark: bool = False, status: str = STARTING):
        self._client = CLIENT_HTML.read_text(encoding="utf-8")
        self._lock = threading.Lock()
        self.dark = dark
        self.show(status)

    def show(self, status: str, dark: bool | None = None) -> None:
        if dark is not None:
            self.dark = dark
        bg, fg = COLORS[self.dark]
        subtitle = TITLE.split("\n", 1)[1]
        block = _SPLASH.format(bg=bg, fg=fg, subtitle=html.escape(subtitle), status=_markdown_inline(status))
        page = (self._client.replace("<title>Viser</title>", "<title>Maglev Lab</title>", 1)
                .replace("</body>", block + SOFTWARE_GL_JS + "\n</body>", 1).encode("utf-8"))
        with self._lock:
            self.status, self._page = status, page

    def respond(self, connection: Any, request: Any) -> Response | None:
        if request.headers.get("Upgrade") == "websocket":
            return None
        if request.path.partition("?")[0] not in ("/", "/index.html"):
            return None
        with self._lock:
            body = self._page
        headers = Headers([("Content-Type", "text/html; charset=utf-8"), ("Content-Length", str(len(body))),
                           ("Cache-Control", "no-store")])   # the state in it changes
        return Response(http.HTTPStatus.OK, "OK", headers, body)


#: the page's Content-Security-Policy: the tightest policy viser's client runs under (checked in
#: headless Chromium, tests/test_app_hostile2_browser.py: no violation, the page works; each
#: source below was needed: without it Chromium reported a violation). viser's loader unpacks
#: its bundle into an inline module script and an inline style and runs zstd as WebAssembly
#: fetched from a data: URL ('unsafe-inline', 'wasm-unsafe-eval', connect-src data:); the 3D
#: view starts workers from blob: URLs and images (the orbit chart) come as blob: URLs. No
#: 'unsafe-eval'. Everything else is this server only: no other host to load from, connect or
#: post to, no plugins, no framing by any page.
CONTENT_SECURITY_POLICY = "; ".join((
    "default-src 'none'",
    "script-src 'self' 'unsafe-inline' 'wasm-unsafe-eval'",
    "style-src 'self' 'unsafe-inline'",
    "img-src 'self' data: blob:",
    "font-src 'self' data:",
    "connect-src 'self' data:",
    "worker-src blob:",
    "frame-src 'none'",
    "object-src 'none'",
    "base-uri 'none'",
    "form-action 'none'",
    "frame-ancestors 'none'",
))
SECURITY_HEADERS = (("Content-Security-Policy", CONTENT_SECURITY_POLICY), ("X-Frame-Options", "DENY"),
                    ("X-Content-Type-Options", "nosniff"), ("Referrer-Policy", "no-referrer"))


def security_headers(connection: Any, request: Any, response: Response) -> Response:
    """``process_response`` hook: every HTTP response of the server carries
    :data:`SECURITY_HEADERS` (the page, viser's files, refusals)."""
    for name, value in SECURITY_HEADERS:
        if name not in response.headers:
            response.headers[name] = value
    return response


@dataclass
class PageHead:
    title: Any
    status: Any
    dark: bool


def theme(server: viser.ViserServer, dark: bool) -> None:
    server.gui.configure_theme(control_width="large", dark_mode=dark, show_logo=False,
                               show_share_button=False)


def page_head(server: viser.ViserServer, dark: bool = False) -> PageHead:
    """Theme first (so nothing flashes in viser's defaults), then the title and the status
    line in its starting state."""
    theme(server, dark)
    server.gui.main_panel.dock_right()
    title = server.gui.add_markdown(TITLE)
    status = server.gui.add_markdown(STARTING)
    return PageHead(title, status, dark)
