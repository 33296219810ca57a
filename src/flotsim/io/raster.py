"""ESRI ASCII grids (``.asc``): bed elevations, roughness maps and other gridded inputs.

The format is a short header followed by ``nrows`` rows of ``ncols`` values, the first row
being the *northmost* one::

    ncols         4
    nrows         3
    xllcorner     0.0
    yllcorner     0.0
    cellsize      0.5
    NODATA_value  -9999
    1 2 3 4
    ...

Header keys are case-insensitive; ``xllcenter``/``yllcenter`` may replace the corner keys and
``NODATA_value`` is optional.  Values may be wrapped over lines freely: only their total
count matters.  In memory a :class:`Raster` stores its rows *south to north* (row 0 is the
southmost), matching the ``(ny, nx)`` layout of the flotsim grids, and no-data cells as NaN.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flotsim.errors import UserError

__all__ = ["Raster", "read_esri_ascii", "write_esri_ascii"]

#: header keys, lower case, that a file must give (corner or centre for each axis).
_INT_KEYS = ("ncols", "nrows")
_ORIGIN_KEYS = {"x": ("xllcorner", "xllcenter"), "y": ("yllcorner", "yllcenter")}
_KNOWN_KEYS = {
    "ncols",
    "nrows",
    "xllcorner",
    "xllcenter",
    "yllcorner",
    "yllcenter",
    "cellsize",
    "nodata_value",
}
#: relative slack (in cells) on top of the half-cell tolerance of :meth:`Raster.sample`.
_EDGE_EPS = 1e-9


@dataclass(frozen=True)
class Raster:
    """A regular grid of values read from (or destined for) an ESRI ASCII file.

    Attributes
    ----------
    x : numpy.ndarray, shape (nx,)
        Cell-centre x coordinates (m), ascending, spacing ``cellsize``.
    y : numpy.ndarray, shape (ny,)
        Cell-centre y coordinates (m), ascending (south to north).
    values : numpy.ndarray, shape (ny, nx), float64
        Cell values; row 0 is the southmost row; no-data cells are NaN.
    cellsize : float
        Cell size (m), the same along x and y.
    source : str, optional
        File the raster was read from, used in error messages.
    """

    x: np.ndarray
    y: np.ndarray
    values: np.ndarray
    cellsize: float
    source: str | None = None

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``, the shape of :attr:`values`."""
        return self.values.shape

    def _label(self) -> str:
        return f"raster file {self.source}" if self.source else "raster"

    def sample(self, xc: np.ndarray, yc: np.ndarray) -> np.ndarray:
        """Interpolate bilinearly at the cell centres of another regular grid.

        Parameters
        ----------
        xc : array_like, shape (nx_out,)
            Target cell-centre x coordinates (m).
        yc : array_like, shape (ny_out,)
            Target cell-centre y coordinates (m).

        Returns
        -------
        numpy.ndarray, shape (ny_out, nx_out), float64
            Interpolated values; ``out[j, i]`` is the value at ``(xc[i], yc[j])``.

        Raises
        ------
        UserError
            If a target point lies more than half a raster cell outside the outermost raster
            cell centres (i.e. outside the raster's extent), or if it needs a no-data cell.

        Notes
        -----
        Between the outermost cell centre and the raster edge (the half-cell margin) the
        bilinear formula of the edge cells is extended linearly, so a linear field is
        reproduced exactly everywhere inside the raster's extent.  A neighbour whose weight
        is exactly zero is ignored, so a target on a cell centre next to no-data is valid.
        """
        xc = np.atleast_1d(np.asarray(xc, dtype=np.float64))
        yc = np.atleast_1d(np.asarray(yc, dtype=np.float64))
        if xc.ndim != 1 or yc.ndim != 1:
            raise ValueError("xc and yc must be one-dimensional arrays of cell centres")
        ix, wx = self._axis_weights(self.x, xc, "x")
        iy, wy = self._axis_weights(self.y, yc, "y")
        nx, ny = self.x.size, self.y.size
        ix1 = np.minimum(ix + 1, nx - 1)
        iy1 = np.minimum(iy + 1, ny - 1)
        out = np.zeros((yc.size, xc.size))
        corners = (
            (iy, ix, (1.0 - wy)[:, None] * (1.0 - wx)[None, :]),
            (iy, ix1, (1.0 - wy)[:, None] * wx[None, :]),
            (iy1, ix, wy[:, None] * (1.0 - wx)[None, :]),
            (iy1, ix1, wy[:, None] * wx[None, :]),
        )
        for rows, cols, weight in corners:
            corner = self.values[rows[:, None], cols[None, :]]
            out += np.where(weight == 0.0, 0.0, weight * corner)
        self._check_no_nan(out, xc, yc)
        return out

    def _axis_weights(
        self, centres: np.ndarray, targets: np.ndarray, axis: str
    ) -> tuple[np.ndarray, np.ndarray]:
        """Left-neighbour indices and linear weights of ``targets`` along one axis."""
        n = centres.size
        pos = (targets - centres[0]) / self.cellsize  # in cells, 0 at the first centre
        tol = 0.5 + _EDGE_EPS
        outside = (pos < -tol) | (pos > (n - 1) + tol) | ~np.isfinite(pos)
        if outside.any():
            lo = centres[0] - 0.5 * self.cellsize
            hi = centres[-1] + 0.5 * self.cellsize
            bad = targets[outside]
            raise UserError(
                f"{self._label()} does not cover the model grid: {axis} from "
                f"{np.nanmin(bad):g} to {np.nanmax(bad):g} m is outside its extent "
                f"[{lo:g}, {hi:g}] m"
            )
        if n == 1:
            return np.zeros(targets.size, dtype=np.intp), np.zeros(targets.size)
        index = np.clip(np.floor(pos).astype(np.intp), 0, n - 2)
        return index, pos - index

    def _check_no_nan(self, out: np.ndarray, xc: np.ndarray, yc: np.ndarray) -> None:
        """Raise a :class:`UserError` naming the first target cell that hit no-data."""
        missing = np.isnan(out)
        if not missing.any():
            return
        j, i = np.argwhere(missing)[0]
        raise UserError(
            f"{self._label()} has no data (NODATA) where the model grid needs it: "
            f"{int(missing.sum())} target cell(s), first at x={xc[i]:g} m, y={yc[j]:g} m"
        )


def read_esri_ascii(path: str | Path) -> Raster:
    """Read an ESRI ASCII grid.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.asc`` file.

    Returns
    -------
    Raster
        Cell centres (m), values ``(nrows, ncols)`` float64 with row 0 the southmost, NaN
        where the file holds ``NODATA_value``.

    Raises
    ------
    UserError
        If the file is missing or unreadable, a header key is missing, duplicated, unknown
        or has a bad value, a value is not a number, or the number of values is not
        ``nrows * ncols``.  The message names the file and, where it can, the line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except FileNotFoundError:
        raise UserError(f"raster file {path} not found") from None
    except OSError as exc:
        raise UserError(f"cannot read raster file {path}: {exc.strerror or exc}") from None
    lines = text.splitlines()
    header, first_data = _parse_header(lines, path)
    ncols, nrows = int(header["ncols"]), int(header["nrows"])
    data = _parse_values(lines, first_data, path)
    if data.size != ncols * nrows:
        raise UserError(
            f"raster file {path}: expected nrows*ncols = {nrows}*{ncols} = {nrows * ncols} "
            f"values after the header (line {first_data + 1} onwards), found {data.size}"
        )
    values = data.reshape(nrows, ncols)[::-1].copy()
    if "nodata_value" in header:
        values[values == header["nodata_value"]] = np.nan
    cellsize = header["cellsize"]
    x = _centres(header, "x", ncols, cellsize)
    y = _centres(header, "y", nrows, cellsize)
    return Raster(x=x, y=y, values=values, cellsize=cellsize, source=str(path))


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _parse_header(lines: list[str], path: Path) -> tuple[dict[str, float], int]:
    """Parse the ``key value`` header; return it and the index of the first data line."""
    header: dict[str, float] = {}
    index = 0
    for index, line in enumerate(lines):  # noqa: B007 - index is used after the loop
        tokens = line.split()
        if not tokens:
            continue
        if _is_number(tokens[0]):
            break
        key = tokens[0].lower()
        where = f"raster file {path}, line {index + 1}"
        if key not in _KNOWN_KEYS:
            raise UserError(f"{where}: unknown header key {tokens[0]!r}")
        if key in header:
            raise UserError(f"{where}: header key {tokens[0]!r} given twice")
        if len(tokens) != 2 or not _is_number(tokens[1]):
            raise UserError(f"{where}: header key {tokens[0]!r} needs one numeric value")
        header[key] = float(tokens[1])
    else:
        index = len(lines)
    _check_header(header, path)
    return header, index


def _check_header(header: dict[str, float], path: Path) -> None:
    """Check that the header has every required key with a sensible value."""
    where = f"raster file {path}"
    for key in (*_INT_KEYS, "cellsize"):
        if key not in header:
            raise UserError(f"{where}: header key {key!r} is missing")
    for axis, (corner, centre) in _ORIGIN_KEYS.items():
        given = [k for k in (corner, centre) if k in header]
        if not given:
            raise UserError(f"{where}: header key {corner!r} (or {centre!r}) is missing")
        if len(given) == 2:
            raise UserError(f"{where}: give either {corner!r} or {centre!r}, not both")
        if not np.isfinite(header[given[0]]):
            raise UserError(f"{where}: {given[0]!r} must be finite ({axis} origin)")
    for key in _INT_KEYS:
        value = header[key]
        if value != int(value) or value < 1:
            raise UserError(f"{where}: {key!r} must be a positive integer, got {value:g}")
    if not (np.isfinite(header["cellsize"]) and header["cellsize"] > 0):
        raise UserError(f"{where}: 'cellsize' must be positive, got {header['cellsize']:g}")


def _parse_values(lines: list[str], first: int, path: Path) -> np.ndarray:
    """All values after the header as one float64 array, naming the line of a bad token."""
    body = lines[first:]
    try:
        return np.array(" ".join(body).split(), dtype=np.float64)
    except ValueError:
        pass
    for offset, line in enumerate(body):  # error path only: find the offending line
        for token in line.split():
            if not _is_number(token):
                raise UserError(
                    f"raster file {path}, line {first + offset + 1}: "
                    f"value {token!r} is not a number"
                ) from None
    raise UserError(f"raster file {path}: cannot parse the values")  # pragma: no cover


def _centres(header: dict[str, float], axis: str, n: int, cellsize: float) -> np.ndarray:
    """Cell-centre coordinates (m), shape (n,), from the corner or centre origin."""
    corner, centre = _ORIGIN_KEYS[axis]
    first = header[centre] if centre in header else header[corner] + 0.5 * cellsize
    return first + cellsize * np.arange(n, dtype=np.float64)


def write_esri_ascii(
    path: str | Path,
    x: np.ndarray,
    y: np.ndarray,
    values: np.ndarray,
    *,
    nodata: float = -9999.0,
    cellsize: float | None = None,
) -> Path:
    """Write a grid as an ESRI ASCII file that :func:`read_esri_ascii` reads back exactly.

    Parameters
    ----------
    path : str or pathlib.Path
        File to write (overwritten).
    x : array_like, shape (nx,)
        Cell-centre x coordinates (m), ascending and uniformly spaced.
    y : array_like, shape (ny,)
        Cell-centre y coordinates (m), ascending (south to north), same spacing as ``x``.
    values : array_like, shape (ny, nx)
        Cell values, row 0 the southmost; NaN is written as ``nodata``.
    nodata : float, default -9999.0
        The ``NODATA_value`` written to the header.
    cellsize : float, optional
        Cell size (m); needed only when both ``x`` and ``y`` have a single entry.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    UserError
        If the coordinates are not uniform, the x and y spacings differ, or ``values`` has
        the wrong shape.
    """
    path = Path(path)
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    if values.shape != (y.size, x.size):
        raise UserError(
            f"cannot write raster {path}: values have shape {values.shape}, "
            f"expected (ny, nx) = ({y.size}, {x.size})"
        )
    size = _uniform_spacing(path, x, y, cellsize)
    if np.any(values[np.isfinite(values)] == nodata):
        raise UserError(f"cannot write raster {path}: a value equals nodata={nodata:g}")
    rows = np.where(np.isnan(values), nodata, values)[::-1]
    header = (
        f"ncols {x.size}\nnrows {y.size}\n"
        f"xllcorner {x[0] - 0.5 * size:.17g}\nyllcorner {y[0] - 0.5 * size:.17g}\n"
        f"cellsize {size:.17g}\nNODATA_value {nodata:.17g}"
    )
    np.savetxt(path, rows, fmt="%.17g", header=header, comments="")
    return path


def _uniform_spacing(path: Path, x: np.ndarray, y: np.ndarray, cellsize: float | None) -> float:
    """The common spacing (m) of ``x`` and ``y``; raise if they are not one square grid."""
    spacings = [np.diff(c) for c in (x, y) if c.size > 1]
    if cellsize is None:
        if not spacings:
            raise UserError(f"cannot write raster {path}: give cellsize for a 1x1 grid")
        cellsize = float(spacings[0][0])
    if not (np.isfinite(cellsize) and cellsize > 0):
        raise UserError(f"cannot write raster {path}: cell size must be positive")
    for d in spacings:
        if not np.allclose(d, cellsize, rtol=1e-9, atol=0.0):
            raise UserError(
                f"cannot write raster {path}: ESRI ASCII needs uniform square cells, "
                f"got spacings from {d.min():g} to {d.max():g} m (cell size {cellsize:g} m)"
            )
    return cellsize
