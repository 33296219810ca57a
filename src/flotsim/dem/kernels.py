"""Compiled kernels of the DEM sub-step loop (numba).

Everything the sub-step loop :func:`run_substeps` calls lives in this one module: numba's
on-disk cache is invalidated by edits of the file that defines a function, not of the files
of the functions it calls, so keeping the loop and its callees together means that an edit of
any kernel recompiles the loop instead of silently running a stale cached copy.

The physics is described in :mod:`flotsim.dem.contacts` (contact detection and force law)
and :mod:`flotsim.dem.integrator` (time integration, bed friction, exits, impact events),
which re-export the public kernels.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from flotsim._jit import FAST

WALL_PARTNER_BASE = -1
EDGE_PARTNER_BASE = -9
#: number of wall targets preceding the structures in target ids
N_WALL_TARGETS = 4

#: bodies per task of the parallel loops over the bodies
CHUNK = 512


STATUS_OK = 0
STATUS_HISTORY_FULL = 1
STATUS_TARGETS_FULL = 2
STATUS_NONFINITE = 3


# ---------------------------------------------------------------------------------------------
# neighbour search
# ---------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def build_cell_list(x, y, active, cell_size, visit, n_strips_max=64):
    """Sort the active bodies into square cells, storing only the occupied cells.

    Cells (ix, iy) = floor((x - x_min) / h), floor((y - y_min) / h) are numbered along the
    longer side of the bodies' bounding box first (the *major* axis a, the other one b) and the
    bodies are sorted by cell key a B + b (a counting sort when the bounding box holds at most
    8 N cells, else a stable merge sort; ties in the order of ``visit``), so each occupied cell
    is a run of consecutive bodies and the cells of one major line are consecutive runs.
    Memory is O(N) and a rebuild O(N) (dense) or O(N log N) (sparse), however large the
    domain: no grid of empty cells, no cap on the number of bodies or on the size of the
    domain.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Body centres (m).
    active : ndarray of bool, shape (n,)
        Inactive bodies are left out.
    cell_size : float
        Cell size h (m), >= the largest centre distance of two touching capsules.
    visit : ndarray of int64, shape (n,) or (0,)
        Order in which the bodies of one cell are listed (body indices); empty: by index.
    n_strips_max : int
        Most strips of consecutive major lines (about equal body counts) for the parallel
        phases of :func:`contact_forces`.

    Returns
    -------
    order : ndarray of int64, shape (n_active,)
        Body indices sorted by cell.
    run_start : ndarray of int64, shape (n_cells + 1,)
        Bodies of occupied cell r are ``order[run_start[r]:run_start[r + 1]]``.
    same_hi : ndarray of int64, shape (n_cells,)
        End of the bodies of cell r and of its neighbour (a, b + 1) (when occupied).
    up_lo, up_hi : ndarray of int64, shape (n_cells,)
        Range in ``order`` of the bodies of the cells (a + 1, b - 1 .. b + 1).
    strip_start : ndarray of int64, shape (n_strips + 1,)
        Strips of cells: ``run_start`` indices; a strip holds whole major lines.
    """
    n = x.shape[0]
    n_act = 0
    xmin = np.inf
    ymin = np.inf
    xmax = -np.inf
    ymax = -np.inf
    for i in range(n):
        if active[i]:
            n_act += 1
            xmin = min(xmin, x[i])
            xmax = max(xmax, x[i])
            ymin = min(ymin, y[i])
            ymax = max(ymax, y[i])
    if n_act == 0:
        z = np.zeros(0, dtype=np.int64)
        return z, np.zeros(1, dtype=np.int64), z, z, z, np.zeros(1, dtype=np.int64)
    h = max(cell_size, 1e-12)
    # keep the keys inside int64 (a domain of more than 2^30 cells a side gets larger cells)
    h = max(h, max(xmax - xmin, ymax - ymin) / 2.0**30)
    major_x = (xmax - xmin) > (ymax - ymin)
    nb = int(((ymax - ymin) if major_x else (xmax - xmin)) / h) + 1
    width = nb + 2  # minor index b + 1 in [1, nb]: b - 1 and b + 1 stay inside a line
    keys = np.empty(n_act, dtype=np.int64)
    idx = np.empty(n_act, dtype=np.int64)
    k = 0
    by_index = visit.shape[0] == 0
    for q in range(n):
        i = q if by_index else visit[q]
        if active[i]:
            ix = int((x[i] - xmin) / h)
            iy = int((y[i] - ymin) / h)
            a = ix if major_x else iy
            b = iy if major_x else ix
            keys[k] = a * width + b + 1
            idx[k] = i
            k += 1
    na = int(((xmax - xmin) if major_x else (ymax - ymin)) / h) + 1
    n_keys = na * width
    dense = n_keys <= 8 * n_act + 1024
    if dense:  # counting sort, O(N + cells)
        start = np.zeros(n_keys + 1, dtype=np.int64)
        for q in range(n_act):
            start[keys[q] + 1] += 1
        for c in range(n_keys):
            start[c + 1] += start[c]
        order = np.empty(n_act, dtype=np.int64)
        skeys = np.empty(n_act, dtype=np.int64)
        for q in range(n_act):
            c = keys[q]
            order[start[c]] = idx[q]
            skeys[start[c]] = c
            start[c] += 1
    else:  # sparse: stable merge sort, O(N log N)
        perm = np.argsort(keys, kind="mergesort")
        order = idx[perm]
        skeys = keys[perm]
    n_runs = 1
    for q in range(1, n_act):
        if skeys[q] != skeys[q - 1]:
            n_runs += 1
    run_start = np.empty(n_runs + 1, dtype=np.int64)
    run_key = np.empty(n_runs, dtype=np.int64)
    r = 0
    run_start[0] = 0
    run_key[0] = skeys[0]
    for q in range(1, n_act):
        if skeys[q] != skeys[q - 1]:
            r += 1
            run_start[r] = q
            run_key[r] = skeys[q]
    run_start[n_runs] = n_act
    same_hi = np.empty(n_runs, dtype=np.int64)
    up_lo = np.empty(n_runs, dtype=np.int64)
    up_hi = np.empty(n_runs, dtype=np.int64)
    if dense:  # first run at or after each key, by a sweep over the keys
        first = np.empty(n_keys + 1, dtype=np.int64)
        r = n_runs
        for c in range(n_keys, -1, -1):
            if r > 0 and c <= run_key[r - 1]:
                r -= 1
            first[c] = r
    for r in range(n_runs):
        if r + 1 < n_runs and run_key[r + 1] == run_key[r] + 1:
            same_hi[r] = run_start[r + 2]
        else:
            same_hi[r] = run_start[r + 1]
        k_lo = run_key[r] + width - 1
        k_hi = run_key[r] + width + 1
        if dense:
            lo = first[min(k_lo, n_keys)]
            hi = first[min(k_hi + 1, n_keys)]
        else:
            lo = np.searchsorted(run_key, k_lo)
            hi = np.searchsorted(run_key, k_hi, side="right")
        up_lo[r] = run_start[lo]
        up_hi[r] = run_start[hi] if hi > lo else run_start[lo]
    # strips: whole major lines, about n_act / n_strips_max bodies each
    target = max(1, n_act // n_strips_max)
    strip_tmp = np.empty(n_runs + 1, dtype=np.int64)
    n_strips = 0
    strip_tmp[0] = 0
    count = 0
    for r in range(n_runs):
        count += run_start[r + 1] - run_start[r]
        last_of_line = r + 1 == n_runs or run_key[r + 1] // width != run_key[r] // width
        if last_of_line and (count >= target or r + 1 == n_runs):
            n_strips += 1
            strip_tmp[n_strips] = r + 1
            count = 0
    return order, run_start, same_hi, up_lo, up_hi, strip_tmp[: n_strips + 1].copy()


# ---------------------------------------------------------------------------------------------
# geometry
# ---------------------------------------------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def _clamp01(v):
    return 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)


@njit(cache=True, inline="always", error_model="numpy")
def closest_points(p1x, p1y, q1x, q1y, p2x, p2y, q2x, q2y):
    """Parameters (s, t) in [0, 1]^2 of the closest points of segments p1-q1 and p2-q2.

    Ericson's algorithm (Real-Time Collision Detection, 5.1.9); degenerate segments (points)
    are handled, and (near-)parallel segments (sin^2 of the angle < 1e-12) return the middle of
    the overlap of their projections instead of an arbitrary end.
    """
    d1x = q1x - p1x
    d1y = q1y - p1y
    d2x = q2x - p2x
    d2y = q2y - p2y
    rx = p1x - p2x
    ry = p1y - p2y
    a = d1x * d1x + d1y * d1y
    e = d2x * d2x + d2y * d2y
    f = d2x * rx + d2y * ry
    if a <= 1e-300 and e <= 1e-300:
        return 0.0, 0.0
    if a <= 1e-300:
        return 0.0, _clamp01(f / e)
    c = d1x * rx + d1y * ry
    if e <= 1e-300:
        return _clamp01(-c / a), 0.0
    b = d1x * d2x + d1y * d2y
    denom = a * e - b * b
    if denom > 1e-12 * a * e:
        s = _clamp01((b * f - c * e) / denom)
    else:
        s = 0.5 * (_clamp01(-c / a) + _clamp01((b - c) / a))
    t = (b * s + f) / e
    if t < 0.0:
        t = 0.0
        s = _clamp01(-c / a)
    elif t > 1.0:
        t = 1.0
        s = _clamp01((b - c) / a)
    return s, t


# ---------------------------------------------------------------------------------------------
# force law
# ---------------------------------------------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def spring_dashpot(overlap, nx, ny, vrx, vry, xix, xiy, inv_m, k_n, k_t, zeta, mu, dt, new):
    """Tension-free spring-dashpot normal force and Coulomb-limited tangential spring.

    The dashpots are integrated with the trapezoidal rule over the sub-step in the contact's
    own frame: with omega = sqrt(k / m_eff) and gamma = zeta omega dt, the force of a spring
    F_s and a dashpot c v (c = 2 zeta m_eff omega) is (F_s + c v) / (1 + gamma), which is what
    one velocity update with the mean of the old and new relative velocities gives for an
    isolated pair.  On the first sub-step of a contact (``new``) the dashpot acts over the part
    of the previous half step since the surfaces met, tau = min(delta / v_approach, dt), plus
    the coming half step: its force is weighted by w = (tau + dt/2) / dt (at most
    (1 + gamma) / (2 gamma), so that a stiff dashpot cannot reverse the approach in one step),
    and the tangential displacement starts at v_t tau.  Both corrections remove the O(dt)
    error of the recovered restitution (see ``tests/dem``).

    In plan view the tangent is t = (-n_y, n_x); the stored displacement is projected onto the
    current tangent every sub-step (its rotation with the contact normal).

    Parameters
    ----------
    overlap : float
        delta > 0 (m).
    nx, ny : float
        Unit normal from the body towards its partner.
    vrx, vry : float
        Velocity of the partner relative to the body at the contact point (m/s).
    xix, xiy : float
        Accumulated tangential displacement from the previous sub-step (m).
    inv_m : float
        Inverse effective mass 1/m_eff = 1/m_i + 1/m_j (1/m_i for walls) (1/kg).
    k_n, k_t : float
        Normal and tangential stiffness (N/m).
    zeta : float
        Damping ratio.
    mu : float
        Coulomb coefficient.
    dt : float
        Sub-step (s).
    new : bool
        True on the first sub-step of the contact (no history).

    Returns
    -------
    fx, fy : float
        Contact force on the body (N).
    fn : float
        Normal force (N, >= 0, positive in compression).
    xix, xiy : float
        Updated tangential displacement (m).
    """
    vn = vrx * nx + vry * ny  # > 0 separating
    tx = -ny
    ty = nx
    vt = vrx * tx + vry * ty
    onset = new and vn < 0.0
    tau = min(overlap / -vn, dt) if onset else dt
    xi = vt * tau if new else xix * tx + xiy * ty + vt * dt
    if zeta > 0.0:
        # omega_t = r omega_n with r = sqrt(k_t / k_n); one division for both dashpots
        om = math.sqrt(k_n * inv_m)
        r = math.sqrt(k_t / k_n)
        gam = zeta * om * dt
        weight = 1.0
        if onset:
            weight = min((tau + 0.5 * dt) / dt, (1.0 + gam) / (2.0 * gam))
        damp = 2.0 * zeta * weight
        qn = 1.0 + gam
        qt = 1.0 + r * gam
        inv = 1.0 / (om * qn * qt)
        fn = k_n * (overlap * om - damp * vn) * qt * inv
        ft = k_t * (xi * r * om + damp * vt) * qn * inv / r
    else:
        fn = k_n * overlap
        ft = k_t * xi
    # no tension (the contact lets go when the force vanishes) and the Coulomb limit, written
    # as min/max selections: these branches are unpredictable in a dense pack
    fn = max(fn, 0.0)
    limit = mu * fn
    ftc = min(max(ft, -limit), limit)
    xi = xi if ftc == ft else ftc / k_t
    ft = ftc
    return -fn * nx + ft * tx, -fn * ny + ft * ty, fn, xi * tx, xi * ty


@njit(cache=True, inline="always", error_model="numpy")
def _history(count, partner, disp, i, pid, guess):
    """Stored tangential displacement of body i with partner ``pid``; (0, 0, True) if new.

    Slot ``guess`` is tried first: contacts are enumerated in the same order every sub-step,
    so a persisting contact usually sits where it was (a predictable branch instead of a scan).
    """
    if guess < count[i] and partner[i, guess] == pid:
        return disp[i, guess, 0], disp[i, guess, 1], False
    for k in range(count[i]):
        if partner[i, k] == pid:
            return disp[i, k, 0], disp[i, k, 1], False
    return 0.0, 0.0, True


@njit(cache=True, inline="always", error_model="numpy")
def _touch(touch_count, touch_target, touch_force, i, target, fn, fx, fy):
    """Add a wall/structure contact to body i's target list; False if the list is full."""
    nt = touch_count[i]
    for k in range(nt):
        if touch_target[i, k] == target:
            touch_force[i, k, 0] += fn
            touch_force[i, k, 1] += fx
            touch_force[i, k, 2] += fy
            return True
    if nt >= touch_target.shape[1]:
        return False
    touch_target[i, nt] = target
    touch_force[i, nt, 0] = fn
    touch_force[i, nt, 1] = fx
    touch_force[i, nt, 2] = fy
    touch_count[i] = nt + 1
    return True


# ---------------------------------------------------------------------------------------------
# pair list: the candidate pairs of the cell list that can touch before the next rebuild
# ---------------------------------------------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def _within_reach(x, y, radius, half_length, i, j, margin):
    """True if the centres of bodies i and j lie closer than a_i + r_i + a_j + r_j + margin."""
    dx = x[j] - x[i]
    dy = y[j] - y[i]
    reach = half_length[i] + radius[i] + half_length[j] + radius[j] + margin
    return dx * dx + dy * dy < reach * reach


@njit(cache=True, inline="always", error_model="numpy")
def _scan_pairs(x, y, radius, half_length, order, ka, same_hi, up_lo, up_hi, margin, out, w):
    """Partners of the body at ``order[ka]`` within reach + ``margin``, in the order of the
    forward half neighbourhood (the rest of its cell and the next cell of the line, then the
    three cells of the next line); written to ``out[w:]`` when ``out`` is not empty.

    Returns the number of partners.
    """
    i = order[ka]
    m = 0
    for part in range(2):
        lo = ka + 1 if part == 0 else up_lo
        hi = same_hi if part == 0 else up_hi
        for kk in range(lo, hi):
            j = order[kk]
            if _within_reach(x, y, radius, half_length, i, j, margin):
                if out.shape[0] > 0:
                    out[w + m] = j
                m += 1
    return m


@njit(cache=True, parallel=True, error_model="numpy")
def build_pair_list(x, y, radius, half_length, order, run_start, run_same_hi, run_up_lo,
                    run_up_hi, margin):  # fmt: skip
    """Every pair of the cell list whose centres lie within reach + ``margin``, each once.

    A Verlet list on top of :func:`build_cell_list`: a pair of the forward half
    neighbourhood (see :func:`contact_forces`) is kept when its centre distance is below
    a_i + r_i + a_j + r_j + margin.  While no body moves by more than margin / 2, every pair
    that touches is in the list, and the pairs appear in the order in which the cell list
    enumerates them (so the contacts, their order and the sums of forces are those of a scan
    of the cells every sub-step).  Two parallel passes (count, fill) over the cells.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Body centres (m).
    radius, half_length : ndarray, shape (n,)
        Capsule radius and half segment length (m).
    order, run_start, run_same_hi, run_up_lo, run_up_hi :
        Cell list of :func:`build_cell_list`.
    margin : float
        Distance (m) by which a pair may close before the next rebuild.

    Returns
    -------
    pair_start : ndarray of int64, shape (n_active + 1,)
        Pairs owned by the body at ``order[ka]`` are ``pair_start[ka]:pair_start[ka + 1]``.
    pair_j : ndarray of int64, shape (n_pairs,)
        Partner (body index) of each pair.
    """
    n_act = order.shape[0]
    n_runs = run_start.shape[0] - 1
    none = np.zeros(0, dtype=np.int64)
    pair_start = np.zeros(n_act + 1, dtype=np.int64)
    for r in prange(n_runs):
        for ka in range(run_start[r], run_start[r + 1]):
            pair_start[ka + 1] = _scan_pairs(
                x, y, radius, half_length, order, ka, run_same_hi[r], run_up_lo[r],
                run_up_hi[r], margin, none, 0,
            )  # fmt: skip
    for ka in range(n_act):
        pair_start[ka + 1] += pair_start[ka]
    pair_j = np.empty(pair_start[n_act], dtype=np.int64)
    for r in prange(n_runs):
        for ka in range(run_start[r], run_start[r + 1]):
            _scan_pairs(
                x, y, radius, half_length, order, ka, run_same_hi[r], run_up_lo[r],
                run_up_hi[r], margin, pair_j, pair_start[ka],
            )  # fmt: skip
    return pair_start, pair_j


@njit(cache=True, inline="always", error_model="numpy")
def _find_slot(count, partner, i, pid):
    """Slot of partner ``pid`` in the contact history of body i, or -1."""
    for k in range(count[i]):
        if partner[i, k] == pid:
            return k
    return -1


@njit(cache=True, parallel=True, error_model="numpy")
def load_pair_history(order, pair_start, pair_j, count, partner, disp):
    """Tangential displacements of the listed pairs from the per-body contact history.

    A pair is kept by one of its bodies (:mod:`flotsim.dem.contacts`); its owner in the pair
    list may be the other one (the displacement then changes sign).

    Parameters
    ----------
    order, pair_start, pair_j :
        Pair list of :func:`build_pair_list`.
    count, partner, disp : ndarray (n,), (n, S), (n, S, 2)
        Contact history (read).

    Returns
    -------
    pair_disp : ndarray, shape (n_pairs, 2)
        Accumulated tangential displacement as seen by the owner (m); zero for new pairs.
    pair_on : ndarray of bool, shape (n_pairs,)
        True for the pairs in contact in the history.
    """
    n_pairs = pair_j.shape[0]
    pair_disp = np.zeros((n_pairs, 2))
    pair_on = np.zeros(n_pairs, dtype=np.bool_)
    for ka in prange(order.shape[0]):
        i = order[ka]
        for p in range(pair_start[ka], pair_start[ka + 1]):
            j = pair_j[p]
            k = _find_slot(count, partner, i, j)
            if k >= 0:
                pair_disp[p, 0] = disp[i, k, 0]
                pair_disp[p, 1] = disp[i, k, 1]
                pair_on[p] = True
            else:
                k = _find_slot(count, partner, j, i)
                if k >= 0:
                    pair_disp[p, 0] = -disp[j, k, 0]
                    pair_disp[p, 1] = -disp[j, k, 1]
                    pair_on[p] = True
    return pair_disp, pair_on


@njit(cache=True, parallel=True, error_model="numpy")
def store_pair_history(order, pair_start, pair_j, pair_disp, pair_on, count, partner, disp):
    """Append the pairs in contact to their owners' contact history (after the wall and
    structure contacts the sub-step wrote), as a scan of the cells would have stored them.

    Parameters
    ----------
    order, pair_start, pair_j, pair_disp, pair_on :
        Pair list (:func:`build_pair_list`) and its contact state (:func:`pair_contacts`).
    count, partner, disp : ndarray (n,), (n, S), (n, S, 2)
        Contact history, updated in place (slots beyond S are dropped: that sub-step has
        already reported the overflow).
    """
    n_slots = partner.shape[1]
    for ka in prange(order.shape[0]):
        i = order[ka]
        nh = count[i]
        for p in range(pair_start[ka], pair_start[ka + 1]):
            if pair_on[p] and nh < n_slots:
                partner[i, nh] = pair_j[p]
                disp[i, nh, 0] = pair_disp[p, 0]
                disp[i, nh, 1] = pair_disp[p, 1]
                nh += 1
        count[i] = nh


# ---------------------------------------------------------------------------------------------
# contact forces
# ---------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _walls_range(
    lo, hi, x, y, heading, u, v, omega, inv_mass, radius, half_length, axis_offset, active,
    wall_pos, wall_closed,
    edge_a, edge_b, edge_normal, edge_structure, edge_prev,
    eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
    k_n, k_t, zeta, mu, dt,
    old_count, old_partner, old_disp, new_count, new_partner, new_disp,
    force, torque, touch_count, touch_target, touch_force, max_overlap, overflow,
    axis_x, axis_y,
):  # fmt: skip
    """:func:`body_contacts` for the bodies lo <= i < hi (serial)."""
    n_slots = new_partner.shape[1]
    n_edges = edge_a.shape[0]
    for i in range(lo, hi):
        if half_length[i] > 0.0:
            ang = heading[i] + axis_offset[i]
            axis_x[i] = half_length[i] * math.cos(ang)
            axis_y[i] = half_length[i] * math.sin(ang)
        else:
            axis_x[i] = 0.0
            axis_y[i] = 0.0
        force[i, 0] = 0.0
        force[i, 1] = 0.0
        torque[i] = 0.0
        touch_count[i] = 0
        new_count[i] = 0
        max_overlap[i] = 0.0
        overflow[i] = 0
        if not active[i]:
            continue
        xi_ = x[i]
        yi_ = y[i]
        ri = radius[i]
        ai = half_length[i]
        inv_mi = inv_mass[i]
        ex = axis_x[i]
        ey = axis_y[i]
        p0x = xi_ - ex
        p0y = yi_ - ey
        p1x = xi_ + ex
        p1y = yi_ + ey
        ui = u[i]
        vi = v[i]
        wi = omega[i]
        fx = 0.0
        fy = 0.0
        tq = 0.0
        nh = new_count[i]
        mov = max_overlap[i]
        # ---------------------------------------------------------------- walls
        n_ends = 2 if ai > 0.0 else 1
        for k in range(4):
            if not wall_closed[k]:
                continue
            for e in range(n_ends):
                px = p0x if e == 0 else p1x
                py = p0y if e == 0 else p1y
                if k == 0:
                    dist = px - wall_pos[0]
                    nnx, nny = -1.0, 0.0
                elif k == 1:
                    dist = wall_pos[1] - px
                    nnx, nny = 1.0, 0.0
                elif k == 2:
                    dist = py - wall_pos[2]
                    nnx, nny = 0.0, -1.0
                else:
                    dist = wall_pos[3] - py
                    nnx, nny = 0.0, 1.0
                overlap = ri - dist
                if overlap <= 0.0:
                    continue
                ccx = px + nnx * (ri - 0.5 * overlap)
                ccy = py + nny * (ri - 0.5 * overlap)
                rix = ccx - xi_
                riy = ccy - yi_
                vrx = -(ui - wi * riy)
                vry = -(vi + wi * rix)
                pid = WALL_PARTNER_BASE - (2 * k + e)
                hx, hy, fresh = _history(old_count, old_partner, old_disp, i, pid, nh)
                cfx, cfy, fn, hx, hy = spring_dashpot(
                    overlap, nnx, nny, vrx, vry, hx, hy, inv_mi, k_n, k_t, zeta, mu, dt, fresh
                )
                if nh < n_slots:
                    new_partner[i, nh] = pid
                    new_disp[i, nh, 0] = hx
                    new_disp[i, nh, 1] = hy
                    nh += 1
                else:
                    overflow[i] = 1
                fx += cfx
                fy += cfy
                tq += rix * cfy - riy * cfx
                if overlap > mov * ri:
                    mov = overlap / ri
                if not _touch(touch_count, touch_target, touch_force, i, k, fn, -cfx, -cfy):
                    overflow[i] = 2
        # ---------------------------------------------------------------- structure edges
        if n_edges > 0:
            gx = int(math.floor((xi_ - eg_x0) / eg_h))
            gy = int(math.floor((yi_ - eg_y0) / eg_h))
            if 0 <= gx < eg_nx and 0 <= gy < eg_ny:
                gc = gx + eg_nx * gy
                for kk in range(eg_start[gc], eg_start[gc + 1]):
                    g = eg_edges[kk]
                    ax_ = edge_a[g, 0]
                    ay_ = edge_a[g, 1]
                    bx_ = edge_b[g, 0]
                    by_ = edge_b[g, 1]
                    s, t = closest_points(p0x, p0y, p1x, p1y, ax_, ay_, bx_, by_)
                    if t >= 1.0:  # the end vertex belongs to the next edge
                        continue
                    pix = p0x + s * (p1x - p0x)
                    piy = p0y + s * (p1y - p0y)
                    onx = edge_normal[g, 0]
                    ony = edge_normal[g, 1]
                    # signed distance of the body point from the edge line (> 0 outside)
                    side = (pix - ax_) * onx + (piy - ay_) * ony
                    if side <= 0.0:  # behind the line: the far side of the structure
                        continue
                    if t <= 0.0:  # start vertex: only past the end of the previous edge
                        g0 = edge_prev[g]
                        if (pix - ax_) * (edge_b[g0, 0] - edge_a[g0, 0]) + (piy - ay_) * (
                            edge_b[g0, 1] - edge_a[g0, 1]
                        ) < 0.0:
                            continue
                    qx = ax_ + t * (bx_ - ax_)
                    qy = ay_ + t * (by_ - ay_)
                    dx = qx - pix
                    dy = qy - piy
                    dist = math.sqrt(dx * dx + dy * dy)
                    overlap = ri - dist
                    if overlap <= 0.0:
                        continue
                    if dist > 1e-12 * ri:
                        nnx = dx / dist
                        nny = dy / dist
                    else:
                        nnx = -onx
                        nny = -ony
                    ccx = pix + nnx * (ri - 0.5 * overlap)
                    ccy = piy + nny * (ri - 0.5 * overlap)
                    rix = ccx - xi_
                    riy = ccy - yi_
                    vrx = -(ui - wi * riy)
                    vry = -(vi + wi * rix)
                    pid = EDGE_PARTNER_BASE - g
                    hx, hy, fresh = _history(old_count, old_partner, old_disp, i, pid, nh)
                    cfx, cfy, fn, hx, hy = spring_dashpot(
                        overlap, nnx, nny, vrx, vry, hx, hy, inv_mi, k_n, k_t, zeta, mu, dt, fresh
                    )
                    if nh < n_slots:
                        new_partner[i, nh] = pid
                        new_disp[i, nh, 0] = hx
                        new_disp[i, nh, 1] = hy
                        nh += 1
                    else:
                        overflow[i] = 1
                    fx += cfx
                    fy += cfy
                    tq += rix * cfy - riy * cfx
                    if overlap > mov * ri:
                        mov = overlap / ri
                    target = N_WALL_TARGETS + edge_structure[g]
                    if not _touch(
                        touch_count, touch_target, touch_force, i, target, fn, -cfx, -cfy
                    ):
                        overflow[i] = 2
        force[i, 0] += fx
        force[i, 1] += fy
        torque[i] += tq
        new_count[i] = nh
        max_overlap[i] = mov


@njit(cache=True, parallel=True, error_model="numpy")
def body_contacts(
    x, y, heading, u, v, omega, inv_mass, radius, half_length, axis_offset, active,
    wall_pos, wall_closed,
    edge_a, edge_b, edge_normal, edge_structure, edge_prev,
    eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
    k_n, k_t, zeta, mu, dt,
    old_count, old_partner, old_disp, new_count, new_partner, new_disp,
    force, torque, touch_count, touch_target, touch_force, max_overlap, overflow,
    axis_x, axis_y,
):  # fmt: skip
    """Reset the contact outputs of every body and add its wall and structure contacts.

    One parallel pass over chunks of :data:`CHUNK` bodies: half axis vectors (no
    trigonometry in the pair loop), outputs reset, walls (one contact per segment end) and
    structure edges.  Arguments as
    in :func:`contact_forces`; the history of the wall and structure contacts goes to the
    first ``new_count`` slots.
    """
    n = x.shape[0]
    for c in prange((n + CHUNK - 1) // CHUNK):
        _walls_range(
            c * CHUNK, min(n, (c + 1) * CHUNK),
            x, y, heading, u, v, omega, inv_mass, radius, half_length, axis_offset, active,
            wall_pos, wall_closed,
            edge_a, edge_b, edge_normal, edge_structure, edge_prev,
            eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
            k_n, k_t, zeta, mu, dt,
            old_count, old_partner, old_disp, new_count, new_partner, new_disp,
            force, torque, touch_count, touch_target, touch_force, max_overlap, overflow,
            axis_x, axis_y,
        )  # fmt: skip


@njit(cache=True, parallel=True, fastmath=FAST, error_model="numpy")
def pair_contacts(
    x, y, u, v, omega, inv_mass, radius, half_length, active, axis_x, axis_y,
    order, run_start, strip_start, pair_start, pair_j, pair_disp, pair_on,
    k_n, k_t, zeta, mu, dt, n_slots, wall_count, force, torque, max_overlap, overflow,
):  # fmt: skip
    """Body-body contact forces of the listed pairs, each pair once (Newton's third law).

    The owner of a pair (the body that comes first in the cell list) evaluates it and keeps
    its history.  Strips of whole major lines of cells (see :func:`build_cell_list`) are done
    in two parallel phases: a strip writes to the bodies of its own cells and of the next
    major line only, so two strips of the same parity never write to the same body (no
    races).  The strips do not depend on the number of threads, so neither does the
    summation order.  Compiled with the fast-math flags :data:`FAST` (results change at the
    round-off level only).

    Parameters
    ----------
    x, y, u, v, omega, inv_mass, radius, half_length, active : ndarray, shape (n,)
        Body state and constants (SI; ``inv_mass`` = 1 / mass, 1/kg).
    axis_x, axis_y : ndarray, shape (n,)
        Half axis vector of each capsule (m).
    order, run_start, strip_start :
        Cell list of :func:`build_cell_list`.
    pair_start, pair_j :
        Pair list of :func:`build_pair_list`.
    pair_disp, pair_on : ndarray (n_pairs, 2), (n_pairs,)
        Tangential displacement (m, as seen by the owner) and contact flag of each pair,
        updated in place (from the previous sub-step to this one).
    k_n, k_t, zeta, mu, dt : float
        Stiffnesses (N/m), damping ratio, contact friction, sub-step (s).
    n_slots : int
        Contact-history slots per body.
    wall_count : ndarray of int64, shape (n,)
        Wall and structure contacts each body keeps this sub-step.
    force, torque, max_overlap, overflow : ndarray, shape (n, 2), (n,), (n,), (n,)
        Added to (N, N m), raised (overlap / smaller radius) and set to 1 where a body's
        contacts exceed its history slots.
    """
    n_strips = strip_start.shape[0] - 1
    for parity in range(2):
        for ks in prange((n_strips - parity + 1) // 2):
            strip = parity + 2 * ks
            for ka in range(run_start[strip_start[strip]], run_start[strip_start[strip + 1]]):
                p_lo = pair_start[ka]
                p_hi = pair_start[ka + 1]
                if p_lo == p_hi:
                    continue
                i = np.uint64(order[ka])  # unsigned: no negative-index wraparound
                if not active[i]:
                    for p in range(p_lo, p_hi):
                        pair_on[p] = False
                    continue
                xi_ = x[i]
                yi_ = y[i]
                ri = radius[i]
                ai = half_length[i]
                inv_mi = inv_mass[i]
                ex = axis_x[i]
                ey = axis_y[i]
                p0x = xi_ - ex
                p0y = yi_ - ey
                p1x = xi_ + ex
                p1y = yi_ + ey
                ext_i = ai + ri
                ui = u[i]
                vi = v[i]
                wi = omega[i]
                fx = 0.0
                fy = 0.0
                tq = 0.0
                nh = wall_count[i]
                mov = max_overlap[i]
                for p in range(p_lo, p_hi):
                    j = np.uint64(pair_j[p])
                    if not active[j]:
                        pair_on[p] = False
                        continue
                    xj_ = x[j]
                    yj_ = y[j]
                    dxc = xj_ - xi_
                    dyc = yj_ - yi_
                    rj = radius[j]
                    aj = half_length[j]
                    reach = ext_i + aj + rj
                    if dxc * dxc + dyc * dyc >= reach * reach:
                        pair_on[p] = False
                        continue
                    if ai == 0.0 and aj == 0.0:  # two discs: the centres
                        pix = xi_
                        piy = yi_
                        dx = dxc
                        dy = dyc
                    else:
                        exj = axis_x[j]
                        eyj = axis_y[j]
                        q0x = xj_ - exj
                        q0y = yj_ - eyj
                        q1x = xj_ + exj
                        q1y = yj_ + eyj
                        s, t = closest_points(p0x, p0y, p1x, p1y, q0x, q0y, q1x, q1y)
                        pix = p0x + s * (p1x - p0x)
                        piy = p0y + s * (p1y - p0y)
                        dx = (q0x + t * (q1x - q0x)) - pix
                        dy = (q0y + t * (q1y - q0y)) - piy
                    rr = ri + rj
                    d2 = dx * dx + dy * dy
                    if d2 >= rr * rr:
                        pair_on[p] = False
                        continue
                    dist = math.sqrt(d2)
                    if dist > 1e-12 * rr:
                        inv_d = 1.0 / dist
                        nnx = dx * inv_d
                        nny = dy * inv_d
                    else:  # segments cross: push along the centre line
                        dc = math.sqrt(dxc * dxc + dyc * dyc)
                        if dc > 0.0:
                            nnx = dxc / dc
                            nny = dyc / dc
                        else:
                            nnx = 1.0
                            nny = 0.0
                    overlap = rr - dist
                    ccx = pix + nnx * (ri - 0.5 * overlap)
                    ccy = piy + nny * (ri - 0.5 * overlap)
                    rix = ccx - xi_
                    riy = ccy - yi_
                    rjx = ccx - xj_
                    rjy = ccy - yj_
                    wj = omega[j]
                    vrx = (u[j] - wj * rjy) - (ui - wi * riy)
                    vry = (v[j] + wj * rjx) - (vi + wi * rix)
                    cfx, cfy, fn, hx, hy = spring_dashpot(
                        overlap, nnx, nny, vrx, vry, pair_disp[p, 0], pair_disp[p, 1],
                        inv_mi + inv_mass[j], k_n, k_t, zeta, mu, dt, not pair_on[p],
                    )  # fmt: skip
                    pair_disp[p, 0] = hx
                    pair_disp[p, 1] = hy
                    pair_on[p] = True
                    if nh < n_slots:
                        nh += 1
                    else:
                        overflow[i] = 1
                    fx += cfx
                    fy += cfy
                    tq += rix * cfy - riy * cfx
                    force[j, 0] -= cfx
                    force[j, 1] -= cfy
                    torque[j] -= rjx * cfy - rjy * cfx
                    rmin = min(ri, rj)
                    if overlap > mov * rmin:  # (kept by the owner only)
                        mov = overlap / rmin
                force[i, 0] += fx
                force[i, 1] += fy
                torque[i] += tq
                max_overlap[i] = mov


@njit(cache=True, error_model="numpy")
def contact_forces(
    x, y, heading, u, v, omega, inv_mass, radius, half_length, axis_offset, active,
    order, run_start, strip_start, pair_start, pair_j, pair_disp, pair_on,
    wall_pos, wall_closed,
    edge_a, edge_b, edge_normal, edge_structure, edge_prev,
    eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
    k_n, k_t, zeta, mu, dt,
    old_count, old_partner, old_disp, new_count, new_partner, new_disp,
    force, torque, touch_count, touch_target, touch_force, max_overlap, overflow,
    axis_x, axis_y,
):  # fmt: skip
    """Contact forces and torques on every body; rebuilds the contact history.

    A first parallel loop over the bodies (:func:`body_contacts`) resets the outputs and adds
    the wall and structure contacts.  Body-body pairs are then evaluated once each (Newton's
    third law, :func:`pair_contacts`) from the pair list of :func:`build_pair_list`: the pairs
    of the forward half of the 3 x 3 cell neighbourhood -- the rest of the own cell and the
    cells at (minor, major) offsets (+1, 0), (-1, +1), (0, +1), (+1, +1) -- that are within
    reach, by the body that comes first (its *owner*, which also keeps the pair's history),
    in two parallel phases over strips of cells that never write to the same body (no races;
    the result does not depend on the number of threads).

    Parameters
    ----------
    x, y, heading, u, v, omega, inv_mass, radius, half_length, axis_offset, active : ndarray (n,)
        Body state and constants (SI; ``inv_mass`` = 1 / mass, 1/kg).
    order, run_start, strip_start :
        Cell list of :func:`build_cell_list`.
    pair_start, pair_j :
        Pair list of :func:`build_pair_list` built with a margin of twice the largest
        displacement of a body since (inactive bodies listed in it are skipped).
    pair_disp, pair_on : ndarray (n_pairs, 2), (n_pairs,)
        Tangential displacement and contact flag of each listed pair, from the previous
        sub-step to this one (in place; stored into the per-body history by
        :func:`store_pair_history`).
    wall_pos : ndarray, shape (4,)
        x_min, x_max, y_min, y_max (m).
    wall_closed : ndarray of bool, shape (4,)
        Solid sides.
    edge_a, edge_b, edge_normal : ndarray, shape (E, 2)
        Structure edges and unit outward normals.
    edge_structure, edge_prev : ndarray of int64, shape (E,)
        Owning structure and previous edge of each edge.
    eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges :
        Edge grid (:class:`flotsim.dem.obstacles.EdgeGrid`).
    k_n, k_t, zeta, mu, dt : float
        Stiffnesses (N/m), damping ratio, contact friction, sub-step (s).
    old_count, old_partner, old_disp : ndarray (n,), (n, S), (n, S, 2)
        Contact history of the previous sub-step (read).
    new_count, new_partner, new_disp : same shapes
        Contact history of this sub-step (written: the wall and structure contacts; the
        pairs are kept in ``pair_disp``, ``pair_on``).
    force : ndarray, shape (n, 2)
        Output: total contact force on each body (N).
    torque : ndarray, shape (n,)
        Output: contact torque (N m, counter-clockwise).
    touch_count, touch_target, touch_force : ndarray (n,), (n, T), (n, T, 3)
        Output: walls (ids 0-3) and structures (4 + s) touched by each body with the summed
        normal force and the force (x, y) exerted ON the target (N).
    max_overlap : ndarray, shape (n,)
        Output: largest overlap / smaller radius of the contacts each body keeps (its walls and
        edges and the pairs it owns; the maximum over the bodies is that of all contacts).
    overflow : ndarray of int64, shape (n,)
        Output: 1 where the history slots (2 the target slots) ran out.
    axis_x, axis_y : ndarray, shape (n,)
        Scratch: half axis vector of each capsule (m), filled here.
    """
    body_contacts(
        x, y, heading, u, v, omega, inv_mass, radius, half_length, axis_offset, active,
        wall_pos, wall_closed,
        edge_a, edge_b, edge_normal, edge_structure, edge_prev,
        eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
        k_n, k_t, zeta, mu, dt,
        old_count, old_partner, old_disp, new_count, new_partner, new_disp,
        force, torque, touch_count, touch_target, touch_force, max_overlap, overflow,
        axis_x, axis_y,
    )  # fmt: skip
    pair_contacts(
        x, y, u, v, omega, inv_mass, radius, half_length, active, axis_x, axis_y,
        order, run_start, strip_start, pair_start, pair_j, pair_disp, pair_on,
        k_n, k_t, zeta, mu, dt, new_partner.shape[1], new_count,
        force, torque, max_overlap, overflow,
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# kernels
# ---------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _advance_range(
    lo, hi, x, y, heading, u, v, omega, mass, inertia, active,
    contact_force, contact_torque, fluid_force, fluid_torque, bed_load,
    mu_s, mu_k, dt, one_dimensional, wall_pos, wall_open, t_end, exit_time, exit_side,
    overflow, max_overlap, x_ref, y_ref,
):  # fmt: skip
    """:func:`integrate_substep` for the bodies lo <= i < hi (serial; same returns)."""
    n_hist = 0
    n_targ = 0
    n_bad = 0
    d2 = 0.0
    mov = 0.0
    for i in range(lo, hi):
        if overflow[i] == 1:
            n_hist += 1
        elif overflow[i] == 2:
            n_targ += 1
        mov = max(mov, max_overlap[i])
        if not active[i]:
            continue
        m = mass[i]
        fx = contact_force[i, 0] + fluid_force[i, 0]
        fy = contact_force[i, 1] + fluid_force[i, 1]
        tq = contact_torque[i] + fluid_torque[i]
        if one_dimensional:
            fy = 0.0
            tq = 0.0
        load = bed_load[i]
        ui = u[i]
        vi = v[i]
        if one_dimensional:
            vi = 0.0
        if load > 0.0:
            if ui == 0.0 and vi == 0.0 and math.sqrt(fx * fx + fy * fy) <= mu_s * load:
                pass  # static friction holds: stays exactly at rest
            else:
                ut = ui + dt * fx / m
                vt = vi + dt * fy / m
                speed = math.sqrt(ut * ut + vt * vt)
                dv = dt * mu_k * load / m
                if speed <= dv:
                    ui = 0.0
                    vi = 0.0
                else:
                    scale = 1.0 - dv / speed
                    ui = ut * scale
                    vi = vt * scale
        else:
            ui += dt * fx / m
            vi += dt * fy / m
        w = omega[i]
        if one_dimensional:
            w = 0.0
        else:
            inert = inertia[i]
            if load > 0.0:
                lever = (2.0 / 3.0) * math.sqrt(2.0 * inert / m)
                if not (w == 0.0 and abs(tq) <= mu_s * load * lever):
                    wt = w + dt * tq / inert
                    dw = dt * mu_k * load * lever / inert
                    if abs(wt) <= dw:
                        w = 0.0
                    else:
                        w = wt - math.copysign(dw, wt)
            else:
                w += dt * tq / inert
        u[i] = ui
        x[i] += dt * ui
        if not one_dimensional:
            v[i] = vi
            omega[i] = w
            y[i] += dt * vi
            heading[i] += dt * w
            if abs(heading[i]) > 2.0 * math.pi:
                heading[i] -= 2.0 * math.pi * np.round(heading[i] / (2.0 * math.pi))
        side = -1
        if wall_open[0] and x[i] < wall_pos[0]:
            side = 0
        elif wall_open[1] and x[i] > wall_pos[1]:
            side = 1
        elif wall_open[2] and y[i] < wall_pos[2]:
            side = 2
        elif wall_open[3] and y[i] > wall_pos[3]:
            side = 3
        if side >= 0:
            active[i] = False
            exit_side[i] = side
            exit_time[i] = t_end
            u[i] = 0.0
            v[i] = 0.0
            omega[i] = 0.0
        elif not (
            math.isfinite(x[i]) and math.isfinite(y[i]) and math.isfinite(heading[i])
            and math.isfinite(u[i]) and math.isfinite(v[i]) and math.isfinite(omega[i])
        ):  # fmt: skip
            n_bad += 1
        else:
            dx = x[i] - x_ref[i]
            dy = y[i] - y_ref[i]
            d2 = max(d2, dx * dx + dy * dy)
    return n_hist, n_targ, n_bad, d2, mov


@njit(cache=True, parallel=True, error_model="numpy")
def integrate_substep(
    x, y, heading, u, v, omega, mass, inertia, active,
    contact_force, contact_torque, fluid_force, fluid_torque, bed_load,
    mu_s, mu_k, dt, one_dimensional, wall_pos, wall_open, t_end, exit_time, exit_side,
    overflow, max_overlap, x_ref, y_ref,
):  # fmt: skip
    """One semi-implicit Euler step of every active body, with Coulomb bed friction.

    The same parallel loop (over chunks of :data:`CHUNK` bodies) also checks the sub-step
    (one parallel region instead of two).

    Parameters
    ----------
    x, y, heading, u, v, omega : ndarray, shape (n,)
        Updated in place (m, rad, m/s, rad/s).
    mass, inertia : ndarray, shape (n,)
        kg, kg m^2.
    active : ndarray of bool, shape (n,)
        Updated in place (bodies leaving through an open side).
    contact_force, fluid_force : ndarray, shape (n, 2)
        N.
    contact_torque, fluid_torque : ndarray, shape (n,)
        N m.
    bed_load : ndarray, shape (n,)
        Bed normal load N >= 0 (N).
    mu_s, mu_k : float
        Static and kinetic bed friction coefficients.
    dt : float
        Sub-step (s).
    one_dimensional : bool
        Move along x only: y, v, heading and omega are left untouched (the y force and the
        torque are ignored, and bed friction sees the x velocity only).
    wall_pos : ndarray, shape (4,)
        x_min, x_max, y_min, y_max (m).
    wall_open : ndarray of bool, shape (4,)
        Open sides.
    t_end : float
        Time at the end of the sub-step (s), recorded as the exit time.
    exit_time, exit_side : ndarray, shape (n,)
        Written for bodies that leave.
    overflow, max_overlap : ndarray, shape (n,)
        Slot overflow flags and overlap ratios of :func:`flotsim.dem.contacts.contact_forces`.
    x_ref, y_ref : ndarray, shape (n,)
        Positions (m) at which the cell list was built.

    Returns
    -------
    n_hist, n_targ, n_bad : int
        Bodies whose history slots overflowed, whose target slots overflowed, and active
        bodies with a non-finite state after the step.
    d2 : float
        Largest squared displacement (m^2) of an active body since the cell list was built.
    mov : float
        Largest overlap ratio of the sub-step.
    """
    n_hist = 0
    n_targ = 0
    n_bad = 0
    d2 = 0.0
    mov = 0.0
    n = x.shape[0]
    for c in prange((n + CHUNK - 1) // CHUNK):
        c_hist, c_targ, c_bad, c_d2, c_mov = _advance_range(
            c * CHUNK, min(n, (c + 1) * CHUNK),
            x, y, heading, u, v, omega, mass, inertia, active,
            contact_force, contact_torque, fluid_force, fluid_torque, bed_load,
            mu_s, mu_k, dt, one_dimensional, wall_pos, wall_open, t_end, exit_time, exit_side,
            overflow, max_overlap, x_ref, y_ref,
        )  # fmt: skip
        n_hist += c_hist
        n_targ += c_targ
        n_bad += c_bad
        d2 = max(d2, c_d2)
        mov = max(mov, c_mov)
    return n_hist, n_targ, n_bad, d2, mov


@njit(cache=True, parallel=True, error_model="numpy")
def integrate_and_walls(
    x, y, heading, u, v, omega, mass, inertia, active,
    contact_force, contact_torque, fluid_force, fluid_torque, bed_load,
    mu_s, mu_k, dt, one_dimensional, wall_pos, wall_open, t_end, exit_time, exit_side,
    overflow, max_overlap, x_ref, y_ref,
    inv_mass, radius, half_length, axis_offset, wall_closed,
    edge_a, edge_b, edge_normal, edge_structure, edge_prev,
    eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
    k_n, k_t, zeta, mu,
    old_count, old_partner, old_disp, new_count, new_partner, new_disp,
    touch_count, touch_target, touch_force, overflow_next, axis_x, axis_y,
):  # fmt: skip
    """:func:`integrate_substep`, then :func:`body_contacts` of the next sub-step, in one
    pass over the bodies (the wall and structure contacts of a body depend on it alone).

    The first arguments and the returns are those of :func:`integrate_substep` (the checks
    are of this sub-step); ``contact_force``, ``contact_torque`` and ``max_overlap`` are then
    reset and filled with the wall and structure contacts of the next sub-step, and
    ``inv_mass`` ... ``axis_y`` are the remaining arguments of :func:`body_contacts` for it
    (``old_*`` the history of this sub-step, ``new_*`` and ``touch_*`` other arrays than
    this sub-step's, ``overflow_next`` another array than ``overflow``).
    """
    n_hist = 0
    n_targ = 0
    n_bad = 0
    d2 = 0.0
    mov = 0.0
    n = x.shape[0]
    for c in prange((n + CHUNK - 1) // CHUNK):
        lo = c * CHUNK
        hi = min(n, lo + CHUNK)
        c_hist, c_targ, c_bad, c_d2, c_mov = _advance_range(
            lo, hi, x, y, heading, u, v, omega, mass, inertia, active,
            contact_force, contact_torque, fluid_force, fluid_torque, bed_load,
            mu_s, mu_k, dt, one_dimensional, wall_pos, wall_open, t_end, exit_time, exit_side,
            overflow, max_overlap, x_ref, y_ref,
        )  # fmt: skip
        n_hist += c_hist
        n_targ += c_targ
        n_bad += c_bad
        d2 = max(d2, c_d2)
        mov = max(mov, c_mov)
        _walls_range(
            lo, hi, x, y, heading, u, v, omega, inv_mass, radius, half_length, axis_offset,
            active, wall_pos, wall_closed,
            edge_a, edge_b, edge_normal, edge_structure, edge_prev,
            eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
            k_n, k_t, zeta, mu, dt,
            old_count, old_partner, old_disp, new_count, new_partner, new_disp,
            contact_force, contact_torque, touch_count, touch_target, touch_force, max_overlap,
            overflow_next, axis_x, axis_y,
        )  # fmt: skip
    return n_hist, n_targ, n_bad, d2, mov


@njit(cache=True, error_model="numpy")
def _first_bad(active, x, y, heading, u, v, omega, overflow, inv):
    """(status, body) of the first body in error (serial; only called after an error).

    The arrays are in the sub-step order; ``inv`` (body index -> position) visits them by
    body index, and the body index is returned.
    """
    for b in range(x.shape[0]):
        i = inv[b]
        if overflow[i] == 1:
            return STATUS_HISTORY_FULL, b
        if overflow[i] == 2:
            return STATUS_TARGETS_FULL, b
        if active[i] and not (
            math.isfinite(x[i]) and math.isfinite(y[i]) and math.isfinite(heading[i])
            and math.isfinite(u[i]) and math.isfinite(v[i]) and math.isfinite(omega[i])
        ):  # fmt: skip
            return STATUS_NONFINITE, b
    return STATUS_OK, -1


@njit(cache=True, error_model="numpy")
def _bookkeeping(
    touch_count, touch_target, touch_force,
    ev_count, ev_target, ev_start, ev_last, ev_peak, ev_impulse,
    t0, dt, target_sum, target_peak, ev_buf, ev_n, inv, perm, listed,
):  # fmt: skip
    """Serial pass after a sub-step: impact events and target force sums.

    Events of targets no longer touched are closed into ``ev_buf`` (rows: body, target,
    t_start, t_end, peak normal force, impulse; enlarged when full).  Returns (status, event
    buffer, events stored, offending body or -1).  The ``touch_*`` arrays are in the sub-step
    order (``perm``: body at each position, ``inv``: position of each body), the ``ev_*``
    arrays by body index.  Only the bodies that touch a target or have an open event are
    visited (listed in the scratch array ``listed``, shape (n,), by two sequential scans), in
    the order of their indices, so the sums and the events do not depend on the order of the
    sub-steps.
    """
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


# ---------------------------------------------------------------------------------------------
# bodies in cell order
# ---------------------------------------------------------------------------------------------
#: rows of the per-body work array of :func:`run_substeps` (bodies in cell order)
ROW_X, ROW_Y, ROW_HEADING, ROW_U, ROW_V, ROW_OMEGA = 0, 1, 2, 3, 4, 5
ROW_MASS, ROW_INERTIA, ROW_RADIUS, ROW_HALF_LENGTH, ROW_AXIS_OFFSET = 6, 7, 8, 9, 10
ROW_INV_MASS, ROW_FLUID_TORQUE, ROW_BED_LOAD, ROW_EXIT_TIME = 11, 12, 13, 14
N_BODY_ROWS = 15


@njit(cache=True, error_model="numpy")
def cell_order(order, active, perm, inv):
    """Positions of the bodies in the sub-steps: the active ones in the order of the cell
    list, then the inactive ones by index.

    Parameters
    ----------
    order : ndarray of int64, shape (n_active,)
        Active bodies sorted by cell (:func:`build_cell_list`).
    active : ndarray of bool, shape (n,)
    perm, inv : ndarray of int64, shape (n,)
        Output: body at each position, and position of each body.
    """
    n_act = order.shape[0]
    perm[:n_act] = order
    k = n_act
    for i in range(active.shape[0]):
        if not active[i]:
            perm[k] = i
            k += 1
    for q in range(perm.shape[0]):
        inv[perm[q]] = q


@njit(cache=True, parallel=True, error_model="numpy")
def gather_bodies(
    perm, x, y, heading, u, v, omega, mass, inertia, radius, half_length, axis_offset, active,
    fluid_force, fluid_torque, bed_load, exit_time, exit_side,
    body, body_active, body_fluid_force, body_exit_side,
):  # fmt: skip
    """Copy the bodies into the work arrays at their positions ``perm`` (body at position).

    ``body`` (:data:`N_BODY_ROWS`, n) holds the float fields (rows ``ROW_*``, SI units; the
    inverse mass 1/kg included), ``body_active``, ``body_fluid_force`` (n, 2) and
    ``body_exit_side`` the others.
    """
    for q in prange(perm.shape[0]):
        i = perm[q]
        body[ROW_X, q] = x[i]
        body[ROW_Y, q] = y[i]
        body[ROW_HEADING, q] = heading[i]
        body[ROW_U, q] = u[i]
        body[ROW_V, q] = v[i]
        body[ROW_OMEGA, q] = omega[i]
        body[ROW_MASS, q] = mass[i]
        body[ROW_INERTIA, q] = inertia[i]
        body[ROW_RADIUS, q] = radius[i]
        body[ROW_HALF_LENGTH, q] = half_length[i]
        body[ROW_AXIS_OFFSET, q] = axis_offset[i]
        body[ROW_INV_MASS, q] = 1.0 / mass[i]
        body[ROW_FLUID_TORQUE, q] = fluid_torque[i]
        body[ROW_BED_LOAD, q] = bed_load[i]
        body[ROW_EXIT_TIME, q] = exit_time[i]
        body_active[q] = active[i]
        body_fluid_force[q, 0] = fluid_force[i, 0]
        body_fluid_force[q, 1] = fluid_force[i, 1]
        body_exit_side[q] = exit_side[i]


@njit(cache=True, parallel=True, error_model="numpy")
def scatter_bodies(
    perm, body, body_active, body_exit_side, x, y, heading, u, v, omega, active, exit_time,
    exit_side,
):  # fmt: skip
    """Copy the fields the sub-steps change back from the work arrays to the bodies."""
    for q in prange(perm.shape[0]):
        i = perm[q]
        x[i] = body[ROW_X, q]
        y[i] = body[ROW_Y, q]
        heading[i] = body[ROW_HEADING, q]
        u[i] = body[ROW_U, q]
        v[i] = body[ROW_V, q]
        omega[i] = body[ROW_OMEGA, q]
        exit_time[i] = body[ROW_EXIT_TIME, q]
        active[i] = body_active[q]
        exit_side[i] = body_exit_side[q]


@njit(cache=True, parallel=True, error_model="numpy")
def move_history(src, dst, new_id, count, partner, disp, out_count, out_partner, out_disp):
    """Copy the used history slots of body ``src[q]`` to ``dst[q]`` for every q, renaming body
    partners j to ``new_id[j]`` (wall and edge ids < 0 are kept).

    Parameters
    ----------
    src, dst, new_id : ndarray of int64, shape (n,)
        Rows read and written, and the new index of every body.
    count, partner, disp : ndarray (n,), (n, S), (n, S, 2)
        History read.
    out_count, out_partner, out_disp : same shapes
        History written (other arrays).
    """
    for q in prange(src.shape[0]):
        i = src[q]
        o = dst[q]
        c = count[i]
        out_count[o] = c
        for k in range(c):
            pid = partner[i, k]
            out_partner[o, k] = new_id[pid] if pid >= 0 else pid
            out_disp[o, k, 0] = disp[i, k, 0]
            out_disp[o, k, 1] = disp[i, k, 1]


@njit(cache=True, error_model="numpy")
def _pair_list(x, y, radius, half_length, cells, skin, h_count, h_partner, h_disp):
    """Pair list (margin ``skin``) of a cell list and the pairs' history from the slots.

    Returns (pair_start, pair_j, pair_disp, pair_on), see :func:`build_pair_list` and
    :func:`load_pair_history`.
    """
    order, run_start, same_hi, up_lo, up_hi, _ = cells
    # the margin covers the approach of two bodies that each moved by half the skin (the
    # factor guards the comparison against round-off)
    pair_start, pair_j = build_pair_list(
        x, y, radius, half_length, order, run_start, same_hi, up_lo, up_hi, skin * (1.0 + 1e-6)
    )
    pair_disp, pair_on = load_pair_history(order, pair_start, pair_j, h_count, h_partner, h_disp)
    return pair_start, pair_j, pair_disp, pair_on


@njit(cache=True, error_model="numpy")
def _substep_loop(
    n_sub, dt, t_start, body, active, fluid_force, exit_side, perm, inv, cells,
    one_dimensional,
    wall_pos, wall_closed, wall_open,
    edge_a, edge_b, edge_normal, edge_structure, edge_prev,
    eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
    k_n, k_t, zeta, mu, mu_s, mu_k, cell_size, skin,
    h_count, h_partner, h_disp, h2_count, h2_partner, h2_disp,
    ev_count, ev_target, ev_start, ev_last, ev_peak, ev_impulse,
    target_sum, target_peak, ev_buf,
    force, torque, touch, touch2, max_ov, overflow, overflow2,
    axis_x, axis_y, x_ref, y_ref,
):  # fmt: skip
    """The sub-steps of :func:`run_substeps` on the bodies in cell order (``body`` rows,
    ``active``, ``fluid_force``, ``exit_side`` and the history ``h_*`` at the positions of
    ``inv``, ``perm`` the body at each position; ``cells`` the cell list of these positions;
    ``h2_*`` the spare history).

    The wall and structure contacts of a sub-step are found in the pass that integrates the
    previous one (:func:`integrate_and_walls`), so their history, the targets touched
    (``touch``, ``touch2``: (count, target, force)) and the overflow flags alternate between
    two sets of arrays.

    Returns (status, sub-steps done, offending body index, event buffer, events stored,
    largest overlap ratio, current history (count, partner, disp), spare history).
    """
    x = body[ROW_X]
    y = body[ROW_Y]
    heading = body[ROW_HEADING]
    u = body[ROW_U]
    v = body[ROW_V]
    omega = body[ROW_OMEGA]
    mass = body[ROW_MASS]
    inertia = body[ROW_INERTIA]
    radius = body[ROW_RADIUS]
    half_length = body[ROW_HALF_LENGTH]
    axis_offset = body[ROW_AXIS_OFFSET]
    inv_mass = body[ROW_INV_MASS]
    fluid_torque = body[ROW_FLUID_TORQUE]
    bed_load = body[ROW_BED_LOAD]
    exit_time = body[ROW_EXIT_TIME]
    x_ref[:] = x
    y_ref[:] = y
    listed = np.empty(x.shape[0], dtype=np.int64)  # bodies visited by the bookkeeping
    ev_n = 0
    mov_all = 0.0
    rebuild_d2 = (0.5 * skin) ** 2
    pair_start, pair_j, pair_disp, pair_on = _pair_list(
        x, y, radius, half_length, cells, skin, h_count, h_partner, h_disp
    )
    # walls of the first sub-step; from here on h_* hold the history of the current sub-step
    body_contacts(
        x, y, heading, u, v, omega, inv_mass, radius, half_length, axis_offset, active,
        wall_pos, wall_closed,
        edge_a, edge_b, edge_normal, edge_structure, edge_prev,
        eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
        k_n, k_t, zeta, mu, dt,
        h_count, h_partner, h_disp, h2_count, h2_partner, h2_disp,
        force, torque, touch[0], touch[1], touch[2], max_ov, overflow,
        axis_x, axis_y,
    )  # fmt: skip
    h_count, h2_count = h2_count, h_count
    h_partner, h2_partner = h2_partner, h_partner
    h_disp, h2_disp = h2_disp, h_disp
    status = STATUS_OK
    bad = -1
    done = n_sub
    for k in range(n_sub):
        order, run_start, _, _, _, strips = cells
        t0 = t_start + k * dt
        pair_contacts(
            x, y, u, v, omega, inv_mass, radius, half_length, active, axis_x, axis_y,
            order, run_start, strips, pair_start, pair_j, pair_disp, pair_on,
            k_n, k_t, zeta, mu, dt, h_partner.shape[1], h_count,
            force, torque, max_ov, overflow,
        )  # fmt: skip
        last = k + 1 == n_sub
        if last:
            n_hist, n_targ, n_bad, d2, mov = integrate_substep(
                x, y, heading, u, v, omega, mass, inertia, active,
                force, torque, fluid_force, fluid_torque, bed_load,
                mu_s, mu_k, dt, one_dimensional, wall_pos, wall_open, t0 + dt, exit_time,
                exit_side, overflow, max_ov, x_ref, y_ref,
            )  # fmt: skip
        else:
            n_hist, n_targ, n_bad, d2, mov = integrate_and_walls(
                x, y, heading, u, v, omega, mass, inertia, active,
                force, torque, fluid_force, fluid_torque, bed_load,
                mu_s, mu_k, dt, one_dimensional, wall_pos, wall_open, t0 + dt, exit_time,
                exit_side, overflow, max_ov, x_ref, y_ref,
                inv_mass, radius, half_length, axis_offset, wall_closed,
                edge_a, edge_b, edge_normal, edge_structure, edge_prev,
                eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
                k_n, k_t, zeta, mu,
                h_count, h_partner, h_disp, h2_count, h2_partner, h2_disp,
                touch2[0], touch2[1], touch2[2], overflow2, axis_x, axis_y,
            )  # fmt: skip
        mov_all = max(mov_all, mov)
        if n_hist + n_targ + n_bad > 0:
            status, bad = _first_bad(active, x, y, heading, u, v, omega, overflow, inv)
            done = k
            break
        status, ev_buf, ev_n, bad = _bookkeeping(
            touch[0], touch[1], touch[2],
            ev_count, ev_target, ev_start, ev_last, ev_peak, ev_impulse,
            t0, dt, target_sum, target_peak, ev_buf, ev_n, inv, perm, listed,
        )  # fmt: skip
        if status != STATUS_OK:
            done = k
            break
        if last:
            break
        if d2 > rebuild_d2:
            store_pair_history(order, pair_start, pair_j, pair_disp, pair_on, h_count, h_partner,
                               h_disp)  # fmt: skip
            cells = build_cell_list(x, y, active, cell_size + skin, inv)
            pair_start, pair_j, pair_disp, pair_on = _pair_list(
                x, y, radius, half_length, cells, skin, h_count, h_partner, h_disp
            )
            x_ref[:] = x
            y_ref[:] = y
        # the next sub-step's walls become current
        h_count, h2_count = h2_count, h_count
        h_partner, h2_partner = h2_partner, h_partner
        h_disp, h2_disp = h2_disp, h_disp
        touch, touch2 = touch2, touch
        overflow, overflow2 = overflow2, overflow
    store_pair_history(cells[0], pair_start, pair_j, pair_disp, pair_on, h_count, h_partner,
                       h_disp)  # fmt: skip
    return (
        status, done, bad, ev_buf, ev_n, mov_all,
        h_count, h_partner, h_disp, h2_count, h2_partner, h2_disp,
    )  # fmt: skip


@njit(cache=True, error_model="numpy")
def run_substeps(
    n_sub, dt, t_start,
    x, y, heading, u, v, omega, mass, inertia, radius, half_length, axis_offset, active,
    fluid_force, fluid_torque, bed_load, one_dimensional,
    wall_pos, wall_closed, wall_open,
    edge_a, edge_b, edge_normal, edge_structure, edge_prev,
    eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
    k_n, k_t, zeta, mu, mu_s, mu_k, cell_size,
    h_count, h_partner, h_disp, h2_count, h2_partner, h2_disp,
    ev_count, ev_target, ev_start, ev_last, ev_peak, ev_impulse,
    exit_time, exit_side, target_sum, target_peak, ev_buf,
    force, torque, touch_count, touch_target, touch_force, max_ov, overflow,
    axis_x, axis_y, x_ref, y_ref,
    body, body_active, body_fluid_force, body_exit_side, perm, inv,
    touch_count2, touch_target2, touch_force2, overflow2,
):  # fmt: skip
    """Run ``n_sub`` sub-steps; returns (status, sub-steps done, offending body, history
    arrays now current, event buffer, events stored, largest overlap ratio).

    ``force`` ... ``overflow2`` are scratch arrays (shapes as in :func:`contact_forces`, the
    ``*2`` ones as their namesakes; ``x_ref``, ``y_ref``, ``body_active``, ``body_exit_side``,
    ``perm``, ``inv`` (n,); ``body`` (:data:`N_BODY_ROWS`, n); ``body_fluid_force`` (n, 2)),
    kept by the caller from one call to the next so that a call allocates nothing of size N
    but the cell and pair lists.

    The cell list is built with cells of ``cell_size`` (the largest centre distance of two
    touching capsules) plus a skin of 5 %, and the pair list from it with the skin as margin;
    both are kept while no body has moved by more than half the skin since they were built:
    then every pair within reach is still listed, so the contacts found are exactly those of
    a rebuild every sub-step.  Between rebuilds the body-body contacts keep their history in
    the pair list; it is written back to the per-body slots before a rebuild and at the end.

    The sub-steps run on copies of the bodies renumbered in the order of the first cell list
    (:func:`cell_order`), so that bodies close in space are close in memory; every sum runs in
    the order of the body indices or of the cell list as without renumbering, so the results
    do not depend on it.  The state and the history are copied back at the end.
    """
    skin = 0.05 * cell_size
    cells = build_cell_list(x, y, active, cell_size + skin, np.zeros(0, dtype=np.int64))
    cell_order(cells[0], active, perm, inv)
    gather_bodies(
        perm, x, y, heading, u, v, omega, mass, inertia, radius, half_length, axis_offset, active,
        fluid_force, fluid_torque, bed_load, exit_time, exit_side,
        body, body_active, body_fluid_force, body_exit_side,
    )  # fmt: skip
    # the history at the positions (into the spare arrays)
    identity = np.arange(perm.shape[0])
    move_history(perm, identity, inv, h_count, h_partner, h_disp, h2_count, h2_partner, h2_disp)
    cells = (identity[: cells[0].shape[0]], cells[1], cells[2], cells[3], cells[4], cells[5])
    result = _substep_loop(
        n_sub, dt, t_start, body, body_active, body_fluid_force, body_exit_side, perm, inv,
        cells, one_dimensional, wall_pos, wall_closed, wall_open,
        edge_a, edge_b, edge_normal, edge_structure, edge_prev,
        eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
        k_n, k_t, zeta, mu, mu_s, mu_k, cell_size, skin,
        h2_count, h2_partner, h2_disp, h_count, h_partner, h_disp,
        ev_count, ev_target, ev_start, ev_last, ev_peak, ev_impulse,
        target_sum, target_peak, ev_buf,
        force, torque, (touch_count, touch_target, touch_force),
        (touch_count2, touch_target2, touch_force2), max_ov, overflow, overflow2,
        axis_x, axis_y, x_ref, y_ref,
    )  # fmt: skip
    status, done, bad, ev_buf, ev_n, mov_all, hc, hp, hd, sc, sp, sd = result
    scatter_bodies(
        perm, body, body_active, body_exit_side, x, y, heading, u, v, omega, active, exit_time,
        exit_side,
    )  # fmt: skip
    # the history back at the body indices (into the arrays the sub-steps left spare)
    move_history(identity, perm, perm, hc, hp, hd, sc, sp, sd)
    return status, done, bad, sc, sp, sd, ev_buf, ev_n, mov_all
