"""Boundary values that vary along a side: :class:`SideProfile`.

A profile holds values at points along a side (stations projected on it, or the cells of a
gridded file) over time.  Before each step the prescribed-side filling
(:func:`flotsim.swe.boundaries.fill_prescribed_ghosts`) asks it for the values at the
boundary cells: linear in time between the two rows around ``t``, then linear along the side
(``np.interp``), the first and last points' values held beyond them.  Vectorised numpy,
O(points + cells) a step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class SideProfile:
    """Values over time at points along a side.

    Parameters
    ----------
    times : (nt,) array
        Run time (s), strictly increasing, nt >= 1.
    along : (n,) array
        Coordinate of each point along the side (m): y on west/east, x on south/north;
        strictly increasing.
    value : (nt, n) array
        The side's value: level (m, absolute) or unit discharge into the domain (m^2/s).
    u, v : (nt, n) arrays or None
        Prescribed velocity components (m/s), or unit discharges (m^2/s) when
        ``discharge``; None where the file gives none.
    discharge : bool
        ``u``, ``v`` are unit discharges ``hu``, ``hv``.
    """

    times: np.ndarray
    along: np.ndarray
    value: np.ndarray
    u: np.ndarray | None = None
    v: np.ndarray | None = None
    discharge: bool = False

    def _row(self, table: np.ndarray, t: float) -> np.ndarray:
        """``table`` (nt, n) at time ``t``, linear in time, held beyond the ends."""
        times = self.times
        if times.size == 1 or t <= times[0]:
            return table[0]
        if t >= times[-1]:
            return table[-1]
        k = int(np.searchsorted(times, t, side="right")) - 1
        w = (t - times[k]) / (times[k + 1] - times[k])
        return table[k] + w * (table[k + 1] - table[k])

    def _along(self, row: np.ndarray, s: np.ndarray) -> np.ndarray:
        if self.along.size == 1:
            return np.full(s.shape, row[0])
        return np.interp(s, self.along, row)

    def at(self, t: float, s: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Value, ``u`` and ``v`` (None where not given) at time ``t`` (s) at the points
        ``s`` (m) along the side, each (len(s),)."""
        out = [None if table is None else self._along(self._row(table, t), s)
               for table in (self.value, self.u, self.v)]
        return out[0], out[1], out[2]

    def value_at(self, t: float, s: np.ndarray) -> np.ndarray:
        """The value alone at time ``t`` (s) at the points ``s`` (m)."""
        return self._along(self._row(self.value, t), s)
