"""PNG figures of the Hu 2009 table for ``maglev analyze PRESET --plots DIR`` (matplotlib, Agg):
``table_step_push.png`` (step and push responses, PID vs fuzzy PID, same base gains — compare
with the paper's Fig. 6 and 7) and ``table_kp_kd_map.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..figure import plt, save as _save


def table_plots(v: Mapping[str, Any], d: Path, axes: dict) -> dict:
    from ...table import run_scenario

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
