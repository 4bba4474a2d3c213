"""The supervisor block's per-sample logic (issue 8), shared by the bearing's and the whole
rotor's kernels: bumpless switching of C_g and RC, and the lift-off logic.

* **Bumpless switching** (``switch_ramp_s``): a switched part's contribution is weighted by
  w ∈ [0, 1], which :func:`ramp` moves towards 1 (wanted) or 0 by ``dw`` per sample; the
  scheduled switch-on at ``enable_at_s`` is a step (the paper's experiment).
* **Lift-off logic** (``liftoff_logic``): a touchdown / levitation state machine
  (:func:`touchdown`) with anti-windup. At a touchdown the PID integrators restart from the
  PID-only levitation value and C_g/RC drop out; the integrators hold while the amplifier
  clipped last sample or the rotor is in contact (:func:`hold`); after ``liftoff_hold_s`` of
  levitation without clipping C_g and RC ramp back in; RC runs only with C_g (alone its DC
  integration ramps the rotor off-centre).

Written by hand: a few lines of state machine that the compiled loops call every sample.
"""

from __future__ import annotations

from numba import njit

from . import integral_feedback, pid

#: the state machine's mode values
LEVITATING, TOUCHED_DOWN = 0.0, 1.0


@njit(cache=True, nogil=True)
def ramp(w, want, dw):
    """One sample of a part's contribution weight towards 1 (wanted) or 0; dw ≥ 1 is a step."""
    if want:
        return 1.0 if w + dw >= 1.0 else w + dw
    return 0.0 if w - dw <= 0.0 else w - dw


@njit(cache=True, nogil=True)
def wants(on, cg_switch, rc_switch, lift, mode):
    """(C_g wanted, RC wanted): switched on, past the enable time, and (with the lift-off logic)
    levitating; with the lift-off logic RC only together with C_g."""
    up = (not lift) or mode == LEVITATING
    cg_want = on and cg_switch and up
    rc_want = on and rc_switch and up and (cg_switch or not lift)
    return cg_want, rc_want


@njit(cache=True, nogil=True)
def hold(lift, sat_prev, mode, free_n):
    """Anti-windup (PID on_touchdown = hold): the integrators hold while the amplifier clipped
    last sample or while in contact."""
    return lift and (sat_prev > 0.5 or (mode == TOUCHED_DOWN and free_n == 0.0))


@njit(cache=True, nogil=True)
def touchdown(contact, mode, free_n, sat_prev, hold_n):
    """One sample of the touchdown / levitation state machine. Returns (mode, free_n, landed):
    ``landed`` is True at the sample of a touchdown (the caller then restarts the integrators
    and drops C_g and RC)."""
    landed = False
    if contact:
        landed = mode == LEVITATING
        return TOUCHED_DOWN, 0.0, landed
    if mode == TOUCHED_DOWN:
        if sat_prev > 0.5:
            return mode, 0.0, landed
        free_n += 1.0
        if free_n >= hold_n:
            return LEVITATING, free_n, landed   # levitated long enough: C_g and RC ramp back in
    return mode, free_n, landed


@njit(cache=True, nogil=True)
def cg_pid(e, i, gi, integral, deriv, e_prev, cg_on, cg_run, w_cg, hold_now, kg_dt, kp, ki_dt, kd_dt, alpha, umax):
    """One channel's C_g and PID under the supervisor: while running (``cg_run``) C_g integrates
    the current, and while on it adds w_cg·gi to the error; the PID's integrator holds
    (anti-windup) while ``hold_now``. Returns (u, e, gi, integral, deriv)."""
    if cg_on:
        if cg_run:
            gi = integral_feedback.step(i, gi, kg_dt, umax)
        e += w_cg * gi
    u, integ, deriv = pid.step(e, e_prev, integral, deriv, kp, ki_dt, kd_dt, alpha, umax)
    if hold_now:
        u -= integ - integral
        integ = integral
    return u, e, gi, integ, deriv
