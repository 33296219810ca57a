"""Bodies at rest in still water or on dry ground: found cheaply and skipped by the exchange.

A body *sleeps* in a step when the fluid cannot give it an impulse above round-off:

    ``|J| <= mu |U - w| <= m (|U| + |w|) <= m eps``

where ``J`` is the bounded fluid impulse (:mod:`flotsim.coupling.exchange` projects it onto
the disc ``B(mu r / 2, mu |r| / 2)``, ``r = U - w``), ``U`` the mean velocity of the water
under the body, ``w`` the body's velocity, ``mu <= m`` the reduced mass and ``eps`` the
*sleep speed* (m/s, ``debris_model.sleep_speed``).  Since ``U`` is a weighted mean of the
cells' velocities ``q_c / h_c``, ``|U| <= max_c |q_c| / h_c`` over the cells it is taken
from, so the test needs no footprint pass: every *wet fluid* cell (``h_c > h_dry``) of the
body's cell box (:func:`body_box`: the bilinear stencils of its footprint's bounding box,
which hold every point the force kernel and the footprint pass read) must satisfy
``|q_c| <= eps_u h_c``, and the body
``|w| + |omega| R <= eps_w``, with ``eps_u + eps_w = eps`` (``eps / 2`` each).

Two cases:

* **dry** (every fluid cell of the box at or below ``h_dry``): every sample point is dry and
  no cell takes part in the footprint, so the full computation gives exactly zero force and
  torque; skipping it is exact, whatever ``eps``, bit for bit;
* **still** (wet, but water and body slower than ``eps / 2``): the force and torque are set
  to zero.  That differs from the full computation by an impulse of at most ``m eps`` per
  step, a change of the body's velocity of at most ``eps`` (the default 1e-9 m/s is
  six orders above the round-off velocities of a lake at rest at +250 m and nine below any
  flow that moves debris).  ``eps = 0`` keeps only the dry case and the exactly still one.

The test runs in the pass over the bodies of :mod:`flotsim.coupling.body_pass`, before
their footprint and force.  A sleeping body still gets its bed load, grounding, immersion
and centre depth from the centre sample (the DEM needs them for bed friction), and it is
still stepped by the DEM, so contacts wake it as before; the flow wakes it in the first step
whose state breaks the test.
"""

from __future__ import annotations

import math

from numba import njit

from flotsim._jit import HOT as COMPILE
from flotsim.dem import SHAPE_DISC
from flotsim.dem.shapes import footprint_scalar as _footprint

__all__ = ["body_box", "body_sleeps"]


@njit(**COMPILE)
def _axis_range(c, extent, origin, h, n):
    """Interior cells ``lo .. hi`` along one axis whose centres bracket any point within
    ``extent`` (m) of coordinate ``c`` (the bilinear stencils of
    :func:`flotsim.coupling.sampling.axis_weights`), the extent widened by 1e-6 of a cell for
    the rounding of the points."""
    e = extent + 1e-6 * h
    lo = int(math.floor((c - e - origin) / h - 0.5))
    hi = int(math.floor((c + e - origin) / h - 0.5)) + 1
    return min(max(lo, 0), n - 1), min(max(hi, 0), n - 1)


@njit(**COMPILE)
def body_box(flow, bodies, i):
    """Padded rows ``j0 .. j1`` and columns ``i0 .. i1`` of the cell box of body ``i``: every
    cell whose state the force kernel or the footprint pass can read for it (the bilinear
    stencils of the points of its footprint, whose axis-aligned half extents are
    ``(L |cos a| + W |sin a|) / 2`` and ``(L |sin a| + W |cos a|) / 2`` for a heading ``a``,
    the radius for a disc).

    Returns ``(j0, j1, i0, i1, radius)`` with the footprint's circumscribed radius
    ``R = sqrt(L^2 + W^2) / 2`` (m; the radius for a disc).
    """
    code = bodies.shape[i]
    length, width = _footprint(code, bodies.dims[i, 0], bodies.dims[i, 1], bodies.dims[i, 2])
    if code == SHAPE_DISC:
        ex = ey = radius = bodies.dims[i, 0]
    else:
        ca = abs(math.cos(bodies.heading[i]))
        sa = abs(math.sin(bodies.heading[i]))
        ex = 0.5 * (length * ca + width * sa)
        ey = 0.5 * (length * sa + width * ca)
        radius = 0.5 * math.sqrt(length * length + width * width)
    i0, i1 = _axis_range(bodies.x[i], ex, flow.x0, flow.dx, flow.nx_all)
    if flow.one_dimensional:
        j0, j1 = 0, 0
    else:
        j0, j1 = _axis_range(bodies.y[i], ey, flow.y0, flow.dy, flow.ny_all)
        j0 -= flow.row0
        j1 -= flow.row0
    # the whole grid's cells in flow's arrays (a window's under MPI), clipped to them
    i0 = min(max(i0 - flow.col0, 0), flow.nx - 1)
    i1 = min(max(i1 - flow.col0, 0), flow.nx - 1)
    j0 = min(max(j0, 0), flow.ny - 1)
    j1 = min(max(j1, 0), flow.ny - 1)
    return j0 + 1, j1 + 1, i0 + 1, i1 + 1, radius


@njit(**COMPILE)
def _body_sleeps(i, flow, bodies, eps):
    """Whether body ``i`` sleeps (module docstring): dry box, or water and body slower than
    ``eps / 2`` each.  A row of the box is read for its depths first and for its discharges
    only where it holds water; solid cells are not told apart (they are dry), which can
    only keep a body awake."""
    if not bodies.active[i]:
        return False
    j0, j1, i0, i1, radius = body_box(flow, bodies, i)
    one_d = flow.one_dimensional
    half = 0.5 * eps
    speed = abs(bodies.u[i]) if one_d else (math.hypot(bodies.u[i], bodies.v[i])
                                            + abs(bodies.omega[i]) * radius)
    body_still = speed <= half
    eta = flow.eta
    z = flow.z
    qx = flow.qx
    qy = flow.qy
    h_dry = flow.dry_depth
    lim2 = half * half
    for j in range(j0, j1 + 1):
        wet = 0
        for c in range(i0, i1 + 1):
            wet += eta[j, c] - z[j, c] > h_dry
        if wet == 0:
            continue
        if not body_still:
            return False
        fast = 0
        for c in range(i0, i1 + 1):
            h = eta[j, c] - z[j, c]
            a = qx[j, c]
            b = 0.0 if one_d else qy[j, c]
            fast += (h > h_dry) & (a * a + b * b > lim2 * (h * h))
        if fast > 0:
            return False
    return True


#: the test of one body, for :mod:`flotsim.coupling.body_pass`
body_sleeps = _body_sleeps
