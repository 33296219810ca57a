"""GIS and ParaView files made from a run folder (``flotsim export RUN_DIR --gis / --vtk``;
``flotsim run`` writes the GIS files when ``[output] gis = true``).

GIS files, in the case's CRS (``summary.json`` ``crs``, or the ``crs`` variable of
``fields.nc``):

- ``max_depth.tif``, ``max_speed.tif``, ``max_momentum_flux.tif``, ``arrival_time.tif``:
  the maps of ``maxima.nc``, one band of float64 each, NaN as no-data, cloud-optimised
  (GDAL's COG driver) when GDAL has it, else tiled GeoTIFF; ``maxima.nc`` also gets the
  CF ``grid_mapping`` variable if it lacks it;
- ``debris.gpkg`` from ``debris.csv`` and ``impacts.csv``: layer ``tracks`` (one line per
  body through its recorded positions), ``points`` (every row of ``debris.csv`` as a
  point) and ``impacts`` (one point per contact event at the body's centre at that time,
  interpolated along its track, with ``normal_force`` (peak, N) and ``impulse`` (N s)).

ParaView: ``vtk/flotsim.pvd``, a time series of multiblock files ``vtk/t<k>.vtm``, one per
time of ``fields.nc``: block ``water`` (the water surface as a structured grid at the
level, with point arrays ``depth``, ``speed``, ``bed``, ``level``) and block ``bodies``
(one closed mesh per body, a box or a cylinder at its position and heading, its bottom at
the local level minus its draft).  The meshes are written by pyvista; the ``.pvd`` file is
the small XML index of the series that ParaView reads.
"""

from __future__ import annotations

import json
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from flotsim.errors import UserError

MAP_VARIABLES = ("max_depth", "max_speed", "max_momentum_flux", "arrival_time")


def _require(module: str, what: str):
    from flotsim.io.gis import GIS_EXTRA

    try:
        return __import__(module)
    except ImportError:
        raise UserError(f"{what} needs {module}, which is part of the optional extra "
                        f"{GIS_EXTRA} (pip install \"{GIS_EXTRA}\")") from None


def run_crs(run_dir: Path) -> str | None:
    """The CRS of a run folder: ``summary.json`` ``crs``, else ``fields.nc``'s ``crs``."""
    summary = run_dir / "summary.json"
    if summary.exists():
        crs = json.loads(summary.read_text()).get("crs")
        if crs:
            return crs
    fields = run_dir / "fields.nc"
    if fields.exists():
        import netCDF4

        with netCDF4.Dataset(fields) as ds:
            if "crs" in ds.variables and "crs_wkt" in ds["crs"].ncattrs():
                return ds["crs"].crs_wkt
    return None


def export_gis(run_dir: str | Path) -> list[Path]:
    """Write the GIS files of a run folder; returns the files written.

    Raises
    ------
    UserError
        Not a run folder, no CRS, or a GIS library missing.
    """
    run_dir = _run_dir(run_dir)
    crs = run_crs(run_dir)
    if crs is None:
        raise UserError(f"{run_dir}: the run has no coordinate system; give the case "
                        "[grid] crs (or a georeferenced bed.file) to make GIS files")
    written: list[Path] = []
    if (run_dir / "maxima.nc").exists():
        written += write_maps(run_dir / "maxima.nc", run_dir, crs)
    if (run_dir / "debris.csv").exists():
        written.append(write_debris_gpkg(run_dir, crs))
    return written


def _run_dir(run_dir: str | Path) -> Path:
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise UserError(f"run folder {run_dir} not found")
    if not any((run_dir / f).exists() for f in ("summary.json", "fields.nc", "debris.csv")):
        raise UserError(f"{run_dir} is not a flotsim run folder (no summary.json, fields.nc "
                        "or debris.csv)")
    return run_dir


# ---------------------------------------------------------------------- maps
def _grid_transform(x: np.ndarray, y: np.ndarray):
    """North-up affine transform of cell centres ``x``, ``y`` (ascending, uniform)."""
    from rasterio.transform import from_origin

    dx = float(x[1] - x[0]) if x.size > 1 else float(y[1] - y[0])
    dy = float(y[1] - y[0]) if y.size > 1 else dx
    return from_origin(float(x[0]) - 0.5 * dx, float(y[-1]) + 0.5 * dy, dx, dy)


def write_geotiff(path: Path, values: np.ndarray, x: np.ndarray, y: np.ndarray,
                  crs: str) -> Path:
    """One float64 band (rows south to north in ``values``, (ny, nx)) as a GeoTIFF, NaN as
    no-data; cloud-optimised where GDAL has the COG driver."""
    rasterio = _require("rasterio", "a GeoTIFF")
    from rasterio.crs import CRS

    values = np.asarray(values, dtype=np.float64)
    profile = {"width": values.shape[1], "height": values.shape[0], "count": 1,
               "dtype": "float64", "crs": CRS.from_user_input(crs),
               "transform": _grid_transform(x, y), "nodata": np.nan}
    with rasterio.Env() as env:
        cog = "COG" in env.drivers()
    if cog:
        profile.update(driver="COG", compress="deflate")
    else:
        profile.update(driver="GTiff", tiled=True, compress="deflate")
    with rasterio.open(path, "w", **profile) as ds:
        ds.write(values[::-1], 1)
    return path


def write_maps(maxima: Path, out_dir: Path, crs: str) -> list[Path]:
    """GeoTIFFs of the maps of ``maxima.nc`` (:data:`MAP_VARIABLES` present in it); adds
    the ``grid_mapping`` to ``maxima.nc`` when it has none."""
    import netCDF4

    from flotsim.io.gis import grid_mapping_attrs
    from flotsim.io.netcdf import write_grid_mapping

    written = []
    with netCDF4.Dataset(maxima) as ds:
        x = np.asarray(ds["x"][:], dtype=float)
        y = np.asarray(ds["y"][:], dtype=float)
        maps = {name: np.ma.filled(ds[name][:].astype(float), np.nan)
                for name in MAP_VARIABLES if name in ds.variables}
        has_mapping = "crs" in ds.variables
    for name, values in maps.items():
        written.append(write_geotiff(out_dir / f"{name}.tif", values, x, y, crs))
    if not has_mapping:
        with netCDF4.Dataset(maxima, "a") as ds:
            names = [v for v, var in ds.variables.items() if var.dimensions[-2:] == ("y", "x")]
            write_grid_mapping(ds, grid_mapping_attrs(crs), names)
    return written


# ---------------------------------------------------------------------- debris
def write_debris_gpkg(run_dir: Path, crs: str) -> Path:
    """``debris.gpkg`` (layers ``tracks``, ``points``, ``impacts``) from ``debris.csv`` and
    ``impacts.csv``."""
    gpd = _require("geopandas", "debris.gpkg")
    import pandas as pd
    from shapely.geometry import LineString

    path = run_dir / "debris.gpkg"
    if path.exists():
        path.unlink()
    tracks = pd.read_csv(run_dir / "debris.csv")
    points = gpd.GeoDataFrame(tracks, geometry=gpd.points_from_xy(tracks.x, tracks.y),
                              crs=crs)
    rows = []
    for body, t in tracks.groupby("body", sort=False):
        xy = t[["x", "y"]].to_numpy()
        if len(xy) == 1:
            xy = np.vstack([xy, xy])
        rows.append({"body": body, "start_time": float(t.time.iloc[0]),
                     "end_time": float(t.time.iloc[-1]), "points": len(t),
                     "geometry": LineString(xy)})
    lines = gpd.GeoDataFrame(rows, geometry="geometry", crs=crs)
    lines.to_file(path, layer="tracks", driver="GPKG", engine="pyogrio")
    points.to_file(path, layer="points", driver="GPKG", engine="pyogrio")
    impacts_csv = run_dir / "impacts.csv"
    if impacts_csv.exists():
        imp = pd.read_csv(impacts_csv)
        xy = np.array([_position(tracks, b, t) for b, t in zip(imp.body, imp.time,
                                                               strict=True)]).reshape(-1, 2)
        impacts = gpd.GeoDataFrame(imp, geometry=gpd.points_from_xy(xy[:, 0], xy[:, 1]),
                                   crs=crs)
        impacts.to_file(path, layer="impacts", driver="GPKG", engine="pyogrio",
                        geometry_type="Point")
    return path


def _position(tracks, body: str, time: float) -> tuple[float, float]:
    """Centre (m) of ``body`` at ``time`` (s), interpolated linearly along its track."""
    t = tracks[tracks.body == body]
    if t.empty:
        return float("nan"), float("nan")
    return (float(np.interp(time, t.time, t.x)), float(np.interp(time, t.time, t.y)))


# ---------------------------------------------------------------------- ParaView
def export_vtk(run_dir: str | Path, out: str | Path | None = None) -> Path:
    """Write the ParaView series of a 2D run folder's ``fields.nc``; returns the ``.pvd``.

    Parameters
    ----------
    run_dir : path
        The run folder (with ``fields.nc``).
    out : path, optional
        Folder of the series (default ``RUN_DIR/vtk``); replaced if it exists.
    """
    pv = _require("pyvista", "flotsim export --vtk")
    import shutil

    import xarray as xr

    run_dir = _run_dir(run_dir)
    fields = run_dir / "fields.nc"
    if not fields.exists():
        raise UserError(f"{run_dir}: no fields.nc (the ParaView series is made from it; "
                        "set [output] fields = true)")
    out = run_dir / "vtk" if out is None else Path(out)
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    with xr.open_dataset(fields) as ds:
        if "y" not in ds.dims:
            raise UserError(f"{fields}: the ParaView series needs a 2D run")
        x, y = ds.x.values, ds.y.values
        bed = ds.bed.values
        bodies = _body_table(ds)
        entries = []
        for k, t in enumerate(ds.time.values):
            frame = ds.isel(time=k)
            level = np.where(np.isfinite(frame.level.values), frame.level.values, bed)
            depth = np.nan_to_num(frame.depth.values)
            speed = np.hypot(np.nan_to_num(frame.u.values), np.nan_to_num(frame.v.values))
            block = pv.MultiBlock()
            block["water"] = _surface(pv, x, y, level, depth, speed, bed)
            block["bodies"] = _body_meshes(pv, bodies, frame, x, y, level)
            name = f"t{k:04d}.vtm"
            block.save(out / name)
            entries.append((float(t), name))
    pvd = out / "flotsim.pvd"
    _write_pvd(pvd, entries)
    return pvd


def _surface(pv, x, y, level, depth, speed, bed):
    """The water surface (ny, nx) at cell centres as a pyvista StructuredGrid."""
    xx, yy = np.meshgrid(x, y)
    grid = pv.StructuredGrid(xx.T, yy.T, level.T)
    for name, a in (("depth", depth), ("speed", speed), ("bed", bed), ("level", level)):
        grid.point_data[name] = np.ascontiguousarray(a, dtype=float).ravel()
    return grid


def _body_table(ds) -> dict | None:
    """Static body data of ``fields.nc`` (names, shapes, footprint, height), or None."""
    if "body" not in ds.dims or "body_x" not in ds:
        return None
    n = ds.sizes["body"]

    def static(key, default):
        return ds[f"body_{key}"].values if f"body_{key}" in ds else np.full(n, default)

    return {"name": [str(b) for b in ds.body.values], "shape": static("shape", "box"),
            "length": static("length", 1.0), "width": static("width", 1.0),
            "height": static("height", 1.0)}


def _body_meshes(pv, bodies: dict | None, frame, x, y, level):
    """One mesh per body at this time (an empty mesh for a body that has left)."""
    block = pv.MultiBlock()
    if bodies is None:
        return block
    bx, by = frame.body_x.values, frame.body_y.values
    heading = frame.body_heading.values if "body_heading" in frame else np.zeros(bx.size)
    draft = frame.body_draft.values if "body_draft" in frame else np.zeros(bx.size)
    dx = x[1] - x[0] if x.size > 1 else 1.0
    dy = y[1] - y[0] if y.size > 1 else 1.0
    for b, name in enumerate(bodies["name"]):
        if not (np.isfinite(bx[b]) and np.isfinite(by[b])):
            block[name] = pv.PolyData()
            continue
        i = int(np.clip(np.floor((bx[b] - x[0]) / dx + 0.5), 0, x.size - 1))
        j = int(np.clip(np.floor((by[b] - y[0]) / dy + 0.5), 0, y.size - 1))
        bottom = level[j, i] - (draft[b] if np.isfinite(draft[b]) else 0.0)
        block[name] = _body_mesh(pv, str(bodies["shape"][b]), float(bodies["length"][b]),
                                 float(bodies["width"][b]), float(bodies["height"][b]),
                                 float(bx[b]), float(by[b]), float(bottom),
                                 float(heading[b]) if np.isfinite(heading[b]) else 0.0)
    return block


def _body_mesh(pv, shape: str, length: float, width: float, height: float, x: float,
               y: float, bottom: float, heading: float):
    """A closed surface mesh of one body; ``heading`` in rad anticlockwise from +x.

    Made around the origin, then moved in double precision (pyvista's primitives are single
    precision, which would put a body in UTM coordinates centimetres off)."""
    # unit shapes (coordinates +-0.5, exact in single precision), scaled in double
    if shape == "cylinder":  # a log: horizontal axis along the heading
        mesh = pv.Cylinder(center=(0.0, 0.0, 0.0), direction=(1.0, 0.0, 0.0), radius=0.5,
                           height=1.0, resolution=24)
    elif shape == "disc":
        mesh = pv.Cylinder(center=(0.0, 0.0, 0.0), direction=(0.0, 0.0, 1.0), radius=0.5,
                           height=1.0, resolution=24)
    else:
        mesh = pv.Cube(center=(0.0, 0.0, 0.0), x_length=1.0, y_length=1.0, z_length=1.0)
    p = mesh.points.astype(np.float64) * np.array([length, width, height])
    c, s = np.cos(heading), np.sin(heading)
    mesh.points = np.column_stack([x + c * p[:, 0] - s * p[:, 1], y + s * p[:, 0] + c * p[:, 1],
                                   bottom + 0.5 * height + p[:, 2]])
    return mesh


def _write_pvd(path: Path, entries: list[tuple[float, str]]) -> None:
    """The ParaView collection index of a time series (``<Collection>`` of ``<DataSet>``)."""
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]
    lines += [f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(f)}/>'
              for t, f in entries]
    lines += ["  </Collection>", "</VTKFile>", ""]
    path.write_text("\n".join(lines), encoding="utf-8")
