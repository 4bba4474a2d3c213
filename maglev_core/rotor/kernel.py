"""Sampled loop of the whole rotor: 4 DOF plant, four channels A-x, A-y, B-x, B-y.

Each sample k:

1. sensors: s_c = k_s·(displacement at the sensor plane + runout of that sensor);
2. per channel, the bearing's own blocks in the bearing kernel's order (``bearing.pid``,
   ``bearing.integral_feedback``, ``bearing.repetitive``): C_g → PID → repetitive + C_f;
   plus the gyroscopic cross-feedback (``cross_feedback``) on the differential commands;
3. i_cmd = clip(k_w·u, ±current_limit) per channel (now, or one sample later);
4. plant: exact ZOH step of the 12 states with the generalised force = gravity + static
   and couple unbalance (at mid-step) + gimbal moment + the contacts of the two backup
   bearings (the bearing kernel's contact law, one per backup plane).

During a run-up (``RAMP_ON``) the speed follows the ramp sample by sample: the ZOH matrices
are interpolated on a speed grid, the repetitive delay is retuned every sample
(``rc_tuning``) and the repetitive output fades in only inside its stable speed band and
fades out outside it (bumpless), its memory cleared once faded out.

``run.py_func`` is the plain-Python reference. Hand-written for the same reason as the
bearing kernel: no library steps this mixed linear/nonlinear sampled loop at this speed.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..bearing import integral_feedback, pid, repetitive
from . import cross_feedback, rc_tuning

# ---- coefficients -------------------------------------------------------------------------
N_PM = 8 * 20                          # mechanical rows of [Ad | Bd]: 8 × (12 states + 8 inputs)
PM = 0
IA, IB = 160, 161                      # amplifier ZOH: i' = IA·i + IB·i_cmd
KS, KW, ILIM, FGRAV, DT = 162, 163, 164, 165, 166
KP, KI_DT, KD_DT, ALPHA = 167, 168, 169, 170
KG_DT = 171
KRC, FL_A, FL_B, CF_B0, CF_B1, CF_A1, NDELAY = 172, 173, 174, 175, 176, 177, 178
CG_ON, RC_ON, T_ENABLE, DELAY1, U_MAX = 179, 180, 181, 182, 183
CLEAR, KC, CC, MEFF_A, MEFF_B, MU = 184, 185, 186, 187, 188, 189
ZS_A, ZS_B, ZC_A, ZC_B = 190, 191, 192, 193
RO_A, RO_B = 194, 200                  # per sensor: (x_ri·cos α_ri, x_ri·sin α_ri), i = 1..3
UNB_ME, UNB_PH, CPL, CPL_PH = 206, 207, 208, 209   # m·ε; χ; (J_t − J_p)·τ; its phase
GIMBAL_M = 210                         # J_p·Ω·ω_g at the set speed (N·m), scales with Ω in a ramp
GIMBAL_PER_W = 211                     # J_p·ω_g
CROSS_ON, CROSS_KV, CROSS_KD = 212, 213, 214
SPEED, RAMP_ON, RAMP_START, RAMP_TOP, RAMP_RATE, GRID_DHZ = 215, 216, 217, 218, 219, 220
BAND_LO, BAND_HI, FADE_STEP = 221, 222, 223
ZB_A, ZB_B = 224, 225
N_COEF = 226

# ---- state ----------------------------------------------------------------------------------
QX, QY, PX, PY, VX, VY, WX, WY = range(8)   # plant: q = [x, y, φx, φy], then q̇
ICUR = 8                                     # currents of channels 0..3 at 8..11
CH0 = 12                                     # per-channel controller states from here
PI, PD, EPREV, GI, RP, RD, CFX, CFY, UPREV = range(9)
CH = 9
T = CH0 + 4 * CH                             # 48
THETA, WIDX, N_TOUCH, N_SAT, ACTIVE_CG, ACTIVE_RC = 49, 50, 51, 52, 53, 54
XS_PREV, YS_PREV, XRATE, YRATE = 55, 56, 57, 58   # cross-feedback: tilt signals and rates
SPEED_NOW, RC_GAIN, NDELAY_NOW = 59, 60, 61
N_STATE = 62

COLUMNS = ("t_s", "x_a_um", "y_a_um", "x_b_um", "y_b_um", "i_ax_A", "i_ay_A", "i_bx_A", "i_by_A",
           "u_ax_V", "u_ay_V", "u_bx_V", "u_by_V", "contact", "speed_hz", "rc_gain")


@njit(cache=True, nogil=True)
def _contact(dx, dy, vx, vy, clear, kc, cc, mu, meff, dt):
    """Radial spring-damper beyond the clearance with Coulomb friction on the whirl (the
    bearing kernel's law). Returns (f_x, f_y, touching)."""
    r2 = dx * dx + dy * dy
    if r2 <= clear * clear:
        return 0.0, 0.0, False
    r = math.sqrt(r2)
    nx = dx / r
    ny = dy / r
    vr = vx * nx + vy * ny
    fn = kc * (r - clear) + cc * vr
    if fn <= 0.0:
        return 0.0, 0.0, True
    vt = -vx * ny + vy * nx
    ft = min(mu * fn, 0.5 * meff * abs(vt) / dt)
    if vt < 0.0:
        ft = -ft
    return -fn * nx + ft * ny, -fn * ny - ft * nx, True


@njit(cache=True, nogil=True)
def _unbalance_phasors(co, w, dt):
    """m·ε·Ω²·e^{j(χ+Ωh/2)} and (J_t−J_p)·τ·Ω²·e^{j(phase+Ωh/2)} as (re, im, re, im)."""
    half = 0.5 * w * dt
    w2 = w * w
    fu = co[UNB_ME] * w2
    mu_ = co[CPL] * w2
    return (fu * math.cos(co[UNB_PH] + half), fu * math.sin(co[UNB_PH] + half),
            mu_ * math.cos(co[CPL_PH] + half), mu_ * math.sin(co[CPL_PH] + half))


@njit(cache=True, nogil=True)
def run(n_steps, co, st, buf, grid, out):
    """Advance ``n_steps`` samples in place; one row of :data:`COLUMNS` per sample.

    ``grid[g]`` holds the mechanical [Ad | Bd] rows at speed g·GRID_DHZ (used while ramping).
    """
    dt = co[DT]
    umax = co[U_MAX]
    size = buf.shape[1]
    st_out = st
    st = st.copy()
    pm = co[PM:PM + N_PM].copy()
    x = np.empty(20)
    mech = np.empty(8)
    sens = np.empty(4)
    ramp = co[RAMP_ON] > 0.5
    n_grid = grid.shape[0]
    speed = co[SPEED]
    ndelay = co[NDELAY]
    fuc = fus = muc = mus = 0.0
    for k in range(n_steps):
        t = st[T]
        theta = st[THETA]
        on = t >= co[T_ENABLE]
        cg_on = on and co[CG_ON] > 0.5
        rc_on = on and co[RC_ON] > 0.5
        rc_gain = 1.0
        if ramp:
            t_top = (co[RAMP_TOP] - co[RAMP_START]) / co[RAMP_RATE]
            tr = t - co[T_ENABLE]
            if tr < 0.0 or tr > 2.0 * t_top:
                tr = 0.0
            speed = co[RAMP_START] + co[RAMP_RATE] * (t_top - abs(tr - t_top))
            gpos = speed / co[GRID_DHZ]
            g0 = min(int(gpos), n_grid - 2)
            wgt = gpos - g0
            for j in range(N_PM):
                pm[j] = (1.0 - wgt) * grid[g0, j] + wgt * grid[g0 + 1, j]
            in_band = co[BAND_LO] <= speed <= co[BAND_HI]
            rc_gain = st[RC_GAIN]
            if rc_on and in_band:
                rc_gain = min(1.0, rc_gain + co[FADE_STEP])
            else:
                rc_gain = max(0.0, rc_gain - co[FADE_STEP])
            st[RC_GAIN] = rc_gain
            rc_on = rc_gain > 0.0 or (rc_on and in_band)
            ndelay = rc_tuning.delay_samples(max(speed, repetitive.MIN_SPEED_HZ), co[FL_A], co[FL_B], dt)
            st[NDELAY_NOW] = ndelay
        w = 2.0 * math.pi * speed
        # a block switched off forgets its state, so switching it on again starts clean
        if st[ACTIVE_CG] > 0.5 and not cg_on:
            for c in range(4):
                st[CH0 + c * CH + GI] = 0.0
        if st[ACTIVE_RC] > 0.5 and not rc_on:
            for c in range(4):
                b = CH0 + c * CH
                st[b + RP] = 0.0
                st[b + RD] = 0.0
                st[b + CFX] = 0.0
                st[b + CFY] = 0.0
                for j in range(size):
                    buf[c, j] = 0.0
        st[ACTIVE_CG] = 1.0 if cg_on else 0.0
        st[ACTIVE_RC] = 1.0 if rc_on else 0.0

        # backup-bearing contacts at the two backup planes, from the state at t
        fcx = 0.0
        fcy = 0.0
        mcx = 0.0
        mcy = 0.0
        contact = 0.0
        for j in range(2):
            z = co[ZC_A + j]
            fx, fy, touch = _contact(st[QX] + z * st[PX], st[QY] + z * st[PY],
                                     st[VX] + z * st[WX], st[VY] + z * st[WY],
                                     co[CLEAR], co[KC], co[CC], co[MU], co[MEFF_A + j], dt)
            if touch:
                contact = 1.0
            fcx += fx
            fcy += fy
            mcx += z * fx
            mcy += z * fy
        if contact > 0.0:
            st[N_TOUCH] += 1.0
        # harmonics of θ by angle addition
        c1 = math.cos(theta)
        s1 = math.sin(theta)
        c2 = c1 * c1 - s1 * s1
        s2 = 2.0 * s1 * c1
        c3 = c2 * c1 - s2 * s1
        s3 = s2 * c1 + c2 * s1
        # static and couple unbalance at mid-step (phasors recomputed only while the speed ramps)
        if ramp or k == 0:
            fuc, fus, muc, mus = _unbalance_phasors(co, w, dt)
        fux = c1 * fuc - s1 * fus
        fuy = s1 * fuc + c1 * fus
        mux = c1 * muc - s1 * mus
        muy = s1 * muc + c1 * mus
        mg = co[GIMBAL_PER_W] * w if ramp else co[GIMBAL_M]

        out[k, 0] = t
        widx = int(st[WIDX])
        for j in range(2):
            ro = RO_A + 6 * j
            rx = (co[ro] * s1 + co[ro + 3] * c1 + co[ro + 1] * s2 + co[ro + 4] * c2
                  + co[ro + 2] * s3 + co[ro + 5] * c3)
            ry = -(co[ro] * c1 - co[ro + 3] * s1 + co[ro + 1] * c2 - co[ro + 4] * s2
                   + co[ro + 2] * c3 - co[ro + 5] * s3)
            zs = co[ZS_A + j]
            sens[2 * j] = co[KS] * (st[QX] + zs * st[PX] + rx)
            sens[2 * j + 1] = co[KS] * (st[QY] + zs * st[PY] + ry)
        dux = 0.0
        duy = 0.0
        if co[CROSS_ON] > 0.5:
            dsx = sens[2] - sens[0]
            dsy = sens[3] - sens[1]
            dux, duy, st[XRATE], st[YRATE] = cross_feedback.step(
                dsx, dsy, st[XS_PREV], st[YS_PREV], st[XRATE], st[YRATE], co[ALPHA], 1.0 / dt,
                co[CROSS_KV], co[CROSS_KD])
            st[XS_PREV] = dsx
            st[YS_PREV] = dsy
            dux *= w
            duy *= w
        for c in range(4):
            b = CH0 + c * CH
            i = st[ICUR + c]
            e = -sens[c]
            if cg_on:
                st[b + GI] = integral_feedback.step(i, st[b + GI], co[KG_DT], umax)
                e += st[b + GI]
            u, st[b + PI], st[b + PD] = pid.step(e, st[b + EPREV], st[b + PI], st[b + PD],
                                                 co[KP], co[KI_DT], co[KD_DT], co[ALPHA], umax)
            st[b + EPREV] = e
            if rc_on:
                p, d = repetitive.step(-i, buf[c], widx, ndelay, st[b + RP], st[b + RD],
                                       co[FL_A], co[FL_B], umax)
                st[b + RP] = p
                st[b + RD] = d
                x_lead = co[KRC] * p
                y_lead = repetitive.lead_step(x_lead, st[b + CFX], st[b + CFY],
                                              co[CF_B0], co[CF_B1], co[CF_A1])
                if y_lead > umax:
                    y_lead = umax
                elif y_lead < -umax:
                    y_lead = -umax
                st[b + CFX] = x_lead
                st[b + CFY] = y_lead
                u += rc_gain * y_lead
            # differential cross-feedback: +δ on bearing B, −δ on bearing A
            du = dux if c % 2 == 0 else duy
            u += du if c >= 2 else -du
            if co[DELAY1] > 0.5:
                u, st[b + UPREV] = st[b + UPREV], u
            icmd = co[KW] * u
            if icmd > co[ILIM]:
                icmd = co[ILIM]
                st[N_SAT] += 1.0
            elif icmd < -co[ILIM]:
                icmd = -co[ILIM]
                st[N_SAT] += 1.0
            x[12 + c] = icmd
            out[k, 5 + c] = i
            out[k, 9 + c] = u
        # plant: generalised forces [F_x, F_y, M_x, M_y]
        x[16] = -co[FGRAV] + fux + fcx
        x[17] = -co[FGRAV] + fuy + fcy
        x[18] = mux + mcx + mg
        x[19] = muy + mcy
        for j in range(12):
            x[j] = st[j]
        # true displacement at the bearing planes, for the traces
        for j in range(2):
            z = co[ZB_A + j]
            out[k, 1 + 2 * j] = (st[QX] + z * st[PX]) * 1e6
            out[k, 2 + 2 * j] = (st[QY] + z * st[PY]) * 1e6
        for r in range(8):
            acc = 0.0
            row = r * 20
            for j in range(20):
                acc += pm[row + j] * x[j]
            mech[r] = acc
        for r in range(8):
            st[r] = mech[r]
        for c in range(4):
            st[ICUR + c] = co[IA] * x[ICUR + c] + co[IB] * x[12 + c]
        out[k, 13] = contact
        out[k, 14] = speed
        out[k, 15] = rc_gain if rc_on else 0.0
        st[WIDX] = (widx + 1) % size
        st[T] = t + dt
        theta += w * dt
        if theta > 2.0 * math.pi:
            theta -= 2.0 * math.pi
        st[THETA] = theta
        st[SPEED_NOW] = speed
    st_out[:] = st
    return n_steps


def new_state() -> np.ndarray:
    return np.zeros(N_STATE)


def new_coefficients() -> np.ndarray:
    return np.zeros(N_COEF)
