"""Bridges and culverts of a run over MPI: the serial pass on the serial cells, on every rank.

A bridge deck's pass (:mod:`flotsim.swe.bridges`) and a culvert's transfer
(:mod:`flotsim.swe.culverts`) act on a handful of cells each (the deck cells, the end
cells) but couple them across the grid: a deck's upstream energy head is a maximum over all
its cells, its forces sums over them in cell order; a culvert's discharge depends on the
levels at both ends, which may lie on different ranks.  So every rank does the serial
computation itself, on the serial cells, with the serial values:

- the cells (:class:`CellSet`, in the serial order: the serial deck cells; the culverts'
  end cells, each once) are cut from the serial model's arrays, never recomputed on a
  window: their flat indices in the serial padded grid and their bed above the serial datum;
- after the flow step each rank sends the level and discharges of the cells it owns, and
  every rank gets all of them, in cell order (one ``Allgatherv``): the serial state of
  these cells, since a rank's owned cells hold the serial values;
- every rank runs the serial pass (the same compiled kernels, the same NumPy operations) on
  these compact arrays, so each gets the serial discharges, heads, forces and impulses,
  bit for bit, in the same order of summation;
- each rank writes the cells of its window back (owned and halo), so its halo stays
  consistent until the next exchange overwrites it.

The culverts' wave speed for the next time step comes from the same compact cells: the
same on every rank, the serial one.
"""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace
from typing import Any

import numpy as np

from flotsim.case.load import Case
from flotsim.swe.bridges import BridgeDecks
from flotsim.swe.culverts import Culverts

__all__ = ["CellSet", "WindowDecks", "attach_structures", "compact_culverts",
           "copy_deck_state", "culvert_transfer", "warm_up_decks"]


class CellSet:
    """Cells of the serial grid that every rank needs each step, in a fixed (serial) order.

    Parameters
    ----------
    flat : (n,) int64
        Flat indices of the cells in the serial padded grid ``(ny + 2, nx + 2)``.
    flow : WindowFlow
        This rank's window (its block, the decomposition, the communicator).
    bed : (ny, nx) float64
        The serial bed (m, absolute).

    Attributes
    ----------
    z : (n,) float64
        The cells' bed above the serial datum (m): the serial model's ``_z`` there.
    """

    def __init__(self, flat: np.ndarray, flow: Any, bed: np.ndarray):
        self.comm = flow.comm
        g = flow.serial_grid
        flat = np.asarray(flat, dtype=np.int64)
        self.size = int(flat.size)
        j, i = np.divmod(flat, g.nx + 2)  # padded row and column
        rows, cols = j - 1, i - 1
        self.z = np.ascontiguousarray(bed[rows, cols] - flow.datum, dtype=np.float64)
        owner = np.full(self.size, -1, dtype=np.int64)
        for b in flow.decomposition.blocks:
            owner[_inside(rows, cols, b.rows, b.cols)] = b.rank
        #: positions of the cells in the order the ranks send them (rank by rank)
        self._order = np.concatenate([np.flatnonzero(owner == r)
                                      for r in range(self.comm.size)]).astype(np.int64)
        self._counts = np.array([np.count_nonzero(owner == r) for r in range(self.comm.size)],
                                dtype=np.int64)
        blk = flow.block
        width = blk.window_cols[1] - blk.window_cols[0] + 2  # the window's padded width

        def local(mask: np.ndarray) -> np.ndarray:
            return ((j[mask] - blk.window_rows[0]) * width
                    + (i[mask] - blk.window_cols[0])).astype(np.int64)

        mine = owner == self.comm.rank
        self._mine = local(mine)
        inside = _inside(rows, cols, blk.window_rows, blk.window_cols)
        self._here_pos = np.flatnonzero(inside)
        self._here = local(inside)
        self._recv = np.zeros((self.size, 3))

    def gather(self, eta: np.ndarray, qx: np.ndarray, qy: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The level and discharges of every cell, each from its owner (collective), as
        three C-contiguous ``(n,)`` arrays in the set's order."""
        from mpi4py import MPI

        send = np.ascontiguousarray(np.stack([a.reshape(-1)[self._mine]
                                              for a in (eta, qx, qy)], axis=1))
        recv = self._recv
        self.comm.Allgatherv([send, MPI.DOUBLE], [recv, 3 * self._counts, MPI.DOUBLE])
        out = np.empty((3, self.size))
        out[:, self._order] = recv.T
        return out[0].copy(), out[1].copy(), out[2].copy()

    def put_back(self, window: tuple[np.ndarray, ...], compact: tuple[np.ndarray, ...]
                 ) -> None:
        """Write the compact values ``compact`` into the window's padded arrays ``window``
        at the cells the window holds (its own and its halo)."""
        for a, c in zip(window, compact, strict=True):
            a.reshape(-1)[self._here] = c[self._here_pos]


def _inside(rows: np.ndarray, cols: np.ndarray, r: tuple[int, int], c: tuple[int, int]
            ) -> np.ndarray:
    return (rows >= r[0]) & (rows < r[1]) & (cols >= c[0]) & (cols < c[1])


class WindowDecks(BridgeDecks):
    """The bridge decks of a window: the serial :class:`BridgeDecks` (built on the serial
    grid, with the serial datum), whose pass runs on the serial deck cells gathered from
    their owners (module docstring).  Its forces and impulses are the serial run's, on
    every rank.  Its ``cells_of`` are the serial padded grid's flat indices (what rank 0's
    mirror reads them as), not the window's.

    Parameters
    ----------
    flow : WindowFlow
        This rank's window.
    bridges : list of Bridge
    bed : (ny, nx) float64
        The serial bed (m).
    """

    def __init__(self, flow: Any, bridges: list, bed: np.ndarray):
        g = flow.serial_grid
        p = flow.parameters
        super().__init__(g, bridges, flow.datum, (g.ny + 2, g.nx + 2), p.gravity,
                         p.water_density, p.dry_depth)
        self.cells = CellSet(self._cells, flow, bed)
        # the pass runs on the compact arrays of the cells, in the serial order
        self._cells = np.arange(self._cells.size, dtype=np.int64)

    def apply(self, eta: np.ndarray, z: np.ndarray, qx: np.ndarray, qy: np.ndarray,
              dt: float) -> None:
        """:meth:`BridgeDecks.apply` on the serial deck cells (collective); the window's
        deck cells get the new discharges (``z``, the window's bed, is not read)."""
        if dt <= 0.0 or self._cells.size == 0:
            return
        cells = self.cells
        e, cqx, cqy = cells.gather(eta, qx, qy)
        super().apply(e, cells.z, cqx, cqy, dt)
        cells.put_back((qx, qy), (cqx, cqy))


def copy_deck_state(source: BridgeDecks, target: BridgeDecks) -> None:
    """The forces of the last step and the impulses of ``source`` into ``target``."""
    target.force[...] = source.force
    target.impulse[...] = source.impulse
    target.last_impulse = np.array(source.last_impulse, dtype=float)


def compact_culverts(culverts: Culverts) -> tuple[Culverts, np.ndarray]:
    """The culverts with their end cells numbered in a compact set (each cell once, in
    the order of the culverts, inlet then outlet), and the flat indices of that set's cells
    in the serial padded grid."""
    flat: list[int] = []
    where: dict[int, int] = {}
    items = []
    for c in culverts.items:
        ends = []
        for cells in (c.inlet_cells, c.outlet_cells):
            for k in cells.tolist():
                if k not in where:
                    where[k] = len(flat)
                    flat.append(k)
            ends.append(np.array([where[k] for k in cells.tolist()], dtype=np.int64))
        items.append(replace(c, inlet_cells=ends[0], outlet_cells=ends[1]))
    out = Culverts(items, culverts.cell_area, culverts.water_density)
    out.restore_state(culverts.checkpoint_state())
    return out, np.array(flat, dtype=np.int64)


def culvert_transfer(flow: Any, dt: float) -> float:
    """The culverts' step of ``dt`` s on a window (collective): the serial transfer on the
    gathered end cells, written back into the window; returns the largest ``|u| + 2
    sqrt(g h)`` (m/s) of the cells it changed (the serial value, on every rank)."""
    cells = flow.culvert_cells
    e, qx, qy = cells.gather(flow._eta, flow._qx, flow._qy)
    fastest = flow.culverts.transfer(e, cells.z, qx, qy, dt, flow.parameters.gravity,
                                     flow.datum)
    cells.put_back((flow._eta, flow._qx, flow._qy), (e, qx, qy))
    return fastest


def attach_structures(case: Case, flow: Any, parts: Any, labels: np.ndarray) -> None:
    """Give the window ``flow`` the case's bridge decks and culverts (checked as in one
    process, on every rank).

    Raises
    ------
    flotsim.errors.CaseError
        A deck covering no cell centre, a bad culvert end (as in one process).
    """
    spec = case.spec
    # what the serial checks and builders read of a flow model, from the serial arrays
    bed = (parts.bed - flow.datum) + flow.datum  # the serial model's bed view
    serial = SimpleNamespace(grid=parts.grid, bed=bed, labels=labels,
                             structures=list(parts.structures), datum=flow.datum,
                             parameters=flow.parameters, decks=None)
    if spec.bridges:
        from flotsim.case.bridges import build_bridges, check_bridges

        flow.decks = WindowDecks(flow, build_bridges(case), parts.bed)
        serial.decks = flow.decks
        check_bridges(case, serial)
    if spec.culverts:
        from flotsim.case.culverts import build_culverts

        flow.culverts, flat = compact_culverts(build_culverts(case, serial))
        flow.culvert_cells = CellSet(flat, flow, parts.bed)


def warm_up_decks() -> None:
    """Compile (or load) the deck kernels on a throwaway deck cell (rank 0, while the
    others wait: a cold cache is filled once)."""
    from flotsim.swe.bridges import deck_losses, upstream_energy

    one = np.ones(1)
    cells = np.zeros(1, dtype=np.int64)
    head = np.zeros(1)
    upstream_energy(2.0 * one, 0.0 * one, one, one, cells, one, cells, 9.81, 1e-6, head)
    deck_losses(2.0 * one, 0.0 * one, one.copy(), one.copy(), cells, one, 1.5 * one, one,
                one, cells, head, 0.1, 1e-6, 1.0, np.zeros((1, 3)))
