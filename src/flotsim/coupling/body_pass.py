"""One pass over the bodies per step: the sleep test, the water under the footprint, the force.

For every body ``i``, in this order and while its cells are in cache:

1. the sleep test of :mod:`flotsim.coupling.sleep`: a sleeping body gets ``F = 0`` and its
   centre state (:func:`flotsim.coupling.forces.body_centre`), no entries and no water;
2. otherwise the water under its footprint (entries, shares, exchange mass ``M`` and mean
   velocity ``U``: :func:`flotsim.coupling.spreading.footprint_water`), then
   ``1 / M`` (0 in one-way coupling or with no water), then
3. its fluid force, torque and bed load for the step (Eqs. 4-6,
   :func:`flotsim.coupling.forces.force_kernel`), relaxing body and water together.

Each body's result depends on nothing but its own inputs, so it is the result of the three
separate passes, bit for bit.  The bodies are taken in parallel in bands of grid rows as in
:func:`flotsim.coupling.spreading.footprint_water` (bodies of different bands touch
different cells of the shared work array); bodies across two bands follow serially.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from flotsim._jit import HOT as COMPILE
from flotsim._jit import serial_twin
from flotsim.coupling.forces import _body_force, body_centre
from flotsim.coupling.sleep import body_sleeps as _body_sleeps
from flotsim.coupling.spreading import _body_bands, _body_water

__all__ = ["body_pass", "body_pass_serial"]


@njit(**COMPILE)
def _one_body(i, flow, bodies, counts, h_wet, entries, eps, law, two_way, inv_water, asleep,
              out):
    """Steps 1-3 of the module docstring for body ``i``."""
    water = entries.water
    asleep[i] = eps >= 0.0 and _body_sleeps(i, flow, bodies, eps)
    if asleep[i] or not bodies.active[i]:
        body_centre(i, flow, bodies, law, out)
        entries.count[i] = 0
        water[i, 0] = 0.0
        water[i, 1] = 0.0
        water[i, 2] = 0.0
        inv_water[i] = 0.0
        return
    entries.count[i] = _body_water(i, flow, bodies, counts, h_wet, law.rho, entries,
                                   entries.start[i])
    m = water[i, 0]
    inv_water[i] = 1.0 / m if two_way and m > 0.0 else 0.0
    _body_force(i, flow, bodies, inv_water, law, asleep, out)


@njit(**COMPILE)
def _band_pass(b, band, flow, bodies, counts, h_wet, entries, eps, law, two_way, inv_water,
               asleep, out):
    """:func:`_one_body` for the bodies of band ``b``."""
    for i in range(band.shape[0]):
        if band[i] == b:
            _one_body(i, flow, bodies, counts, h_wet, entries, eps, law, two_way, inv_water,
                      asleep, out)


@njit(parallel=True, **COMPILE)
def body_pass(flow, bodies, counts, h_wet, entries, eps, law, two_way, inv_water, asleep, out,
              n_bands=1):
    """Sleep test, footprint water and fluid force of every body (module docstring).

    Parameters
    ----------
    flow : PaddedState
        The padded flow state.
    bodies : BodyArrays
        The bodies.
    counts : ndarray of int64, shape (n, 2)
        Footprint sample points per axis.
    h_wet : float
        Depth (m) a cell needs to take part in the footprint.
    entries : Entries
        Out: every body's entries in its slot, their count and its water.
    eps : float
        Sleep speed (m/s); negative: no body sleeps.
    law : ForceLaw
        The force law and the step ``dt`` (s).
    two_way : bool
        Whether the water is relaxed with the body (``1 / M`` in the force's step factor).
    inv_water : ndarray, shape (n,)
        Out: ``1 / M`` (1/kg), 0 for a body with no water or in one-way coupling.
    asleep : ndarray of bool, shape (n,)
        Out: the sleeping bodies.
    out : ForceOut
        Out: forces, torques, bed loads, grounding, immersion and depth of every body.
    n_bands : int
        Row bands taken in parallel (the number of threads).

    Returns
    -------
    int
        Number of entries.
    """
    n = bodies.x.shape[0]
    n_bands = max(n_bands, 1)
    band = np.empty(n, dtype=np.int64)
    asleep[:] = False  # decided in the pass; only inactive bodies are left out of the bands
    _body_bands(flow, bodies, counts, n_bands, band, entries.start, asleep)
    for b in prange(n_bands):
        _band_pass(b, band, flow, bodies, counts, h_wet, entries, eps, law, two_way,
                   inv_water, asleep, out)
    _band_pass(-1, band, flow, bodies, counts, h_wet, entries, eps, law, two_way, inv_water,
               asleep, out)
    _band_pass(-2, band, flow, bodies, counts, h_wet, entries, eps, law, two_way, inv_water,
               asleep, out)
    return _entry_total(entries.count)


@njit(**COMPILE)
def _entry_total(count):
    total = 0
    for i in range(count.shape[0]):
        total += count[i]
    return total


body_pass_serial = serial_twin(body_pass, "body_pass_serial")
