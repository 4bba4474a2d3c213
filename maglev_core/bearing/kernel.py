"""Sampled simulation loop of the Xu 2017 bearing (both radial axes), compiled with numba.

Each sample k, for X and Y:

1. sensor: y = k_s·(x + x_r(θ)); coil current measured exactly;
2. controller (as the DSP runs it, blocks of chain.py): C_g integrator → PID → repetitive
   internal model and C_f lead, each active only when switched on and t ≥ enable time →
   notch (when switched on, fading in/out);
3. amplifier command i_cmd = clip(k_w·u, ±current_limit) — applied now, or one sample
   later with a computation delay;
4. plant: exact ZOH step of (x, v, i) with the force F = gravity + unbalance (evaluated at
   mid-step) + backup-bearing contact (radial spring-damper beyond the clearance, with
   Coulomb friction against the whirl; the rotor's spin is not modelled in the contact).

Everything is bounded for any gains: the amplifier clips, contact stops the rotor, and the
controller states are clamped to ±``U_MAX`` volts. ``run.py_func`` is the same loop in
plain Python (the reference the tests compare against). Written by hand because no library
steps a mixed linear/nonlinear sampled loop with a fractional delay line at this speed. The
block steps it calls (``supervisor``, ``contact``, ``disturbance``, ``amplifier``, the C_g + PID
``supervisor.cg_pid``, ``repetitive.plug_in_step``, ``notch.fade`` / ``channel``) are the whole
rotor's kernel's too; what both still write out is each block's place in the loop.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..layout import Ready
from . import contact as contact_law
from . import amplifier, disturbance, notch, repetitive, supervisor
from .chain import LAYOUT

# ---- indices, all derived from the declared chain (chain.py); numba folds them as constants
L = LAYOUT
_c, _s, _g = L.coef, L.state, L.glob
DT, T_ENABLE, T = _c("clock", "dt"), _c("clock", "t_enable"), _g("clock", "t")
AD, BD, FGRAV = _c("plant", "ad"), _c("plant", "bd"), _c("plant", "fgrav")
X, V, I = _s("plant", "x"), _s("plant", "v"), _s("plant", "i")
DTHETA, F_UNB_C, F_UNB_S = _c("disturbance", "dtheta"), _c("disturbance", "f_unb_c"), _c("disturbance", "f_unb_s")
RO_C, RO_S, THETA = _c("disturbance", "ro_c"), _c("disturbance", "ro_s"), _g("disturbance", "theta")
CLEAR, KC, CC, M, MU = (_c("contact", n) for n in ("clear", "kc", "cc", "m", "mu"))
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
DELAY1, UPREV = _c("delay", "one"), _s("delay", "u_prev")
KW, ILIM, U_MAX, N_SAT = _c("amplifier", "kw"), _c("amplifier", "ilim"), _c("amplifier", "u_max"), _g("amplifier", "n_sat")
RAMP_DW, LIFTOFF, HOLD_N, I_LIFT = (_c("supervisor", n) for n in ("ramp_dw", "liftoff", "hold_n", "i_lift"))
W_CG, W_RC, MODE, FREE_N, SAT_PREV, SCHEDULED = (_g("supervisor", n) for n in ("w_cg", "w_rc", "mode", "free_n",
                                                                              "sat_prev", "scheduled"))
#: MODE values of the touchdown / levitation state machine (the lift-off logic)
LEVITATING, TOUCHED_DOWN = supervisor.LEVITATING, supervisor.TOUCHED_DOWN
AXIS = L.stride
N_COEF, N_STATE = L.n_coef, L.n_state
#: compiled into :func:`run` and returned by it: detects a cached kernel built for another layout
LAYOUT_KEY = float(L.key())

#: trace columns written by :func:`run`
COLUMNS = ("t_s", "x_um", "y_um", "ix_A", "iy_A", "ux_V", "uy_V", "contact")


@njit(cache=True, nogil=True)
def run(n_steps, co, st, buf, out):
    """Advance ``n_steps`` samples in place; write one row of :data:`COLUMNS` per sample.
    Returns :data:`LAYOUT_KEY` (see :func:`ready`)."""
    dt = co[DT]
    umax = co[U_MAX]
    size = buf.shape[1]
    st_out = st
    st = st.copy()  # a private copy the compiler knows is not aliased by buf or out
    lift = co[LIFTOFF] > 0.5          # the lift-off logic: anti-windup + touchdown state machine
    for k in range(n_steps):
        t = st[T]
        theta = st[THETA]
        on = t >= co[T_ENABLE]
        # ---- supervisor (chain.py, supervisor.py): what C_g and RC should do; with the lift-off
        # logic they are off while touched down, and RC runs only with C_g (alone its DC integration ramps)
        cg_want, rc_want = supervisor.wants(on, co[CG_ON] > 0.5, co[RC_ON] > 0.5, lift, st[MODE])
        if on and st[SCHEDULED] < 0.5:
            # the scheduled switch-on at enable_at_s is a step, as in the paper's experiment
            st[SCHEDULED] = 1.0
            st[W_CG] = 1.0 if cg_want else 0.0
            st[W_RC] = 1.0 if rc_want else 0.0
        # ---- switch hooks: C_g and RC on_switch_on/off = bumpless, their contribution ramps
        st[W_CG] = supervisor.ramp(st[W_CG], cg_want, co[RAMP_DW])
        st[W_RC] = supervisor.ramp(st[W_RC], rc_want, co[RAMP_DW])
        cg_on = cg_want or st[W_CG] > 0.0
        rc_on = rc_want or st[W_RC] > 0.0
        # once its ramp is at zero a block forgets its state, so switching on again starts clean
        if st[ACTIVE_CG] > 0.5 and not cg_on:
            st[GI] = 0.0
            st[AXIS + GI] = 0.0
        if st[ACTIVE_RC] > 0.5 and not rc_on:
            for a in range(2):
                b = a * AXIS
                st[b + RP] = 0.0
                st[b + RD] = 0.0
                st[b + CFX] = 0.0
                st[b + CFY] = 0.0
                for j in range(size):
                    buf[a, j] = 0.0
        st[ACTIVE_CG] = 1.0 if cg_on else 0.0
        st[ACTIVE_RC] = 1.0 if rc_on else 0.0
        # notch, on_switch_on / on_switch_off = bumpless: a fresh start begins at the steady
        # state of its input, and the output fades between u and N(u) (mix ramps 0 <-> 1)
        mix, notch_start = notch.fade(co[NOTCH_ON] > 0.5, st[NMIX], co[NFADE])
        st[NMIX] = mix
        st[ACTIVE_NOTCH] = 1.0 if co[NOTCH_ON] > 0.5 else 0.0
        # anti-windup (PID on_touchdown = hold): while the amplifier clipped last sample, or while
        # in contact, the integrators hold instead of winding up against their clamps
        hold = supervisor.hold(lift, st[SAT_PREV], st[MODE], st[FREE_N])

        # ---- backup-bearing contact (radial, contact.py), from the state at t, and the touchdown hooks
        fcx, fcy, touch = contact_law.force(st[X], st[AXIS + X], st[V], st[AXIS + V],
                                            co[CLEAR], co[KC], co[CC], co[MU], co[M], dt)
        contact = 1.0 if touch else 0.0
        if touch:
            st[N_TOUCH] += 1.0
        if lift:
            st[MODE], st[FREE_N], landed = supervisor.touchdown(touch, st[MODE], st[FREE_N], st[SAT_PREV],
                                                                co[HOLD_N])
            if landed:
                # touchdown: the PID integrator restarts from the PID-only levitation value
                # (wound up, it would keep the rotor down once the gains are good again);
                # C_g and RC (on_touchdown = reset) drop out at once
                st[PI] = co[I_LIFT]
                st[AXIS + PI] = co[I_LIFT]
                st[W_CG] = 0.0
                st[W_RC] = 0.0
        # harmonics of the rotor angle θ, and the runout x_r (eq. 3) they make (disturbance.py)
        c1, s1, c2, s2, c3, s3 = disturbance.harmonics(theta)
        rx, ry = disturbance.runout_xy(co, RO_C, c1, s1, c2, s2, c3, s3)
        # unbalance force m·ε·Ω²·(cos, sin)(θ + χ) at mid-step (eq. 1-2)
        fux = c1 * co[F_UNB_C] - s1 * co[F_UNB_S]
        fuy = s1 * co[F_UNB_C] + c1 * co[F_UNB_S]

        out[k, 0] = t
        out[k, 7] = contact
        widx = int(st[WIDX])
        sat = 0.0
        for a in range(2):
            b = a * AXIS
            x = st[b + X]
            v = st[b + V]
            i = st[b + I]
            y = co[KS] * (x + (rx if a == 0 else ry))
            u, st[b + EPREV], st[b + GI], st[b + PI], st[b + PD] = supervisor.cg_pid(
                -y, i, st[b + GI], st[b + PI], st[b + PD], st[b + EPREV], cg_on, cg_want and not hold, st[W_CG],
                hold, co[KG_DT], co[KP], co[KI_DT], co[KD_DT], co[ALPHA], umax)
            if rc_on:
                y_lead, st[b + RP], st[b + RD], st[b + CFX] = repetitive.plug_in_step(
                    i, buf[a], widx, co[NDELAY], st[b + RP], st[b + RD], st[b + CFX], st[b + CFY],
                    co[KRC], co[FL_A], co[FL_B], co[CF_B0], co[CF_B1], co[CF_A1], umax)
                st[b + CFY] = y_lead
                u += st[W_RC] * y_lead
            if mix > 0.0:
                u, st[b + NS1], st[b + NS2] = notch.channel(u, notch_start, mix, st[b + NS1], st[b + NS2],
                                                           co[NB0], co[NB1], co[NB2], co[NA1], co[NA2])
            if co[DELAY1] > 0.5:
                u, st[b + UPREV] = st[b + UPREV], u
            icmd, clipped = amplifier.command(u, co[KW], co[ILIM])
            if clipped:
                sat = 1.0
            force = -co[FGRAV] + (fux if a == 0 else fuy) + (fcx if a == 0 else fcy)
            st[b + X] = co[AD + 0] * x + co[AD + 1] * v + co[AD + 2] * i + co[BD + 0] * icmd + co[BD + 1] * force
            st[b + V] = co[AD + 3] * x + co[AD + 4] * v + co[AD + 5] * i + co[BD + 2] * icmd + co[BD + 3] * force
            st[b + I] = co[AD + 6] * x + co[AD + 7] * v + co[AD + 8] * i + co[BD + 4] * icmd + co[BD + 5] * force
            out[k, 1 + a] = x * 1e6
            out[k, 3 + a] = i
            out[k, 5 + a] = u
        st[N_SAT] += sat
        st[SAT_PREV] = sat
        st[WIDX] = (widx + 1) % size
        st[T] = t + dt
        theta += co[DTHETA]
        if theta > 2.0 * math.pi:
            theta -= 2.0 * math.pi
        st[THETA] = theta
    st_out[:] = st
    return LAYOUT_KEY


new_state, new_coefficients = L.new_state, L.new_coefficients
#: makes sure the compiled :func:`run` was built for :data:`LAYOUT` (numba's cache does not notice a
#: change of the index constants in chain.py); recompiles a stale cached kernel
ready = Ready(run, int(LAYOUT_KEY), lambda: (0, new_coefficients(), new_state(), np.zeros((2, 1)),
                                            np.zeros((0, len(COLUMNS)))))
