"""Solid structures (buildings, columns, piers) rasterised onto the grid.

A cell whose centre lies inside a structure polygon is solid: its faces with fluid cells are
reflecting walls.  The force of the flow on a structure is the wall pressure integrated over
those faces (impact included, see :func:`flotsim.swe.kernels.wall_momentum_flux`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.path import Path

from flotsim.grid import Grid


@dataclass(frozen=True)
class Structure:
    """A named solid polygon.

    Parameters
    ----------
    name : str
        Label used in outputs.
    polygon : (n, 2) array
        Vertices ``(x, y)`` in metres, in order (either orientation).
    """

    name: str
    polygon: np.ndarray


def rasterise_structures(grid: Grid, structures: list[Structure]) -> np.ndarray:
    """Label cells covered by structures.

    Returns
    -------
    labels : (ny, nx) int32
        0 for fluid cells, ``k + 1`` for cells whose centre lies inside structure ``k``
        (later structures win where they overlap).
    """
    labels = np.zeros((grid.ny, grid.nx), dtype=np.int32)
    if not structures:
        return labels
    for k, s in enumerate(structures):
        poly = np.asarray(s.polygon, dtype=float)
        # only the cells of the polygon's bounding box can be inside it
        i0, i1 = np.searchsorted(grid.x, [poly[:, 0].min(), poly[:, 0].max()])
        j0, j1 = np.searchsorted(grid.y, [poly[:, 1].min(), poly[:, 1].max()])
        i0, j0 = max(i0 - 1, 0), max(j0 - 1, 0)
        i1, j1 = min(i1 + 1, grid.nx), min(j1 + 1, grid.ny)
        if i1 <= i0 or j1 <= j0:
            continue
        xx, yy = np.meshgrid(grid.x[i0:i1], grid.y[j0:j1])
        inside = Path(poly).contains_points(np.column_stack([xx.ravel(), yy.ravel()]))
        block = labels[j0:j1, i0:i1]
        block[inside.reshape(xx.shape)] = k + 1
    return labels


@dataclass(frozen=True)
class StructureFaces:
    """Padded face indices of the wall faces of each structure.

    ``x_faces[k]`` and ``y_faces[k]`` are flat indices into the padded ``(ny+2, nx+2)`` face
    arrays of the solver (x faces west of a cell, y faces south of a cell).
    """

    x_faces: list[np.ndarray]
    y_faces: list[np.ndarray]


def structure_faces(labels: np.ndarray) -> StructureFaces:
    """Find, for each structure label, the x and y faces between it and fluid cells.

    Without structures (all labels 0) nothing grid-sized is allocated; with them, one
    structure's face masks at a time (bytes a cell), no index grids."""
    ny, nx = labels.shape
    n = int(labels.max()) if labels.size else 0
    x_faces: list[np.ndarray] = []
    y_faces: list[np.ndarray] = []
    if n < 1:
        return StructureFaces(x_faces, y_faces)
    padded = np.zeros((ny + 2, nx + 2), dtype=np.int32)
    padded[1:-1, 1:-1] = labels
    # x face west of padded cell (j, i), between (j, i-1) and (j, i), for i in 1..nx+1
    left = padded[1:-1, 0:-1]
    right = padded[1:-1, 1:]
    # y face south of padded cell (j, i), between (j-1, i) and (j, i), for j in 1..ny+1
    below = padded[0:-1, 1:-1]
    above = padded[1:, 1:-1]
    for k in range(1, n + 1):
        mx = ((left == k) & (right == 0) & _interior_x(nx)) | (
            (right == k) & (left == 0) & _interior_x(nx)
        )
        my = ((below == k) & (above == 0) & _interior_y(ny)) | (
            (above == k) & (below == 0) & _interior_y(ny)
        )
        # the faces in row-major order: mx covers rows 1..ny, columns 1..nx+1 of the padded
        # grid, my rows 1..ny+1, columns 1..nx
        jx, ix = np.nonzero(mx)
        jy, iy = np.nonzero(my)
        x_faces.append(np.ravel_multi_index((jx + 1, ix + 1), (ny + 2, nx + 2)))
        y_faces.append(np.ravel_multi_index((jy + 1, iy + 1), (ny + 2, nx + 2)))
    return StructureFaces(x_faces, y_faces)


def _interior_x(nx: int) -> np.ndarray:
    """Mask of x faces (columns 1..nx+1) that are not on the domain boundary."""
    m = np.ones(nx + 1, dtype=bool)
    m[0] = m[-1] = False
    return m


def _interior_y(ny: int) -> np.ndarray:
    """Mask of y faces (rows 1..ny+1) that are not on the domain boundary."""
    m = np.ones((ny + 1, 1), dtype=bool)
    m[0] = m[-1] = False
    return m
