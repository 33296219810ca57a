"""The public, zero-copy handle on a shallow-water model's padded state (for other kernels)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class PaddedState(NamedTuple):
    """Handles on the padded state arrays of :class:`flotsim.swe.model.ShallowWaterModel`.

    A flat bundle for compiled kernels (the coupling samples the flow and writes the momentum
    source through it).  The arrays are the model's own, updated in place by every step, so a
    handle stays valid for the model's lifetime.

    Attributes
    ----------
    eta, z : ndarray, shape (ny + 2, nx + 2)
        Level and bed (m) relative to ``datum``; interior cell ``(j, i)`` at ``[j + 1, i + 1]``.
    qx, qy : ndarray, shape (ny + 2, nx + 2)
        Unit discharges (m^2/s).
    kind : ndarray of int8, shape (ny + 2, nx + 2)
        Cell kinds (``flotsim.swe.kernels.FLUID`` for water cells).
    source_x, source_y : ndarray, shape (ny + 2, nx + 2)
        External momentum source S_p (m^2/s^2), read by the next step.
    x0, y0, dx, dy : float
        West/south domain edges and cell sizes (m); ``dy`` is the flume width in 1D.
    nx, ny : int
        Interior cells.
    one_dimensional : bool
    datum : float
        Elevation (m) that ``eta`` and ``z`` are relative to.
    dry_depth : float
        Depth (m) below which a cell is dry.
    col0, row0 : int
        Interior cells of the whole grid west and south of these arrays: 0, except in a
        window of the grid under MPI (:mod:`flotsim.parallel.window`), where ``x0, y0`` are
        then the whole grid's edges, so that a point's cell is found from the same
        coordinates, bit for bit, as in one process.
    nx_all, ny_all : int
        Interior cells of the whole grid (``nx, ny`` but in a window).
    """

    eta: np.ndarray
    z: np.ndarray
    qx: np.ndarray
    qy: np.ndarray
    kind: np.ndarray
    source_x: np.ndarray
    source_y: np.ndarray
    x0: float
    y0: float
    dx: float
    dy: float
    nx: int
    ny: int
    one_dimensional: bool
    datum: float
    dry_depth: float
    col0: int = 0
    row0: int = 0
    nx_all: int = 0
    ny_all: int = 0
