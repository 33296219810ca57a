"""The momentum exchange between a body and the water under it, bounded so it cannot run away.

Over a flow step ``dt`` a body of mass ``m`` and velocity ``w`` receives the fluid impulse
``J = F dt`` (:mod:`flotsim.coupling.forces`) and, in two-way coupling, the water under its
footprint receives ``-J`` (:mod:`flotsim.coupling.spreading`).  That water has the exchange
mass ``M`` (the mass whose velocity changes most, per unit impulse) and the mean velocity
``U``.  With the relative velocity ``r = U - w`` and the reduced mass
``mu = 1 / (1 / m + 1 / M)`` (``mu = m`` in one-way coupling, where the flow does not feel the
bodies), the exchange changes the relative velocity to

    ``r' = r - J / mu``.

A physical exchange between two bodies can only bring their velocities together: it never
reverses ``r`` and never makes it larger.  Both hold, for any direction of ``r'``, exactly
when ``r'`` lies in the disc (the ball in 1D) with diameter from 0 to ``r`` (Thales:
``r' . (r - r') >= 0``), that is when

    ``J in B(mu r / 2, mu |r| / 2)``.

:func:`limit_exchange` projects ``J`` onto that disc (the nearest admissible impulse).  So:

* the flow never gains more momentum from a body than ``mu |r|``, the momentum the body has
  relative to it, and the relative velocity is never reversed within a step;
* nothing is exchanged where body and water move together (``r = 0``: a lake at rest stays
  exactly at rest) or where no water is under the body (``M = 0``);
* a free body is never pushed faster than the water around it, apart from contacts: its speed
  stays bounded by the flow speed plus its initial relative speed.

This is what removes the blow-up of grounded bodies at wetting fronts: there the hydrostatic
and dynamic pressures of the deep water beside a resting car act on it, and without a bound
their counter-force, put into the few millimetres of water under the car, drove that water
to tens of m/s within a step.  With the bound the impulse is at most ``M |r|``, whatever the
ratio of body size to cell size and however thin the layer.  A pure drag force, already
integrated implicitly for both masses (:mod:`flotsim.coupling.forces`), lies inside the disc
and is not changed; the bound acts on the hydrostatic part and at wet/dry fronts only.

The yaw torque is scaled by the same factor as the force magnitude.  The impulse taken off
is reported (``removed``) and counted in ``summary.json``.
"""

from __future__ import annotations

import math

from numba import njit

from flotsim._jit import HOT as COMPILE

__all__ = ["limit_exchange", "reduced_mass"]


@njit(**COMPILE)
def reduced_mass(m, water_mass, two_way):
    """``mu = 1 / (1 / m + 1 / M)`` (kg) in two-way coupling, ``m`` in one-way; 0 when no water
    is under the body (``M = 0``)."""
    if water_mass <= 0.0:
        return 0.0
    if not two_way:
        return m
    return 1.0 / (1.0 / m + 1.0 / water_mass)


@njit(**COMPILE)
def limit_exchange(force, torque, bodies, water, dt, one_d, two_way, removed):
    """Bound every body's fluid impulse ``J = F dt`` to ``B(mu r / 2, mu |r| / 2)`` in place.

    Parameters
    ----------
    force : ndarray, shape (n, 2)
        Fluid force on each body (N), held over the step; limited in place.
    torque : ndarray, shape (n,)
        Yaw torque (N m), scaled in place by the factor of the force magnitude.
    bodies : BodyArrays
        The bodies (mass (kg), velocities u, v (m/s) and active are read).
    water : ndarray, shape (n, 3)
        Exchange mass ``M`` (kg) and mean velocity ``U`` (m/s, x and y) of the water under
        each body (:func:`flotsim.coupling.spreading.footprint_water`).
    dt : float
        Flow step (s), > 0.
    one_d : bool
        1D run: x components only.
    two_way : bool
        Whether the water receives the counter-force (sets ``mu``).
    removed : ndarray, shape (2,)
        Out: the impulse taken off the bodies (N s, x and y), summed over bodies.

    Returns
    -------
    int
        Number of bodies whose impulse was limited.
    """
    mass = bodies.mass
    u = bodies.u
    v = bodies.v
    active = bodies.active
    n_limited = 0
    removed[0] = 0.0
    removed[1] = 0.0
    for i in range(force.shape[0]):
        if not active[i]:
            continue
        fx = force[i, 0]
        fy = 0.0 if one_d else force[i, 1]
        if fx == 0.0 and fy == 0.0:
            continue
        mu = reduced_mass(mass[i], water[i, 0], two_way)
        rx = water[i, 1] - u[i]
        ry = 0.0 if one_d else water[i, 2] - v[i]
        jx = fx * dt
        jy = fy * dt
        cx = 0.5 * mu * rx
        cy = 0.5 * mu * ry
        radius = 0.5 * mu * math.sqrt(rx * rx + ry * ry)
        dx = jx - cx
        dy = jy - cy
        dist = math.sqrt(dx * dx + dy * dy)
        if dist <= radius:
            continue
        n_limited += 1
        scale = radius / dist
        nx = cx + dx * scale
        ny = cy + dy * scale
        new_fx = nx / dt
        new_fy = 0.0 if one_d else ny / dt
        old = math.sqrt(fx * fx + fy * fy)
        torque[i] *= math.sqrt(new_fx * new_fx + new_fy * new_fy) / old
        removed[0] += (fx - new_fx) * dt
        removed[1] += (fy - new_fy) * dt
        force[i, 0] = new_fx
        force[i, 1] = new_fy
    return n_limited
