"""The debris of a run over MPI: every rank holds every body, each body's coupling is its
owner's.

Bodies are few beside the cells (10^4 against 10^7-10^8), so every rank keeps the whole
:class:`~flotsim.dem.BodyState` and advances it with the serial DEM, with the same inputs,
hence the same bits on every rank (contacts across a rank edge, bodies spanning two or four
blocks, bodies larger than the flow's halo are then nothing special).  What a body needs
of the flow is computed by its *owner*, the rank whose block holds its centre:

- the pass over the bodies (sleep test, the water under the footprint, the fluid force,
  :mod:`flotsim.coupling.body_pass`) runs on each rank for the bodies whose footprint
  reaches its own cells or the 2 cells around them (their counter-forces there feed its
  step), and the owners' results are gathered to every rank in body order;
- so are the shares of the counter-force lost to cells that dried in the step.

The halo is widened so that every such body lies inside the window, with 2 cells to spare
on each side (:func:`body_halo`): its footprint then reads only cells that hold the serial
values.  The counter-force each rank spreads into its window is that of the serial run, in
the same body order.  The run is the serial run's to round-off: a footprint's cells are
found from positions relative to the window's origin, which can differ from the serial
ones in the last bit.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from flotsim.coupling.bundles import body_arrays
from flotsim.coupling.forces import FluidForces, force_law, force_outputs
from flotsim.coupling.model import CoupledModel
from flotsim.dem.obstacles import Walls
from flotsim.dem.shapes import footprint_size
from flotsim.parallel.decomposition import HALO_COLUMNS, HALO_ROWS, Halo

__all__ = ["WindowCoupled", "body_halo"]

#: the cells around a body's circumscribed circle its footprint may touch: the bilinear
#: corners and rounding (:func:`flotsim.coupling.spreading._body_bands`)
FOOTPRINT_MARGIN = 3
#: the cells around a rank's own cells whose momentum source its step reads
SOURCE_REACH = 2


def _radii(shape: np.ndarray, dims: np.ndarray) -> np.ndarray:
    """Circumscribed radius of each body's footprint (m), shape (n,)."""
    length, width = footprint_size(shape, dims)
    return 0.5 * np.hypot(length, width)


def body_halo(shape: np.ndarray, dims: np.ndarray, dx: float, dy: float) -> Halo:
    """The halo that holds the whole footprint of every body whose counter-force reaches a
    rank's cells, with the 2-cell rim of the step to spare: twice the largest footprint
    reach plus the source reach and the rim, at least the flow's own halo."""
    if len(shape) == 0:
        return Halo()
    r = float(_radii(shape, dims).max())
    rows = 2 * (math.ceil(r / dy) + FOOTPRINT_MARGIN) + SOURCE_REACH + 2
    cols = 2 * (math.ceil(r / dx) + FOOTPRINT_MARGIN) + SOURCE_REACH + 2
    return Halo(columns=max(cols, HALO_COLUMNS), rows=max(rows, HALO_ROWS))


class WindowCoupled(CoupledModel):
    """:class:`CoupledModel` of one rank's window: every body, with the flow coupling of
    each taken from its owner (module docstring).

    Parameters
    ----------
    flow : WindowFlow
        The rank's window.
    bodies, dem_params, params
        As for :class:`CoupledModel`.
    walls : Walls
        The serial domain's sides (not the window's).
    """

    def __init__(self, flow: Any, bodies: Any, dem_params: Any, params: Any, walls: Walls):
        super().__init__(flow, bodies, dem_params, params, walls=walls)
        self.comm = flow.comm
        dec = flow.decomposition
        xs = sorted({b.cols[0] for b in dec.blocks} | {b.cols[1] for b in dec.blocks})
        ys = sorted({b.rows[0] for b in dec.blocks} | {b.rows[1] for b in dec.blocks})
        self._col_cuts = np.array(xs[1:-1], dtype=np.int64)
        self._row_cuts = np.array(ys[1:-1], dtype=np.int64)
        self._px = dec.px
        self._radius = _radii(bodies.shape, bodies.dims)

    # ------------------------------------------------------------------ who does what
    def _owners(self) -> np.ndarray:
        """The rank whose block holds each body's centre, shape (n,)."""
        g = self.flow.serial_grid
        b = self.bodies
        i = np.clip(np.floor((b.x - g.x0) / g.dx), 0, g.nx - 1).astype(np.int64)
        j = np.clip(np.floor((b.y - g.y0) / g.dy), 0, g.ny - 1).astype(np.int64)
        ix = np.searchsorted(self._col_cuts, i, side="right")
        iy = np.searchsorted(self._row_cuts, j, side="right")
        return iy * self._px + ix

    def _reaching(self) -> np.ndarray:
        """The active bodies whose footprint reaches this rank's cells or the cells within
        :data:`SOURCE_REACH` of them (or whose centre it owns)."""
        g = self.flow.serial_grid
        blk = self.flow.block
        b = self.bodies
        reach_x = self._radius / g.dx + FOOTPRINT_MARGIN + SOURCE_REACH
        reach_y = self._radius / g.dy + FOOTPRINT_MARGIN + SOURCE_REACH
        fx = (b.x - g.x0) / g.dx
        fy = (b.y - g.y0) / g.dy
        near = ((fx + reach_x >= blk.cols[0]) & (fx - reach_x <= blk.cols[1])
                & (fy + reach_y >= blk.rows[0]) & (fy - reach_y <= blk.rows[1]))
        return b.active & (near | (self._owners() == self.comm.rank))

    def _from_owners(self, arrays: list[np.ndarray]) -> None:
        """Every body's rows of ``arrays`` (first axis: bodies) from its owner, in place,
        on every rank."""
        mine = np.flatnonzero(self._owners() == self.comm.rank)
        parts = self.comm.allgather((mine, [a[mine] for a in arrays]))
        for index, values in parts:
            for a, v in zip(arrays, values, strict=True):
                a[index] = v

    # ------------------------------------------------------------------ the step
    def _exchange_pass(self, dt: float) -> FluidForces:
        """The pass over the bodies reaching this rank (the others are left out as if
        inactive), then every body's results from its owner.  The halo is refreshed first:
        a footprint reaching into it must find the neighbours' water, not the window's own
        step of it, which lacks the counter-forces of the bodies out of this rank's
        reach."""
        self.flow.exchange()
        from numba import get_num_threads

        from flotsim.coupling.forces import as_fluid_forces

        b = self.bodies
        p = self.flow.parameters
        out = force_outputs(b.n)
        law = force_law(self.params.face_samples, p.water_density, p.gravity,
                        self.params.beta, self.params.dynamic_coefficient, dt)
        reaching = self._reaching()
        local = body_arrays(b)._replace(active=reaching)
        self._n_touched = self._pass_kernel()(self._fa, local, self._counts, self._h_wet,
                                              self._entries, self._sleep_speed, law,
                                              self.params.two_way, self._inv_water,
                                              self._asleep, out, get_num_threads())
        # the pass leaves the bodies it skips alone: those out of reach now spread nothing
        # here (their entries are of an earlier step, when they were in reach)
        self._count[~reaching] = 0
        self._from_owners([out.force, out.torque, out.dynamic, out.bed_load, out.grounded,
                           out.immersion, out.depth, self._water, self._inv_water,
                           self._asleep])
        return as_fluid_forces(out)

    def _body_tops(self, forces: FluidForces) -> np.ndarray:
        """:func:`flotsim.coupling.bridges.body_tops` of every body (the obstacles with a
        level, the bridge decks, are the serial ones on every rank): each from its owner,
        whose window holds the bed of the body's cell."""
        from flotsim.coupling.forces import body_height

        flow = self.flow
        g = flow.serial_grid
        blk = flow.block
        b = self.bodies
        i = np.clip(np.floor((b.x - g.x0) / g.dx).astype(np.int64), 0, g.nx - 1)
        j = np.clip(np.floor((b.y - g.y0) / g.dy).astype(np.int64), 0, g.ny - 1)
        ii = np.clip(i - blk.window_cols[0], 0, blk.window_cols[1] - blk.window_cols[0] - 1)
        jj = np.clip(j - blk.window_rows[0], 0, blk.window_rows[1] - blk.window_rows[0] - 1)
        bed = flow._z[jj + 1, ii + 1] + flow.datum
        bottom = bed + np.where(~forces.grounded, forces.depth - b.draft, 0.0)
        tops = np.where(b.active, bottom + body_height(b), bed)
        self._from_owners([tops])
        return tops

    def _drying_shares(self) -> None:
        """:meth:`CoupledModel._drying_shares` of the bodies reaching this rank, then every
        body's share from its owner."""
        self.flow.exchange()  # the cells under a footprint after the step, as for the pass
        super()._drying_shares()
        self._from_owners([self._lost_share])

    # ------------------------------------------------------------------ outputs
    def gather_diagnostics(self) -> None:
        """:meth:`CoupledModel.diagnostics` of the current state, collectively: each rank
        computes its own bodies' (over its window), then every rank gets every body's from
        its owner, cached for the outputs."""
        b = self.bodies
        active = b.active.copy()
        b.active[:] = active & (self._owners() == self.comm.rank)
        try:
            d = self.fluid_forces(0.0)
        finally:
            b.active[:] = active
        self._from_owners([d.force, d.torque, d.bed_load, d.grounded, d.immersion, d.depth,
                           d.dynamic])
        self._diag = d
        self._diag_key = (self.flow.steps, self.flow.time)
