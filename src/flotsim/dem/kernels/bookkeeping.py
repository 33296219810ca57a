"""Bookkeeping after a sub-step: impact events, target force sums, the first body in error.

    J_target += dt sum_i F_i,target,   event impulse += F_n dt,  peak = max(peak, F_n)
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from flotsim.dem.kernels.bundles import (
    OVERFLOW_HISTORY,
    OVERFLOW_TARGETS,
    ROW_HEADING,
    ROW_OMEGA,
    ROW_U,
    ROW_V,
    ROW_X,
    ROW_Y,
    SERIAL,
    STATUS_HISTORY_FULL,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_TARGETS_FULL,
)

__all__ = ["bookkeeping", "first_bad"]


@njit(**SERIAL)
def first_bad(bodies, overflow, inv):
    """min {b : slots of b overflowed or state of b not finite}: (status, body) of the first
    body in error (serial; only called after an error).

    The arrays are in the sub-step order; ``inv`` (body index -> position) visits them by
    body index, and the body index is returned.
    """
    f = bodies.f
    x = f[ROW_X]
    y = f[ROW_Y]
    heading = f[ROW_HEADING]
    u = f[ROW_U]
    v = f[ROW_V]
    omega = f[ROW_OMEGA]
    active = bodies.active
    for b in range(x.shape[0]):
        i = inv[b]
        if overflow[i] == OVERFLOW_HISTORY:
            return STATUS_HISTORY_FULL, b
        if overflow[i] == OVERFLOW_TARGETS:
            return STATUS_TARGETS_FULL, b
        if active[i] and not (
            math.isfinite(x[i]) and math.isfinite(y[i]) and math.isfinite(heading[i])
            and math.isfinite(u[i]) and math.isfinite(v[i]) and math.isfinite(omega[i])
        ):  # fmt: skip
            return STATUS_NONFINITE, b
    return STATUS_OK, -1


@njit(**SERIAL)
def bookkeeping(touches, events, t0, dt, ev_buf, ev_n, work):
    """J_target += dt sum_i F_i,target; events: impulse += F_n dt, peak = max(peak, F_n).

    Serial pass after a sub-step (from t0 to t0 + dt, s): impact events and target force sums
    (:class:`Events`).  Events of targets no longer touched are closed into ``ev_buf`` (rows:
    body, target, t_start, t_end, peak normal force, impulse; enlarged when full).  Returns
    (status, event buffer, events stored, offending body or -1).  The ``touches`` are in the
    sub-step order (``work.perm``: body at each position, ``work.inv``: position of each
    body), the ``events`` by body index.  Only the bodies that touch a target or have an open
    event are visited (listed in ``work.listed`` by two sequential scans), in the order of
    their indices, so the sums and the events do not depend on the order of the sub-steps.
    """
    touch_count = touches.count
    touch_target = touches.target
    touch_force = touches.force
    ev_count = events.count
    ev_target = events.target
    ev_start = events.start
    ev_last = events.last
    ev_peak = events.peak
    ev_impulse = events.impulse
    target_sum = events.target_sum
    target_peak = events.target_peak
    inv = work.inv
    perm = work.perm
    listed = work.listed
    n = touch_count.shape[0]
    t1 = t0 + dt
    n_targets = target_sum.shape[0]
    sub = np.zeros((n_targets, 3))
    m = 0
    for q in range(n):
        if touch_count[q] > 0:
            listed[m] = perm[q]
            m += 1
    for b in range(n):
        if ev_count[b] > 0 and touch_count[inv[b]] == 0:
            listed[m] = b
            m += 1
    listed[:m].sort()
    for r in range(m):
        b = listed[r]
        i = inv[b]
        nt = touch_count[i]
        ne = ev_count[b]
        for q in range(nt):
            tg = touch_target[i, q]
            sub[tg, 0] += touch_force[i, q, 0]
            sub[tg, 1] += touch_force[i, q, 1]
            sub[tg, 2] += touch_force[i, q, 2]
        w = 0
        for k in range(ne):
            tg = ev_target[b, k]
            found = -1
            for q in range(nt):
                if touch_target[i, q] == tg:
                    found = q
            if found < 0:
                if ev_n >= ev_buf.shape[0]:
                    grown = np.empty((2 * ev_buf.shape[0] + 16, 6))
                    grown[:ev_n] = ev_buf[:ev_n]
                    ev_buf = grown
                ev_buf[ev_n, 0] = b
                ev_buf[ev_n, 1] = tg
                ev_buf[ev_n, 2] = ev_start[b, k]
                ev_buf[ev_n, 3] = ev_last[b, k]
                ev_buf[ev_n, 4] = ev_peak[b, k]
                ev_buf[ev_n, 5] = ev_impulse[b, k]
                ev_n += 1
            else:
                fn = touch_force[i, found, 0]
                ev_target[b, w] = tg
                ev_start[b, w] = ev_start[b, k]
                ev_last[b, w] = t1
                ev_peak[b, w] = max(ev_peak[b, k], fn)
                ev_impulse[b, w] = ev_impulse[b, k] + fn * dt
                w += 1
        n_kept = w
        for q in range(nt):
            tg = touch_target[i, q]
            known = False
            for k in range(n_kept):
                if ev_target[b, k] == tg:
                    known = True
            if not known:
                if w >= ev_target.shape[1]:
                    return STATUS_TARGETS_FULL, ev_buf, ev_n, b
                fn = touch_force[i, q, 0]
                ev_target[b, w] = tg
                ev_start[b, w] = t0
                ev_last[b, w] = t1
                ev_peak[b, w] = fn
                ev_impulse[b, w] = fn * dt
                w += 1
        ev_count[b] = w
    for tg in range(n_targets):
        target_sum[tg, 0] += sub[tg, 0] * dt
        target_sum[tg, 1] += sub[tg, 1] * dt
        target_sum[tg, 2] += sub[tg, 2] * dt
        target_peak[tg] = max(target_peak[tg], sub[tg, 0])
    return STATUS_OK, ev_buf, ev_n, -1
