"""Neighbour search: cell list of the occupied cells, pair list, pair history.

    pairs = {(i, j) : |c_i - c_j| < a_i + r_i + a_j + r_j + skin}

A cell list of the occupied cells only (cells no smaller than the largest centre distance of
two touching capsules plus a skin, so the 3 x 3 neighbouring cells hold every partner) and a
Verlet pair list built from it; both are kept while no body has moved by half the skin.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from flotsim._jit import INLINE, serial_twin
from flotsim.dem.kernels.bundles import (
    ROW_HALF_LENGTH,
    ROW_RADIUS,
    ROW_X,
    ROW_Y,
    SERIAL,
    CellList,
    PairList,
    serial_tree,
)

__all__ = ["build_cell_list", "build_pair_list", "load_pair_history", "pair_list",
           "store_pair_history", "store_pairs"]


@njit(**SERIAL)
def build_cell_list(x, y, active, cell_size, visit, n_strips_max=64):
    """key(i) = a_i B + b_i, (ix, iy) = floor((x_i - x_min) / h), floor((y_i - y_min) / h).

    Sort the active bodies into square cells, storing only the occupied cells.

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
        phases of :func:`flotsim.dem.kernels.pair_contacts`.

    Returns
    -------
    CellList
        Body indices sorted by cell and the ranges of the cells, their neighbours and strips.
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
        return CellList(z, np.zeros(1, dtype=np.int64), z, z, z, np.zeros(1, dtype=np.int64))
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
    return CellList(order, run_start, same_hi, up_lo, up_hi, strip_tmp[: n_strips + 1].copy())


@njit(**INLINE)
def _within_reach(x, y, radius, half_length, i, j, margin):
    """|c_j - c_i| < a_i + r_i + a_j + r_j + margin: bodies i and j may touch soon."""
    dx = x[j] - x[i]
    dy = y[j] - y[i]
    reach = half_length[i] + radius[i] + half_length[j] + radius[j] + margin
    return dx * dx + dy * dy < reach * reach


@njit(**INLINE)
def _scan_pairs(x, y, radius, half_length, order, ka, same_hi, up_lo, up_hi, margin, out, w):
    """{j in the forward half neighbourhood of order[ka] : |c_j - c_i| < reach + margin}.

    Partners of the body at ``order[ka]`` within reach + ``margin``, in the order of the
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


@njit(parallel=True, **SERIAL)
def build_pair_list(x, y, radius, half_length, order, run_start, run_same_hi, run_up_lo,
                    run_up_hi, margin):  # fmt: skip
    """{(i, j) : |c_j - c_i| < a_i + r_i + a_j + r_j + margin}, each pair once.

    Every pair of the cell list whose centres lie within reach + ``margin``.  A Verlet list
    on top of :func:`build_cell_list`: a pair of the forward half neighbourhood (the rest of
    the own cell and the cells at (minor, major) offsets (+1, 0), (-1, +1), (0, +1),
    (+1, +1)) is kept when its centre distance is below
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


@njit(**INLINE)
def _find_slot(count, partner, i, pid):
    """k such that partner[i, k] = pid: slot of partner ``pid`` of body i, or -1."""
    for k in range(count[i]):
        if partner[i, k] == pid:
            return k
    return -1


@njit(parallel=True, **SERIAL)
def load_pair_history(order, pair_start, pair_j, count, partner, disp):
    """xi_p = xi_(i, j) from the slots of i, or -xi_(j, i) from those of j; 0 if new.

    Tangential displacements of the listed pairs from the per-body contact history.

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


@njit(parallel=True, **SERIAL)
def store_pair_history(order, pair_start, pair_j, pair_disp, pair_on, count, partner, disp):
    """slots of i += {(j_p, xi_p) : p owned by i, in contact}.

    Append the pairs in contact to their owners' contact history (after the wall and
    structure contacts the sub-step wrote), as a scan of the cells would have stored them.

    Parameters
    ----------
    order, pair_start, pair_j, pair_disp, pair_on :
        Pair list (:func:`build_pair_list`) and its contact state
        (:func:`flotsim.dem.kernels.pair_contacts`).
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


@njit(**SERIAL)
def pair_list(bodies, cells, skin, history):
    """pairs = {(i, j) : |c_j - c_i| < reach + skin (1 + 1e-6)}, xi_p from ``history``.

    Pair list of ``cells`` and the pairs' state (:func:`build_pair_list`,
    :func:`load_pair_history`).

    The margin covers the approach of two bodies that each moved by half the skin (the factor
    guards the comparison against round-off).  Returns a :class:`PairList`.
    """
    f = bodies.f
    start, j = build_pair_list(f[ROW_X], f[ROW_Y], f[ROW_RADIUS], f[ROW_HALF_LENGTH],
                               cells.order, cells.run_start, cells.same_hi, cells.up_lo,
                               cells.up_hi, skin * (1.0 + 1e-6))  # fmt: skip
    disp, on = load_pair_history(cells.order, start, j, history.count, history.partner,
                                 history.disp)  # fmt: skip
    return PairList(start, j, disp, on)


@njit(**SERIAL)
def store_pairs(cells, pairs, history):
    """slots of i += {(j_p, xi_p) : p owned by i, in contact}: :func:`store_pair_history` of
    a :class:`PairList` into a :class:`History`."""
    store_pair_history(cells.order, pairs.start, pairs.j, pairs.disp, pairs.on, history.count,
                       history.partner, history.disp)  # fmt: skip


build_pair_list_serial = serial_twin(build_pair_list, "build_pair_list_serial")
load_pair_history_serial = serial_twin(load_pair_history, "load_pair_history_serial")
store_pair_history_serial = serial_twin(store_pair_history, "store_pair_history_serial")
pair_list_serial = serial_tree(pair_list, "pair_list_serial",
                               build_pair_list=build_pair_list_serial,
                               load_pair_history=load_pair_history_serial)
store_pairs_serial = serial_tree(store_pairs, "store_pairs_serial",
                                 store_pair_history=store_pair_history_serial)
