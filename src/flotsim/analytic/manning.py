"""Uniform (normal) flow in a wide rectangular channel with Manning friction.

For a wide channel the hydraulic radius is the depth ``h``, and Manning's formula (SI units,
so ``n`` is in s/m^(1/3)) gives the mean velocity ``u = h^(2/3) sqrt(S) / n``.  In uniform
flow the friction slope ``S_f = n^2 u^2 / h^(4/3) = n^2 q^2 / h^(10/3)`` equals the bed slope
``S0``, i.e. the gravity and friction source terms of the momentum equation balance:
``g h S0 = g n^2 q^2 / h^(7/3)``.
"""

from __future__ import annotations

import numpy as np

from flotsim.analytic._checks import positive

__all__ = ["manning_friction_slope", "manning_normal_depth", "manning_velocity"]


def _positive_array(name: str, value: np.ndarray | float) -> np.ndarray:
    """Return ``value`` as a float array, raising ``ValueError`` unless all finite and > 0."""
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr) & (arr > 0.0)):
        raise ValueError(f"{name} must be finite and > 0 everywhere")
    return arr


def manning_normal_depth(
    q: np.ndarray | float,
    slope: np.ndarray | float,
    n: np.ndarray | float,
    *,
    g: float = 9.81,
) -> np.ndarray:
    """Normal depth of a wide channel, ``h_n = (n q / sqrt(S0))^(3/5)``.

    Parameters
    ----------
    q : array_like of float
        Unit discharge (m^2/s), > 0.
    slope : array_like of float, broadcastable with ``q``
        Bed slope ``S0 = -dz/dx`` (dimensionless), > 0.
    n : array_like of float, broadcastable
        Manning coefficient (s/m^(1/3)), > 0.
    g : float, optional
        Gravitational acceleration (m/s^2).  Manning's normal depth does not depend on
        ``g``; it is accepted (and checked) so that every flotsim exact solution takes the
        same keyword.

    Returns
    -------
    h : ndarray of float, shape ``broadcast(q, slope, n).shape``
        Normal depth (m).

    Raises
    ------
    ValueError
        If any input is not finite and > 0.
    """
    positive("g", g)
    q = _positive_array("q", q)
    slope = _positive_array("slope", slope)
    n = _positive_array("n", n)
    return (n * q / np.sqrt(slope)) ** 0.6


def manning_velocity(
    h: np.ndarray | float, slope: np.ndarray | float, n: np.ndarray | float
) -> np.ndarray:
    """Manning mean velocity of a wide channel, ``u = h^(2/3) sqrt(S) / n``.

    Parameters
    ----------
    h : array_like of float
        Depth (m), > 0 (the hydraulic radius of a wide channel).
    slope : array_like of float, broadcastable with ``h``
        Energy (friction) slope, equal to the bed slope in uniform flow; > 0.
    n : array_like of float, broadcastable
        Manning coefficient (s/m^(1/3)), > 0.

    Returns
    -------
    u : ndarray of float, shape ``broadcast(h, slope, n).shape``
        Velocity (m/s).
    """
    h = _positive_array("h", h)
    slope = _positive_array("slope", slope)
    n = _positive_array("n", n)
    return h ** (2.0 / 3.0) * np.sqrt(slope) / n


def manning_friction_slope(
    q: np.ndarray | float, h: np.ndarray | float, n: np.ndarray | float
) -> np.ndarray:
    """Manning friction slope of a wide channel, ``S_f = n^2 q |q| / h^(10/3)``.

    Parameters
    ----------
    q : array_like of float
        Unit discharge (m^2/s); the sign gives the flow direction.
    h : array_like of float, broadcastable with ``q``
        Depth (m), > 0.
    n : array_like of float, broadcastable
        Manning coefficient (s/m^(1/3)), > 0.

    Returns
    -------
    s_f : ndarray of float, shape ``broadcast(q, h, n).shape``
        Friction slope (dimensionless), with the sign of ``q``.
    """
    q = np.asarray(q, dtype=float)
    h = _positive_array("h", h)
    n = _positive_array("n", n)
    return n * n * q * np.abs(q) / h ** (10.0 / 3.0)
