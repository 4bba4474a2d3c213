"""PNG figures for ``maglev analyze PRESET --plots DIR`` (matplotlib, Agg backend).

Bearing (Xu 2017): ``kg_root_locus.png`` (Fig. 4), ``mx_attenuation.png`` (|M_x|, eq. 11),
``current_history.png`` (coil current of the scenario, in the style of Fig. 7).
Table (Hu 2009): ``table_step_push.png`` (step and push responses, PID vs fuzzy PID, same
base gains — compare with the paper's Fig. 6 and 7) and ``table_kp_kd_map.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..params import ParamError  # noqa: E402
from . import attenuation, ranges, root_locus  # noqa: E402


def _save(fig, path: Path) -> str:
    try:
        fig.savefig(path, dpi=120)
    except OSError as exc:
        raise ParamError(f"--plots: cannot write {path}: {exc.strerror}") from None
    finally:
        plt.close(fig)
    return str(path)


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
    from ..bearing import run_scenario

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


def table_plots(v: Mapping[str, Any], d: Path, axes: dict) -> dict:
    from ..table import run_scenario

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for ctrl, style in (("pid", "--"), ("fuzzy-pid", "-")):
        tr, rep = run_scenario({**v, "controller": ctrl})
        t = tr["t_s"]
        st = rep["metrics"]["step"]
        lab = f"{ctrl}: overshoot {st['overshoot_pct']:.1f} %, rise {st['rise_time_s']:.3f} s"
        s1 = (t >= v["step_time_s"] - 0.05) & (t < v["push_time_s"])
        a1.plot(t[s1], tr["z_um"][s1], style, lw=1, label=lab)
        s2 = (t >= v["push_time_s"] - 0.05)
        pu = rep["metrics"]["push"]
        a2.plot(t[s2], tr["z_um"][s2], style, lw=1, label=f"{ctrl}: peak {pu['peak_mm']:.3f} mm")
    a1.plot(t[s1], tr["ref_um"][s1], "k:", lw=0.8, label="set-point")
    a1.set_title("step (lift-off), cf. Hu 2009 Fig. 4/6")
    a2.set_title("push, cf. Hu 2009 Fig. 7")
    for a in (a1, a2):
        a.set_xlabel("t [s]")
        a.set_ylabel("heave z [µm]")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    out = {"table_step_push": _save(fig, d / "table_step_push.png")}
    fig, axs = plt.subplots(1, len(axes), figsize=(4 * len(axes), 3.6))
    for a, (name, rep) in zip(np.atleast_1d(axs), axes.items()):
        m = rep["map"]
        a.imshow(np.asarray(m["stable"], dtype=float).T, origin="lower", aspect="auto", cmap="Greens",
                 extent=[m["kp"][0], m["kp"][-1], m["kd"][0], m["kd"][-1]], vmin=0, vmax=1.3)
        a.plot(rep["gains"]["kp"], rep["gains"]["kd"], "kx")
        a.set_title(f"{name}: stable K_p-K_d (K_i = {m['ki']:g})", fontsize=9)
        a.set_xlabel("K_p [V/V]")
        a.set_ylabel("K_d [V·s/V]")
    fig.tight_layout()
    out["table_kp_kd_map"] = _save(fig, d / "table_kp_kd_map.png")
    return out
