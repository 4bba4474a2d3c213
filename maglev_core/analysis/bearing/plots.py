"""PNG figures of the Xu 2017 bearing for ``maglev analyze PRESET --plots DIR`` (matplotlib, Agg):
``kg_root_locus.png`` (Fig. 4), ``mx_attenuation.png`` (|M_x|, eq. 11), ``current_history.png``
(coil current of the scenario, in the style of Fig. 7).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..figure import plt, save as _save
from . import attenuation, ranges, root_locus


def kg_locus_figure(v: Mapping[str, Any], path: Path) -> str:
    gains = np.concatenate([np.linspace(0.0, 934.0 * 1.6, 600)])
    fig, ax = plt.subplots(figsize=(7, 5))
    for model, ms in (("continuous", 2.0), ("sampled", 0.8)):
        loc = root_locus.kg_root_locus(v, gains=gains, model=model)
        re, im = np.ravel(loc["poles_real"]), np.ravel(loc["poles_imag"])
        color = "tab:blue" if model == "continuous" else "tab:orange"
        ax.plot(re, im, ".", ms=ms, color=color,
                label=f"{model} ({'ideal D' if model == 'continuous' else 'as the DSP samples'})")
    cur = np.asarray(root_locus.kg_root_locus(v, gains=gains[:2], model="continuous")["current_poles"])
    ax.plot(cur[:, 0], cur[:, 1], "kx", ms=8, label=f"current k_g = {v['kg']:g}")
    hi = ranges.kg_range(v, "continuous")[1]
    crossing = root_locus.kg_root_locus(v, gains=np.array([hi]), model="continuous")
    ax.plot(np.ravel(crossing["poles_real"]), np.ravel(crossing["poles_imag"]), "r+", ms=10,
            label=f"k_g = {hi:.0f} (limit; paper: 934)")
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlim(-600, 200)
    ax.set_ylim(-600, 600)
    ax.set_xlabel("Re s [1/s]")
    ax.set_ylabel("Im s [rad/s]")
    ax.set_title("Root locus of k_g, PID + C_g (Xu 2017 Fig. 4)")
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)


def mx_figure(v: Mapping[str, Any], path: Path) -> str:
    fig, ax = plt.subplots(figsize=(7, 4))
    for sampled, style in ((False, "-"), (True, "--")):
        c = attenuation.curve(v, sampled)
        ax.plot(c["f_hz"], 20 * np.log10(np.maximum(c["mx_abs"], 1e-6)), style, lw=1,
                label="sampled loop" if sampled else "continuous (eq. 11)")
    for h in attenuation.HARMONICS:
        ax.axvline(h * v["speed_hz"], color="grey", lw=0.5, ls=":")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|M_x| [dB]")
    ax.set_title(f"Attenuation function M_x, k_rc = {v['krc']:g}, speed {v['speed_hz']:g} Hz")
    ax.set_ylim(-60, 20)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)


def current_history_figure(v: Mapping[str, Any], path: Path) -> str:
    from ...bearing import run_scenario

    tr, rep = run_scenario(dict(v))
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(tr["t_s"], tr["ix_A"], lw=0.6)
    ax.axvline(v["enable_at_s"], color="r", lw=0.8, ls="--", label="C_g + RC on")
    m = rep["metrics"]
    title = "X coil current (cf. Xu 2017 Fig. 7)"
    if "before" in m:
        title += f": p-p {m['before']['pp_current_A']:.3f} A → {m['after']['pp_current_A']:.3f} A"
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("i_x [A]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)


def bearing_plots(v: Mapping[str, Any], d: Path) -> dict:
    return {
        "kg_root_locus": kg_locus_figure(v, d / "kg_root_locus.png"),
        "mx_attenuation": mx_figure(v, d / "mx_attenuation.png"),
        "current_history": current_history_figure(v, d / "current_history.png"),
    }
