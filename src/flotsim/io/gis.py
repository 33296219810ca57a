"""Georeferenced inputs: rasters through rasterio (GDAL), vector layers through geopandas
(pyogrio), coordinate systems through pyproj.

These libraries are the optional extra ``flotsim[gis]``; the rest of flotsim imports and runs
without them.  :func:`require` turns a missing library into a :class:`~flotsim.errors.CaseError`
that names the case key and the extra.

Conventions: the model grid is a regular grid of square cells whose row 0 is the southmost;
its coordinates are those of the case's CRS (``[grid] crs``, or the bed raster's CRS), which
must be projected and in metres.  Rasters are resampled onto the grid cells by a named method
(``bilinear``, ``nearest`` or ``average``); vector layers are reprojected to the case's CRS.
"""

from __future__ import annotations

import importlib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from flotsim.errors import CaseError

if TYPE_CHECKING:
    from flotsim.grid import Grid

#: resampling methods of rasters onto the grid (names of the case file)
RESAMPLING = ("bilinear", "nearest", "average")
GIS_EXTRA = "flotsim[gis]"


def require(module: str, key: str, source: str = "") -> Any:
    """Import ``module`` of the GIS extra, or raise a :class:`CaseError` naming ``key``.

    Parameters
    ----------
    module : str
        ``rasterio``, ``geopandas``, ``shapely``, ``pyproj`` or ``pyvista``.
    key : str
        The case key (or command) that needs it, for the message.
    source : str
        The case file, for the message.
    """
    try:
        return importlib.import_module(module)
    except ImportError:
        where = f"{source}: " if source else ""
        raise CaseError(f"{where}{key}: needs {module}, which is part of the optional extra "
                        f"{GIS_EXTRA} (pip install \"{GIS_EXTRA}\")", key=key) from None


def _fail(source: str, key: str, message: str) -> None:
    raise CaseError(f"{source}: {key}: {message}", key=key)


# ---------------------------------------------------------------------- coordinate systems
def parse_crs(text: str, key: str, source: str):
    """A :class:`pyproj.CRS` from ``"EPSG:32610"``, WKT or a PROJ string; it must be
    projected and in metres."""
    pyproj = require("pyproj", key, source)
    try:
        crs = pyproj.CRS.from_user_input(text)
    except pyproj.exceptions.CRSError as exc:
        _fail(source, key, f"{text!r} is not a coordinate reference system ({exc})")
    check_projected(crs, key, source)
    return crs


def check_projected(crs, key: str, source: str) -> None:
    """Refuse a geographic CRS (degrees) or a projected one in other units than metres."""
    name = crs.to_string() if len(crs.to_string()) < 40 else crs.name
    if crs.is_geographic:
        _fail(source, key, f"{name} is a geographic CRS in degrees: flotsim needs a "
              "projected CRS in metres (for example the UTM zone, EPSG:326xx)")
    units = {a.unit_name for a in crs.axis_info[:2]}
    if not units <= {"metre", "meter", "m"}:
        _fail(source, key, f"{name} has units {', '.join(sorted(units))}: flotsim needs a "
              "projected CRS in metres")


def raster_crs(path: Path, key: str, source: str):
    """The CRS of a raster file (a :class:`pyproj.CRS`), or None when it has none."""
    rasterio = require("rasterio", key, source)
    pyproj = require("pyproj", key, source)
    with _open_raster(rasterio, path, key, source) as ds:
        if ds.crs is None:
            return None
        return pyproj.CRS.from_user_input(ds.crs.to_wkt())


def crs_text(crs) -> str:
    """Short text of a CRS: ``EPSG:<code>`` where it has one, else WKT."""
    code = crs.to_epsg()
    return f"EPSG:{code}" if code is not None else crs.to_wkt()


def grid_mapping_attrs(crs_text_or_wkt: str) -> dict[str, Any]:
    """CF ``grid_mapping`` attributes of a CRS (with ``crs_wkt`` and GDAL's ``spatial_ref``),
    for the ``crs`` variable of ``fields.nc`` and ``maxima.nc``."""
    import pyproj

    crs = pyproj.CRS.from_user_input(crs_text_or_wkt)
    attrs = {k: v for k, v in crs.to_cf().items() if v is not None}
    attrs["crs_wkt"] = crs.to_wkt()
    attrs["spatial_ref"] = crs.to_wkt()
    return attrs


# ---------------------------------------------------------------------- rasters
#: GDAL reads ESRI ASCII grids as 32-bit floats unless told otherwise: at +250 m that is
#: 1.5e-5 m, enough to break a lake at rest over a raster bed
os.environ.setdefault("AAIGRID_DATATYPE", "Float64")


def _open_raster(rasterio, path: Path, key: str, source: str):
    if not Path(path).exists() and not str(path).upper().startswith(("NETCDF:", "/VSI")):
        _fail(source, key, f"raster file {path} not found")
    try:
        return rasterio.open(path)
    except rasterio.errors.RasterioIOError as exc:
        _fail(source, key, f"cannot read raster file {path}: {exc}")


def _aligned_window(ds, grid: Grid) -> tuple[int, int] | None:
    """Row and column offsets of the grid in the raster when the raster's cells are the
    grid's cells (north-up, same size, origin on a cell corner); else None."""
    t = ds.transform
    if t.b != 0.0 or t.d != 0.0 or t.e >= 0.0:
        return None
    tol = 1e-9 * grid.dx
    if abs(t.a - grid.dx) > tol or abs(-t.e - grid.dy) > tol:
        return None
    col = (grid.x0 - t.c) / grid.dx
    row = (t.f - grid.y1) / grid.dy
    if abs(col - round(col)) > 1e-6 or abs(row - round(row)) > 1e-6:
        return None
    col, row = int(round(col)), int(round(row))
    if col < 0 or row < 0 or col + grid.nx > ds.width or row + grid.ny > ds.height:
        return None
    return row, col


def read_raster(path: Path, grid: Grid, crs, resampling: str, key: str,
                source: str) -> np.ndarray:
    """A raster resampled onto the cells of ``grid``, shape (ny, nx), row 0 the southmost.

    Parameters
    ----------
    path : Path
        Any raster GDAL reads (GeoTIFF, ESRI ASCII, NetCDF...).
    grid : Grid
        The model grid, in the coordinates of ``crs``.
    crs : pyproj.CRS or None
        The case's CRS.  A raster in another CRS is reprojected onto the grid; a raster
        without a CRS is taken to be in the grid's coordinates.
    resampling : str
        ``bilinear``, ``nearest`` or ``average`` (the mean of the raster cells in each grid
        cell, for a raster finer than the grid).
    key, source : str
        The case key and file, for messages.

    Raises
    ------
    CaseError
        File missing or unreadable; the raster does not cover the grid (naming the part of
        the domain outside it); no-data in the domain (naming the first cell).
    """
    rasterio = require("rasterio", key, source)
    from rasterio.crs import CRS as RioCRS
    from rasterio.warp import Resampling, reproject

    with _open_raster(rasterio, path, key, source) as ds:
        src_crs = ds.crs
        same_crs = src_crs is None or crs is None or _same_crs(src_crs, crs)
        window = _aligned_window(ds, grid) if same_crs else None
        if window is not None:
            row, col = window
            win = rasterio.windows.Window(col, row, grid.nx, grid.ny)
            out = ds.read(1, window=win, masked=True).astype(np.float64).filled(np.nan)
        else:
            from rasterio.transform import from_origin

            dst_transform = from_origin(grid.x0, grid.y1, grid.dx, grid.dy)
            if same_crs:  # no CRS or the same: an identity warp in some projected CRS
                dst_crs = src = src_crs or RioCRS.from_epsg(3857)
            else:
                src, dst_crs = src_crs, RioCRS.from_wkt(crs.to_wkt())
            out = np.full((grid.ny, grid.nx), np.nan)
            win = _domain_window(ds, grid, src, dst_crs, same_crs)
            if win is not None:  # read only the part of the raster around the domain
                band = ds.read(1, window=win, masked=True).astype(np.float64).filled(np.nan)
                reproject(band, out, src_transform=ds.window_transform(win), src_crs=src,
                          src_nodata=np.nan, dst_transform=dst_transform, dst_crs=dst_crs,
                          dst_nodata=np.nan, resampling=getattr(Resampling, resampling))
        out = out[::-1].copy()
        if np.isnan(out).any():
            _coverage_error(ds, out, grid, crs, same_crs, path, key, source)
    return out


def _domain_window(ds, grid: Grid, src_crs, dst_crs, same_crs: bool, pad: int = 3):
    """The raster window (rasterio) over the domain, ``pad`` cells wider; None when the
    raster does not reach the domain at all."""
    from rasterio.errors import WindowError
    from rasterio.warp import transform_bounds
    from rasterio.windows import Window, from_bounds

    bounds = (grid.x0, grid.y0, grid.x1, grid.y1)
    if not same_crs:
        bounds = transform_bounds(dst_crs, src_crs, *bounds, densify_pts=21)
    try:
        win = from_bounds(*bounds, transform=ds.transform)
        win = Window(win.col_off - pad, win.row_off - pad, win.width + 2 * pad,
                     win.height + 2 * pad).round_offsets(op="floor").round_lengths(op="ceil")
        return win.intersection(Window(0, 0, ds.width, ds.height))
    except WindowError:
        return None


def _same_crs(rio_crs, crs) -> bool:
    import pyproj

    return pyproj.CRS.from_user_input(rio_crs.to_wkt()).equals(crs, ignore_axis_order=True)


def _coverage_error(ds, out: np.ndarray, grid: Grid, crs, same_crs: bool, path: Path,
                    key: str, source: str) -> None:
    """Raise the error of a raster that leaves grid cells without a value: outside its
    extent, or no-data inside it."""
    jj, ii = np.nonzero(np.isnan(out))
    xs, ys = grid.x[ii], grid.y[jj]
    px, py = xs, ys
    if not same_crs:
        import pyproj

        tr = pyproj.Transformer.from_crs(crs, pyproj.CRS.from_wkt(ds.crs.to_wkt()),
                                         always_xy=True)
        px, py = tr.transform(xs, ys)
    b = ds.bounds
    outside = (px < b.left) | (px > b.right) | (py < b.bottom) | (py > b.top)
    if outside.any():
        sel = outside
        _fail(source, key, f"raster file {path} does not cover the domain: "
              f"{int(sel.sum())} grid cell(s) in x {xs[sel].min():.10g}..{xs[sel].max():.10g}"
              f", y {ys[sel].min():.10g}..{ys[sel].max():.10g} m lie outside its extent "
              f"(x {b.left:.10g}..{b.right:.10g}, y {b.bottom:.10g}..{b.top:.10g}"
              f"{'' if same_crs else ' in its own CRS'})")
    _fail(source, key, f"raster file {path} has no data (nodata) inside the domain: "
          f"{xs.size} grid cell(s), first at x = {xs[0]:.10g} m, y = {ys[0]:.10g} m")


# ---------------------------------------------------------------------- vector layers
_GEOMETRY_KINDS = {"polygon": ("Polygon", "MultiPolygon"), "point": ("Point", "MultiPoint")}


def read_layer(path: Path, layer: str | None, where: str | None, crs, kind: str, key: str,
               source: str):
    """A vector layer as a GeoDataFrame in the case's CRS.

    Parameters
    ----------
    path : Path
        GeoPackage, Shapefile, GeoJSON... (anything pyogrio reads).
    layer : str, optional
        Layer name (default: the first layer).
    where : str, optional
        SQL ``WHERE`` clause selecting features (``"type = 'car park'"``).
    crs : pyproj.CRS
        The case's CRS; the layer is reprojected to it.
    kind : str
        ``polygon`` or ``point``: the geometry type every feature must have.
    key, source : str
        The case section (``structures[0]``; messages name ``<key>.file``, ``.layer``,
        ``.where``) and the case file.

    Raises
    ------
    CaseError
        Missing file or layer, bad ``where``, no CRS, wrong geometry type, no feature.
    """
    section = key
    key = f"{section}.file"
    gpd = require("geopandas", key, source)
    pyogrio = require("pyogrio", key, source)
    if not Path(path).exists():
        _fail(source, key, f"vector file {path} not found")
    try:
        layers = [row[0] for row in pyogrio.list_layers(path)]
    except Exception as exc:  # noqa: BLE001 - any driver error is the user's file
        _fail(source, key, f"cannot read vector file {path}: {exc}")
    if layer is not None and layer not in layers:
        _fail(source, f"{section}.layer",
              f"layer {layer!r} is not in {path} (layers: {', '.join(layers)})")
    try:
        frame = gpd.read_file(path, layer=layer, where=where or None, engine="pyogrio")
    except Exception as exc:  # noqa: BLE001
        what = f" with where = {where!r}" if where else ""
        _fail(source, f"{section}.where" if where else key,
              f"cannot read {path}{what}: {exc}")
    if frame.crs is None:
        _fail(source, key, f"vector file {path} has no CRS: give it one (a .prj, or the "
              "layer's spatial reference) so flotsim can place it")
    if crs is None:
        _fail(source, key, "a vector layer needs the case's CRS: give [grid] crs or a "
              "georeferenced bed.file")
    frame = frame[~(frame.geometry.isna() | frame.geometry.is_empty)]
    if frame.empty:
        _fail(source, key, f"no features in {path}"
              + (f" with where = {where!r}" if where else ""))
    allowed = _GEOMETRY_KINDS[kind]
    bad = ~frame.geometry.geom_type.isin(allowed)
    if bad.any():
        _fail(source, key, f"{path} holds {frame.geometry.geom_type[bad].iloc[0]} "
              f"geometries, but this key needs {kind}s ({' or '.join(allowed)})")
    try:
        out = frame.to_crs(crs)
        finite = bool(np.all(np.isfinite(out.total_bounds)))
    except Exception:  # noqa: BLE001 - PROJ/GEOS errors of coordinates out of range
        finite = False
    if not finite:
        _fail(source, key, f"cannot reproject {path} from {crs_text(frame.crs)} to the case's "
              f"{crs_text(crs)}: are its coordinates really in {crs_text(frame.crs)}?")
    return out


def polygon_parts(geometry) -> list:
    """The polygons of a Polygon or MultiPolygon (shapely)."""
    return list(geometry.geoms) if geometry.geom_type == "MultiPolygon" else [geometry]


def keyhole_ring(polygon) -> list[tuple[float, float]]:
    """One closed ring (first vertex not repeated) of a shapely polygon with holes: each hole
    is joined to the ring by a zero-width cut from its nearest vertex, so a point-in-polygon
    test of the ring (even-odd or non-zero) is the test of the polygon with its holes."""
    from shapely.geometry.polygon import orient

    polygon = orient(polygon, 1.0)  # exterior anticlockwise, holes clockwise
    ring = [tuple(p) for p in np.asarray(polygon.exterior.coords)[:-1]]
    for hole in polygon.interiors:
        pts = np.asarray(hole.coords)[:-1]
        current = np.asarray(ring)
        d = ((current[:, None, :] - pts[None, :, :]) ** 2).sum(axis=2)
        a, b = np.unravel_index(int(np.argmin(d)), d.shape)
        loop = [tuple(p) for p in np.roll(pts, -b, axis=0)] + [tuple(pts[b])]
        ring = ring[: a + 1] + loop + ring[a:]
    return ring


def cells_inside(geometry, grid: Grid) -> np.ndarray:
    """Mask (ny, nx) of the grid cells whose centre lies inside a shapely geometry."""
    import shapely

    xx, yy = grid.centres()
    return shapely.contains_xy(geometry, xx, yy)


@dataclass(frozen=True)
class GridValues:
    """A whole raster as cell-centre coordinates and values, rows south to north.

    Attributes
    ----------
    x : ndarray, shape (nx,)
        Cell-centre x coordinates (m), ascending.
    y : ndarray, shape (ny,)
        Cell-centre y coordinates (m), ascending (south to north).
    values : ndarray, shape (ny, nx)
        Cell values, row 0 the southmost; no-data cells are NaN.
    cellsize : float
        Cell size (m; square cells).
    """

    x: np.ndarray
    y: np.ndarray
    values: np.ndarray
    cellsize: float


def read_grid_values(path: str | Path, key: str = "file", source: str = "") -> GridValues:
    """Read a whole north-up raster with square cells (any GDAL format) through rasterio."""
    rasterio = require("rasterio", key, source)
    path = Path(path)
    ds = _open_raster(rasterio, path, key, source)
    with ds:
        t = ds.transform
        if t.b != 0.0 or t.d != 0.0 or t.e >= 0.0 or abs(t.a + t.e) > 1e-9 * abs(t.a):
            _fail(source, key, f"{path}: needs a north-up raster with square cells")
        values = ds.read(1, masked=True).astype(np.float64).filled(np.nan)[::-1]
        cell = float(t.a)
        x = t.c + cell * (np.arange(ds.width) + 0.5)
        y = t.f + t.e * (ds.height - np.arange(ds.height) - 0.5)
    return GridValues(x=x, y=y, values=np.ascontiguousarray(values), cellsize=cell)


def write_grid_values(path: str | Path, x: np.ndarray, y: np.ndarray, values: np.ndarray,
                      crs: str | None = None, nodata: float = -9999.0) -> Path:
    """Write cell values on centres ``x`` (nx,), ``y`` (ny,) (rows south to north, NaN as
    ``nodata``) as a raster GDAL reads: ESRI ASCII for ``.asc``, else GeoTIFF."""
    rasterio = require("rasterio", "file")
    from rasterio.transform import from_origin

    path = Path(path)
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    cell = float(x[1] - x[0]) if x.size > 1 else float(y[1] - y[0])
    data = np.where(np.isnan(values), nodata, np.asarray(values, dtype=np.float64))[::-1]
    transform = from_origin(float(x[0] - 0.5 * cell), float(y[-1] + 0.5 * cell), cell, cell)
    ascii_grid = path.suffix.lower() == ".asc"
    options = {"SIGNIFICANT_DIGITS": 17} if ascii_grid else {}  # values read back exactly
    with rasterio.open(path, "w", driver="AAIGrid" if ascii_grid else "GTiff", width=x.size,
                       height=y.size, count=1, dtype="float64", transform=transform,
                       nodata=nodata, crs=crs, **options) as ds:
        ds.write(np.ascontiguousarray(data), 1)
    return path
