"""Campbell figure (PNG): mode frequency vs speed, forward/backward, 1×/2×/3×, unstable stretches."""

from __future__ import annotations

from pathlib import Path

from ..figure import save as _save


STYLES = {("cylindrical", "forward"): ("tab:blue", "o"), ("cylindrical", "backward"): ("tab:blue", "x"),
          ("conical", "forward"): ("tab:red", "o"), ("conical", "backward"): ("tab:red", "x")}


def draw_campbell(ax, speed_hz: float | None, camp: dict, fontsize: float = 8.0,
                  legend_below: bool = False, set_speed_line: bool = False) -> None:
    """The Campbell diagram on ``ax``: every rotor mode (colour: shape, marker: whirl, black:
    unstable, size ∝ lightly damped), the 1×/2×/3× lines, the unstable speeds shaded, the
    current speed as a green line (none when ``speed_hz`` is None). Used by ``maglev analyze
    --plots`` and the dashboard. ``legend_below``: the legend under the axes, outside the data
    (in the dashboard's small picture it covered the 2×/3× lines and the shading), with a
    "shaded: unstable speeds" entry and, with ``set_speed_line``, "green: set speed" (the line
    the dashboard paints)."""
    pts: dict = {}
    for row in camp["rows"]:
        for m in row["modes"]:
            in_loop = m.get("in_loop", True)    # False: the RC-off loop's mode while RC is on
            key = (m["shape"], m["whirl"], m["stable"] or not in_loop, in_loop)
            pts.setdefault(key, []).append((row["speed_hz"], m["freq_hz"],
                                            10 + 60 * max(0.0, min(1.0, 1 - m["damping"])) ** 2))
    for (shape, whirl, stable, in_loop), p in sorted(pts.items(), key=lambda kv: (not kv[0][2], kv[0])):
        color, marker = STYLES[(shape, whirl)]
        xs, ys, ss = zip(*p)
        ax.scatter(xs, ys, s=ss, c=color if stable else "black", marker=marker, alpha=1.0 if in_loop else 0.3,
                   label=f"{shape} {whirl}" + ("" if stable else " (unstable)") + ("" if in_loop else " (without RC)"))
    speeds = camp["speeds_hz"]
    for order in camp["excitation_orders"]:
        ax.plot(speeds, [order * s for s in speeds], "k--", lw=0.7)
        ax.text(speeds[-1] / order * 0.98 if order > 1 else speeds[-1] * 0.9,
                min(400, speeds[-1]) * 0.98, f"{order}×", fontsize=fontsize)
    for lo, hi in camp["unstable_stretches_hz"]:
        ax.axvspan(lo, hi, color="tab:red", alpha=0.12, lw=0)
    if speed_hz is not None:
        ax.axvline(speed_hz, color="tab:green", lw=1.2)
    ax.set_xlim(0, speeds[-1])
    ax.set_ylim(0, 450)
    ax.set_xlabel("rotor speed Ω/2π [Hz]", fontsize=fontsize)
    ax.set_ylabel("closed-loop mode frequency [Hz]", fontsize=fontsize)
    ax.tick_params(labelsize=fontsize)
    if not legend_below:
        ax.legend(fontsize=fontsize, loc="upper left")
        return
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles, labels = ax.get_legend_handles_labels()
    handles.append(Patch(color="tab:red", alpha=0.25))
    labels.append("shaded: unstable speeds")
    if set_speed_line:
        handles.append(Line2D([], [], color="tab:green", lw=2.0))
        labels.append("green line: the set speed")
    labels = [t.replace(" (unstable)", " unstable") for t in labels]
    ax.legend(handles, labels, fontsize=fontsize, loc="upper center", bbox_to_anchor=(0.42, -0.2), ncol=2,
              frameon=False, handletextpad=0.2, columnspacing=0.4, borderaxespad=0.0)


def campbell_figure(v, camp: dict, path: Path) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    draw_campbell(ax, v["speed_hz"], camp)
    title = f"Campbell diagram, sampled closed loop: {camp.get('blocks', 'PID')}"
    ax.set_title(title + "\n(marker size ∝ lightly damped; black = unstable; shaded = unstable speeds)", fontsize=9)
    return _save(fig, path)


def runup_figure(report: dict, path: Path) -> str:
    """1× displacement at bearing A (x) and B (y) vs speed: the run-up's (up and down) and the linear prediction."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m, p = report["response"]["measured"], report["response"]["predicted"]
    n = len(p["speed_hz"])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.5, 6.0), sharex=True)
    for c, color in (("ax", "tab:blue"), ("by", "tab:red")):
        label = f"bearing {c[0].upper()}, {c[1]}"
        ax1.plot(m["speed_hz"][:n], m[f"{c}_um"][:n], "o", color=color, ms=3, label=f"{label}: run-up")
        ax1.plot(m["speed_hz"][n:], m[f"{c}_um"][n:], "s", mfc="none", color=color, ms=3, label=f"{label}: coast-down")
        ax1.plot(p["speed_hz"], p[f"{c}_um"], "-", color=color, lw=1, label=f"{label}: linear prediction")
        ax2.plot(m["speed_hz"][:n], m[f"i_{c}_A"][:n], "o", color=color, ms=3)
        ax2.plot(m["speed_hz"][n:], m[f"i_{c}_A"][n:], "s", mfc="none", color=color, ms=3)
        ax2.plot(p["speed_hz"], p[f"i_{c}_A"], "-", color=color, lw=1)
    lo, hi = report["metrics"]["rc_band_hz"]
    for ax in (ax1, ax2):
        if lo < hi and lo == lo:
            ax.axvspan(lo, min(hi, max(p["speed_hz"] + [lo])), color="tab:green", alpha=0.08, lw=0)
        ax.set_yscale("log")
    ax1.set_ylabel("1× displacement [µm]")
    ax2.set_ylabel("1× coil current [A]")
    ax2.set_xlabel("rotor speed [Hz] (green: repetitive control faded in)")
    ax1.legend(fontsize=7, ncol=2)
    ax1.set_title("Run-up / coast-down: 1× response, simulated vs the closed-loop prediction", fontsize=9)
    return _save(fig, path)
