"""Uniform Cartesian grid: cell centres, faces and spacing; no physics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Grid:
    """A uniform grid of square cells (``ny = 1`` and ``one_dimensional`` for a flume run).

    Parameters
    ----------
    x0, x1 : float
        West and east edges of the domain (m).
    y0, y1 : float
        South and north edges (m); for a 1D run the flume width is ``y1 - y0``.
    cell_size : float
        Cell edge length (m).
    one_dimensional : bool
        True for a 1D run: one row of cells spanning the whole width.
    """

    x0: float
    x1: float
    y0: float
    y1: float
    cell_size: float
    one_dimensional: bool = False

    @property
    def nx(self) -> int:
        """Number of cells along x."""
        return max(1, int(round((self.x1 - self.x0) / self.cell_size)))

    @property
    def ny(self) -> int:
        """Number of cells along y (1 in 1D)."""
        if self.one_dimensional:
            return 1
        return max(1, int(round((self.y1 - self.y0) / self.cell_size)))

    @property
    def dx(self) -> float:
        """Cell size along x (m), adjusted so that ``nx`` cells fill the domain exactly."""
        return (self.x1 - self.x0) / self.nx

    @property
    def dy(self) -> float:
        """Cell size along y (m): the whole width in 1D."""
        return (self.y1 - self.y0) / self.ny

    @property
    def cells(self) -> int:
        """Number of cells."""
        return self.nx * self.ny

    @property
    def x(self) -> np.ndarray:
        """Cell-centre x coordinates (m), shape (nx,)."""
        return self.x0 + (np.arange(self.nx) + 0.5) * self.dx

    @property
    def y(self) -> np.ndarray:
        """Cell-centre y coordinates (m), shape (ny,)."""
        return self.y0 + (np.arange(self.ny) + 0.5) * self.dy

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Meshgrids ``(X, Y)`` of cell centres, each shape (ny, nx)."""
        return np.meshgrid(self.x, self.y)

    def cell_index(self, x: float, y: float) -> tuple[int, int]:
        """Interior ``(j, i)`` of the cell containing point ``(x, y)`` (clipped to the grid)."""
        i = int(np.clip(np.floor((x - self.x0) / self.dx), 0, self.nx - 1))
        j = int(np.clip(np.floor((y - self.y0) / self.dy), 0, self.ny - 1))
        return j, i

    def contains(self, x: float, y: float) -> bool:
        """Whether ``(x, y)`` lies inside the domain (edges included)."""
        return self.x0 <= x <= self.x1 and self.y0 <= y <= self.y1
