"""Can any contact start during a flow step?  (Chooses the DEM sub-stepping.)

The DEM resolves a contact with sub-steps a fraction of the contact oscillation period; away
from any contact the bodies only feel the fluid force and the bed friction, both held constant
over the flow step, and one sub-step integrates them as well as a hundred.  The coupled model
therefore asks :func:`contacts_possible` before each step: with every body's bounding circle
(radius ``reach`` = capsule half-length + radius) grown by a bound on how far it can move in the
step, does any body come near another body, a solid side of the domain or a structure's
bounding box?  Pairs whose circles meet are then compared capsule to capsule (segment
distance against the sum of radii and travel bounds).  If no contact is possible, the DEM runs
the step as one sub-step.  Whether a pair is "possible" is decided conservatively: the travel
bound (see :func:`travel_bound`) doubles the largest displacement the constant forces allow,
so a contact can only start in a step that is sub-stepped.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from flotsim.dem.kernels import closest_points

__all__ = ["Capsules", "contacts_possible", "segment_gap", "travel_bound"]


class Capsules(NamedTuple):
    """Plan-view capsules of the bodies, each (n,): centres ``x, y`` (m), bounding radius
    ``reach`` (m), ``heading`` (rad), capsule ``half_length`` and ``radius`` (m), the capsule
    axis' ``axis_offset`` from the heading (rad) and ``active``."""

    x: np.ndarray
    y: np.ndarray
    reach: np.ndarray
    heading: np.ndarray
    half_length: np.ndarray
    radius: np.ndarray
    axis_offset: np.ndarray
    active: np.ndarray


@njit(cache=True)
def travel_bound(u, v, omega, force, mass, reach, active, dt, safety):
    """Upper bound (m) on how far any point of each body moves in ``dt`` seconds, shape (n,).

    ``safety * (dt |w| + dt^2 |F| / m + dt |omega| reach)`` with the current velocity ``w``,
    the fluid force ``F`` (held over the step) and the yaw rate.
    """
    n = u.shape[0]
    out = np.zeros(n)
    for i in range(n):
        if not active[i]:
            continue
        speed = math.sqrt(u[i] * u[i] + v[i] * v[i])
        acc = math.sqrt(force[i, 0] ** 2 + force[i, 1] ** 2) / mass[i]
        out[i] = safety * (dt * speed + dt * dt * acc + dt * abs(omega[i]) * reach[i])
    return out


@njit(cache=True)
def segment_gap(p1x, p1y, q1x, q1y, p2x, p2y, q2x, q2y):
    """Shortest distance (m) between segments p1-q1 and p2-q2 (either may be a point), from
    the DEM's closest-point kernel."""
    s, t = closest_points(p1x, p1y, q1x, q1y, p2x, p2y, q2x, q2y)
    gx = p1x + (q1x - p1x) * s - (p2x + (q2x - p2x) * t)
    gy = p1y + (q1y - p1y) * s - (p2y + (q2y - p2y) * t)
    return math.sqrt(gx * gx + gy * gy)


@njit(cache=True)
def contacts_possible(caps, move, wall_pos, wall_closed, boxes, margin):
    """Whether any body may touch another body, a solid side or a structure within the step.

    Parameters
    ----------
    caps : Capsules
        The bodies' plan-view capsules: centres ``x, y`` (m), bounding radius ``reach`` (m),
        ``heading``, ``half_length``, ``radius`` (m) and ``axis_offset`` (rad), ``active``.
        Bodies whose bounding circles meet are compared capsule to capsule.
    move : ndarray, shape (n,)
        Travel bound over the step (m), from :func:`travel_bound`.
    wall_pos : ndarray, shape (4,)
        x_min, x_max, y_min, y_max (m).
    wall_closed : ndarray of bool, shape (4,)
        Solid sides (west, east, south, north).
    boxes : ndarray, shape (m, 4)
        Bounding boxes of the structures (x_min, x_max, y_min, y_max), m.
    margin : float
        Extra clearance (m).

    Returns
    -------
    bool
        True if a contact cannot be excluded (the body-body test sweeps the bodies sorted along
        the longer axis of their spread: O(n log n) for spread-out bodies).
    """
    x = caps.x
    y = caps.y
    reach = caps.reach
    active = caps.active
    heading = caps.heading
    half_length = caps.half_length
    radius = caps.radius
    axis_offset = caps.axis_offset
    n = x.shape[0]
    r_max = 0.0
    m_max = 0.0
    for i in range(n):
        if not active[i]:
            continue
        g = reach[i] + move[i] + margin
        if wall_closed[0] and x[i] - g <= wall_pos[0]:
            return True
        if wall_closed[1] and x[i] + g >= wall_pos[1]:
            return True
        if wall_closed[2] and y[i] - g <= wall_pos[2]:
            return True
        if wall_closed[3] and y[i] + g >= wall_pos[3]:
            return True
        for s in range(boxes.shape[0]):
            if (boxes[s, 0] - g <= x[i] <= boxes[s, 1] + g
                    and boxes[s, 2] - g <= y[i] <= boxes[s, 3] + g):
                return True
        r_max = max(r_max, reach[i])
        m_max = max(m_max, move[i])
    if n < 2:
        return False
    sx = x.max() - x.min()
    sy = y.max() - y.min()
    key = x if sx >= sy else y
    order = np.argsort(key)
    for a in range(n):
        i = order[a]
        if not active[i]:
            continue
        limit = key[i] + reach[i] + move[i] + r_max + m_max + 2.0 * margin
        for b in range(a + 1, n):
            j = order[b]
            if key[j] > limit:
                break
            if not active[j]:
                continue
            gap = reach[i] + reach[j] + move[i] + move[j] + 2.0 * margin
            ddx = x[j] - x[i]
            ddy = y[j] - y[i]
            if ddx * ddx + ddy * ddy > gap * gap:
                continue
            # bounding circles meet: compare the capsules themselves
            ai = heading[i] + axis_offset[i]
            aj = heading[j] + axis_offset[j]
            exi = half_length[i] * math.cos(ai)
            eyi = half_length[i] * math.sin(ai)
            exj = half_length[j] * math.cos(aj)
            eyj = half_length[j] * math.sin(aj)
            dist = segment_gap(x[i] - exi, y[i] - eyi, x[i] + exi, y[i] + eyi,
                               x[j] - exj, y[j] - eyj, x[j] + exj, y[j] + eyj)
            if dist <= radius[i] + radius[j] + move[i] + move[j] + 2.0 * margin:
                return True
    return False
