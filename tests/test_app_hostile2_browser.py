"""Hostile input, round two, from a real tab (issue 20): an uploaded setup's description and
file name are shown as text in every tab (never HTML: the page title stays), the page's HTTP
responses carry a Content-Security-Policy and X-Frame-Options under which viser's client runs
without a single violation, and a normal session sends no message type the allow-list refuses."""

from __future__ import annotations

import re
import urllib.request

import polling
from browsers import CEILING_MS, CEILING_S, chromium, live_server, open_page   # skips the module without Chromium

from app.startup import CONTENT_SECURITY_POLICY

#: the issue's payload: a script in an iframe's srcdoc that would set the page title
PAYLOAD = "<iframe srcdoc=\"<script>parent.document.title='XSS:'+parent.location.host</script>\"></iframe>"
#: and an MDX expression (viser's markdown evaluates {…} as JavaScript)
EXPRESSION = "{document.title='EXPR'}"
NAME = "<img src=x onerror=\"document.title='NAME'\">*bold*.toml"

VIOLATIONS_JS = """() => { window.__csp = []; document.addEventListener('securitypolicyviolation',
  e => window.__csp.push(e.violatedDirective + ' ' + e.blockedURI)); }"""


def _open_setup(pg):
    if not pg.get_by_role("button", name="download setup (TOML)").is_visible():
        pg.get_by_text("save / load setup", exact=True).first.click()


def test_uploaded_description_and_name_are_shown_as_text_in_every_tab():
    description = f"{PAYLOAD} {EXPRESSION} **not bold** `not code`"
    toml = f"system = 'bearing'\nbase = 'xu2017'\ndescription = '''{description}'''\n[params]\nkp = 0.45\n"
    with live_server() as (server, dash), chromium() as b:
        pg = open_page(b, server)
        pg.evaluate(VIOLATIONS_JS)
        title = pg.title()
        _open_setup(pg)
        pg.locator("input[type=file]").first.set_input_files(
            {"name": NAME, "mimeType": "text/plain", "buffer": toml.encode()})
        assert polling.wait_until(lambda: dash.runs["bearing"].sim is not None
                                  and dash.runs["bearing"].sim.values["kp"] == 0.45, CEILING_S)
        shown = pg.get_by_text(re.compile("LOADED")).first
        shown.wait_for(timeout=CEILING_MS)
        for tab in (pg, open_page(b, server)):     # the tab that loaded it and one opened later
            _open_setup(tab)
            # the text shows literally -- or the script ran (then the title is no longer the page's)
            tab.wait_for_function("([t, p]) => document.title !== t || document.body.innerText.includes(p)",
                                  arg=[title, PAYLOAD], timeout=CEILING_MS)
            assert tab.title() == title, tab.title()
            text = tab.locator("body").inner_text()
            assert PAYLOAD in text and EXPRESSION in text and "**not bold** `not code`" in text
            assert "<img src=x" in text            # the file name, as typed
            assert tab.title() == title, tab.title()
            assert tab.locator("iframe").count() == 0
            assert tab.locator("img[src=x]").count() == 0
        assert not server.message_gate.refused, server.message_gate.refused   # a normal upload passes the gate


def test_every_response_carries_the_csp_and_the_page_works_under_it():
    with live_server() as (server, dash), chromium() as b:
        base = f"http://127.0.0.1:{server.get_port()}"
        for path in ("/", "/index.html", "/nothing-here"):
            try:
                resp = urllib.request.urlopen(base + path, timeout=CEILING_S)
                headers = resp.headers
            except urllib.error.HTTPError as exc:
                headers = exc.headers
            assert headers["Content-Security-Policy"] == CONTENT_SECURITY_POLICY, path
            assert headers["X-Frame-Options"] == "DENY", path
        assert "frame-ancestors 'none'" in CONTENT_SECURITY_POLICY
        pg = b.new_page(viewport={"width": 1400, "height": 1000})
        violations: list[str] = []
        pg.on("console", lambda m: violations.append(m.text) if "Content Security Policy" in m.text else None)
        pg.set_default_timeout(CEILING_MS)
        pg.goto(base + "/")
        pg.get_by_text(re.compile(r"· running ·")).first.wait_for(timeout=CEILING_MS)
        pg.get_by_text("Tour 1/", exact=False).first.wait_for(timeout=CEILING_MS)   # markdown renders
        assert pg.locator("canvas").count() > 0                                     # the 3D view and plots
        assert not violations, violations
        # a page of another origin cannot frame the dashboard: the frame stays an error page
        framer = b.new_page()
        framer.set_content(f'<iframe src="{base}/"></iframe>', wait_until="load")
        child = framer.frames[1]
        assert "Maglev Lab" not in child.evaluate("() => document.documentElement.outerHTML")
        assert not server.message_gate.refused, server.message_gate.refused
