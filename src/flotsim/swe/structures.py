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

    One pass over the grid whatever the number of structures: the wall faces of all of them
    (a labelled cell beside a fluid cell, inside the domain) are found together and split by
    label, each structure's faces in row-major order.  Without structures (all labels 0)
    nothing grid-sized is allocated."""
    ny, nx = labels.shape
    n = int(labels.max()) if labels.size else 0
    if n < 1:
        return StructureFaces([], [])
    padded = np.zeros((ny + 2, nx + 2), dtype=np.int32)
    padded[1:-1, 1:-1] = labels
    shape = (ny + 2, nx + 2)
    # x face west of padded cell (j, i), between (j, i-1) and (j, i), for i in 1..nx+1;
    # the mask covers rows 1..ny, columns 1..nx+1 of the padded grid
    x_faces = _faces_by_label(padded[1:-1, 0:-1], padded[1:-1, 1:], _interior_x(nx), n,
                              shape)  # fmt: skip
    # y face south of padded cell (j, i), between (j-1, i) and (j, i), for j in 1..ny+1;
    # the mask covers rows 1..ny+1, columns 1..nx
    y_faces = _faces_by_label(padded[0:-1, 1:-1], padded[1:, 1:-1], _interior_y(ny), n,
                              shape)  # fmt: skip
    return StructureFaces(x_faces, y_faces)


def _faces_by_label(a: np.ndarray, b: np.ndarray, interior: np.ndarray, n: int,
                    shape: tuple[int, int]) -> list[np.ndarray]:
    """Flat padded indices of the faces between the cells ``a`` and ``b`` (labels, same
    shape) where exactly one side is fluid (label 0), for labels 1..n in turn, each in
    row-major order; ``interior`` masks out the faces on the domain boundary."""
    wall = (a != b) & ((a == 0) | (b == 0)) & interior
    j, i = np.nonzero(wall)  # row-major
    label = np.maximum(a[j, i], b[j, i])
    order = np.argsort(label, kind="stable")  # by label, row-major within one
    flat = np.ravel_multi_index((j[order] + 1, i[order] + 1), shape)
    bounds = np.searchsorted(label[order], np.arange(1, n + 2))
    return [flat[bounds[k]:bounds[k + 1]] for k in range(n)]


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
