"""The counter-force of the bodies on the flow: the momentum source S_p of Eq. (7).

Each body's fluid force ``F`` (N) is given back to the flow, with the opposite sign, as the
per-cell momentum source ``S_p`` (m^2/s^2) on the wet cells under its plan-view footprint:

1. :func:`footprint_water` samples the footprint (circle or rectangle) by a regular grid of
   points about a cell apart; each point shares a bilinear weight ``w_k`` among the
   surrounding cell centres (cloud-in-cell; linearly along x in 1D), and only *wet fluid*
   cells (depth above ``h_wet``, not a structure) take part.  Entry ``k`` takes the share
   ``s_k = w_k h_c / sum w h`` of the force: in proportion to the water the cell holds, so
   every cell under a body receives the same velocity increment, and a thin layer at a
   wetting front is not driven harder than the deep water beside it.  The same pass gives the
   body's *exchange mass* and the mean velocity of that water, which bound the exchange
   (:mod:`flotsim.coupling.exchange`).
2. :func:`spread_counter_forces` writes ``S_p = -F s_k / (rho A)``; the flow gains
   ``rho A dt sum_k S_p = -F dt`` (``A = dx dy``; in 1D ``dy`` is the flume width).
3. The shallow-water corrector adds ``dt S_p`` to ``h u`` of every cell still wet after the
   update; :func:`drying_shares` finds the share that fell on cells that dried out in the
   step, which the coupled model takes off the bodies' force, so the momentum the flow
   receives equals what the bodies lose, to round-off.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from flotsim._jit import HOT as COMPILE
from flotsim._jit import serial_twin
from flotsim.coupling.sampling import bilinear_corner, bilinear_stencil
from flotsim.dem import SHAPE_DISC
from flotsim.dem.shapes import footprint_scalar as _footprint
from flotsim.swe.kernels import FLUID

__all__ = ["PARALLEL_BODIES", "clear_sources", "clear_sources_serial", "drying_shares",
           "drying_shares_serial", "footprint_counts", "footprint_water",
           "footprint_water_serial", "spread_counter_forces"]


@njit(**COMPILE)
def _points_per_axis(extent, h, cap):
    n = int(math.ceil(extent / h)) + 1
    if n < 1:
        n = 1
    return min(n, cap)


@njit(**COMPILE)
def footprint_counts(shape, dims, active, h, cap):
    """Number of footprint sample points per axis of each body, shape (n, 2) int64.

    About one point per cell size ``h`` (m) along each footprint axis, at most ``cap``.
    """
    n = shape.shape[0]
    out = np.zeros((n, 2), dtype=np.int64)
    for i in range(n):
        if not active[i]:
            continue
        length, width = _footprint(shape[i], dims[i, 0], dims[i, 1], dims[i, 2])
        out[i, 0] = _points_per_axis(length, h, cap)
        out[i, 1] = _points_per_axis(width, h, cap)
    return out


@njit(**COMPILE)
def _point(code, d0, length, width, a, b, na, nb, ch, sh, xc, yc):
    """World coordinates of footprint sample (a, b) and whether it lies in the footprint."""
    xi = ((a + 0.5) / na - 0.5) * length
    zeta = ((b + 0.5) / nb - 0.5) * width
    inside = True
    if code == SHAPE_DISC and (na > 1 or nb > 1):
        inside = xi * xi + zeta * zeta <= d0 * d0
    return xc + xi * ch - zeta * sh, yc + xi * sh + zeta * ch, inside


@njit(**COMPILE)
def _body_water(i, flow, bodies, counts, h_wet, rho, entries, first):
    """Entries of body ``i`` from index ``first`` on, its shares and its water (see
    :func:`footprint_water`); returns the number of entries (0 for a body over no water)."""
    eta = flow.eta
    z = flow.z
    kind = flow.kind
    dx = flow.dx
    dy = flow.dy
    nx = flow.nx
    one_d = flow.one_dimensional
    dims = bodies.dims
    heading = bodies.heading
    touched = entries.touched
    share = entries.share
    water = entries.water
    cell_weight = entries.cell_weight
    nx2 = nx + 2
    # flat views: an entry's cell is its flat index (no division to decode it)
    eta_f = eta.ravel()
    z_f = z.ravel()
    qx_f = flow.qx.ravel()
    qy_f = flow.qy.ravel()
    area = dx * dy
    water[i, 0] = 0.0
    water[i, 1] = 0.0
    water[i, 2] = 0.0
    code = bodies.shape[i]
    length, width = _footprint(code, dims[i, 0], dims[i, 1], dims[i, 2])
    na = counts[i, 0]
    nb = counts[i, 1]
    ch = math.cos(heading[i])
    sh = math.sin(heading[i])
    n_t = first
    for a in range(na):
        for b in range(nb):
            px, py, inside = _point(code, dims[i, 0], length, width, a, b, na, nb,
                                    ch, sh, bodies.x[i], bodies.y[i])
            if not inside:
                continue
            ia, ib, ja, jb, wa, wb, va, vb = bilinear_stencil(flow, px, py)
            for c in range(4):
                j, ii, w = bilinear_corner(c, ia, ib, ja, jb, wa, wb, va, vb)
                if w == 0.0:
                    continue
                jj = j + 1
                ic = ii + 1
                if kind[jj, ic] != FLUID or eta[jj, ic] - z[jj, ic] <= h_wet:
                    continue
                touched[n_t] = jj * nx2 + ic
                share[n_t] = w
                n_t += 1
    # cell weights W_c, the water sum_k w_k h_k and momentum, then the shares
    held = 0.0
    mom_x = 0.0
    mom_y = 0.0
    w_max = 0.0
    for k in range(first, n_t):
        cell = touched[k]
        w = share[k]
        held += w * (eta_f[cell] - z_f[cell])
        mom_x += w * qx_f[cell]
        mom_y += w * qy_f[cell]
        cell_weight[cell] += w
        w_max = max(w_max, cell_weight[cell])
    for k in range(first, n_t):
        cell_weight[touched[k]] = 0.0
    if held <= 0.0:
        return 0
    for k in range(first, n_t):
        cell = touched[k]
        share[k] = share[k] * (eta_f[cell] - z_f[cell]) / held
    water[i, 0] = rho * area * held / w_max
    water[i, 1] = mom_x / held
    water[i, 2] = 0.0 if one_d else mom_y / held
    return n_t - first


@njit(**COMPILE)
def _body_bands(flow, bodies, counts, n_bands, band, bound, skip):
    """Row band of each body (``-1``: across two bands, ``-2``: inactive or skipped) into
    ``band``, and into ``bound`` (n + 1,) the first entry index each body may write
    (``4 na nb`` each).
    A body's entries lie in the rows of its circumscribed circle, widened by a cell (the
    bilinear corners) and a cell more for rounding; the ``ny`` rows are cut into ``n_bands``
    bands of equal height."""
    ny = flow.ny
    rows = (ny + n_bands - 1) // n_bands
    bound[0] = 0
    for i in range(bodies.x.shape[0]):
        bound[i + 1] = bound[i]
        band[i] = -2
        if not bodies.active[i] or skip[i]:
            continue
        bound[i + 1] += 4 * counts[i, 0] * counts[i, 1]
        length, width = _footprint(bodies.shape[i], bodies.dims[i, 0], bodies.dims[i, 1],
                                   bodies.dims[i, 2])
        r = 0.5 * math.sqrt(length * length + width * width)
        if flow.one_dimensional:
            lo, hi = 0, 0
        else:
            fy = (bodies.y[i] - flow.y0) / flow.dy - 0.5 - flow.row0
            lo = int(math.floor(fy - r / flow.dy)) - 2
            hi = int(math.floor(fy + r / flow.dy)) + 3
            lo = min(max(lo, 0), ny - 1)
            hi = min(max(hi, 0), ny - 1)
        b = lo // rows
        band[i] = b if hi // rows == b else -1


@njit(**COMPILE)
def _band_water(b, band, flow, bodies, counts, h_wet, rho, entries):
    """:func:`_body_water` of the bodies of band ``b`` into their slots, their entry counts
    into ``entries.count``."""
    for i in range(band.shape[0]):
        if band[i] == b:
            entries.count[i] = _body_water(i, flow, bodies, counts, h_wet, rho, entries,
                                           entries.start[i])


@njit(parallel=True, **COMPILE)
def footprint_water(flow, bodies, counts, h_wet, rho, entries, skip, n_bands=1):
    """The water under every body's footprint: the cells, their shares, its mass and velocity.

    The footprint is sampled by ``counts`` points per axis; each point spreads a bilinear
    weight ``w_k`` over the surrounding cell centres, and the entries of *wet fluid* cells
    (depth ``h_c > h_wet``, not a structure) are kept.  Entry ``k`` then takes the share
    ``s_k = w_k h_c / sum_k' w_k' h_c'`` of the body's counter-force: proportional to the
    water it holds, so every cell under a body gets the same velocity increment however thin
    its layer (``sum_k s_k = 1``).

    With ``W_c`` the summed weight of cell ``c``, an impulse ``J`` given this way changes the
    velocity of cell ``c`` by ``J W_c / (rho A sum_c' W_c' h_c')``, at most ``J / M`` with the
    *exchange mass*

        ``M = rho A sum_c W_c h_c / max_c W_c``  (kg; ``A = dx dy``).

    For a body inside one cell ``M`` is that cell's water; for a body covering many cells,
    about the water under its footprint.  The mass-weighted mean velocity
    ``U = sum_k w_k (h u)_c / sum_k w_k h_c`` is the flow velocity the body exchanges momentum
    with (:func:`flotsim.coupling.exchange.limit_exchange`).

    Parameters
    ----------
    flow : PaddedState
        The padded flow state.
    bodies : BodyArrays
        The bodies (shape, dims, x, y, heading and active are read).
    counts : ndarray of int64, shape (n, 2)
        Footprint sample points per axis (:func:`footprint_counts`).
    h_wet : float
        Depth (m) a cell needs to take part.
    rho : float
        Water density (kg/m^3).
    entries : Entries
        Out: the cell entries, shares, body slots and water of every body (the work array
        ``cell_weight`` is left zero).
    skip : ndarray of bool, shape (n,)
        Bodies left out, as if inactive (no entries, no water): the sleeping bodies of
        :mod:`flotsim.coupling.sleep`, whose exchange is zero.
    n_bands : int
        Row bands taken in parallel (see Notes); the number of threads, 1 for one band.

    Returns
    -------
    int
        Number of entries.

    Notes
    -----
    Body ``i`` owns the slot ``start[i] .. start[i + 1] - 1`` of the entry arrays, of
    ``4 na nb`` entries (its sample points' bilinear corners), and writes its
    ``count[i]`` entries from its start.  The bodies are taken in parallel, in ``n_bands``
    bands of grid rows: a body whose circumscribed circle, widened by two cells, lies within
    one band goes to that band's thread; the others follow serially.  Bodies of different
    bands touch different cells, so the work array ``cell_weight`` is shared without a race,
    and each body's entries are those of a serial pass over the bodies, bit for bit.
    """
    n = bodies.x.shape[0]
    n_bands = max(n_bands, 1)
    band = np.empty(n, dtype=np.int64)
    _body_bands(flow, bodies, counts, n_bands, band, entries.start, skip)
    for b in prange(n_bands):
        _band_water(b, band, flow, bodies, counts, h_wet, rho, entries)
    _band_water(-1, band, flow, bodies, counts, h_wet, rho, entries)
    return _clear_skipped(band, entries)


@njit(**COMPILE)
def _clear_skipped(band, entries):
    """No entries and no water for the bodies left out (band ``-2``); the number of entries
    of all bodies."""
    count = entries.count
    water = entries.water
    total = 0
    for i in range(band.shape[0]):
        if band[i] == -2:
            count[i] = 0
            water[i, 0] = 0.0
            water[i, 1] = 0.0
            water[i, 2] = 0.0
        total += count[i]
    return total


footprint_water_serial = serial_twin(footprint_water, "footprint_water_serial")

#: bodies from which :func:`footprint_water`, :func:`drying_shares` and
#: :func:`clear_sources` run in parallel (as the force kernel)
PARALLEL_BODIES = 256


@njit(**COMPILE)
def spread_counter_forces(force, active, entries, rho, flow):
    """Add the counter-force of every body to the momentum source arrays (Eq. 7):
    ``S_p,c += -F_i s_k / (rho A)`` (m^2/s^2) for every entry ``k`` (cell ``c``) of body
    ``i``, so the flow gains ``-F_i dt`` over a step.

    Parameters
    ----------
    force : ndarray, shape (n, 2)
        Fluid force on each body (N); the flow receives its opposite.
    active : ndarray of bool, shape (n,)
    entries : Entries
        The entries of :func:`footprint_water`.
    rho : float
        Water density (kg/m^3).
    flow : PaddedState
        The flow: ``source_x`` (and in 2D ``source_y``) are incremented in place; the cell
        area is ``dx dy`` (``dy`` the flume width in 1D).
    """
    one_d = flow.one_dimensional
    touched = entries.touched
    share = entries.share
    start = entries.start
    count = entries.count
    sx_flat = flow.source_x.ravel()
    sy_flat = flow.source_y.ravel()
    scale = 1.0 / (rho * (flow.dx * flow.dy))
    for i in range(force.shape[0]):
        if not active[i] or count[i] == 0:
            continue
        fx = -force[i, 0] * scale
        fy = -force[i, 1] * scale
        for k in range(start[i], start[i] + count[i]):
            sx_flat[touched[k]] += fx * share[k]
            if not one_d:
                sy_flat[touched[k]] += fy * share[k]


@njit(parallel=True, **COMPILE)
def drying_shares(flow, active, entries, out):
    """Share ``sum_{k: h_c <= h_dry} s_k`` of each body's counter-force that fell on cells dry
    after the flow step, into ``out`` (n,).

    The shallow-water corrector adds ``dt S_p`` only to cells still wet after the update
    (depth above ``h_dry``, the same test); a cell that dried out in the step has no
    momentum, so its part of the counter-force never reached the flow.  The coupled model
    takes that part off the bodies' force too, so the two sides of the exchange stay equal.
    """
    ez = flow.eta.ravel()
    zz = flow.z.ravel()
    h_dry = flow.dry_depth
    touched = entries.touched
    share = entries.share
    start = entries.start
    count = entries.count
    for i in prange(count.shape[0]):
        lost = 0.0
        if active[i]:
            for k in range(start[i], start[i] + count[i]):
                c = touched[k]
                if not (ez[c] - zz[c] > h_dry):
                    lost += share[k]
        out[i] = lost


@njit(parallel=True, **COMPILE)
def clear_sources(flow, entries):
    """Zero the momentum source of ``flow`` at the cells of every body's entries of the last
    step (in parallel: a cell listed twice is set to zero twice)."""
    sx = flow.source_x.ravel()
    sy = flow.source_y.ravel()
    touched = entries.touched
    start = entries.start
    count = entries.count
    for i in prange(count.shape[0]):
        for k in range(start[i], start[i] + count[i]):
            sx[touched[k]] = 0.0
            sy[touched[k]] = 0.0


drying_shares_serial = serial_twin(drying_shares, "drying_shares_serial")
clear_sources_serial = serial_twin(clear_sources, "clear_sources_serial")
