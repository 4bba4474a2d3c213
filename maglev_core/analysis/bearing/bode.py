"""Open-loop Bode diagram and sensitivity |S(jω)| of the bearing loop, for the dashboard's
"Bode / ISO" view.

The loop is broken at the amplifier input u, as in :mod:`.frequency` and :mod:`.margins`
(where ISO 14839-3 measures the sensitivity): L = loop gain of the configured loop (PID,
+ C_g, + repetitive control, sampled with the kernel's blocks), S = 1/(1 + L). The margins
are found on the dense grid by interpolating between the grid points where |L| crosses 1
(phase margin) and where L crosses the negative real axis (upper and lower gain margins, as
:func:`..common.from_loop_response` defines them); hand-written because
``control.stability_margins`` on a 4000-point frequency response takes ≈ 1.7 s, and this view
must follow a slider within 300 ms (a test checks both agree). The curves
are reduced to ``n_bins`` log-spaced bins for plotting, keeping each bin's largest |L| and
|S| (the repetitive controller's narrow peaks at the speed harmonics are not dropped).
The ISO 14839-3 zone limits on the peak of |S| are :data:`.common.ZONES` (A < 9.5 dB,
B < 12 dB, C < 14 dB).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ...bearing import chain
from .. import common
from . import frequency


def _db(x: np.ndarray) -> np.ndarray:
    return 20.0 * np.log10(np.maximum(np.abs(x), 1e-300))


def fast_margins(w: np.ndarray, loop: np.ndarray) -> dict:
    """The fields of :func:`..common.from_loop_response`, from grid crossings (interpolated)."""
    mag = np.abs(loop)
    lm = np.log(np.maximum(mag, 1e-300))
    pms, gains = [], []
    for k in np.flatnonzero(np.sign(lm[:-1]) != np.sign(lm[1:])):        # |L| = 1
        t = lm[k] / (lm[k] - lm[k + 1])
        ang = np.angle(loop[k]) + t * _wrap(np.angle(loop[k + 1]) - np.angle(loop[k]))
        pm = math.degrees(_wrap(ang + math.pi))
        pms.append((abs(pm), pm, w[k] + t * (w[k + 1] - w[k])))
    im, re = loop.imag, loop.real
    for k in np.flatnonzero(np.sign(im[:-1]) != np.sign(im[1:])):        # L on the real axis
        t = im[k] / (im[k] - im[k + 1])
        r = re[k] + t * (re[k + 1] - re[k])
        if r < 0:
            gains.append((1.0 / -r, w[k] + t * (w[k + 1] - w[k])))
    up = [(g, f) for g, f in gains if g > 1]
    lo = [(g, f) for g, f in gains if 0 < g < 1]
    g_up, w_up = min(up) if up else (math.inf, math.nan)
    g_lo, w_lo = max(lo) if lo else (0.0, math.nan)
    _, p_min, w_p = min(pms) if pms else (math.inf, math.inf, math.nan)
    sens = np.abs(1.0 / (1.0 + loop))
    j = int(np.argmax(sens))
    peak_db = common.db(float(sens[j]))
    return {
        "gain_db": common.db(g_up), "gain_f_hz": float(w_up / (2 * math.pi)),
        "gain_lower_db": common.db(g_lo), "gain_lower_f_hz": float(w_lo / (2 * math.pi)),
        "phase_deg": float(p_min), "phase_f_hz": float(w_p / (2 * math.pi)),
        "sensitivity_peak_db": peak_db, "sensitivity_peak_f_hz": float(w[j] / (2 * math.pi)),
        "iso_zone": common.iso_zone(peak_db),
    }


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def bode_view(v: Mapping[str, Any], n_bins: int = 300, f_min_hz: float = 1.0) -> dict:
    """Curves (Hz, dB, degrees) and margins of the loop as simulated at ``v`` (the verdict's
    enabled set), and the verdict's level: margins and the ISO zone describe a stable loop
    only, so the view says so when the verdict is "unstable"."""
    from .verdict import enabled_as_simulated, linear_verdict

    enabled = enabled_as_simulated(v)
    w = frequency.dense_grid(v, True, w_min=2 * math.pi * 0.5)
    comp = frequency.sampled(v, w)
    loop = comp.loop(enabled, float(v["krc"]))
    m = fast_margins(w, loop)
    f = w / (2 * math.pi)
    keep = f >= f_min_hz
    f, loop = f[keep], loop[keep]
    mag, sens = _db(loop), _db(1.0 / (1.0 + loop))
    phase = np.degrees(np.unwrap(np.angle(loop)))
    edges = np.geomspace(f[0], f[-1] * (1 + 1e-9), n_bins + 1)
    idx = np.clip(np.searchsorted(edges, f, side="right") - 1, 0, n_bins - 1)
    out_f, out_mag, out_phase, out_sens = [], [], [], []
    for b in np.unique(idx):
        sel = np.flatnonzero(idx == b)
        j = sel[np.argmax(sens[sel])]
        out_f.append(f[j])
        out_mag.append(mag[sel].max())
        out_phase.append(phase[j])
        out_sens.append(sens[j])
    name = "PID" + "".join(f" + {chain.LAYOUT.block(b).label}" for b in chain.SWITCHABLE if b in enabled)
    return {"loop": name, "f_hz": out_f, "mag_db": out_mag, "phase_deg": out_phase, "sens_db": out_sens,
            "margins": m, "zones_db": [limit for _, limit in common.ZONES],
            "verdict_level": linear_verdict(v)["level"],
            "zone_names": [z for z, _ in common.ZONES] + ["D"]}
