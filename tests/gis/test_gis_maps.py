"""GeoTIFF maps from a ``maxima.nc`` laid out as in its contract (issue 8: variables on
``(y, x)`` with cell-centre coordinates), in a run folder made by hand."""

from __future__ import annotations

import json

import numpy as np
import pytest

rasterio = pytest.importorskip("rasterio")
pytest.importorskip("pyproj")

import netCDF4  # noqa: E402

from flotsim.cli import main  # noqa: E402
from flotsim.io.export import MAP_VARIABLES  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")


def _maxima(path, x, y, rng):
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("y", y.size)
        ds.createDimension("x", x.size)
        for name, values in (("x", x), ("y", y)):
            var = ds.createVariable(name, "f8", (name,))
            var[:] = values
            var.setncatts({"units": "m", "standard_name": f"projection_{name}_coordinate",
                           "axis": name.upper()})  # as in fields.nc
        for name in (*MAP_VARIABLES, "max_level", "time_of_max_depth"):
            var = ds.createVariable(name, "f8", ("y", "x"), fill_value=np.nan)
            values = rng.uniform(0.0, 5.0, (y.size, x.size))
            values[0, :3] = np.nan  # never wet / structure cells
            var[:] = values


def test_maps_have_the_grid_crs_and_transform_and_equal_maxima_nc(tmp_path):
    rng = np.random.default_rng(1)
    x = 431_000.0 + 0.5 + np.arange(30)  # 1 m cells, a UTM zone 33N grid
    y = 4_500_000.0 + 0.5 + np.arange(20)
    _maxima(tmp_path / "maxima.nc", x, y, rng)
    (tmp_path / "summary.json").write_text(json.dumps({"crs": "EPSG:32633"}))
    assert main(["export", str(tmp_path), "--gis"]) == 0
    with netCDF4.Dataset(tmp_path / "maxima.nc") as ds:
        expected = {name: np.ma.filled(ds[name][:], np.nan) for name in MAP_VARIABLES}
        assert ds["max_depth"].grid_mapping == "crs"  # added by the export
    for name in MAP_VARIABLES:
        with rasterio.open(tmp_path / f"{name}.tif") as r:
            assert r.crs.to_epsg() == 32633
            assert tuple(r.transform)[:6] == (1.0, 0.0, 431_000.0, 0.0, -1.0, 4_500_020.0)
            assert r.tags(ns="IMAGE_STRUCTURE").get("LAYOUT") == "COG"
            np.testing.assert_array_equal(r.read(1)[::-1], expected[name])
    # and GDAL now places maxima.nc itself
    with rasterio.open(f"netcdf:{tmp_path / 'maxima.nc'}:max_depth") as r:
        assert r.crs.to_epsg() == 32633
        assert r.transform.c == pytest.approx(431_000.0)


def test_export_of_a_run_without_crs_is_an_error(tmp_path, capsys):
    (tmp_path / "summary.json").write_text(json.dumps({"case": "flume"}))
    assert main(["export", str(tmp_path), "--gis"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and "[grid] crs" in err[0]


def test_overwrite_removes_the_vtk_folder_only_when_it_holds_vtk_files(tmp_path):
    from flotsim.errors import UserError
    from flotsim.io.outdir import prepare_output_dir

    (tmp_path / "fields.nc").write_text("")
    (tmp_path / "max_depth.tif").write_text("")
    (tmp_path / "vtk" / "t0000").mkdir(parents=True)
    (tmp_path / "vtk" / "flotsim.pvd").write_text("")
    (tmp_path / "vtk" / "t0000" / "t0000_0.vts").write_text("")
    (tmp_path / "vtk" / "notes.txt").write_text("mine")
    with pytest.raises(UserError, match="vtk/"):
        prepare_output_dir(tmp_path, overwrite=True)
    assert (tmp_path / "vtk" / "notes.txt").exists() and (tmp_path / "fields.nc").exists()
    (tmp_path / "vtk" / "notes.txt").unlink()
    prepare_output_dir(tmp_path, overwrite=True)
    assert not any(tmp_path.iterdir())
