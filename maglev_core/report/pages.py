"""The report as a standalone HTML page (figures as base64 PNG), a PDF (matplotlib's
``PdfPages``: the same tables as text pages, then the figures) or JSON. Rendering only: every
number comes from :func:`.build.build`."""

from __future__ import annotations

import base64
import html
import io
import math
from typing import Any, Mapping

ISO_COLOURS = {"A": "#2e7d32", "B": "#7a8f00", "C": "#c77700", "D": "#c62828"}


def _f(x: Any, fmt: str = ".3g", unit: str = "") -> str:
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float)):
        if isinstance(x, float) and not math.isfinite(x):
            return "∞" if x > 0 else ("−∞" if x < 0 else "–")
        return f"{x:{fmt}}" + (f" {unit}" if unit else "")
    return str(x)


def _range(r: Any, fmt: str = ".4g") -> str:
    if not r:
        return "none"
    if isinstance(r[0], (list, tuple)):
        return ", ".join(_range(b, fmt) for b in r) if r else "none"
    return f"{r[0]:{fmt}} … {r[1]:{fmt}}"


def _verdict(ok: Any) -> str:
    return "–" if ok is None else ("pass" if ok else "FAIL")


# ------------------------------------------------------------------------------ rows (shared by HTML and PDF)
def axis_rows(rep: Mapping[str, Any]) -> list[list[str]]:
    bad = any(not a.get("meaningful", True) for a in rep.get("axes", []))
    rows = [["axis", "loop", "|S| peak", "at", "ISO zone", "upper GM", "lower GM", "PM"] + (["note"] if bad else [])]
    for a in rep.get("axes", []):
        rows.append([a["axis"], a.get("loop", "sampled PID"), _f(a["sensitivity_peak_db"], ".2f", "dB"),
                     _f(a["sensitivity_peak_f_hz"], ".1f", "Hz"), a["iso_zone"],
                     _f(a["gain_db"], ".2f", "dB") + (f" @ {a['gain_f_hz']:.0f} Hz" if "gain_f_hz" in a and
                                                       math.isfinite(a['gain_f_hz']) else ""),
                     _f(a["gain_lower_db"], ".2f", "dB"), _f(a["phase_deg"], ".1f", "°")]
                    + ([] if a.get("meaningful", True) else ["NOT MEANINGFUL: " + a["why"]]))
    return rows


def range_rows(rep: Mapping[str, Any]) -> list[list[str]]:
    rows = [["range", "model", "stable for"]]
    rng = rep.get("ranges") or {}
    for name, label in (("kg", "k_g [V/(A·s)]"), ("krc", "k_rc [V/A]")):
        for model, r in (rng.get(name) or {}).items():
            rows.append([label, model, _range(r)])
    if "rc_stable_speed_hz" in rng:
        rows.append(["speed with RC as set [Hz]", "sampled", _range(rng["rc_stable_speed_hz"])])
    if "stability_boundary_hz" in rng:
        b = rng["stability_boundary_hz"]
        rows.append(["speed, loop without RC [Hz]", "sampled 4-DOF",
                     "0 … 400 (no boundary)" if b is None else f"unstable from {b:.1f}"])
    for axis, r in rng.items():
        if isinstance(r, Mapping) and "kp_range_sampled" in r:
            rows.append([f"K_p, axis {axis}", "sampled", _range(r["kp_range_sampled"])])
            rows.append([f"K_d, axis {axis}", "sampled", _range(r["kd_range_sampled"])])
    return rows


def mode_rows(rep: Mapping[str, Any]) -> list[list[str]]:
    md = rep.get("modes")
    if not md:
        return []
    orders = md["orders"]
    rows = [["mode [Hz]", "ζ", "AF", "SM required"] + [f"from {h}×" for h in orders] + ["API 617"]]
    for r in md["rows"]:
        name = _f(r["f_hz"], ".1f") + (f" ({r['shape']} {r['whirl']})" if "shape" in r else "")
        rows.append([name, _f(r["zeta"], ".3f"), _f(r["amplification_factor"], ".2f"),
                     _f(r["required_separation_pct"], ".1f", "%")]
                    + [_f(r["separation_pct"].get(f"{h}x"), ".1f", "%") for h in orders] + [_verdict(r["meets_api_617"])])
    return rows


def claim_rows(rep: Mapping[str, Any]) -> list[list[str]]:
    rows = [["claim", "source", "paper", "simulated", "deviation", "reproduces", "note"]]
    for c in rep.get("claims", []):
        rows.append([c["claim"], c["source"], _f(c["paper"], ".4g", c["unit"]), _f(c["simulated"], ".4g", c["unit"]),
                     _f(c["deviation_pct"], "+.1f", "%") + (f" (tol ±{c['tolerance_pct']:.0f} %)" if c["tolerance_pct"] else ""),
                     _verdict(c["reproduces"]).replace("pass", "yes").replace("FAIL", "NO"),
                     ("not compared: " + c["not_compared"]) if c.get("not_compared") else
                     ("fitted: " + c["fitted"]) if c.get("fitted") else ""])
    return rows


def unbalance_lines(rep: Mapping[str, Any]) -> list[str]:
    u = rep.get("unbalance_response")
    if not u:
        return []
    a = u["at_set_speed"]
    peak = max((p for p in u["pp_um"] if p is not None), default=None)
    return [f"At the set speed {a['speed_hz']:.0f} Hz: {_f(a['pp_um'], '.2f', 'µm')} p-p against A_vl = "
            f"{a['allowable_um']:.1f} µm and 75 % of the {u['diametral_clearance_um']:.0f} µm diametral clearance = "
            f"{u['clearance_limit_um']:.0f} µm: {_verdict(a['within_limits'])}.",
            f"Through speed ({u['speeds_hz'][0]:.0f}–{u['speeds_hz'][-1]:.0f} Hz, stable speeds): largest "
            f"{_f(peak, '.2f', 'µm')} p-p; all within both limits: {_f(u['all_within_limits'])}."
            + ("" if all(u["stable"]) else f" Unstable (not assessed) at {sum(not s for s in u['stable'])} of "
               f"{len(u['stable'])} speeds."),
            f"What is plotted: {u['response']}."]


# ------------------------------------------------------------------------------ HTML
def _table(rows: list[list[str]], zone_col: int | None = None) -> str:
    if not rows:
        return ""
    head = "".join(f"<th>{html.escape(c)}</th>" for c in rows[0])
    body = []
    for r in rows[1:]:
        cells = []
        for j, c in enumerate(r):
            style = ""
            if j == zone_col and c in ISO_COLOURS:
                style = f' style="color:#fff;background:{ISO_COLOURS[c]};font-weight:bold;text-align:center"'
            elif c in ("FAIL", "NO"):
                style = ' class="fail"'
            elif c in ("pass", "yes"):
                style = ' class="ok"'
            cells.append(f"<td{style}>{html.escape(c)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:24px auto;max-width:1000px;color:#222;
line-height:1.4;padding:0 16px;font-size:14px}
h1{font-size:22px;margin-bottom:4px}h2{font-size:17px;margin-top:28px;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:8px 0;font-size:13px}th,td{border:1px solid #ccc;padding:3px 7px;
vertical-align:top}th{background:#f2f2f2;text-align:left}td.fail{color:#c62828;font-weight:bold}
td.ok{color:#2e7d32}.clause{font-size:12px;color:#555}.meta{color:#555;font-size:13px}
figure{margin:10px 0}figcaption{font-size:12px;color:#555}img{max-width:100%}
"""


def to_html(rep: Mapping[str, Any], figs: Mapping[str, tuple[str, bytes]]) -> str:
    esc = html.escape
    iso, api = rep["standards"]["iso_14839_3"], rep["standards"]["api_617"]
    zones = ", ".join(f"{z['zone']} below {z['below_db']} dB (|S| {z['below_ratio']})" for z in iso["zones"]
                      if z["below_db"] is not None) + ", D above"

    def fig(key: str) -> str:
        if key not in figs:
            return ""
        cap, png = figs[key]
        data = base64.b64encode(png).decode("ascii")
        return (f'<figure><img alt="{esc(cap)}" src="data:image/png;base64,{data}">'
                f"<figcaption>{esc(cap)}</figcaption></figure>")

    parts = [f"<!doctype html><html lang='en'><head><meta charset='utf-8'><title>Maglev Lab standards report: "
             f"{esc(rep['preset'])}</title><style>{CSS}</style></head><body>",
             f"<h1>Standards report: {esc(rep['preset'])} ({esc(rep['system'])})</h1>",
             f"<p class='meta'>Maglev Lab {esc(rep.get('version', ''))}; computed in {rep['compute_s']:.1f} s by the "
             f"same analysis <code>maglev analyze</code> prints and the dashboard shows. Changed from the preset: "
             f"{esc(', '.join(f'{k} = {x}' for k, x in rep.get('overrides', {}).items()) or 'nothing')}.</p>",
             "<h2>1. Stability margin per control axis (ISO 14839-3)</h2>",
             f"<p class='clause'>{esc(iso['clause'])}. Quantity: {esc(iso['quantity'])}. Zone limits: "
             f"{esc(zones)}.</p>"]
    if rep.get("axes"):
        parts.append(_table(axis_rows(rep), zone_col=4))
    if rep.get("axes_note"):
        parts.append(f"<p>{esc(rep['axes_note'])}.</p>")
    for a in rep.get("axes", []):
        if a.get("note"):
            parts.append(f"<p class='clause'>Axis {esc(a['axis'])}: {esc(a['note'])}.</p>")
    parts.append(fig("sensitivity"))
    parts += ["<h2>2. Stable ranges</h2>", _table(range_rows(rep))]
    if rep.get("modes"):
        sm = api["separation_margin"]
        parts += ["<h2>3. Modes and separation margins (API 617)</h2>",
                  f"<p class='clause'>{esc(sm['clause'])}: {esc(sm['text'])}. Separation from h × the running "
                  f"speed ({rep['modes']['speed_hz']:.0f} Hz), loop: {esc(rep['modes']['loop'])}.</p>",
                  _table(mode_rows(rep)), fig("campbell")]
    if rep.get("unbalance_response"):
        av, cl = api["allowable_vibration"], api["clearance"]
        parts += ["<h2>4. Unbalance response through speed (API 617)</h2>",
                  f"<p class='clause'>{esc(av['clause'])}: {esc(av['text'])}.<br>{esc(cl['clause'])}: "
                  f"{esc(cl['text'])}.</p>"]
        parts += [f"<p>{esc(line)}</p>" for line in unbalance_lines(rep)]
        parts.append(fig("unbalance"))
    if rep.get("note"):
        parts.append(f"<p>{esc(rep['note'])}.</p>")
    parts += ["<h2>5. The paper's claims: claimed vs simulated</h2>",
              "<p class='clause'>Simulated by the preset's scenario (<code>maglev simulate PRESET --json</code>) at "
              "the values above; a claim reproduces within the stated tolerance. 'fitted' marks figures a model "
              "constant was calibrated to (agreement there is no prediction).</p>",
              "" if rep.get("at_paper_values", True) else
              "<p><b>These are not the paper's values</b> (see the changes above): the claims are the paper's "
              "for its own values, so a difference here need not be a failure to reproduce.</p>",
              _table(claim_rows(rep)),
              f"<p class='clause'>{esc(api['note'])}.</p></body></html>"]
    return "\n".join(p for p in parts if p)


# ------------------------------------------------------------------------------ PDF
def to_pdf(rep: Mapping[str, Any], figs: Mapping[str, tuple[str, bytes]]) -> bytes:
    """Text pages with the same rows as the HTML, then one page per figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
    from matplotlib.backends.backend_pdf import PdfPages

    iso, api = rep["standards"]["iso_14839_3"], rep["standards"]["api_617"]
    lines = [f"Standards report: {rep['preset']} ({rep['system']}), Maglev Lab {rep.get('version', '')}; changed "
             f"from the preset: {', '.join(f'{k} = {x}' for k, x in rep.get('overrides', {}).items()) or 'nothing'}",
             f"ISO: {iso['clause']}; zones " + ", ".join(f"{z['zone']} < {z['below_db']} dB" for z in iso["zones"]
                                                        if z["below_db"] is not None) + ", D above",
             f"API: {api['allowable_vibration']['text']}; {api['clearance']['text']}; {api['separation_margin']['text']}",
             f"     ({api['note']})", ""]
    for title, rows in (("1. ISO 14839-3 per control axis", axis_rows(rep) if rep.get("axes") else []),
                        ("2. Stable ranges", range_rows(rep)), ("3. Modes, API 617 separation", mode_rows(rep)),
                        ("5. Paper claims", [r[:6] for r in claim_rows(rep)])):
        lines.append(title)
        if rep.get("axes_note") and title.startswith("1."):
            lines.append("   " + rep["axes_note"])
        if rows:
            width = [max(len(r[j]) for r in rows) for j in range(len(rows[0]))]
            lines += ["   " + "  ".join(c.ljust(width[j]) for j, c in enumerate(r)) for r in rows]
        lines.append("")
        if title.startswith("3.") and rep.get("unbalance_response"):
            lines.append("4. Unbalance response (API 617)")
            lines += ["   " + t for t in unbalance_lines(rep)]
            lines.append("")
    buf = io.BytesIO()
    per_page = 52
    with PdfPages(buf) as pdf:
        for k in range(0, len(lines), per_page):
            fig = plt.figure(figsize=(11.69, 8.27))
            fig.text(0.03, 0.97, "\n".join(lines[k:k + per_page]), family="monospace", fontsize=6.5, va="top")
            pdf.savefig(fig)
            plt.close(fig)
        for cap, png in figs.values():
            fig = plt.figure(figsize=(11.69, 8.27))
            ax = fig.add_axes([0.03, 0.03, 0.94, 0.9])
            ax.imshow(mpimg.imread(io.BytesIO(png), format="png"))
            ax.axis("off")
            fig.suptitle(cap)
            pdf.savefig(fig)
            plt.close(fig)
    return buf.getvalue()
