"""Campbell figure (PNG): mode frequency vs speed, forward/backward, 1×/2×/3×, unstable stretches."""

from __future__ import annotations

from pathlib import Path

from ..figure import save as _save


def campbell_figure(v, camp: dict, path: Path) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    styles = {("cylindrical", "forward"): ("tab:blue", "o"), ("cylindrical", "backward"): ("tab:blue", "x"),
              ("conical", "forward"): ("tab:red", "o"), ("conical", "backward"): ("tab:red", "x")}
    seen = set()
    for row in camp["rows"]:
        for m in row["modes"]:
            key = (m["shape"], m["whirl"])
            color, marker = styles[key]
            ax.scatter(row["speed_hz"], m["freq_hz"], s=10 + 60 * max(0.0, min(1.0, 1 - m["damping"])) ** 2,
                       c=color if m["stable"] else "black", marker=marker,
                       label=f"{key[0]} {key[1]}" if key not in seen else None)
            seen.add(key)
    speeds = camp["speeds_hz"]
    for order in camp["excitation_orders"]:
        ax.plot(speeds, [order * s for s in speeds], "k--", lw=0.7)
        ax.text(speeds[-1] / order * 0.98 if order > 1 else speeds[-1] * 0.9,
                min(400, speeds[-1]) * 0.98, f"{order}×", fontsize=8)
    for lo, hi in camp["unstable_stretches_hz"]:
        ax.axvspan(lo, hi, color="tab:red", alpha=0.12, lw=0)
    ax.axvline(v["speed_hz"], color="tab:green", lw=1.0)
    ax.set_xlim(0, speeds[-1])
    ax.set_ylim(0, 450)
    ax.set_xlabel("rotor speed Ω/2π [Hz]")
    ax.set_ylabel("closed-loop mode frequency [Hz]")
    title = "Campbell diagram, sampled closed loop" + (" + cross-feedback" if camp["cross_feedback"] else "")
    ax.set_title(title + "\n(marker size ∝ lightly damped; black = unstable; shaded = unstable speeds)", fontsize=9)
    ax.legend(fontsize=8, loc="upper left")
    return _save(fig, path)
