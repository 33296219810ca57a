"""Boundary conditions on the four sides of the domain, and on segments of them.

``wall`` (reflecting), ``open`` (transmissive, zero gradient), ``level`` (prescribed water
level, velocity extrapolated), ``discharge`` (prescribed unit discharge into the domain,
depth from the outgoing Riemann invariant) and ``wave`` (an incoming long wave of prescribed
level; outgoing waves leave: a characteristic, Flather-type condition).  Values may be
constant or hydrographs ``[[t, value], ...]`` interpolated linearly in time, or vary along
the side too (a :class:`~flotsim.swe.forcing_files.SideProfile`, from a file: issue 30),
optionally with the velocity that enters.

Prescribed levels are **absolute** (the elevation datum of the bed and of the case file).
The model stores levels and beds relative to an internal datum (its lowest bed); the ghost
filling here takes that datum as an argument and converts, so an absolute level meets the
datum-relative bed in one place only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from flotsim.swe.forcing_files import SideProfile
from flotsim.swe.kernels.bundles import INFLOW, PRESCRIBED, SOLID, TRANSMISSIVE

SIDES = ("west", "east", "south", "north")


@dataclass(frozen=True)
class Boundary:
    """One side's (or segment's) condition.

    Parameters
    ----------
    type : {"wall", "open", "level", "discharge", "wave"}
        The condition.
    times, values : (n,) arrays
        The prescribed level (m, absolute), unit discharge into the domain (m^2/s) or
        incoming-wave level (m, absolute) against time (s); a single pair for a constant
        value.  Unused for walls and open sides.
    still_level : float or None
        ``wave`` only: the still-water level (m, absolute) about which the incoming wave is
        measured (its velocity is that of a simple wave entering still water at this level).
        None: the first prescribed value (with a ``profile``: its value at t = 0, per cell).
    profile : SideProfile or None
        Values varying along the side (:mod:`flotsim.swe.forcing_files`), used instead of
        ``times``, ``values``; it may also prescribe the entering velocity.
    """

    type: str = "wall"
    times: np.ndarray = field(default_factory=lambda: np.zeros(1))
    values: np.ndarray = field(default_factory=lambda: np.zeros(1))
    still_level: float | None = None
    profile: SideProfile | None = None

    @property
    def kind(self) -> int:
        """Ghost-cell kind code of the solver kernels."""
        return {"wall": SOLID, "open": TRANSMISSIVE, "discharge": INFLOW}.get(self.type, PRESCRIBED)

    @property
    def prescribed(self) -> bool:
        """Whether the ghost cells are filled from prescribed values before each step."""
        return self.type in ("level", "discharge", "wave")

    def value_at(self, t: float) -> float:
        """Prescribed value at time ``t`` (s), held constant beyond the table's ends."""
        return float(np.interp(t, self.times, self.values))

    @property
    def reference_level(self) -> float:
        """Still-water level (m, absolute) of a ``wave`` side."""
        return float(self.values[0]) if self.still_level is None else float(self.still_level)


@dataclass(frozen=True)
class BoundarySegment:
    """A condition on part of a side; the rest of the side keeps the side's condition.

    Parameters
    ----------
    side : {"west", "east", "south", "north"}
    start, end : float
        The coordinate along the side (m): y for west/east, x for south/north.  The ghost
        cells whose centres lie in ``[start, end]`` take the condition.
    boundary : Boundary
    """

    side: str
    start: float
    end: float
    boundary: Boundary


def ghost_slices(side: str) -> tuple[tuple, tuple, int, int]:
    """Index expressions of a side's ghost and first interior cells in padded arrays.

    Returns ``(ghost, inside, axis, direction)`` where ``axis`` is 1 for x-normal sides and
    0 for y-normal sides and ``direction`` is +1 when "into the domain" is the positive axis
    direction.
    """
    if side == "west":
        return (slice(1, -1), 0), (slice(1, -1), 1), 1, +1
    if side == "east":
        return (slice(1, -1), -1), (slice(1, -1), -2), 1, -1
    if side == "south":
        return (0, slice(1, -1)), (1, slice(1, -1)), 0, +1
    if side == "north":
        return (-1, slice(1, -1)), (-2, slice(1, -1)), 0, -1
    raise ValueError(f"unknown side {side!r}")


def inflow_depth(q_in: np.ndarray | float, h_inside: np.ndarray, w_inside: np.ndarray,
                 g: float) -> np.ndarray:
    """Depth of an inflow boundary from the outgoing Riemann invariant.

    Solves ``q_in / h - 2 sqrt(g h) = w_i - 2 sqrt(g h_i)`` for ``h`` (subcritical inflow),
    with ``w`` the velocity component into the domain; the depth is never below the critical
    depth ``(q_in^2 / g)^(1/3)`` (supercritical inflow enters at critical depth).

    Parameters
    ----------
    q_in : float or (n,) array
        Unit discharge into the domain (m^2/s), >= 0.
    h_inside, w_inside : (n,) arrays
        Depth (m) and into-domain velocity (m/s) of the first interior cells.
    """
    q = np.ascontiguousarray(np.broadcast_to(np.asarray(q_in, dtype=float), h_inside.shape))
    return _inflow_depth_kernel(q, np.ascontiguousarray(h_inside, dtype=float),
                                np.ascontiguousarray(w_inside, dtype=float), float(g))


@njit(cache=True)
def _inflow_depth_kernel(q, h_inside, w_inside, g):
    """Newton iterations of :func:`inflow_depth`, one boundary cell at a time."""
    out = np.empty_like(h_inside)
    for k in range(q.size):
        qk = q[k]
        if qk <= 0.0:
            out[k] = max(h_inside[k], 0.0)
            continue
        h_crit = (qk * qk / g) ** (1.0 / 3.0)
        invariant = w_inside[k] - 2.0 * math.sqrt(g * max(h_inside[k], 0.0))
        h = max(1e-3 * h_crit, 1e-9)
        # f(h) = q/h - 2 sqrt(g h) - R is convex and decreasing: Newton from the left
        # increases monotonically to the root
        for _ in range(100):
            f = qk / h - 2.0 * math.sqrt(g * h) - invariant
            df = -qk / (h * h) - math.sqrt(g / h)
            step = -f / df
            if step <= 0.0:
                break
            h += step
            if step < 1e-14 * h:
                break
        out[k] = max(h, h_crit)
    return out


def side_cells(side: str, cells: slice = slice(None)) -> tuple[tuple, tuple, int, int]:
    """Like :func:`ghost_slices`, restricted to the side's interior cells ``cells`` (indices
    along the side from 0, i.e. column ``i`` or row ``j`` of the unpadded grid)."""
    ghost, inside, axis, direction = ghost_slices(side)
    lo = 1 + (cells.start or 0)
    hi = None if cells.stop is None else 1 + cells.stop
    along = slice(lo, hi if hi is not None else -1)
    if axis == 1:
        return (along, ghost[1]), (along, inside[1]), axis, direction
    return (ghost[0], along), (inside[0], along), axis, direction


def _interior_state(ghost: tuple, inside: tuple, axis: int, eta: np.ndarray, qx: np.ndarray,
                    qy: np.ndarray, z: np.ndarray, h_dry: float
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The first interior cells of a side: bed (m, also copied into the ghosts), depth (m)
    and the velocity normal and tangential to the side (m/s, 0 where dry), each (n,)."""
    z_in = z[inside]
    z[ghost] = z_in
    h_in = np.maximum(eta[inside] - z_in, 0.0)
    wet = h_in > h_dry
    u_in = np.where(wet, qx[inside] / np.where(wet, h_in, 1.0), 0.0)
    v_in = np.where(wet, qy[inside] / np.where(wet, h_in, 1.0), 0.0)
    normal_in, tangent_in = (u_in, v_in) if axis == 1 else (v_in, u_in)
    return z_in, h_in, normal_in, tangent_in


def fill_prescribed_ghosts(side: str, bc: Boundary, t: float, eta: np.ndarray,
                           qx: np.ndarray, qy: np.ndarray, z: np.ndarray, g: float,
                           h_dry: float, datum: float, cells: slice = slice(None),
                           along: np.ndarray | None = None) -> None:
    """Set level and discharge of a prescribed side's ghost cells at time ``t`` (in place).

    Parameters
    ----------
    side : str
        The side.
    bc : Boundary
        Its condition (``level``, ``discharge`` or ``wave``); levels are absolute (m).
    t : float
        Time (s).
    eta, qx, qy, z : (ny+2, nx+2) arrays
        Padded level and bed **relative to** ``datum`` (m) and unit discharges (m^2/s).
    g, h_dry : float
        Gravity (m/s^2) and dry threshold (m).
    datum : float
        The model's internal datum (m, absolute): ``level_absolute = eta + datum``.
    cells : slice
        The cells along the side to fill (default: all).
    along : (n,) array, optional
        The coordinates (m) along the side of those cells' centres: needed when ``bc`` has a
        ``profile``.
    """
    if bc.profile is not None:
        _fill_from_profile(side, bc, t, eta, qx, qy, z, g, h_dry, datum, cells, along)
        return
    ghost, inside, axis, direction = side_cells(side, cells)
    z_in, h_in, normal_in, tangent_in = _interior_state(ghost, inside, axis, eta, qx, qy, z,
                                                        h_dry)
    value = bc.value_at(t)
    if bc.type == "level":
        h_g = np.maximum((value - datum) - z_in, 0.0)
        qn = h_g * normal_in
        qt = h_g * tangent_in
    elif bc.type == "wave":
        h_g, w_g = incoming_wave_state(value - datum, bc.reference_level - datum, z_in, h_in,
                                       direction * normal_in, g)
        qn = direction * h_g * w_g
        qt = np.where(w_g > 0.0, 0.0, h_g * tangent_in)  # upwind: inflow carries none
    else:  # discharge into the domain
        h_g = inflow_depth(value, h_in, direction * normal_in, g)
        qn = np.full_like(h_g, direction * value)
        qt = np.zeros_like(h_g)
    eta[ghost] = z_in + h_g
    if axis == 1:
        qx[ghost], qy[ghost] = qn, qt
    else:
        qy[ghost], qx[ghost] = qn, qt


def _fill_from_profile(side: str, bc: Boundary, t: float, eta: np.ndarray, qx: np.ndarray,
                       qy: np.ndarray, z: np.ndarray, g: float, h_dry: float, datum: float,
                       cells: slice, along: np.ndarray | None) -> None:
    """:func:`fill_prescribed_ghosts` of a side whose values vary along it (``bc.profile``).

    As with one value, but per cell, and where the profile gives the velocity it replaces the
    interior's: a ``level`` side takes it as the ghost velocity; a ``wave`` side takes the
    incoming Riemann invariant ``w + 2 c`` of the given level and velocity (the outgoing one
    still from the interior, so outgoing waves leave), and where water enters, the given
    tangential velocity.
    """
    if along is None:
        raise ValueError("a side forced from a profile needs the cells' coordinates (along)")
    profile = bc.profile
    ghost, inside, axis, direction = side_cells(side, cells)
    z_in, h_in, normal_in, tangent_in = _interior_state(ghost, inside, axis, eta, qx, qy, z,
                                                        h_dry)
    value, u_f, v_f = profile.at(t, along)
    normal_f, tangent_f = (u_f, v_f) if axis == 1 else (v_f, u_f)
    if bc.type == "discharge":
        h_g = inflow_depth(value, h_in, direction * normal_in, g)
        qn = direction * value
        qt = np.zeros_like(h_g)
    else:
        h_f = np.maximum((value - datum) - z_in, 0.0)
        if profile.discharge:  # hu, hv given: velocities where the file's level is wet
            wet_f = h_f > h_dry
            safe = np.where(wet_f, h_f, 1.0)
            normal_f = None if normal_f is None else np.where(wet_f, normal_f / safe, 0.0)
            tangent_f = None if tangent_f is None else np.where(wet_f, tangent_f / safe, 0.0)
        if bc.type == "level":
            h_g = h_f
            qn = h_g * (normal_in if normal_f is None else normal_f)
            qt = h_g * (tangent_in if tangent_f is None else tangent_f)
        else:  # wave
            if bc.still_level is None:
                still = profile.value_at(0.0, along) - datum
            else:
                still = bc.still_level - datum
            w_inc = None if normal_f is None else direction * normal_f
            h_g, w_g = incoming_wave_state(value - datum, still, z_in, h_in,
                                           direction * normal_in, g, w_inc)
            qn = direction * h_g * w_g
            enter = 0.0 if tangent_f is None else h_g * tangent_f
            qt = np.where(w_g > 0.0, enter, h_g * tangent_in)
    eta[ghost] = z_in + h_g
    if axis == 1:
        qx[ghost], qy[ghost] = qn, qt
    else:
        qy[ghost], qx[ghost] = qn, qt


def incoming_wave_state(level: float | np.ndarray, still: float | np.ndarray,
                        z_b: np.ndarray, h_in: np.ndarray, w_in: np.ndarray, g: float,
                        w_inc: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Boundary depth and into-domain velocity of a characteristic (Flather-type) side.

    The incoming Riemann invariant ``R+ = w + 2 c`` is that of the prescribed incoming wave:
    a simple wave of level ``level`` entering still water at ``still``, so
    ``w_inc = 2 (c_inc - c_0)`` and ``R+ = w_inc + 2 c_inc``.  The outgoing invariant
    ``R- = w - 2 c`` is taken from the first interior cell, so waves leaving the domain pass
    the side (exactly so for simple waves).  Then ``w_b = (R+ + R-) / 2`` and
    ``c_b = (R+ - R-) / 4``.  The depth is made as ``h_in + (c_b^2 - c_in^2) / g`` so that
    still water at the still level gives back ``h_in`` to the last bit.

    Parameters
    ----------
    level, still : float or (n,) arrays
        Incoming-wave level and still level (m), in the same datum as ``z_b``.
    z_b : (n,) array
        Bed of the boundary cells (m).
    h_in, w_in : (n,) arrays
        Depth (m) and into-domain velocity (m/s) of the first interior cells.
    g : float
        Gravity (m/s^2).
    w_inc : (n,) array, optional
        The incoming wave's into-domain velocity (m/s), when known (a nested run's outer
        velocity): then ``R+ = w_inc + 2 c_inc`` and ``still`` is not used.

    Returns
    -------
    h_b, w_b : (n,) arrays
        Depth (m) and into-domain velocity (m/s) of the boundary state.
    """
    c_inc = np.sqrt(g * np.maximum(level - z_b, 0.0))
    if w_inc is None:
        c_0 = np.sqrt(g * np.maximum(still - z_b, 0.0))
        r_plus = 2.0 * (c_inc - c_0) + 2.0 * c_inc
    else:
        r_plus = w_inc + 2.0 * c_inc
    c_in = np.sqrt(g * h_in)
    r_minus = w_in - 2.0 * c_in
    c_b = np.maximum(0.25 * (r_plus - r_minus), 0.0)
    h_b = np.maximum(h_in + (c_b - c_in) * (c_b + c_in) / g, 0.0)
    w_b = np.where(h_b > 0.0, 0.5 * (r_plus + r_minus), 0.0)
    return h_b, w_b
