"""Can a contact start during a flow step?  (The travel bound behind the DEM's sub-stepping.)

The DEM resolves a contact with sub-steps a fraction of the contact oscillation period; away
from any contact the bodies only feel the fluid force and the bed friction, both held constant
over the flow step, and one sub-step integrates them as well as a hundred.  With every body's
bounding circle (radius ``reach`` = capsule half-length + radius) grown by a bound on how far
it can move in the step, a body may touch another body, a solid side of the domain or a
structure's bounding box only where the grown circles meet and then the capsules themselves
(segment distance against the sum of radii and travel bounds).  The bound is conservative:
:func:`travel_bound` doubles the largest displacement the constant forces allow.

The coupled model steps the DEM with ``advance(..., clusters=True)``: the DEM finds the
*contact clusters* of the step with this bound (the connected components of the bodies that
may touch, :func:`flotsim.dem.kernels.contact_clusters`), sub-steps each group of clusters with
its own stiffest contact and every other body once.  :func:`contacts_possible` is the yes/no
form of the test (is there any cluster?).  :class:`Capsules` and :func:`travel_bound` live in
the DEM's kernels and are re-exported here.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from flotsim.dem.kernels import Capsules, closest_points, travel_bound

__all__ = ["Capsules", "contacts_possible", "segment_gap", "travel_bound"]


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
