"""The report's figures (matplotlib, Agg) as PNG bytes: the sensitivity |S| with the ISO 14839-3
zones, the Campbell diagram with the running speed's harmonics, and the unbalance response
through speed against API 617's allowable vibration. Each draws numbers the report already
holds (or, for |S|, the dashboard's Bode / ISO view :func:`~maglev_core.analysis.bearing.bode.bode_view`)."""

from __future__ import annotations

import io
from typing import Any, Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..analysis.common import ZONES  # noqa: E402

ZONE_COLOURS = ("#d8f0d8", "#eef5c8", "#fbe3c0", "#f6c9c9")
DPI = 110


def _png(fig) -> bytes:
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight")
    finally:
        plt.close(fig)
    return buf.getvalue()


def sensitivity(v: Mapping[str, Any]) -> bytes:
    """|S(jω)| of the bearing loop as simulated (the dashboard's Bode / ISO view) with the zones."""
    from ..analysis.bearing.bode import bode_view

    view = bode_view(v)
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    lo = -40.0
    edges = [lo] + [limit for _, limit in ZONES] + [max(30.0, max(view["sens_db"]) + 3)]
    for k, name in enumerate([z for z, _ in ZONES] + ["D"]):
        ax.axhspan(edges[k], edges[k + 1], color=ZONE_COLOURS[k], lw=0)
        ax.text(1.01, (min(edges[k + 1], 30.0) + max(edges[k], -30.0)) / 2, name, fontsize=8, va="center",
                transform=ax.get_yaxis_transform())
    ax.semilogx(view["f_hz"], view["sens_db"], color="black", lw=1.2, label="|S| = |1/(1 + L)|")
    m = view["margins"]
    ax.plot([m["sensitivity_peak_f_hz"]], [m["sensitivity_peak_db"]], "o", color="tab:red",
            label=f"peak {m['sensitivity_peak_db']:.1f} dB at {m['sensitivity_peak_f_hz']:.0f} Hz (zone {m['iso_zone']})")
    ax.set_ylim(-30, 30)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|S| [dB]")
    ax.set_title(f"Sensitivity at the amplifier input, {view['loop']} (sampled) — ISO 14839-3 zones", fontsize=9)
    ax.legend(fontsize=8, loc="lower right", title="zones A–D at the right edge", title_fontsize=7)
    ax.grid(True, which="both", lw=0.3)
    return _png(fig)


def _harmonics(ax, orders, top: float, speed_hz: float, shade) -> None:
    xs = [0.0, 400.0]
    for h in orders:
        ax.plot(xs, [h * x for x in xs], "k--", lw=0.7)
        ax.text(min(400.0, top / h) * 0.93, min(top, 400.0 * h) * 0.95, f"{h}×", fontsize=8)
    for a, b in shade:
        ax.axvspan(a, b, color="tab:red", alpha=0.12, lw=0)
    ax.axvline(speed_hz, color="tab:green", lw=1.2)


def campbell_bearing(report: Mapping[str, Any]) -> bytes:
    """The bearing's modes (the loop without RC does not depend on the speed: horizontal lines)
    against 1×, 2×, 3× of the speed; shaded: speeds where RC as set is unstable."""
    md = report["modes"]
    fig, ax = plt.subplots(figsize=(7.0, 3.8))
    top = 450.0
    for r in md["rows"]:
        if r["f_hz"] <= top:
            ax.axhline(r["f_hz"], color="tab:blue", lw=1.5)
            ax.text(5, r["f_hz"] + 4, f"{r['f_hz']:.1f} Hz, ζ = {r['zeta']:.2f}, needs SM "
                    f"{r['required_separation_pct']:.1f} %", fontsize=8, color="tab:blue")
    _harmonics(ax, md["orders"], top, md["speed_hz"], md["rc_unstable_speeds_hz"])
    ax.set_xlim(0, 400)
    ax.set_ylim(0, top)
    ax.set_xlabel("rotor speed Ω/2π [Hz] (green: set speed; shaded: RC as set unstable)")
    ax.set_ylabel("closed-loop mode [Hz]")
    ax.set_title(f"Modes vs speed: {md['loop']}", fontsize=9)
    return _png(fig)


def campbell_rotor(report: Mapping[str, Any]) -> bytes:
    """The rotor's Campbell diagram, drawn by the function ``maglev analyze --plots`` and the dashboard use."""
    from ..analysis.rotor.plots import draw_campbell

    fig, ax = plt.subplots(figsize=(7.0, 4.6))
    draw_campbell(ax, report["modes"]["speed_hz"], report["campbell"], legend_below=True, set_speed_line=True)
    ax.set_title(f"Campbell diagram: {report['campbell'].get('blocks', '')}", fontsize=9)
    return _png(fig)


def unbalance(report: Mapping[str, Any]) -> bytes:
    """p-p response through speed with A_vl and 75 % of the diametral clearance."""
    u = report["unbalance_response"]
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    sp = u["speeds_hz"]
    xs = [s for s, p in zip(sp, u["pp_um"]) if p is not None]
    ys = [p for p in u["pp_um"] if p is not None]
    ax.plot(xs, ys, "o-", ms=2.5, lw=1.0, color="tab:blue", label="predicted p-p (stable speeds)")
    bad = [s for s, ok in zip(sp, u["stable"]) if not ok]
    if bad:     # on the bottom edge (axes coordinates): no response exists there
        ax.plot(bad, [0.02] * len(bad), "x", color="black", ms=4, transform=ax.get_xaxis_transform(),
                label="loop unstable at this speed (not assessed)")
    ax.plot(sp, u["allowable_um"], color="tab:red", lw=1.2, label="API 617 A_vl = 25.4·√(12000/N) µm, ≤ 25.4 µm")
    ax.axhline(u["clearance_limit_um"], color="tab:orange", lw=1.2, ls="--",
               label=f"75 % of the diametral clearance ({u['clearance_limit_um']:.0f} µm)")
    ax.axvline(u["at_set_speed"]["speed_hz"], color="tab:green", lw=1.0)
    ax.set_yscale("log")
    lows = [p for p in ys if p > 0]
    ax.set_ylim(min(lows + [1.0]) * 0.3, max(ys + [u["clearance_limit_um"]]) * 3.0)
    ax.set_xlabel("rotor speed [Hz] (green: set speed)")
    ax.set_ylabel("vibration [µm p-p]")
    ax.set_title("Unbalance response through speed against API 617", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(True, lw=0.3)
    return _png(fig)


def figures(system: str, v: Mapping[str, Any], report: Mapping[str, Any]) -> dict[str, tuple[str, bytes]]:
    """``{key: (caption, png)}`` for ``system``'s report."""
    out: dict[str, tuple[str, bytes]] = {}
    if system == "bearing":
        out["sensitivity"] = ("Sensitivity |S| with the ISO 14839-3 zones", sensitivity(v))
        out["campbell"] = ("Modes vs speed with 1×, 2×, 3× of the speed", campbell_bearing(report))
    if system == "rotor":
        out["campbell"] = ("Campbell diagram", campbell_rotor(report))
    if report.get("unbalance_response"):
        out["unbalance"] = ("Unbalance response through speed", unbalance(report))
    return out
