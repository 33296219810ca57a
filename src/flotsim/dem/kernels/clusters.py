"""Contact clusters of a flow step: the bodies whose swept capsules may touch, by components.

    i ~ j  <=>  d(s_i, s_j) <= r_i + r_j + m_i + m_j + 2 margin,
    clusters = connected components of ~ that hold a body which may touch another body or a
    solid side or structure, or which keeps a contact or an open impact event

(s the capsule axes, r the capsule radii, m the travel bounds of :func:`travel_bound`).  Bodies
in no cluster cannot touch anything during the step; the bodies of two different clusters
cannot touch each other while each stays within its travel bound.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from flotsim._jit import INLINE
from flotsim.dem.kernels.bundles import SERIAL
from flotsim.dem.kernels.geometry import closest_points
from flotsim.dem.kernels.neighbours import build_cell_list

__all__ = ["cluster_groups", "contact_clusters", "swept_gap", "travel_bound"]


@njit(cache=True)
def travel_bound(u, v, omega, force, mass, reach, active, dt, safety):
    """m_i = safety (dt |w_i| + dt^2 |F_i| / m_i + dt |omega_i| reach_i), shape (n,).

    Upper bound (m) on how far any point of each body moves in ``dt`` seconds without contacts,
    with the current velocity ``w``, the fluid force ``F`` (held over the step) and the yaw
    rate; 0 for inactive bodies.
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


@njit(**INLINE)
def swept_gap(caps, i, j):
    """d(s_i, s_j) - r_i - r_j: gap (m) between the capsules of bodies i and j (< 0: overlap)."""
    ai = caps.heading[i] + caps.axis_offset[i]
    aj = caps.heading[j] + caps.axis_offset[j]
    exi = caps.half_length[i] * math.cos(ai)
    eyi = caps.half_length[i] * math.sin(ai)
    exj = caps.half_length[j] * math.cos(aj)
    eyj = caps.half_length[j] * math.sin(aj)
    xi = caps.x[i]
    yi = caps.y[i]
    xj = caps.x[j]
    yj = caps.y[j]
    s, t = closest_points(xi - exi, yi - eyi, xi + exi, yi + eyi,
                          xj - exj, yj - eyj, xj + exj, yj + eyj)  # fmt: skip
    gx = (xi - exi) + 2.0 * exi * s - ((xj - exj) + 2.0 * exj * t)
    gy = (yi - eyi) + 2.0 * eyi * s - ((yj - eyj) + 2.0 * eyj * t)
    return math.sqrt(gx * gx + gy * gy) - caps.radius[i] - caps.radius[j]


@njit(**INLINE)
def _root(parent, i):
    """Root of i's component (path halving); the root is the smallest index of the component."""
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@njit(**INLINE)
def _join(parent, i, j):
    """Merge the components of i and j under the smaller of their roots."""
    a = _root(parent, i)
    b = _root(parent, j)
    if a < b:
        parent[b] = a
    elif b < a:
        parent[a] = b


@njit(**INLINE)
def _near_obstacle(caps, i, g, wall_pos, wall_closed, boxes):
    """Whether body i's bounding circle grown by g - reach_i reaches a solid side or a box."""
    x = caps.x[i]
    y = caps.y[i]
    if wall_closed[0] and x - g <= wall_pos[0]:
        return True
    if wall_closed[1] and x + g >= wall_pos[1]:
        return True
    if wall_closed[2] and y - g <= wall_pos[2]:
        return True
    if wall_closed[3] and y + g >= wall_pos[3]:
        return True
    for s in range(boxes.shape[0]):
        if boxes[s, 0] - g <= x <= boxes[s, 1] + g and boxes[s, 2] - g <= y <= boxes[s, 3] + g:
            return True
    return False


@njit(**SERIAL)
def contact_clusters(caps, move, wall_pos, wall_closed, boxes, margin, hist_count,
                     hist_partner, event_count, label):  # fmt: skip
    """label_i = min {j : j ~* i} if i's component is a cluster, else -1.

    The connected components of the bodies whose swept capsules may touch: bodies i and j are
    joined when d(s_i, s_j) <= r_i + r_j + m_i + m_j + 2 ``margin`` (capsule axes s, radii r,
    travel bounds m = ``move``), and when either keeps the other in its contact history.  A
    component is a cluster when one of its bodies may touch another one, or a solid side or a
    structure's bounding box (its bounding circle grown by m_i + margin), or keeps a contact
    (``hist_count`` > 0) or an open impact event (``event_count`` > 0).  The pairs come from a
    cell list of cells 2 (max reach + max m + margin) (:func:`build_cell_list`), each pair
    once: O(N) for evenly spread bodies.  The labels are the smallest body index of each
    cluster, so they depend on nothing but the bodies.

    Parameters
    ----------
    caps : Capsules
        The bodies' plan-view capsules.
    move : ndarray, shape (n,)
        Travel bound of each body over the step (m).
    wall_pos, wall_closed : ndarray, shape (4,)
        Domain sides (x_min, x_max, y_min, y_max; m) and which are solid.
    boxes : ndarray, shape (s, 4)
        Bounding boxes of the structures (x_min, x_max, y_min, y_max; m).
    margin : float
        Extra clearance (m).
    hist_count, hist_partner : ndarray (n,), (n, S)
        Contact history (partner ids >= 0 are bodies).
    event_count : ndarray, shape (n,)
        Open impact events of each body.
    label : ndarray of int64, shape (n,)
        Output: cluster label of each body, -1 for the bodies in no cluster (and inactive ones).

    Returns
    -------
    n_clusters, n_members : int
    """
    active = caps.active
    reach = caps.reach
    n = active.shape[0]
    parent = np.arange(n)
    held = np.zeros(n, dtype=np.bool_)
    r_max = 0.0
    m_max = 0.0
    for i in range(n):
        label[i] = -1
        if not active[i]:
            continue
        r_max = max(r_max, reach[i])
        m_max = max(m_max, move[i])
        if hist_count[i] > 0 or event_count[i] > 0:
            held[i] = True
        elif _near_obstacle(caps, i, reach[i] + move[i] + margin, wall_pos, wall_closed, boxes):
            held[i] = True
        for k in range(hist_count[i]):
            p = hist_partner[i, k]
            if p >= 0 and p < n and active[p]:
                _join(parent, i, p)
    if n == 0:
        return 0, 0
    cells = build_cell_list(caps.x, caps.y, active, 2.0 * (r_max + m_max + margin),
                            np.zeros(0, dtype=np.int64))  # fmt: skip
    order = cells.order
    x = caps.x
    y = caps.y
    for r in range(cells.run_start.shape[0] - 1):
        for ka in range(cells.run_start[r], cells.run_start[r + 1]):
            i = order[ka]
            for part in range(2):
                lo = ka + 1 if part == 0 else cells.up_lo[r]
                hi = cells.same_hi[r] if part == 0 else cells.up_hi[r]
                for kk in range(lo, hi):
                    j = order[kk]
                    clear = move[i] + move[j] + 2.0 * margin
                    gap = reach[i] + reach[j] + clear
                    dx = x[j] - x[i]
                    dy = y[j] - y[i]
                    if dx * dx + dy * dy > gap * gap:
                        continue
                    if swept_gap(caps, i, j) <= clear:
                        _join(parent, i, j)
                        held[i] = True
                        held[j] = True
    flag = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        if active[i] and held[i]:
            flag[_root(parent, i)] = True
    n_clusters = 0
    n_members = 0
    for i in range(n):
        if not active[i]:
            continue
        root = _root(parent, i)
        if flag[root]:
            label[i] = root
            n_members += 1
            if root == i:
                n_clusters += 1
    return n_clusters, n_members


@njit(**SERIAL)
def cluster_groups(label, q, own, k_n, two_pi_over_spp, dt):
    """n_c = max(1, ceil(dt / dt_c)), dt_c = 2 pi sqrt(min_(i in c) q_i / 2 [/ k_n]) / spp.

    The sub-steps of each cluster from its own stiffest oscillator, and the clusters grouped
    by that number.  ``q`` is m_c,i / k_i (``own``: some bodies have their own stiffness) or
    the contact mass m_c,i (then divided by the global ``k_n``), as in
    :func:`flotsim.dem.stable_substep`, which this equals for a cluster holding the stiffest
    body.

    Returns
    -------
    members : ndarray of int64, shape (m,)
        The bodies of the clusters, by group (fewest sub-steps first), by index within a group.
    group_start : ndarray of int64, shape (g + 1,)
        Group k is ``members[group_start[k]:group_start[k + 1]]``.
    group_n : ndarray of int64, shape (g,)
        Sub-steps of each group.
    """
    n = label.shape[0]
    q_min = np.full(n, np.inf)
    for i in range(n):
        c = label[i]
        if c >= 0:
            q_min[c] = min(q_min[c], q[i])
    n_sub = np.zeros(n, dtype=np.int64)
    n_max = 0
    for c in range(n):
        if label[c] == c:
            if own:
                step = two_pi_over_spp * math.sqrt(0.5 * q_min[c])
            else:
                step = two_pi_over_spp * math.sqrt(0.5 * q_min[c] / k_n)
            s = 1
            if math.isfinite(step) and step > 0.0:
                s = max(1, int(math.ceil(dt / step - 1e-9)))
            n_sub[c] = s
            n_max = max(n_max, s)
    # groups: the distinct sub-step counts, ascending
    count = np.zeros(n_max + 2, dtype=np.int64)
    for i in range(n):
        if label[i] >= 0:
            count[n_sub[label[i]]] += 1
    g = 0
    for s in range(n_max + 1):
        if count[s] > 0:
            g += 1
    group_start = np.zeros(g + 1, dtype=np.int64)
    group_n = np.zeros(g, dtype=np.int64)
    slot = np.zeros(n_max + 2, dtype=np.int64)
    k = 0
    for s in range(n_max + 1):
        if count[s] > 0:
            group_n[k] = s
            group_start[k + 1] = group_start[k] + count[s]
            slot[s] = group_start[k]
            k += 1
    members = np.empty(group_start[g], dtype=np.int64)
    for i in range(n):
        if label[i] >= 0:
            s = n_sub[label[i]]
            members[slot[s]] = i
            slot[s] += 1
    return members, group_start, group_n
