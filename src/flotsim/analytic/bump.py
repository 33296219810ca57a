"""Steady one-dimensional flows over a parabolic bump (Goutal & Maurel 1997; SWASHES 3.1).

A frictionless channel of length :data:`BUMP_CHANNEL_LENGTH` (25 m) with the bed
``z(x) = 0.2 - 0.05 (x - 10)^2`` for ``8 < x < 12`` and 0 elsewhere (:func:`bump_bed`; crest
0.2 m high at ``x = 10 m``).  A steady flow of unit discharge ``q`` keeps the Bernoulli head

.. math:: H = \\frac{q^2}{2 g h^2} + h + z(x)

constant along each smooth branch, so at each ``x`` the depth is a positive root of the
cubic ``h^3 - (H - z) h^2 + q^2 / (2 g) = 0``: the larger (subcritical, Froude < 1) or the
smaller (supercritical) one.  The three SWASHES cases (:func:`bump_steady`):

``"subcritical"`` (``q = 4.42 m^2/s``, ``h_out = 2 m``)
    Subcritical everywhere, ``H`` from the outlet depth.
``"transcritical"`` (``q = 1.53 m^2/s``)
    Critical at the crest (``H = z_crest + 3/2 h_c``, ``h_c = (q^2/g)^(1/3)``), subcritical
    upstream, supercritical downstream; the outlet depth plays no part.
``"transcritical_shock"`` (``q = 0.18 m^2/s``, ``h_out = 0.33 m``)
    As ``"transcritical"`` up to a stationary hydraulic jump at ``x_s``
    (:func:`bump_jump_position`), then subcritical with ``H`` from the outlet depth.
    The jump sits where the supercritical depth ``h1`` and the downstream subcritical depth
    ``h2`` are conjugate: equal momentum flux ``q^2/h + g h^2/2`` (Rankine-Hugoniot with zero
    shock speed), i.e. ``h2 = h1 (sqrt(1 + 8 Fr1^2) - 1) / 2``.

Coordinates: ``x`` (m) from the channel inlet; the flow is in +x; the bed datum is the flat
channel floor (``z = 0`` away from the bump).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from scipy.optimize import brentq

from flotsim.analytic._checks import positive

__all__ = [
    "BUMP_CASES",
    "BUMP_CHANNEL_LENGTH",
    "BUMP_CREST_X",
    "BUMP_CREST_Z",
    "bump_bed",
    "bump_bernoulli_head",
    "bump_jump_position",
    "bump_steady",
]

#: Channel length (m) of the SWASHES bump cases.
BUMP_CHANNEL_LENGTH: float = 25.0
#: Position (m) and height (m) of the bump's crest.
BUMP_CREST_X: float = 10.0
BUMP_CREST_Z: float = 0.2
#: SWASHES data ``(q [m^2/s], h_out [m])`` of each case, used when ``q``/``h_out`` are omitted.
BUMP_CASES: dict[str, tuple[float, float]] = {
    "subcritical": (4.42, 2.0),
    "transcritical": (1.53, 0.66),
    "transcritical_shock": (0.18, 0.33),
}

BumpKind = Literal["subcritical", "transcritical", "transcritical_shock"]

_BUMP_HALF_WIDTH = 2.0  # the bump spans BUMP_CREST_X +- 2 m


def bump_bed(x: np.ndarray | float) -> np.ndarray:
    """Bed elevation of the SWASHES bump, ``0.2 - 0.05 (x - 10)^2`` on ``8 < x < 12``, else 0.

    Parameters
    ----------
    x : array_like of float, any shape
        Position (m) along the channel.

    Returns
    -------
    z : ndarray of float, same shape as ``x``
        Bed elevation (m) above the channel floor.
    """
    x = np.asarray(x, dtype=float)
    dx = x - BUMP_CREST_X
    return np.where(np.abs(dx) < _BUMP_HALF_WIDTH, BUMP_CREST_Z - 0.05 * dx * dx, 0.0)


def bump_bernoulli_head(
    h: np.ndarray | float, x: np.ndarray | float, *, q: float, g: float = 9.81
) -> np.ndarray:
    """Bernoulli head ``H = q^2 / (2 g h^2) + h + z(x)`` (m) of a flow over the bump.

    Parameters
    ----------
    h : array_like of float
        Depth (m), > 0.
    x : array_like of float, broadcastable with ``h``
        Position (m).
    q : float
        Unit discharge (m^2/s).
    g : float, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    H : ndarray of float, shape ``broadcast(h, x).shape``
        Head (m) above the channel floor.
    """
    h = np.asarray(h, dtype=float)
    return q * q / (2.0 * g * h * h) + h + bump_bed(x)


def _critical_depth(q: float, g: float) -> float:
    """Critical depth ``(q^2 / g)^(1/3)`` (m) of unit discharge ``q``."""
    return (q * q / g) ** (1.0 / 3.0)


def _momentum_flux(h: np.ndarray, q: float, g: float) -> np.ndarray:
    """Momentum flux per unit width ``q^2 / h + g h^2 / 2`` (m^3/s^2)."""
    return q * q / h + 0.5 * g * h * h


def _depth_from_head(
    energy: np.ndarray, q: float, g: float, branch: Literal["sub", "super"]
) -> np.ndarray:
    """Positive root of ``h^3 - E h^2 + q^2/(2g) = 0`` on the requested branch.

    ``energy`` is the specific energy ``E = H - z`` (m).  The cubic has two positive roots
    iff ``E >= 3/2 h_c``; they meet at ``h_c`` when ``E = 3/2 h_c`` (critical flow).  The
    trigonometric (Viete) form gives all roots; ``"sub"`` is the largest (in
    ``[2E/3, E]``), ``"super"`` the middle one (in ``(0, 2E/3]``).  One Newton step, kept
    only where it reduces the residual, polishes the result.  Energies a few ulps below
    ``3/2 h_c`` (rounding at a critical crest) are treated as critical.
    """
    k = q * q / (2.0 * g)
    e = np.asarray(energy, dtype=float)
    e_min = 1.5 * _critical_depth(q, g)
    if np.any(e < e_min * (1.0 - 1e-12)):
        raise ValueError(
            "no steady continuous solution: the specific energy falls below the critical "
            f"energy 1.5 h_c = {e_min:.6g} m (the bump chokes the flow)"
        )
    # depressed cubic in y = h - E/3:  y^3 + p y + r = 0
    p = -e * e / 3.0
    r = k - 2.0 * e**3 / 27.0
    arg = np.clip(1.5 * r / p * np.sqrt(-3.0 / p), -1.0, 1.0)
    theta = np.arccos(arg) / 3.0
    shift = 2.0 * math.pi / 3.0 if branch == "super" else 0.0
    h = e / 3.0 + 2.0 * np.sqrt(-p / 3.0) * np.cos(theta - shift)

    def residual(hh: np.ndarray) -> np.ndarray:
        return hh * hh * (hh - e) + k

    slope = h * (3.0 * h - 2.0 * e)
    safe = np.abs(slope) > 1e-8 * e * e
    polished = np.where(safe, h - residual(h) / np.where(safe, slope, 1.0), h)
    return np.where(np.abs(residual(polished)) < np.abs(residual(h)), polished, h)


def _resolve_case(kind: str, q: float | None, h_out: float | None) -> tuple[float, float]:
    """Return ``(q, h_out)`` for ``kind``, filling omitted values from :data:`BUMP_CASES`."""
    if kind not in BUMP_CASES:
        raise ValueError(f"kind must be one of {sorted(BUMP_CASES)}, got {kind!r}")
    q_default, h_default = BUMP_CASES[kind]
    q = positive("q", q_default if q is None else q)
    h_out = positive("h_out", h_default if h_out is None else h_out)
    return q, h_out


def _critical_crest_head(q: float, g: float) -> float:
    """Head (m) of a flow that is critical at the crest, ``z_crest + 3/2 h_c``."""
    return BUMP_CREST_Z + 1.5 * _critical_depth(q, g)


def _outlet_head(q: float, h_out: float, g: float) -> float:
    """Head (m) of the subcritical branch fixed by the outlet depth (flat floor there)."""
    return q * q / (2.0 * g * h_out * h_out) + h_out


def bump_jump_position(
    *, q: float = 0.18, h_out: float = 0.33, g: float = 9.81
) -> float:
    """Position (m) of the stationary hydraulic jump of the transcritical flow over the bump.

    Upstream of the jump the flow is critical at the crest and supercritical just downstream
    of it (head ``H1 = z_crest + 3/2 h_c``); downstream it is subcritical with the head
    ``H2`` of the outlet depth.  The jump is the root, on the lee side of the bump
    ``(10, 12)``, of ``M(h2(x)) - M(h1(x))`` with ``M(h) = q^2/h + g h^2/2`` (where the
    difference turns from negative to positive, the stable position), found with
    :func:`scipy.optimize.brentq` (SWASHES data: ``x_s ~ 11.66 m``).

    Parameters
    ----------
    q : float, optional
        Unit discharge (m^2/s).
    h_out : float, optional
        Outlet depth (m), which fixes the downstream subcritical branch.
    g : float, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    x_s : float
        Jump position (m), in ``(10, 12)``.

    Raises
    ------
    ValueError
        If no stationary jump exists on the lee side of the bump: the outlet depth is too
        high (the jump is pushed onto the crest and the flow stays subcritical; try
        ``kind="subcritical"``) or too low (the jump is swept off the bump; try
        ``kind="transcritical"``).
    """
    q = positive("q", q)
    h_out = positive("h_out", h_out)
    g = positive("g", g)
    h_head_up = _critical_crest_head(q, g)
    h_head_down = _outlet_head(q, h_out, g)
    e_crit = 1.5 * _critical_depth(q, g)
    if h_head_down >= h_head_up:
        raise ValueError(
            f"no hydraulic jump: the outlet head {h_head_down:.6g} m is not below the head "
            f"{h_head_up:.6g} m of critical flow at the crest, so the outlet depth drowns the "
            "jump (the flow is subcritical; try kind='subcritical')"
        )
    # the downstream subcritical branch exists where H2 - z(x) >= 3/2 h_c
    lee_start = BUMP_CREST_X
    if h_head_down - BUMP_CREST_Z < e_crit:
        lee_start = BUMP_CREST_X + math.sqrt((BUMP_CREST_Z - (h_head_down - e_crit)) / 0.05)
    lee_end = BUMP_CREST_X + _BUMP_HALF_WIDTH
    if lee_start >= lee_end:
        raise ValueError("no hydraulic jump on the bump: the outlet head is too low")

    def mismatch(xs: float) -> float:
        e1 = h_head_up - bump_bed(xs)
        e2 = np.maximum(h_head_down - bump_bed(xs), e_crit)
        h1 = _depth_from_head(e1, q, g, "super")
        h2 = _depth_from_head(e2, q, g, "sub")
        return float(_momentum_flux(h2, q, g) - _momentum_flux(h1, q, g))

    # A jump moves upstream where the downstream momentum flux wins (mismatch > 0) and
    # downstream where it loses, so the stable stationary jump is where the mismatch
    # crosses zero from below.  Bracket that crossing on a modest grid, then refine.
    grid = np.linspace(lee_start, lee_end, 65)
    values = np.array([mismatch(xs) for xs in grid])
    change = np.nonzero((values[:-1] < 0.0) & (values[1:] >= 0.0))[0]
    if change.size == 0:
        if np.all(values >= 0.0):
            raise ValueError(
                "no stationary hydraulic jump on the bump: the outlet depth is too high and "
                "drowns the jump (the flow is subcritical; try kind='subcritical')"
            )
        raise ValueError(
            "no stationary hydraulic jump on the bump: the outlet depth is too low and the "
            "jump is swept downstream (try kind='transcritical')"
        )
    i = int(change[0])
    if values[i + 1] == 0.0:
        return float(grid[i + 1])
    return float(brentq(mismatch, grid[i], grid[i + 1], xtol=1e-13, rtol=1e-15))


def bump_steady(
    x: np.ndarray | float,
    *,
    q: float | None = None,
    h_out: float | None = None,
    kind: BumpKind = "transcritical_shock",
    g: float = 9.81,
) -> np.ndarray:
    """Exact steady depth of the SWASHES flows over the bump (see the module docstring).

    Parameters
    ----------
    x : array_like of float, any shape
        Position (m) along the channel (the solution is defined for any ``x``; the SWASHES
        channel is ``0 <= x <= 25``).
    q : float, optional
        Unit discharge (m^2/s); default that of ``kind`` in :data:`BUMP_CASES`
        (0.18 for the default ``"transcritical_shock"``).
    h_out : float, optional
        Outlet depth (m) fixing the subcritical head; default that of ``kind`` (0.33 for
        ``"transcritical_shock"``).  Ignored for ``"transcritical"``, whose outflow is
        supercritical.
    kind : {"transcritical_shock", "subcritical", "transcritical"}, optional
        Which flow.
    g : float, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    h : ndarray of float, same shape as ``x``
        Water depth (m).  The velocity is ``q / h``.  At the crest of a transcritical flow
        ``h = h_c`` (to about 1e-8 relative: the two roots merge there); at the jump
        ``x == x_s`` the downstream (subcritical) depth is returned.

    Raises
    ------
    ValueError
        For an unknown ``kind``, a non-positive ``q``/``h_out``/``g``, or data for which the
        requested flow does not exist (e.g. ``"subcritical"`` with an outlet head too low to
        pass the crest, or no stationary jump on the bump).
    """
    q, h_out = _resolve_case(kind, q, h_out)
    g = positive("g", g)
    x = np.asarray(x, dtype=float)
    z = bump_bed(x)
    if kind == "subcritical":
        return _depth_from_head(_outlet_head(q, h_out, g) - z, q, g, "sub")

    head_up = _critical_crest_head(q, g)
    h_sub = _depth_from_head(head_up - z, q, g, "sub")
    h_super = _depth_from_head(head_up - z, q, g, "super")
    h = np.where(x < BUMP_CREST_X, h_sub, h_super)
    if kind == "transcritical":
        return h
    x_s = bump_jump_position(q=q, h_out=h_out, g=g)
    downstream = x >= x_s
    head_down = _outlet_head(q, h_out, g)
    e_down = np.where(downstream, head_down - z, head_down)  # upstream values unused
    h_down = _depth_from_head(e_down, q, g, "sub")
    return np.where(downstream, h_down, h)
