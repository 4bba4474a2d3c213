"""The sampled simulation loop of the maglev table (numba; ``run.py_func`` is the Python reference).

One call advances ``n`` controller samples. Per sample:

1. sensors: corner displacements z_k = J·q, times the sensor gain (V);
2. controllers: decoupling on — eq. 16–18 to (z, b·α, a·β), three PID loops, eq. 19–22 back
   to four corner drives; off — four PID loops on the corner sensors (heave gains). Each loop:
   u = K_p·(w_p·r − y) + I + K_d·d/dt(w_d·r − y), I += K_i·e·T (conditional integration when
   the amplifier is at its limit); w_p, w_d are the set-point weights of ``pid_form``. With the
   fuzzy tuner, K_p, K_i, K_d come from eq. 26–28 every sample (fuzzy_pid.gains);
3. amplifiers: command i* = k_a·u clipped at ±i_max, then the first-order lag, discretised by
   ZOH per substep (coefficients from scipy in simulator.py);
4. mechanics: eq. 1 per pair (force_law.pair_force), corner stops as spring–dampers, gravity,
   the push pulse, M·q̈ = Jᵀ·F + Q; semi-implicit Euler over ``substeps`` substeps.

State and coefficients are flat float64 arrays; the index constants below, derived from
chain.py's declared blocks, name their slots.
Every sample writes one row of ``out`` (columns OUT_*). Non-finite states cannot arise from
bounded gains, but a guard puts the table back on its stops and sets the ``diverged`` flag if
they ever do, so no NaN or inf ever leaves the kernel.
"""

from __future__ import annotations

import numba
import numpy as np

from ..layout import ensure_current
from .chain import LAYOUT
from .force_law import pair_force
from .fuzzy_pid import gains as fuzzy_gains

# --- state and coefficients: every index derived from the declared chain (chain.py) -------------
L = LAYOUT
_c, _g = L.coef, L.glob
S_Q, S_V, S_DIVERGED = _g("mechanics", "q"), _g("mechanics", "v"), _g("mechanics", "diverged")   # 3, 3: z, α, β
S_I, S_SAT = _g("amplifier", "i"), _g("amplifier", "sat")   # 4: amplifier output (control) currents, A
S_T, S_REF, S_PUSH_LEFT = _g("clock", "t"), _g("setpoint", "ref"), _g("push", "left")
S_INT, S_XD, S_D, S_EP, S_EC = (_g("pid", n) for n in ("int", "xd", "d", "ep", "ec"))   # 4 loops each
S_KP = _g("pid", "k_eff")          # 3: effective K_p, K_i, K_d of loop 0 at the last sample
S_TOUCH, S_TOUCH_SAMPLES = _g("stops", "touch"), _g("stops", "touch_samples")
N_STATE = L.n_state

C_DT, C_NSUB = _c("clock", "dt"), _c("clock", "nsub")
C_AMP_A, C_AMP_B, C_KAMP, C_ILIM = (_c("amplifier", n) for n in ("amp_a", "amp_b", "kamp", "ilim"))
C_KS = _c("sensor", "ks")          # sensor gain, V/m
C_KQ, C_BU, C_BL, C_GAP, C_GMIN = (_c("magnets", n) for n in ("kq", "bu", "bl", "gap", "gmin"))
C_ZSTOP, C_KC, C_CC = _c("stops", "zstop"), _c("stops", "kc"), _c("stops", "cc")
C_MINV, C_QG, C_VMAX, C_WMAX = (_c("mechanics", n) for n in ("minv", "qg", "vmax", "wmax"))
C_XK, C_YK = _c("geometry", "xk"), _c("geometry", "yk")
C_DEC = _c("decoupling", "on")
C_WP, C_WD = _c("setpoint", "wp"), _c("setpoint", "wd")
C_GAIN, C_DALPHA, C_DBETA, C_IMAX = (_c("pid", n) for n in ("gain", "dalpha", "dbeta", "imax"))
C_FUZZY, C_FE, C_FEC, C_DK = (_c("fuzzy", n) for n in ("on", "fe", "fec", "dk"))
C_PUSHF, C_PUSHQ = _c("push", "force"), _c("push", "q")
N_COEF = L.n_coef
#: compiled into :func:`run` and returned by it: detects a cached kernel built for another layout
LAYOUT_KEY = float(L.key())

# --- output columns --------------------------------------------------------------------------------
OUT_T = 0
OUT_Z = 1          # µm
OUT_ROLL = 2       # mrad
OUT_PITCH = 3      # mrad
OUT_GAP = 4        # 4: upper air gap per corner, mm
OUT_I = 8          # 4: control current per pair, A
OUT_REF = 12       # µm
OUT_KP = 13        # effective K_p of loop 0
OUT_FLAGS = 14     # bit 0: touching now, bit 1: saturated now, bit 2: diverged
N_OUT = 15


TINY = 1e-150


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _ftz(x):
    """Flush values that would decay into subnormal floats (100x slower arithmetic) to zero."""
    return x if abs(x) > TINY else 0.0


@numba.njit(cache=True, nogil=True, error_model="numpy")
def run(n, coef, state, rules, out):
    """Advance ``n`` samples in place; write one row per sample into ``out[:n]``. Returns
    :data:`LAYOUT_KEY` (see :func:`ready`)."""
    dt = coef[C_DT]
    nsub = int(coef[C_NSUB])
    hs = dt / nsub
    ks = coef[C_KS]
    dec = coef[C_DEC] > 0.5
    fuzzy = coef[C_FUZZY] > 0.5
    nloop = 3 if dec else 4
    ilim = coef[C_ILIM]
    y4 = np.empty(4)
    yl = np.empty(4)
    rl = np.empty(4)
    ul = np.empty(4)
    uk = np.empty(4)
    icmd = np.empty(4)
    zk = np.empty(4)
    vk = np.empty(4)
    fk = np.empty(4)
    kg = np.empty(3)
    kiv = np.empty(4)
    sat_k = np.empty(4)
    for s in range(n):
        # 1. sensors ------------------------------------------------------------------------
        for k in range(4):
            y4[k] = ks * (state[S_Q] + coef[C_YK + k] * state[S_Q + 1] - coef[C_XK + k] * state[S_Q + 2])
        r = ks * state[S_REF]
        if dec:                                            # eq. 16-18, corner-equivalent units
            yl[0] = 0.25 * (y4[0] + y4[1] + y4[2] + y4[3])
            yl[1] = 0.25 * (-y4[0] - y4[1] + y4[2] + y4[3])
            yl[2] = 0.25 * (y4[0] - y4[1] + y4[2] - y4[3])
            rl[0] = r
            rl[1] = 0.0
            rl[2] = 0.0
        else:
            for k in range(4):
                yl[k] = y4[k]
                rl[k] = r
        # 2. controllers --------------------------------------------------------------------
        sat_now = False
        for j in range(nloop):
            g = j if dec else 0
            e = rl[j] - yl[j]
            state[S_EC + j] = _ftz(coef[C_DALPHA] * state[S_EC + j] + coef[C_DBETA] * (e - state[S_EP + j]))
            state[S_EP + j] = e
            xd = coef[C_WD] * rl[j] - yl[j]
            state[S_D + j] = _ftz(coef[C_DALPHA] * state[S_D + j] + coef[C_DBETA] * (xd - state[S_XD + j]))
            state[S_XD + j] = xd
            kp = coef[C_GAIN + 3 * g]
            ki = coef[C_GAIN + 3 * g + 1]
            kd = coef[C_GAIN + 3 * g + 2]
            if fuzzy:
                fuzzy_gains(kp, ki, kd, e * coef[C_FE], state[S_EC + j] * coef[C_FEC],
                            coef[C_DK], coef[C_DK + 1], coef[C_DK + 2], rules, kg)
                kp = kg[0]
                ki = kg[1]
                kd = kg[2]
            kiv[j] = ki
            if j == 0:
                state[S_KP] = kp
                state[S_KP + 1] = ki
                state[S_KP + 2] = kd
            ul[j] = kp * (coef[C_WP] * rl[j] - yl[j]) + state[S_INT + j] + kd * state[S_D + j]
        # corner drives: eq. 19-22, or one loop per corner
        if dec:
            uk[0] = ul[0] - ul[1] + ul[2]
            uk[1] = ul[0] - ul[1] - ul[2]
            uk[2] = ul[0] + ul[1] + ul[2]
            uk[3] = ul[0] + ul[1] - ul[2]
        else:
            for k in range(4):
                uk[k] = ul[k]
        for k in range(4):
            sat_k[k] = 0.0
            c = coef[C_KAMP] * uk[k]
            if c > ilim:
                c = ilim
                sat_k[k] = 1.0
                sat_now = True
            elif c < -ilim:
                c = -ilim
                sat_k[k] = -1.0
                sat_now = True
            icmd[k] = c
        # integrators, with conditional integration (anti-windup): hold I while a corner this
        # loop drives is at its limit and the error would push it further
        for j in range(nloop):
            e = state[S_EP + j]
            hold = False
            for k in range(4):
                sg = 0.0                                   # sign of loop j in corner k (eq. 19-22)
                if not dec:
                    sg = 1.0 if k == j else 0.0
                elif j == 0:
                    sg = 1.0
                elif j == 1:
                    sg = -1.0 if k < 2 else 1.0
                else:
                    sg = 1.0 if (k == 0 or k == 2) else -1.0
                if sat_k[k] * sg * e > 0.0:
                    hold = True
            if not hold:
                x = state[S_INT + j] + kiv[j] * e * dt
                state[S_INT + j] = min(max(x, -coef[C_IMAX]), coef[C_IMAX])
        # record the sample instant
        t = state[S_T]
        out[s, OUT_T] = t
        out[s, OUT_Z] = state[S_Q] * 1e6
        out[s, OUT_ROLL] = state[S_Q + 1] * 1e3
        out[s, OUT_PITCH] = state[S_Q + 2] * 1e3
        touching = False
        for k in range(4):
            zc = y4[k] / ks
            out[s, OUT_GAP + k] = (coef[C_GAP] - zc) * 1e3
            out[s, OUT_I + k] = state[S_I + k]
        out[s, OUT_REF] = state[S_REF] * 1e6
        out[s, OUT_KP] = state[S_KP]
        # 3.-4. amplifiers and mechanics over the sample --------------------------------------
        for h in range(nsub):
            for k in range(4):
                state[S_I + k] = _ftz(coef[C_AMP_A] * state[S_I + k] + coef[C_AMP_B] * icmd[k])
            q0 = state[S_Q]
            q1 = state[S_Q + 1]
            q2 = state[S_Q + 2]
            v0 = state[S_V]
            v1 = state[S_V + 1]
            v2 = state[S_V + 2]
            g0 = coef[C_QG]
            g1 = coef[C_QG + 1]
            g2 = coef[C_QG + 2]
            if state[S_PUSH_LEFT] > 0.0:
                g0 += coef[C_PUSHF] * coef[C_PUSHQ]
                g1 += coef[C_PUSHF] * coef[C_PUSHQ + 1]
                g2 += coef[C_PUSHF] * coef[C_PUSHQ + 2]
                state[S_PUSH_LEFT] -= hs
            for k in range(4):
                xk = coef[C_XK + k]
                yk = coef[C_YK + k]
                zk[k] = q0 + yk * q1 - xk * q2
                vk[k] = v0 + yk * v1 - xk * v2
                f = pair_force(coef[C_KQ + k], coef[C_BU], coef[C_BL], state[S_I + k], zk[k],
                               coef[C_GAP], coef[C_GMIN])
                pen = zk[k] - coef[C_ZSTOP]                     # upper stop
                if pen > 0.0:
                    fc = -coef[C_KC] * pen - coef[C_CC] * vk[k]
                    if fc < 0.0:
                        f += fc
                    touching = True
                pen = -coef[C_ZSTOP] - zk[k]                    # lower stop
                if pen > 0.0:
                    fc = coef[C_KC] * pen - coef[C_CC] * vk[k]
                    if fc > 0.0:
                        f += fc
                    touching = True
                fk[k] = f
                g0 += f
                g1 += yk * f
                g2 -= xk * f
            a0 = coef[C_MINV] * g0 + coef[C_MINV + 1] * g1 + coef[C_MINV + 2] * g2
            a1 = coef[C_MINV + 3] * g0 + coef[C_MINV + 4] * g1 + coef[C_MINV + 5] * g2
            a2 = coef[C_MINV + 6] * g0 + coef[C_MINV + 7] * g1 + coef[C_MINV + 8] * g2
            v0 += a0 * hs
            v1 += a1 * hs
            v2 += a2 * hs
            vmax = coef[C_VMAX]
            wmax = coef[C_WMAX]
            if not np.isfinite(v0 + v1 + v2 + q0 + q1 + q2):
                state[S_DIVERGED] = 1.0
                v0 = 0.0
                v1 = 0.0
                v2 = 0.0
                q0 = -coef[C_ZSTOP]
                q1 = 0.0
                q2 = 0.0
                for k in range(4):
                    state[S_I + k] = 0.0
                for j in range(4):
                    state[S_INT + j] = 0.0
                    state[S_D + j] = 0.0
                    state[S_EC + j] = 0.0
            else:
                v0 = min(max(v0, -vmax), vmax)
                v1 = min(max(v1, -wmax), wmax)
                v2 = min(max(v2, -wmax), wmax)
                q0 += v0 * hs
                q1 += v1 * hs
                q2 += v2 * hs
            state[S_Q] = _ftz(q0)
            state[S_Q + 1] = _ftz(q1)
            state[S_Q + 2] = _ftz(q2)
            state[S_V] = _ftz(v0)
            state[S_V + 1] = _ftz(v1)
            state[S_V + 2] = _ftz(v2)
        if touching:
            state[S_TOUCH] = 1.0
            state[S_TOUCH_SAMPLES] += 1.0
        if sat_now:
            state[S_SAT] = 1.0
        flags = 0.0
        if touching:
            flags += 1.0
        if sat_now:
            flags += 2.0
        if state[S_DIVERGED] > 0.0:
            flags += 4.0
        out[s, OUT_FLAGS] = flags
        state[S_T] = t + dt
    return LAYOUT_KEY


_checked = False


def ready() -> None:
    """Make sure the compiled :func:`run` was built for :data:`LAYOUT` (numba's cache does not
    notice a change of the index constants in chain.py); recompiles a stale cached kernel."""
    global _checked
    if not _checked:
        from .fuzzy_pid import RULES

        ensure_current(run, int(LAYOUT_KEY), 0, np.zeros(N_COEF), np.zeros(N_STATE), RULES, np.zeros((0, N_OUT)))
        _checked = True
