"""Existing raster keys keep working through GDAL: a hand-written ESRI ASCII bed and
level file without a CRS (grid coordinates), and a CF NetCDF bed."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("rasterio")

import xarray as xr  # noqa: E402

import flotsim  # noqa: E402
from flotsim.case.load import loads  # noqa: E402

CASE = """[time]
end = 0.1
[grid]
x = [0.0, 4.0]
y = [10.0, 12.0]
cell_size = 1.0
[bed]
file = "{bed}"
[[initial]]
level_file = "eta.asc"
resampling = "nearest"
"""
# rows north first, as ESRI ASCII files are written; cell centres x 0.5..3.5, y 10.5, 11.5
BED = """ncols 4
nrows 2
xllcorner 0
yllcorner 10
cellsize 1
NODATA_value -9999
-29.0 -28.5 -28.0 -27.5
-30.0 -29.5 -29.0 -28.5
"""
ETA = BED.replace("-29.0 -28.5 -28.0 -27.5\n-30.0 -29.5 -29.0 -28.5",
                  "-28.0 -28.0 -28.0 -28.0\n-28.0 -28.0 -28.0 -28.0")


def test_esri_ascii_bed_and_level_without_crs(tmp_path):
    (tmp_path / "bed.asc").write_text(BED)
    (tmp_path / "eta.asc").write_text(ETA)
    case = loads(CASE.format(bed="bed.asc"), base_dir=tmp_path)
    assert case.spec.grid.crs is None  # no CRS anywhere: grid coordinates as before
    model = flotsim.build_model(case)
    np.testing.assert_array_equal(model.bed, [[-30.0, -29.5, -29.0, -28.5],
                                              [-29.0, -28.5, -28.0, -27.5]])
    np.testing.assert_array_equal(model.level, np.maximum(-28.0, model.bed))


def test_netcdf_bed(tmp_path):
    x = 0.25 + 0.5 * np.arange(8)
    y = 10.25 + 0.5 * np.arange(4)
    z = -30.0 + 0.5 * x[None, :] + 0.25 * (y[:, None] - 10.0)
    xr.Dataset({"z": (("y", "x"), z)},
               coords={"x": ("x", x, {"units": "m", "standard_name": "projection_x_coordinate"}),
                       "y": ("y", y, {"units": "m", "standard_name": "projection_y_coordinate"})}
               ).to_netcdf(tmp_path / "bed.nc")
    (tmp_path / "eta.asc").write_text(ETA)
    case = loads(CASE.format(bed="bed.nc").replace('[bed]\n', '[bed]\nresampling = "average"\n'),
                 base_dir=tmp_path)
    model = flotsim.build_model(case)
    g = model.grid
    # the mean over each 1 m cell of a linear field is its value at the cell centre
    expected = -30.0 + 0.5 * g.x[None, :] + 0.25 * (g.y[:, None] - 10.0)
    np.testing.assert_allclose(model.bed, expected, atol=1e-12)
