r"""Argument bundles, cell kinds and row layouts of the shallow-water kernels.

Every row kernel of :mod:`flotsim.swe.kernels` takes a few flat ``typing.NamedTuple``
bundles instead of dozens of arrays and numbers:

* the state, :class:`flotsim.swe.state.PaddedState`: level, discharges, bed, cell kinds and
  the external momentum source, padded ``(ny + 2, nx + 2)``, with the grid numbers;
* :class:`Numerics`: the scalars of a step (time step, cell sizes, gravity, dry depth, the
  limiter and Riemann-solver codes, eddy viscosity, 1D or 2D);
* :class:`Friction`: the Manning n of every cell and whether it is uniform;
* :class:`StepWork`: the work and output arrays of the step;
* :class:`Maxima`: the per-cell maxima the step raises (``maxima.nc``), or none.

The kernels take them in this order, ``(state, num, friction, ..., maxima)``, which keeps the floats
in the order of the former flat signatures: with fast-math reassociation LLVM orders the
factors of a product by the rank of their values, which follows the argument order, so a
different order (n before dt and g) changes the last bit of the friction factor.

The rules (:mod:`flotsim._jit`): bundles are defined at module level and never nested; a
``parallel=True`` kernel touches no array through a bundle -- its ``prange`` body hands the
bundles intact to a serial function that unpacks them by attribute.

All arrays are padded with one ghost cell on each side, shape ``(ny + 2, nx + 2)``, indexed
``[j, i]`` (row ``j`` along y, column ``i`` along x); the interior is ``[1:-1, 1:-1]``.
Face arrays (x faces ``[j, i]`` = the face on the west side of cell ``i``; y faces ``[j, i]``
= the face on the south side of cell ``j``) have the same padded shape.
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np

__all__ = ["CTU", "FLUID", "INFLOW", "N_FACE", "N_PRED", "PRESCRIBED", "SOLID", "SWEEP_X",
           "SWEEP_Y", "TRANSMISSIVE", "UNSPLIT", "CellKind", "Friction", "Maxima", "Numerics",
           "StepWork", "no_maxima", "step_work", "whole_grid"]


class CellKind(IntEnum):
    """What a padded cell is (the ``kind`` array, int8)."""

    #: a water cell, updated by the step
    FLUID = 0
    #: a solid wall: a domain-wall ghost or a structure cell
    SOLID = 1
    #: a transmissive ghost (open boundary)
    TRANSMISSIVE = 2
    #: a prescribed ghost (level or discharge boundary; the caller sets its h, u, v)
    PRESCRIBED = 3
    #: prescribed discharge: the mass flux through the face is the prescribed one exactly
    INFLOW = 4


#: the cell kinds as plain ints, for compiled code (Numba folds module-level ints)
FLUID = int(CellKind.FLUID)
SOLID = int(CellKind.SOLID)
TRANSMISSIVE = int(CellKind.TRANSMISSIVE)
PRESCRIBED = int(CellKind.PRESCRIBED)
INFLOW = int(CellKind.INFLOW)

#: predicted-state rows (:func:`flotsim.swe.kernels.predictor.predict_row`): h, u, v at
#: t + dt/2 for the x faces, the half undivided differences of h, z, u, v in x and in y
#: (face value = centre +- slope), then h, u, v at t + dt/2 for the y faces (written only by
#: the corner-transport-upwind step, whose x- and y-face states differ)
(P_H, P_U, P_V, P_SXH, P_SXZ, P_SXU, P_SXV, P_SYH, P_SYZ, P_SYU, P_SYV,
 P_HY, P_UY, P_VY) = range(14)
N_PRED = 14

#: the ``sweep`` codes of :class:`Numerics`: the unsplit step (one predicted state from the
#: fluxes in x and y), an x or a y sweep of the dimensionally split step (1D predictor, the
#: faces of one direction), and the corner-transport-upwind step
UNSPLIT, SWEEP_X, SWEEP_Y, CTU = range(4)

#: face-row buffers (:mod:`flotsim.swe.kernels.faces`), rows 0-5: fluxes of mass and of x and
#: y momentum, the rebuilt levels left and right of the face, the face bed
N_FACE = 6

#: columns of :attr:`StepWork.block_stats`
(B_SPEED, B_VOLUME, B_OUTFLOW, B_CLIPPED, B_BAD, B_FIRST_BAD) = range(6)


class Friction(NamedTuple):
    """Manning bed friction.

    manning : (ny+2, nx+2) float64 -- n of each cell (s/m^(1/3)); only fluid cells use it,
        and only when ``n_uniform < 0``.  Full-size also for a uniform n: a smaller stand-in
        array changes how LLVM vectorises the loops (their run-time overlap checks), and with
        it the last bits of results.
    n_uniform : float -- the n of every cell when it is uniform (0: the friction passes are
        skipped), -1 when it varies from cell to cell
    """

    manning: np.ndarray
    n_uniform: float


class Numerics(NamedTuple):
    """The scalars of one step.

    dt : float -- step (s); 0 computes the fluxes and wall forces without changing the state
    dx, dy : float -- cell sizes (m); ``dy`` is the flume width in 1D
    g : float -- gravity (m/s^2)
    h_dry : float -- depth (m) below which a cell is dry
    limiter : int -- slope-limiter code (:data:`flotsim.swe.kernels.limiters.LIMITERS`)
    riemann : int -- Riemann-solver code (:data:`flotsim.swe.kernels.riemann.RIEMANN_SOLVERS`)
    viscosity : float -- eddy viscosity (m^2/s)
    two_d : bool -- False for a 1D run
    sweep : int -- the 2D step, :data:`UNSPLIT`, :data:`SWEEP_X`, :data:`SWEEP_Y` (one sweep
        of the split step) or :data:`CTU`
    sources : bool -- whether this call applies the corrector's friction and the external
        source (once per step: False in the first sweep of a split step)
    """

    dt: float
    dx: float
    dy: float
    g: float
    h_dry: float
    limiter: int
    riemann: int
    viscosity: float
    two_d: bool
    sweep: int = UNSPLIT
    sources: bool = True


class StepWork(NamedTuple):
    """Work and output arrays of :func:`flotsim.swe.kernels.step.step` (allocated once).

    n_blocks : int -- number of row blocks, processed in parallel
    edges : (2 (n_blocks + 1), N_PRED, nx+2) float64 -- the predicted rows at block
        boundaries
    row_lo, row_hi : (ny+2,) int64 -- first and last column of each row holding water at the
        start of the step.  Cells more than one cell away from any water (dry with dry
        neighbours) are skipped: nothing flows there, so the result is the same as updating
        them.
    row_special : (ny+2,) bool -- rows with non-fluid interior cells (and the ghost rows)
    wall_x, wall_y : (ny+2, nx+2) float64 -- out: signed wall pressure force per unit face
        length over the water density (m^3/s^2) at x / y faces touching solid cells (other
        entries untouched)
    block_stats : (n_blocks, 6) float64 -- out per block, columns ``B_*``: max wave-speed /
        cell-size ratio (1/s), volume (m^3), open-boundary outflow rate (m^3/s), volume added
        by depth clipping (m^3), number of non-finite cells, flat index of the first
        non-finite cell (or -1)
    trusted : (4,) int64 -- padded rows ``[0] .. [1] - 1`` and columns ``[2] .. [3] - 1``
        whose cells and faces the figures of ``block_stats`` count (the wave-speed ratio,
        the clipped volume, the non-finite cells, the outflow through the sides): the whole
        grid ``(1, ny + 1, 1, nx + 1)`` in one process; under MPI a rank's window leaves out
        the overlap it shares with its neighbours (:mod:`flotsim.parallel`), whose cells
        their owners count
    """

    n_blocks: int
    edges: np.ndarray
    row_lo: np.ndarray
    row_hi: np.ndarray
    row_special: np.ndarray
    wall_x: np.ndarray
    wall_y: np.ndarray
    block_stats: np.ndarray
    trusted: np.ndarray


def whole_grid(shape: tuple[int, int]) -> np.ndarray:
    """The :attr:`StepWork.trusted` range of a whole padded grid of ``shape``: every
    interior row and column."""
    ny2, nx2 = shape
    return np.array([1, ny2 - 1, 1, nx2 - 1], dtype=np.int64)


def step_work(shape: tuple[int, int], n_blocks: int, wall_x: np.ndarray | None = None,
              wall_y: np.ndarray | None = None,
              trusted: np.ndarray | None = None) -> StepWork:
    """A :class:`StepWork` for padded arrays of ``shape`` and ``n_blocks`` row blocks.

    ``wall_x``, ``wall_y`` (shape ``shape``) are used as given, e.g. a model's own wall-force
    arrays; new zero arrays otherwise.  ``trusted`` (:attr:`StepWork.trusted`) defaults to
    the whole grid.
    """
    ny2, nx2 = shape
    return StepWork(
        n_blocks=int(n_blocks),
        edges=np.zeros((2 * (n_blocks + 1), N_PRED, nx2)),
        row_lo=np.zeros(ny2, dtype=np.int64),
        row_hi=np.zeros(ny2, dtype=np.int64),
        row_special=np.zeros(ny2, dtype=np.bool_),
        wall_x=np.zeros(shape) if wall_x is None else wall_x,
        wall_y=np.zeros(shape) if wall_y is None else wall_y,
        block_stats=np.zeros((n_blocks, 6)),
        trusted=whole_grid(shape) if trusted is None else trusted,
    )


class Maxima(NamedTuple):
    """Per-cell maxima raised by the step with its new state (``maxima.nc``; see
    :mod:`flotsim.swe.maxima`), while the updated rows are in cache.

    max_h, max_speed2, max_flux, t_max, h_t_max, arrival : (ny, nx) float64 -- maximum
        depth (m), squared speed (m^2/s^2), momentum flux h |u|^2 (m^3/s^2), time of the
        maximum depth (s) and the depth then (m; see
        :data:`flotsim.swe.kernels.update.DEPTH_RESOLUTION`), arrival time (s, NaN until the
        depth first exceeds ``arrival_depth``); raised in place, unpadded (cell ``[j, i]`` of
        the padded state is ``[j - 1, i - 1]``)
    t : float -- time of the new state (s)
    arrival_depth : float -- depth (m) whose first exceedance is the arrival time
    on : bool -- whether to raise them (False: the arrays are unused stand-ins)
    """

    max_h: np.ndarray
    max_speed2: np.ndarray
    max_flux: np.ndarray
    t_max: np.ndarray
    h_t_max: np.ndarray
    arrival: np.ndarray
    t: float
    arrival_depth: float
    on: bool


def no_maxima() -> Maxima:
    """A :class:`Maxima` that the step ignores (``on`` False, 1 x 1 stand-in arrays)."""
    a = np.zeros((1, 1))
    return Maxima(a, a, a, a, a, a, 0.0, 0.0, False)
