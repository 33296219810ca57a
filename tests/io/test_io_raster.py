"""Rasters onto the model grid through rasterio (GDAL): GeoTIFF and ESRI ASCII, the three
resampling methods, other CRSs, coverage and no-data errors."""

from __future__ import annotations

import numpy as np
import pytest

rasterio = pytest.importorskip("rasterio")
pyproj = pytest.importorskip("pyproj")

from rasterio.transform import from_origin  # noqa: E402

from flotsim.errors import CaseError  # noqa: E402
from flotsim.grid import Grid  # noqa: E402
from flotsim.io.gis import read_raster  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")  # rasterio's

UTM = pyproj.CRS.from_epsg(32610)
X0, Y0 = 500_000.0, 4_100_000.0


def _linear(x, y):
    return 250.0 + 0.07 * (x - X0) - 0.02 * (y - Y0)


def _write(path, values_south_first, x0, y1, cell, crs="EPSG:32610", nodata=None,
           driver="GTiff"):
    ny, nx = values_south_first.shape
    with rasterio.open(path, "w", driver=driver, width=nx, height=ny, count=1,
                       dtype="float64", crs=crs, transform=from_origin(x0, y1, cell, cell),
                       nodata=nodata) as ds:
        ds.write(values_south_first[::-1], 1)
    return path


def _raster(tmp_path, cell=1.0, n=40, crs="EPSG:32610", driver="GTiff", name="bed.tif"):
    x = X0 + (np.arange(n) + 0.5) * cell
    y = Y0 + (np.arange(n) + 0.5) * cell
    return _write(tmp_path / name, _linear(x[None, :], y[:, None]), X0, Y0 + n * cell, cell,
                  crs=crs, driver=driver)


def test_aligned_raster_is_read_exactly_with_rows_south_first(tmp_path):
    path = _raster(tmp_path)
    grid = Grid(X0 + 5.0, X0 + 25.0, Y0 + 3.0, Y0 + 13.0, 1.0)
    out = read_raster(path, grid, UTM, "bilinear", "bed.file", "case.toml")
    np.testing.assert_array_equal(out, _linear(grid.x[None, :], grid.y[:, None]))


def test_esri_ascii_reads_through_gdal(tmp_path):
    path = _raster(tmp_path, driver="AAIGrid", name="bed.asc", crs=None)
    grid = Grid(X0 + 2.0, X0 + 30.0, Y0 + 1.0, Y0 + 21.0, 0.5)
    out = read_raster(path, grid, None, "bilinear", "bed.file", "case.toml")
    # bilinear interpolation of a linear field is exact away from the raster's edge
    np.testing.assert_allclose(out, _linear(grid.x[None, :], grid.y[:, None]), atol=1e-9)


def test_average_is_the_block_mean(tmp_path):
    path = _raster(tmp_path, cell=0.5, n=80)
    grid = Grid(X0, X0 + 40.0, Y0, Y0 + 40.0, 2.0)
    out = read_raster(path, grid, UTM, "average", "bed.file", "case.toml")
    # the mean of a linear field over a block is its value at the block centre
    np.testing.assert_allclose(out, _linear(grid.x[None, :], grid.y[:, None]), atol=1e-9)
    near = read_raster(path, grid, UTM, "nearest", "bed.file", "case.toml")
    assert np.max(np.abs(near - out)) > 0.01  # nearest picks one of the fine cells


def test_raster_in_another_crs_is_reprojected(tmp_path):
    # the same linear field written in UTM zone 11 coordinates (EPSG:32611): warped back
    # to zone 10 it must match the field at the grid centres
    tr = pyproj.Transformer.from_crs(UTM, pyproj.CRS.from_epsg(32611), always_xy=True)
    back = pyproj.Transformer.from_crs(pyproj.CRS.from_epsg(32611), UTM, always_xy=True)
    cx, cy = tr.transform(X0 + 50.0, Y0 + 50.0)
    cell, n = 1.0, 140
    xs = cx - 70.0 + (np.arange(n) + 0.5) * cell
    ys = cy - 70.0 + (np.arange(n) + 0.5) * cell
    xx, yy = np.meshgrid(xs, ys)
    ux, uy = back.transform(xx, yy)
    _write(tmp_path / "z11.tif", _linear(ux, uy), cx - 70.0, cy - 70.0 + n * cell, cell,
           crs="EPSG:32611")
    grid = Grid(X0 + 20.0, X0 + 80.0, Y0 + 20.0, Y0 + 80.0, 2.0)
    out = read_raster(tmp_path / "z11.tif", grid, UTM, "bilinear", "bed.file", "case.toml")
    # GDAL's warper places points to 1/8 of a source cell (its approximate transformer):
    # 0.125 m times the field's gradient of 0.073 m/m
    np.testing.assert_allclose(out, _linear(grid.x[None, :], grid.y[:, None]), atol=0.0095)


def test_raster_that_does_not_cover_the_domain(tmp_path):
    path = _raster(tmp_path)
    grid = Grid(X0 + 20.0, X0 + 60.0, Y0, Y0 + 10.0, 1.0)
    with pytest.raises(CaseError, match=r"bed.file: raster file .*bed.tif does not cover the "
                       r"domain: .* x 500040.5\.\.500059.5"):
        read_raster(path, grid, UTM, "bilinear", "bed.file", "case.toml")


def test_nodata_inside_the_domain_names_the_cell(tmp_path):
    values = np.full((10, 10), 250.0)
    values[4, 7] = -9999.0
    _write(tmp_path / "hole.tif", values, X0, Y0 + 10.0, 1.0, nodata=-9999.0)
    grid = Grid(X0, X0 + 10.0, Y0, Y0 + 10.0, 1.0)
    with pytest.raises(CaseError, match=r"no data .*first at x = 500007.5 m, y = 4100004.5"):
        read_raster(tmp_path / "hole.tif", grid, UTM, "nearest", "level_file", "case.toml")


def test_missing_and_unreadable_files(tmp_path):
    grid = Grid(0.0, 1.0, 0.0, 1.0, 0.5)
    with pytest.raises(CaseError, match="not found"):
        read_raster(tmp_path / "none.tif", grid, None, "bilinear", "bed.file", "c")
    (tmp_path / "junk.tif").write_text("not a raster")
    with pytest.raises(CaseError, match="cannot read raster file"):
        read_raster(tmp_path / "junk.tif", grid, None, "bilinear", "bed.file", "c")
