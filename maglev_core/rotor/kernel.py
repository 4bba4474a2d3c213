"""Sampled loop of the whole rotor: 4 DOF plant, four channels A-x, A-y, B-x, B-y.

Every index comes from the declared chain (``chain.py``, :data:`chain.LAYOUT` with four
channels); the per-channel blocks are the bearing's, run by the bearing's own compiled
steps. Each sample k:

1. supervisor (``bearing.supervisor``, as in the bearing's kernel): what C_g and RC should do,
   their ramped (bumpless) weights, the notch's fade, anti-windup; the two backup bearings'
   contacts (``bearing.contact``) and the touchdown / levitation state machine;
2. sensors: s_c = k_s·(displacement at the sensor plane + runout of that sensor), turned into
   the bearing planes' displacements when ``sensor_transform`` (``model.sensor_map``);
3. per channel, in the bearing kernel's order: C_g → PID → repetitive + C_f → notch; plus the
   gyroscopic cross-feedback (``cross_feedback``) on the differential commands;
4. i_cmd = clip(k_w·u, ±current_limit) per channel (now, or one sample later);
5. plant: exact ZOH step of the 12 states with the generalised force = gravity + static
   and couple unbalance (at mid-step) + gimbal moment + the contacts of the two backup bearings.

During a run-up (``ramp_on``) the speed follows the ramp sample by sample: the ZOH matrices
are interpolated on a speed grid, the repetitive delay is retuned every sample
(``rc_tuning``), a speed-tracking notch is retuned every sample (``notch.biquad``), and the
repetitive output fades in only inside its stable speed band and out outside it (bumpless),
its memory cleared once faded out.

``run.py_func`` is the plain-Python reference. Hand-written for the same reason as the
bearing kernel: no library steps this mixed linear/nonlinear sampled loop at this speed.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..bearing import contact as contact_law
from ..bearing import amplifier, disturbance, notch, repetitive, supervisor
from ..layout import Ready
from . import cross_feedback, model, rc_tuning
from .chain import LAYOUT, NOTCH_MIN_HZ

# ---- indices, all derived from the declared chain (chain.py); numba folds them as constants
L = LAYOUT
_c, _s, _g = L.coef, L.state, L.glob
CH = L.stride                                  # channel c's state at c·CH
DT, T_ENABLE, T = _c("clock", "dt"), _c("clock", "t_enable"), _g("clock", "t")
RAMP_DW, LIFTOFF, HOLD_N = (_c("supervisor", n) for n in ("ramp_dw", "liftoff", "hold_n"))
W_CG, W_RC, MODE, FREE_N, SAT_PREV, SCHEDULED = (_g("supervisor", n) for n in ("w_cg", "w_rc", "mode", "free_n",
                                                                              "sat_prev", "scheduled"))
SPEED, RAMP_ON, RAMP_START, RAMP_TOP, RAMP_RATE, GRID_DHZ, BAND_LO, BAND_HI, FADE_STEP = (
    _c("runup", n) for n in ("speed", "ramp_on", "start", "top", "rate", "grid_dhz", "band_lo", "band_hi",
                             "fade_step"))
N_TRACK, N_WIDTH, N_DEPTH = _c("runup", "notch_track"), _c("runup", "notch_width"), _c("runup", "notch_depth")
SPEED_NOW, RC_GAIN, NDELAY_NOW = _g("runup", "speed_now"), _g("runup", "rc_gain"), _g("runup", "ndelay_now")
PM, IA, IB, FGRAV, I_LIFT = (_c("plant", n) for n in ("pm", "ia", "ib", "fgrav", "i_lift"))
#: the plant's [state | input] vector (model.py): q, q̇ (8), currents (4) | commands (4), forces (4)
NXU, NQ = model.N_STATE + model.N_INPUT, model.N_MECH
XI, XCMD, XF = NQ, model.N_STATE, model.N_STATE + model.N_CMD
N_PM = L.size("plant", "pm")                   # mechanical rows of [Ad | Bd]: NQ × NXU
assert N_PM == NQ * NXU and NQ == 8
Q = _g("plant", "q")                           # [x, y, φx, φy, ẋ, ẏ, φ̇x, φ̇y]
QX, QY, PX, PY, VX, VY, WX, WY = range(Q, Q + model.N_MECH)
I = _s("plant", "i")
ZB, ZS, ZC, SMAP = _c("geometry", "zb"), _c("geometry", "zs"), _c("geometry", "zc"), _c("geometry", "smap")
UNB_ME, UNB_PH, CPL, CPL_PH, RO = (_c("disturbance", n) for n in ("unb_me", "unb_ph", "cpl", "cpl_ph", "ro"))
THETA = _g("disturbance", "theta")
GIMBAL_M, GIMBAL_PER_W = _c("gimbal", "m"), _c("gimbal", "per_w")
CLEAR, KC, CC, MEFF, MU = (_c("contact", n) for n in ("clear", "kc", "cc", "meff", "mu"))
N_TOUCH = _g("contact", "n_touch")
KS = _c("sensor", "ks")
KG_DT, CG_ON, GI, ACTIVE_CG = _c("cg", "kg_dt"), _c("cg", "on"), _s("cg", "gi"), _g("cg", "active")
KP, KI_DT, KD_DT, ALPHA = (_c("pid", n) for n in ("kp", "ki_dt", "kd_dt", "alpha"))
PI, PD, EPREV = _s("pid", "integral"), _s("pid", "deriv"), _s("pid", "e_prev")
KRC, FL_A, FL_B, CF_B0, CF_B1, CF_A1, NDELAY = (_c("rc", n) for n in ("krc", "fl_a", "fl_b", "cf_b0", "cf_b1",
                                                                     "cf_a1", "ndelay"))
RC_ON, ACTIVE_RC, WIDX = _c("rc", "on"), _g("rc", "active"), _g("rc", "widx")
RP, RD, CFX, CFY = (_s("rc", n) for n in ("p", "d", "lead_x", "lead_y"))
NB0, NB1, NB2, NA1, NA2, NFADE = (_c("notch", n) for n in ("b0", "b1", "b2", "a1", "a2", "fade"))
NOTCH_ON, ACTIVE_NOTCH, NMIX = _c("notch", "on"), _g("notch", "active"), _g("notch", "mix")
NS1, NS2 = _s("notch", "s1"), _s("notch", "s2")
CROSS_ON, CROSS_KV, CROSS_KD = _c("cross", "on"), _c("cross", "kv"), _c("cross", "kd")
XS_PREV, YS_PREV, XRATE, YRATE = (_g("cross", n) for n in ("xs_prev", "ys_prev", "xrate", "yrate"))
ACTIVE_CROSS = _g("cross", "active")
DELAY1, UPREV = _c("delay", "one"), _s("delay", "u_prev")
KW, ILIM, U_MAX, N_SAT = _c("amplifier", "kw"), _c("amplifier", "ilim"), _c("amplifier", "u_max"), _g("amplifier", "n_sat")
LEVITATING, TOUCHED_DOWN = supervisor.LEVITATING, supervisor.TOUCHED_DOWN
N_COEF, N_STATE = L.n_coef, L.n_state
#: compiled into :func:`run` and returned by it: detects a cached kernel built for another layout
LAYOUT_KEY = float(L.key())

COLUMNS = ("t_s", "x_a_um", "y_a_um", "x_b_um", "y_b_um", "i_ax_A", "i_ay_A", "i_bx_A", "i_by_A",
           "u_ax_V", "u_ay_V", "u_bx_V", "u_by_V", "contact", "speed_hz", "rc_gain")
O_T, O_X, O_I, O_U = (COLUMNS.index(n) for n in ("t_s", "x_a_um", "i_ax_A", "u_ax_V"))
O_CONTACT, O_SPEED, O_RC = (COLUMNS.index(n) for n in ("contact", "speed_hz", "rc_gain"))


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
    Returns :data:`LAYOUT_KEY` (see :func:`ready`).
    """
    dt = co[DT]
    umax = co[U_MAX]
    size = buf.shape[1]
    st_out = st
    st = st.copy()
    # the mechanical rows of [Ad | Bd] stored column by column (pm_t[j·NQ + r] = pm[r·NXU + j]), so
    # that the product below runs over contiguous memory with the eight row sums in step
    pm_t = np.empty((NXU, NQ))
    for r in range(NQ):
        for j in range(NXU):
            pm_t[j, r] = co[PM + r * NXU + j]
    x = np.empty(NXU)
    mech = np.empty(NQ)
    ramp = co[RAMP_ON] > 0.5
    n_grid = grid.shape[0]
    speed = co[SPEED]
    ndelay = co[NDELAY]
    nb0, nb1, nb2, na1, na2 = co[NB0], co[NB1], co[NB2], co[NA1], co[NA2]
    track = co[N_TRACK] > 0.0
    fuc = fus = muc = mus = 0.0
    lift = co[LIFTOFF] > 0.5          # the lift-off logic: anti-windup + touchdown state machine
    # the coefficients do not change within a call: read once here, not every sample
    t_enable, ramp_dw, hold_n = co[T_ENABLE], co[RAMP_DW], co[HOLD_N]
    cg_switch, rc_switch = co[CG_ON] > 0.5, co[RC_ON] > 0.5
    ramp_start, ramp_rate, grid_dhz = co[RAMP_START], co[RAMP_RATE], co[GRID_DHZ]
    t_top = (co[RAMP_TOP] - ramp_start) / ramp_rate if ramp else 0.0
    band_lo, band_hi, fade_step = co[BAND_LO], co[BAND_HI], co[FADE_STEP]
    n_track, n_width, n_depth = co[N_TRACK], co[N_WIDTH], co[N_DEPTH]
    notch_on, nfade = co[NOTCH_ON] > 0.5, co[NFADE]
    clear, kc, cc, mu = co[CLEAR], co[KC], co[CC], co[MU]
    zc0, zc1, meff0, meff1 = co[ZC], co[ZC + 1], co[MEFF], co[MEFF + 1]
    zs0, zs1, zb0, zb1, ks = co[ZS], co[ZS + 1], co[ZB], co[ZB + 1], co[KS]
    m00, m01, m10, m11 = co[SMAP], co[SMAP + 1], co[SMAP + 2], co[SMAP + 3]
    smap = not (m00 == 1.0 and m01 == 0.0 and m10 == 0.0 and m11 == 1.0)
    gimbal_m, gimbal_per_w = co[GIMBAL_M], co[GIMBAL_PER_W]
    cross_on, cross_kv, cross_kd, inv_dt = co[CROSS_ON], co[CROSS_KV], co[CROSS_KD], (1.0 / dt if dt > 0.0 else 0.0)
    kg_dt, kp, ki_dt, kd_dt, alpha = co[KG_DT], co[KP], co[KI_DT], co[KD_DT], co[ALPHA]
    krc, fl_a, fl_b, cf_b0, cf_b1, cf_a1 = co[KRC], co[FL_A], co[FL_B], co[CF_B0], co[CF_B1], co[CF_A1]
    delay1, kw, ilim, fgrav, ia, ib = co[DELAY1] > 0.5, co[KW], co[ILIM], co[FGRAV], co[IA], co[IB]
    # the mechanical state q, q̇ stays in local variables through the loop (stored back at the end)
    qx, qy, px, py, vx, vy, wx, wy = st[QX], st[QY], st[PX], st[PY], st[VX], st[VY], st[WX], st[WY]
    for k in range(n_steps):
        t = st[T]
        theta = st[THETA]
        on = t >= t_enable
        # ---- supervisor (bearing.supervisor, as the bearing's kernel): C_g and RC wanted, their
        # ramped weights; the scheduled switch-on at enable_at_s is a step
        cg_want, rc_want = supervisor.wants(on, cg_switch, rc_switch, lift, st[MODE])
        if on and st[SCHEDULED] < 0.5:
            st[SCHEDULED] = 1.0
            st[W_CG] = 1.0 if cg_want else 0.0
            st[W_RC] = 1.0 if rc_want else 0.0
        st[W_CG] = supervisor.ramp(st[W_CG], cg_want, ramp_dw)
        st[W_RC] = supervisor.ramp(st[W_RC], rc_want, ramp_dw)
        cg_on = cg_want or st[W_CG] > 0.0
        rc_on = rc_want or st[W_RC] > 0.0
        rc_gain = 1.0
        if ramp:
            tr = t - t_enable
            if tr < 0.0 or tr > 2.0 * t_top:
                tr = 0.0
            speed = ramp_start + ramp_rate * (t_top - abs(tr - t_top))
            gpos = speed / grid_dhz
            g0 = min(int(gpos), n_grid - 2)
            wgt = gpos - g0
            for r in range(NQ):
                for j in range(NXU):
                    rj = r * NXU + j
                    pm_t[j, r] = (1.0 - wgt) * grid[g0, rj] + wgt * grid[g0 + 1, rj]
            # the run-up's band fade on top of the supervisor's weight: RC only inside its stable band
            in_band = band_lo <= speed <= band_hi
            rc_gain = st[RC_GAIN]
            if rc_want and in_band:
                rc_gain = min(1.0, rc_gain + fade_step)
            else:
                rc_gain = max(0.0, rc_gain - fade_step)
            st[RC_GAIN] = rc_gain
            rc_on = rc_on and (rc_gain > 0.0 or (rc_want and in_band))
            ndelay = rc_tuning.delay_samples(max(speed, repetitive.MIN_SPEED_HZ), fl_a, fl_b, dt)
            st[NDELAY_NOW] = ndelay
            if track:   # a speed-tracking notch follows the speed
                f0 = min(max(n_track * speed, NOTCH_MIN_HZ), notch.MAX_CENTRE_FRACTION / dt)
                nb0, nb1, nb2, na1, na2 = notch.biquad(f0, n_width, n_depth, dt)
        w = 2.0 * math.pi * speed
        # once its weight is at zero a block forgets its state, so switching on again starts clean
        if st[ACTIVE_CG] > 0.5 and not cg_on:
            for c in range(4):
                st[c * CH + GI] = 0.0
        if st[ACTIVE_RC] > 0.5 and not rc_on:
            for c in range(4):
                b = c * CH
                st[b + RP] = 0.0
                st[b + RD] = 0.0
                st[b + CFX] = 0.0
                st[b + CFY] = 0.0
                for j in range(size):
                    buf[c, j] = 0.0
        st[ACTIVE_CG] = 1.0 if cg_on else 0.0
        st[ACTIVE_RC] = 1.0 if rc_on else 0.0
        # notch: bumpless, the output fades between u and N(u)
        mix, notch_start = notch.fade(notch_on, st[NMIX], nfade)
        st[NMIX] = mix
        st[ACTIVE_NOTCH] = 1.0 if notch_on else 0.0
        hold = supervisor.hold(lift, st[SAT_PREV], st[MODE], st[FREE_N])

        # ---- backup-bearing contacts at the two backup planes, from the state at t
        fcx = 0.0
        fcy = 0.0
        mcx = 0.0
        mcy = 0.0
        contact = 0.0
        for j in range(2):
            z = zc0 if j == 0 else zc1
            fx, fy, touch = contact_law.force(qx + z * px, qy + z * py, vx + z * wx, vy + z * wy,
                                              clear, kc, cc, mu, meff0 if j == 0 else meff1, dt)
            if touch:
                contact = 1.0
            fcx += fx
            fcy += fy
            mcx += z * fx
            mcy += z * fy
        if contact > 0.0:
            st[N_TOUCH] += 1.0
        if lift:
            st[MODE], st[FREE_N], landed = supervisor.touchdown(contact > 0.0, st[MODE], st[FREE_N],
                                                                st[SAT_PREV], hold_n)
            if landed:
                # touchdown: the PID integrators restart from the PID-only levitation values;
                # C_g and RC (on_touchdown = reset) drop out at once
                for c in range(4):
                    st[c * CH + PI] = co[I_LIFT + c]
                st[W_CG] = 0.0
                st[W_RC] = 0.0
        # harmonics of θ (bearing.disturbance)
        c1, s1, c2, s2, c3, s3 = disturbance.harmonics(theta)
        # static and couple unbalance at mid-step (phasors recomputed only while the speed ramps)
        if ramp or k == 0:
            fuc, fus, muc, mus = _unbalance_phasors(co, w, dt)
        fux = c1 * fuc - s1 * fus
        fuy = s1 * fuc + c1 * fus
        mux = c1 * muc - s1 * mus
        muy = s1 * muc + c1 * mus
        mg = gimbal_per_w * w if ramp else gimbal_m

        out[k, O_T] = t
        widx = int(st[WIDX])
        rx, ry = disturbance.runout_xy(co, RO, c1, s1, c2, s2, c3, s3)
        sens0 = ks * (qx + zs0 * px + rx)
        sens1 = ks * (qy + zs0 * py + ry)
        rx, ry = disturbance.runout_xy(co, RO + 6, c1, s1, c2, s2, c3, s3)
        sens2 = ks * (qx + zs1 * px + rx)
        sens3 = ks * (qy + zs1 * py + ry)
        if smap:   # the sensor signals turned into the bearing planes' displacements (model.sensor_map)
            sens0, sens2 = m00 * sens0 + m01 * sens2, m10 * sens0 + m11 * sens2
            sens1, sens3 = m00 * sens1 + m01 * sens3, m10 * sens1 + m11 * sens3
        dux = 0.0
        duy = 0.0
        if cross_on > 0.5:
            dsx = sens2 - sens0
            dsy = sens3 - sens1
            dux, duy, st[XRATE], st[YRATE] = cross_feedback.step(
                dsx, dsy, st[XS_PREV], st[YS_PREV], st[XRATE], st[YRATE], alpha, inv_dt, cross_kv, cross_kd)
            st[XS_PREV] = dsx
            st[YS_PREV] = dsy
            dux *= w
            duy *= w
        st[ACTIVE_CROSS] = cross_on
        sat = 0.0
        for c in range(4):
            b = c * CH
            i = st[b + I]
            s_c = sens0 if c == 0 else (sens1 if c == 1 else (sens2 if c == 2 else sens3))
            u, st[b + EPREV], st[b + GI], st[b + PI], st[b + PD] = supervisor.cg_pid(
                -s_c, i, st[b + GI], st[b + PI], st[b + PD], st[b + EPREV], cg_on, cg_want and not hold,
                st[W_CG], hold, kg_dt, kp, ki_dt, kd_dt, alpha, umax)
            if rc_on:
                y_lead, st[b + RP], st[b + RD], st[b + CFX] = repetitive.plug_in_step(
                    i, buf[c], widx, ndelay, st[b + RP], st[b + RD], st[b + CFX], st[b + CFY],
                    krc, fl_a, fl_b, cf_b0, cf_b1, cf_a1, umax)
                st[b + CFY] = y_lead
                u += (st[W_RC] * rc_gain) * y_lead
            if mix > 0.0:
                u, st[b + NS1], st[b + NS2] = notch.channel(u, notch_start, mix, st[b + NS1], st[b + NS2],
                                                           nb0, nb1, nb2, na1, na2)
            # differential cross-feedback: +δ on bearing B, −δ on bearing A
            du = dux if c % 2 == 0 else duy
            u += du if c >= 2 else -du
            if delay1:
                u, st[b + UPREV] = st[b + UPREV], u
            icmd, clipped = amplifier.command(u, kw, ilim)
            if clipped:
                sat = 1.0
            x[XCMD + c] = icmd
            out[k, O_I + c] = i
            out[k, O_U + c] = u
        st[N_SAT] += sat
        st[SAT_PREV] = sat
        # plant: generalised forces [F_x, F_y, M_x, M_y]
        x[XF] = -fgrav + fux + fcx
        x[XF + 1] = -fgrav + fuy + fcy
        x[XF + 2] = mux + mcx + mg
        x[XF + 3] = muy + mcy
        x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7] = qx, qy, px, py, vx, vy, wx, wy
        for c in range(4):
            x[XI + c] = st[c * CH + I]
        # true displacement at the bearing planes, for the traces
        for j in range(2):
            z = zb0 if j == 0 else zb1
            out[k, O_X + 2 * j] = (qx + z * px) * 1e6
            out[k, O_X + 1 + 2 * j] = (qy + z * py) * 1e6
        # mech = [Ad | Bd]·x, each row summed over j in ascending order (as a row-by-row product)
        # (eight scalar sums in registers, one per row; NQ == 8 is asserted above)
        m0 = m1 = m2 = m3 = m4 = m5 = m6 = m7 = 0.0
        for j in range(NXU):
            xj = x[j]
            col = pm_t[j]
            m0 += col[0] * xj
            m1 += col[1] * xj
            m2 += col[2] * xj
            m3 += col[3] * xj
            m4 += col[4] * xj
            m5 += col[5] * xj
            m6 += col[6] * xj
            m7 += col[7] * xj
        qx, qy, px, py, vx, vy, wx, wy = m0, m1, m2, m3, m4, m5, m6, m7
        for c in range(4):
            st[c * CH + I] = ia * x[XI + c] + ib * x[XCMD + c]
        out[k, O_CONTACT] = contact
        out[k, O_SPEED] = speed
        out[k, O_RC] = st[W_RC] * rc_gain if rc_on else 0.0
        st[WIDX] = widx + 1 if widx + 1 < size else 0   # (widx + 1) mod size, widx in [0, size)
        st[T] = t + dt
        theta += w * dt
        if theta > 2.0 * math.pi:
            theta -= 2.0 * math.pi
        st[THETA] = theta
        st[SPEED_NOW] = speed
    st[QX], st[QY], st[PX], st[PY], st[VX], st[VY], st[WX], st[WY] = qx, qy, px, py, vx, vy, wx, wy
    st_out[:] = st
    return LAYOUT_KEY


new_state, new_coefficients = L.new_state, L.new_coefficients
#: makes sure the compiled :func:`run` was built for :data:`LAYOUT` (numba's cache does not notice a
#: change of the index constants in chain.py); recompiles a stale cached kernel
ready = Ready(run, int(LAYOUT_KEY), lambda: (0, new_coefficients(), new_state(), np.zeros((4, 1)), np.zeros((2, N_PM)),
                                                np.zeros((0, len(COLUMNS)))))
