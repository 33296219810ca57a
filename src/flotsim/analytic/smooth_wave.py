"""A smooth, exact, periodic simple wave of the 1D shallow-water equations (for orders of accuracy).

A right-going simple wave on a flat, frictionless bed: the Riemann invariant
``u - 2 sqrt(g h)`` has the same value ``-2 c0`` (``c0 = sqrt(g h0)``) everywhere, so the
flow is carried by the other family of characteristics alone.  With the initial depth

.. math:: h(x, 0) = h_0 + A \\sin(2 \\pi x / L), \\qquad u(x, 0) = 2 (\\sqrt{g h} - c_0),

the celerity ``c = sqrt(g h)`` is constant along the lines
``x = xi + (3 c(xi, 0) - 2 c0) t``, which gives the exact solution implicitly, up to the
time :func:`simple_wave_breaking_time` at which the wave steepens into a shock.  Before that
the solution is smooth (``C^inf``) and periodic in ``x`` with period ``L``: the right test
for the order of accuracy of a scheme on a periodic domain (run to, e.g., half the
breaking time).

Coordinates: ``x`` (m), ``t`` (s); the wave travels in +x.
"""

from __future__ import annotations

import math

import numpy as np

from flotsim.analytic._checks import finite, positive, times

__all__ = ["simple_wave", "simple_wave_breaking_time", "smooth_initial_wave"]

_MAX_ITERATIONS = 100


def _check_wave(h0: float, amp: float, length: float, g: float) -> tuple[float, ...]:
    """Validate the wave parameters; ``0 <= |amp| < h0`` keeps the bed wet."""
    h0 = positive("h0", h0)
    amp = finite("amp", amp)
    length = positive("length", length)
    g = positive("g", g)
    if abs(amp) >= h0:
        raise ValueError(f"|amp| must be < h0 so the bed stays wet, got amp={amp}, h0={h0}")
    return h0, amp, length, g


def _initial_celerity(
    xi: np.ndarray, h0: float, amp: float, length: float, g: float
) -> tuple[np.ndarray, np.ndarray]:
    """Initial celerity ``c(xi, 0)`` (m/s) and its derivative ``dc/dxi`` (1/s)."""
    k = 2.0 * math.pi / length
    h = h0 + amp * np.sin(k * xi)
    c = np.sqrt(g * h)
    return c, 0.5 * g * amp * k * np.cos(k * xi) / c


def smooth_initial_wave(
    x: np.ndarray | float,
    *,
    h0: float = 1.0,
    amp: float = 0.1,
    length: float = 1.0,
    g: float = 9.81,
) -> tuple[np.ndarray, np.ndarray]:
    """Initial state of the periodic simple wave: :func:`simple_wave` at ``t = 0``.

    Parameters
    ----------
    x : array_like of float, any shape
        Position (m).
    h0 : float, optional
        Mean still-water depth (m), > 0.
    amp : float, optional
        Depth amplitude (m), ``|amp| < h0``.
    length : float, optional
        Wavelength and period of the domain (m), > 0.
    g : float, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    h : ndarray of float, same shape as ``x``
        Depth ``h0 + amp sin(2 pi x / length)`` (m).
    u : ndarray of float, same shape
        Velocity ``2 (sqrt(g h) - sqrt(g h0))`` (m/s).
    """
    return simple_wave(x, 0.0, h0=h0, amp=amp, length=length, g=g)


def simple_wave_breaking_time(
    *, h0: float = 1.0, amp: float = 0.1, length: float = 1.0, g: float = 9.81
) -> float:
    """Time (s) at which the periodic simple wave first forms a shock.

    Characteristics ``x = xi + lambda(xi) t``, ``lambda = 3 c(xi, 0) - 2 c0``, first cross at
    ``t_b = -1 / min(lambda'(xi))``.  The minimum of
    ``cos(theta) / sqrt(h0 + amp sin(theta))`` is at ``sin(theta) = (sqrt(h0^2 - amp^2) - h0)
    / amp``, ``cos(theta) < 0``, which gives ``t_b`` in closed form.  ``amp == 0`` gives
    ``inf``.

    Parameters
    ----------
    h0, amp, length, g : float, optional
        As in :func:`simple_wave`.

    Returns
    -------
    t_b : float
        Breaking time (s), > 0.
    """
    h0, amp, length, g = _check_wave(h0, amp, length, g)
    if amp == 0.0:
        return math.inf
    a = abs(amp)  # amp < 0 is a phase shift by half a wavelength
    s = (math.sqrt(h0 * h0 - a * a) - h0) / a
    cos_theta = -math.sqrt(max(0.0, 1.0 - s * s))
    k = 2.0 * math.pi / length
    min_slope = 1.5 * math.sqrt(g) * a * k * cos_theta / math.sqrt(h0 + a * s)
    return -1.0 / min_slope


def simple_wave(
    x: np.ndarray | float,
    t: np.ndarray | float,
    *,
    h0: float = 1.0,
    amp: float = 0.1,
    length: float = 1.0,
    g: float = 9.81,
) -> tuple[np.ndarray, np.ndarray]:
    """Exact periodic right-going simple wave of the 1D shallow-water equations.

    Solves ``x = xi + (3 c(xi, 0) - 2 c0) t`` for the foot ``xi`` of the characteristic
    through each ``(x, t)`` with a vectorised, bracketed Newton iteration (the map is
    monotone for ``t`` below the breaking time), then ``c = c(xi, 0)``, ``h = c^2 / g``,
    ``u = 2 (c - c0)``.

    Parameters
    ----------
    x : array_like of float
        Position (m).
    t : array_like of float, broadcastable with ``x``
        Time (s), ``0 <= t < simple_wave_breaking_time(...)``.
    h0 : float, optional
        Mean depth (m) of the initial profile, > 0.
    amp : float, optional
        Depth amplitude (m) of the initial profile, ``|amp| < h0``.
    length : float, optional
        Wavelength (m); the solution is periodic in ``x`` with this period.
    g : float, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    h : ndarray of float, shape ``broadcast(x, t).shape``
        Depth (m).
    u : ndarray of float, same shape
        Velocity (m/s).

    Raises
    ------
    ValueError
        For invalid parameters, ``t < 0``, or ``t`` at or after the breaking time (the
        solution then contains a shock and is no longer given by this formula).
    RuntimeError
        If the iteration fails to converge (it should not, before breaking).
    """
    h0, amp, length, g = _check_wave(h0, amp, length, g)
    x, t = np.broadcast_arrays(np.asarray(x, dtype=float), times(t))
    t_b = simple_wave_breaking_time(h0=h0, amp=amp, length=length, g=g)
    if np.any(t >= t_b):
        raise ValueError(
            f"simple_wave: t must be below the breaking time {t_b:.6g} s (a shock forms then)"
        )
    c0 = math.sqrt(g * h0)
    lam_min = 3.0 * math.sqrt(g * (h0 - abs(amp))) - 2.0 * c0
    lam_max = 3.0 * math.sqrt(g * (h0 + abs(amp))) - 2.0 * c0
    lo = x - lam_max * t  # F(xi) = xi + lambda(xi) t - x is increasing in xi, F(lo) <= 0
    hi = x - lam_min * t  # and F(hi) >= 0
    xi = x - (3.0 * c0 - 2.0 * c0) * t
    # converged when the step or the residual is at round-off level (near breaking the map
    # is nearly flat, so the residual, not the step, reaches round-off first)
    scale = length + float(np.max(np.abs(x), initial=0.0)) + lam_max * float(
        np.max(t, initial=0.0)
    )
    tol = 8.0 * np.finfo(float).eps * scale
    for _ in range(_MAX_ITERATIONS):
        c, dc = _initial_celerity(xi, h0, amp, length, g)
        f = xi + (3.0 * c - 2.0 * c0) * t - x
        lo = np.where(f <= 0.0, xi, lo)
        hi = np.where(f >= 0.0, xi, hi)
        newton = xi - f / (1.0 + 3.0 * dc * t)
        inside = (newton >= lo) & (newton <= hi)
        xi_new = np.where(inside, newton, 0.5 * (lo + hi))
        done = (np.abs(xi_new - xi) <= tol) | (np.abs(f) <= tol)
        xi = xi_new
        if np.all(done):
            break
    else:
        raise RuntimeError("simple_wave: characteristic foot iteration did not converge")
    c, _ = _initial_celerity(xi, h0, amp, length, g)
    return c * c / g, 2.0 * (c - c0)
