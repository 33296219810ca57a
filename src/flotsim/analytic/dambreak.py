"""Exact solutions of the one-dimensional dam-break (Riemann) problem on a flat bed.

Both solutions are for the frictionless shallow-water equations

.. math:: h_t + (hu)_x = 0, \\qquad (hu)_t + (hu^2 + g h^2/2)_x = 0

with water at rest on both sides of a dam at ``x0`` that is removed at ``t = 0``.

* :func:`ritter` -- dry bed downstream (Ritter 1892): a single rarefaction wave whose front
  (a wet/dry shoreline) moves at ``2 sqrt(g h0)``.
* :func:`stoker` -- wet bed downstream (Stoker 1957): a rarefaction, a constant middle state
  and a shock; :func:`stoker_middle_state` gives the middle state and the shock speed.

Coordinates: ``x`` (m) along the channel, ``t`` (s) since the dam was removed; ``x`` and ``t``
broadcast against each other, so one call can give a profile, a time series or a space-time
table.  Velocities are positive in +x.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from flotsim.analytic._checks import finite, non_negative, positive, times

__all__ = ["ritter", "stoker", "stoker_middle_state"]


def _fan(
    x: np.ndarray, t: np.ndarray, x0: float, c_left: float, g: float
) -> tuple[np.ndarray, np.ndarray]:
    """Depth and velocity inside a left-facing centred rarefaction from still water.

    The fan is the self-similar solution with ``u + 2 sqrt(g h) = 2 c_left``,
    ``u - sqrt(g h) = (x - x0) / t``.  Where ``t == 0`` the similarity variable is set to
    zero; callers mask those points.
    """
    safe_t = np.where(t > 0.0, t, 1.0)
    xi = np.where(t > 0.0, (x - x0) / safe_t, 0.0)
    u = (2.0 / 3.0) * (xi + c_left)
    c = (2.0 * c_left - xi) / 3.0
    return c * c / g, u


def ritter(
    x: np.ndarray | float,
    t: np.ndarray | float,
    *,
    h0: float,
    x0: float,
    g: float = 9.81,
) -> tuple[np.ndarray, np.ndarray]:
    """Ritter's dry-bed dam-break solution on a flat, frictionless bed.

    Initial state: depth ``h0`` at rest for ``x < x0``, dry for ``x >= x0``.  For ``t > 0``,
    with ``c0 = sqrt(g h0)``:

    * ``x <= x0 - c0 t``: undisturbed, ``h = h0``, ``u = 0``;
    * ``x0 - c0 t < x < x0 + 2 c0 t``: rarefaction,
      ``u = 2/3 ((x - x0)/t + c0)``, ``h = (2 c0 - (x - x0)/t)^2 / (9 g)``;
    * ``x >= x0 + 2 c0 t``: dry, ``h = u = 0`` (the front moves at ``2 c0``).

    At ``t = 0`` the initial step is returned.

    Parameters
    ----------
    x : array_like of float, any shape
        Position (m).
    t : array_like of float, broadcastable with ``x``
        Time (s), ``t >= 0``.
    h0 : float
        Upstream depth (m), > 0.
    x0 : float
        Dam position (m).
    g : float, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    h : ndarray of float, shape ``broadcast(x, t).shape``
        Water depth (m), >= 0.
    u : ndarray of float, same shape
        Depth-averaged velocity (m/s); 0 on the dry bed.

    Raises
    ------
    ValueError
        If ``h0 <= 0``, ``g <= 0`` or any ``t < 0``.
    """
    h0 = positive("h0", h0)
    x0 = finite("x0", x0)
    g = positive("g", g)
    x, t = np.broadcast_arrays(np.asarray(x, dtype=float), times(t))
    c0 = math.sqrt(g * h0)
    h_fan, u_fan = _fan(x, t, x0, c0, g)
    left = x <= x0 - c0 * t
    dry = x >= x0 + 2.0 * c0 * t
    h = np.where(left, h0, np.where(dry, 0.0, h_fan))
    u = np.where(left | dry, 0.0, u_fan)
    # t == 0: the step itself (the fan formulas are not defined there)
    at_start = t == 0.0
    h = np.where(at_start, np.where(x < x0, h0, 0.0), h)
    u = np.where(at_start, 0.0, u)
    return h, u


def _stoker_residual(eta: float, rho: float) -> float:
    """Dimensionless velocity mismatch of the rarefaction and shock curves (Stoker relation).

    With ``eta = h_m / h_left``, ``rho = h_right / h_left`` and velocities scaled by
    ``sqrt(g h_left)``: rarefaction from still water ``u = 2 (1 - sqrt(eta))``; shock into
    still water ``u = (eta - rho) sqrt((1/eta + 1/rho) / 2)``, written so that it neither
    overflows nor underflows for any positive ``rho``.
    """
    u_rarefaction = 2.0 * (1.0 - math.sqrt(eta))
    u_shock = (eta - rho) * math.sqrt(0.5) * math.sqrt(1.0 + rho / eta) / math.sqrt(rho)
    return u_rarefaction - u_shock


def stoker_middle_state(
    h_left: float, h_right: float, g: float = 9.81
) -> tuple[float, float, float]:
    """Middle state and shock speed of the wet-bed dam break (Stoker's solution).

    Water at rest on both sides; the deeper side sends a rarefaction into itself and a
    shock into the shallower side.  The middle depth ``h_m`` solves (for ``h_left > h_right``)

    .. math:: 2\\left(\\sqrt{g h_l} - \\sqrt{g h_m}\\right)
              = (h_m - h_r)\\sqrt{\\tfrac{g}{2}\\,\\tfrac{h_m + h_r}{h_m h_r}},

    found (in the scaled form ``h_m / h_l``) with :func:`scipy.optimize.brentq` on
    ``(h_r, h_l)``, to full relative precision for any positive ``h_r / h_l`` (the form
    used neither overflows nor underflows).  The middle velocity is
    ``u_m = 2 (sqrt(g h_l) - sqrt(g h_m))`` and the shock speed, from mass conservation across
    the shock, ``S = h_m u_m / (h_m - h_r)``.  If ``h_left < h_right`` the mirror image
    is returned (``u_m < 0``, ``S < 0``); if they are equal nothing moves (``u_m = S = 0``).

    Parameters
    ----------
    h_left, h_right : float
        Still-water depths (m) left and right of the dam, both > 0.
    g : float, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    h_m : float
        Depth of the middle state (m), strictly between ``h_right`` and ``h_left``.
    u_m : float
        Velocity of the middle state (m/s).
    shock_speed : float
        Speed of the shock (m/s); same sign as ``u_m``.

    Raises
    ------
    ValueError
        If a depth is not > 0 (for a dry side use :func:`ritter`) or ``g <= 0``.
    """
    h_left = positive("h_left", h_left)
    h_right = positive("h_right", h_right)
    g = positive("g", g)
    if h_left == h_right:
        return h_left, 0.0, 0.0
    if h_left < h_right:
        h_m, u_m, s = stoker_middle_state(h_right, h_left, g)
        return h_m, -u_m, -s
    rho = h_right / h_left
    eta = brentq(
        _stoker_residual,
        rho,
        1.0,
        args=(rho,),
        xtol=np.finfo(float).tiny,
        rtol=4.0 * np.finfo(float).eps,
        maxiter=500,
    )
    h_m = eta * h_left
    u_m = 2.0 * (math.sqrt(g * h_left) - math.sqrt(g * h_m))
    shock_speed = h_m * u_m / (h_m - h_right)
    return float(h_m), float(u_m), float(shock_speed)


def stoker(
    x: np.ndarray | float,
    t: np.ndarray | float,
    *,
    h_left: float,
    h_right: float,
    x0: float,
    g: float = 9.81,
) -> tuple[np.ndarray, np.ndarray]:
    """Stoker's wet-bed dam-break solution on a flat, frictionless bed.

    Initial state: still water of depth ``h_left`` for ``x < x0`` and ``h_right`` for
    ``x >= x0``.  For ``h_left > h_right`` and ``t > 0``, with ``c_l = sqrt(g h_left)`` and the
    middle state ``(h_m, u_m)``, ``c_m = sqrt(g h_m)``, shock speed ``S`` from
    :func:`stoker_middle_state`:

    * ``x <= x0 - c_l t``: undisturbed left state;
    * ``x0 - c_l t < x <= x0 + (u_m - c_m) t``: rarefaction (same formulas as :func:`ritter`);
    * ``x0 + (u_m - c_m) t < x < x0 + S t``: middle state ``(h_m, u_m)``;
    * ``x >= x0 + S t``: undisturbed right state.

    ``h_left < h_right`` gives the mirror image about ``x0``; equal depths give still water.
    ``h_right == 0`` falls back to :func:`ritter` (which is the limit ``h_right -> 0``).
    At ``t = 0`` the initial step is returned.

    Parameters
    ----------
    x : array_like of float, any shape
        Position (m).
    t : array_like of float, broadcastable with ``x``
        Time (s), ``t >= 0``.
    h_left, h_right : float
        Still-water depths (m) left and right of the dam; > 0, except that one (not both) of
        them may be exactly 0 (dry bed, Ritter's solution).
    x0 : float
        Dam position (m).
    g : float, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    h : ndarray of float, shape ``broadcast(x, t).shape``
        Water depth (m).
    u : ndarray of float, same shape
        Velocity (m/s).

    Raises
    ------
    ValueError
        If a depth is negative or both are zero, or ``g <= 0``, or any ``t < 0``.
    """
    h_left = non_negative("h_left", h_left)
    h_right = non_negative("h_right", h_right)
    x0 = finite("x0", x0)
    g = positive("g", g)
    if h_left == 0.0 and h_right == 0.0:
        raise ValueError("stoker: h_left and h_right are both 0 (no water)")
    x, t = np.broadcast_arrays(np.asarray(x, dtype=float), times(t))
    if h_left < h_right:  # mirror image about x0
        h, u = _stoker_positive_t(2.0 * x0 - x, t, h_right, h_left, x0, g)
        u = -u
    else:
        h, u = _stoker_positive_t(x, t, h_left, h_right, x0, g)
    at_start = t == 0.0
    h = np.where(at_start, np.where(x < x0, h_left, h_right), h)
    u = np.where(at_start, 0.0, u)
    return h, u


def _stoker_positive_t(
    x: np.ndarray, t: np.ndarray, h_left: float, h_right: float, x0: float, g: float
) -> tuple[np.ndarray, np.ndarray]:
    """Stoker's solution for ``h_left >= h_right >= 0``, ``h_left > 0``, valid for ``t > 0``."""
    if h_right == 0.0:
        return ritter(x, t, h0=h_left, x0=x0, g=g)
    h_m, u_m, s = stoker_middle_state(h_left, h_right, g)
    c_l = math.sqrt(g * h_left)
    c_m = math.sqrt(g * h_m)
    h_fan, u_fan = _fan(x, t, x0, c_l, g)
    left = x <= x0 - c_l * t
    fan = ~left & (x <= x0 + (u_m - c_m) * t)
    right = x >= x0 + s * t
    h = np.where(left, h_left, np.where(fan, h_fan, np.where(right, h_right, h_m)))
    u = np.where(left | right, 0.0, np.where(fan, u_fan, u_m))
    return h, u
