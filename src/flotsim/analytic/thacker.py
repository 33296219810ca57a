"""Thacker's (1981) periodic wet/dry oscillations in a frictionless paraboloid bowl.

Two exact, moving-shoreline solutions of the two-dimensional shallow-water equations

.. math:: h_t + (hu)_x + (hv)_y = 0, \\quad
          (hu)_t + (hu^2 + g h^2/2)_x + (huv)_y = -g h z_x, \\quad
          (hv)_t + (huv)_x + (hv^2 + g h^2/2)_y = -g h z_y

over the bed of :func:`thacker_bed` (SWASHES, Delestre et al. 2013, sections 4.2.1-4.2.2):

* :func:`thacker_planar` -- planar free surface; the water body keeps the shape of the
  still-water lens and its centre circles the bowl's axis with radius ``eta``
  (period ``2 pi / omega``, ``omega = sqrt(2 g h0) / a``);
* :func:`thacker_radial` -- axisymmetric "breathing" oscillation with a curved
  (paraboloid) free surface (``omega = sqrt(8 g h0) / a``).

Conventions
-----------
* Horizontal coordinates ``x``, ``y`` (m); the bowl's axis is at ``(xc, yc)``, default the
  origin (SWASHES puts it at ``(L/2, L/2)`` with ``L = 4 m``: pass ``xc = yc = 2``).
* Vertical datum: the **lowest point of the bed is z = 0**, so the bed
  ``z = h0 r^2 / a^2`` is >= 0 everywhere; the still-water level is ``z = h0`` and the
  still-water shoreline is the circle ``r = a``.  SWASHES' bed ``h0 (r^2/a^2 - 1)`` and
  free-surface elevations are ours minus ``h0``; depths and velocities do not depend on the
  datum.  Stage (free-surface elevation) is ``z + h``.
* Outputs broadcast ``x``, ``y`` and ``t`` against each other.  Velocities are set to zero
  where the bed is dry (``h == 0``).
* Both solutions conserve the volume ``pi h0 a^2 / 2`` (that of the still-water lens).
"""

from __future__ import annotations

import math

import numpy as np

from flotsim.analytic._checks import finite, positive

__all__ = [
    "thacker_bed",
    "thacker_planar",
    "thacker_planar_omega",
    "thacker_radial",
    "thacker_radial_omega",
    "thacker_volume",
]


def thacker_bed(
    x: np.ndarray | float,
    y: np.ndarray | float,
    *,
    a: float,
    h0: float,
    xc: float = 0.0,
    yc: float = 0.0,
) -> np.ndarray:
    """Bed elevation of Thacker's paraboloid bowl, ``z = h0 ((x-xc)^2 + (y-yc)^2) / a^2``.

    Parameters
    ----------
    x, y : array_like of float, broadcastable
        Horizontal coordinates (m).
    a : float
        Radius (m) of the still-water shoreline (where the bed reaches the still-water level).
    h0 : float
        Still-water depth (m) at the centre of the bowl.
    xc, yc : float, optional
        Position (m) of the bowl's axis.

    Returns
    -------
    z : ndarray of float, shape ``broadcast(x, y).shape``
        Bed elevation (m) above the bowl's lowest point (``z >= 0``).
    """
    a = positive("a", a)
    h0 = positive("h0", h0)
    dx = np.asarray(x, dtype=float) - finite("xc", xc)
    dy = np.asarray(y, dtype=float) - finite("yc", yc)
    return h0 * (dx * dx + dy * dy) / (a * a)


def thacker_volume(*, a: float, h0: float) -> float:
    """Water volume (m^3) of both Thacker solutions, ``pi h0 a^2 / 2``, constant in time.

    Parameters
    ----------
    a : float
        Radius (m) of the still-water shoreline.
    h0 : float
        Still-water depth (m) at the centre.
    """
    return 0.5 * math.pi * positive("h0", h0) * positive("a", a) ** 2


def thacker_planar_omega(*, a: float, h0: float, g: float = 9.81) -> float:
    """Angular frequency (rad/s) of the planar-surface solution, ``sqrt(2 g h0) / a``."""
    return math.sqrt(2.0 * positive("g", g) * positive("h0", h0)) / positive("a", a)


def thacker_radial_omega(*, a: float, h0: float, g: float = 9.81) -> float:
    """Angular frequency (rad/s) of the axisymmetric solution, ``sqrt(8 g h0) / a``."""
    return math.sqrt(8.0 * positive("g", g) * positive("h0", h0)) / positive("a", a)


def thacker_planar(
    x: np.ndarray | float,
    y: np.ndarray | float,
    t: np.ndarray | float,
    *,
    a: float,
    h0: float,
    eta: float,
    g: float = 9.81,
    xc: float = 0.0,
    yc: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Thacker's planar-surface oscillation in a paraboloid bowl (SWASHES 4.2.2).

    With ``omega = sqrt(2 g h0) / a`` and the lens centre
    ``(xc + eta cos(omega t), yc + eta sin(omega t))`` at distance ``rho`` from ``(x, y)``:

    * depth ``h = max(0, h0 (1 - rho^2 / a^2))`` (the still-water lens, displaced);
    * stage ``z + h = h0 + eta h0 / a^2 (2 (x-xc) cos(omega t) + 2 (y-yc) sin(omega t) - eta)``
      where wet (a tilted plane);
    * velocity, uniform over the wet region: ``u = -eta omega sin(omega t)``,
      ``v = eta omega cos(omega t)``.

    The shoreline is the circle of radius ``a`` about the lens centre.  At ``t = 0`` the water
    is displaced by ``eta`` towards +x and moves towards +y.

    Parameters
    ----------
    x, y : array_like of float
        Horizontal coordinates (m).
    t : array_like of float
        Time (s); broadcast with ``x`` and ``y`` (any sign: the solution is periodic).
    a : float
        Radius (m) of the still-water shoreline, > 0.
    h0 : float
        Still-water depth (m) at the centre, > 0.
    eta : float
        Displacement (m) of the water body's centre from the axis (SWASHES: 0.5 m with
        ``a = 1 m``, ``h0 = 0.1 m``).
    g : float, optional
        Gravitational acceleration (m/s^2).
    xc, yc : float, optional
        Position (m) of the bowl's axis.

    Returns
    -------
    z : ndarray of float, shape ``broadcast(x, y, t).shape``
        Bed elevation (m), >= 0 (datum: bottom of the bowl).
    h : ndarray of float, same shape
        Water depth (m), >= 0.
    u, v : ndarray of float, same shape
        Velocity components (m/s) along x and y; 0 where dry.
    """
    eta = finite("eta", eta)
    omega = thacker_planar_omega(a=a, h0=h0, g=g)
    x, y, t = np.broadcast_arrays(
        np.asarray(x, dtype=float), np.asarray(y, dtype=float), np.asarray(t, dtype=float)
    )
    z = thacker_bed(x, y, a=a, h0=h0, xc=xc, yc=yc)
    phase = omega * t
    dx = x - xc - eta * np.cos(phase)
    dy = y - yc - eta * np.sin(phase)
    h = np.maximum(0.0, h0 * (1.0 - (dx * dx + dy * dy) / (a * a)))
    wet = h > 0.0
    u = np.where(wet, -eta * omega * np.sin(phase), 0.0)
    v = np.where(wet, eta * omega * np.cos(phase), 0.0)
    return z, h, u, v


def thacker_radial(
    x: np.ndarray | float,
    y: np.ndarray | float,
    t: np.ndarray | float,
    *,
    a: float,
    h0: float,
    r0: float,
    g: float = 9.81,
    xc: float = 0.0,
    yc: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Thacker's axisymmetric curved-surface oscillation in a paraboloid bowl (SWASHES 4.2.1).

    With ``omega = sqrt(8 g h0) / a``, ``A = (a^2 - r0^2) / (a^2 + r0^2)``,
    ``D(t) = 1 - A cos(omega t)``, ``s = sqrt(1 - A^2)`` and ``r`` the distance to the axis:

    * depth ``h = max(0, h0 (s / D - (r^2 / a^2) s^2 / D^2))``;
    * velocity, radial and linear in ``r``:
      ``(u, v) = omega A sin(omega t) / (2 D) (x - xc, y - yc)`` where wet.

    The shoreline is the circle ``r = a sqrt(D / s)``; the water is at rest and most
    contracted at ``t = 0`` when ``r0 < a`` (``A > 0``), with its shoreline at
    ``r = sqrt(a r0)``.  ``r0`` is SWASHES' parameter (0.8 m with ``a = 1 m``,
    ``h0 = 0.1 m``).  ANUGA and others write ``A = (a^4 - R0^4) / (a^4 + R0^4)`` with ``R0``
    the shoreline radius at ``t = 0``: use ``r0 = R0^2 / a``.  ``r0 = a`` is the lake at rest.

    Parameters
    ----------
    x, y : array_like of float
        Horizontal coordinates (m).
    t : array_like of float
        Time (s); broadcast with ``x`` and ``y`` (any sign: the solution is periodic).
    a : float
        Radius (m) of the still-water shoreline, > 0.
    h0 : float
        Still-water depth (m) at the centre, > 0.
    r0 : float
        Amplitude parameter (m), > 0 (see above).
    g : float, optional
        Gravitational acceleration (m/s^2).
    xc, yc : float, optional
        Position (m) of the bowl's axis.

    Returns
    -------
    z : ndarray of float, shape ``broadcast(x, y, t).shape``
        Bed elevation (m), >= 0 (datum: bottom of the bowl).
    h : ndarray of float, same shape
        Water depth (m), >= 0.
    u, v : ndarray of float, same shape
        Velocity components (m/s) along x and y; 0 where dry.
    """
    r0 = positive("r0", r0)
    omega = thacker_radial_omega(a=a, h0=h0, g=g)
    x, y, t = np.broadcast_arrays(
        np.asarray(x, dtype=float), np.asarray(y, dtype=float), np.asarray(t, dtype=float)
    )
    z = thacker_bed(x, y, a=a, h0=h0, xc=xc, yc=yc)
    amp = (a * a - r0 * r0) / (a * a + r0 * r0)
    s = math.sqrt(1.0 - amp * amp)
    phase = omega * t
    d = 1.0 - amp * np.cos(phase)
    dx = x - xc
    dy = y - yc
    h = np.maximum(0.0, h0 * (s / d - (dx * dx + dy * dy) / (a * a) * (s * s) / (d * d)))
    wet = h > 0.0
    rate = omega * amp * np.sin(phase) / (2.0 * d)
    u = np.where(wet, rate * dx, 0.0)
    v = np.where(wet, rate * dy, 0.0)
    return z, h, u, v
