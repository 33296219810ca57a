"""A site from GIS data end to end: a UTM GeoTIFF DEM with a river channel at +250 m, a
buildings layer, a car park with 200 generated cars and a point layer of containers; run
with ``[output] gis = true``, then ``flotsim export --vtk``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rasterio")
gpd = pytest.importorskip("geopandas")
pv = pytest.importorskip("pyvista")

import pandas as pd  # noqa: E402
import xarray as xr  # noqa: E402

import flotsim  # noqa: E402
from flotsim.cli import main  # noqa: E402
from flotsim.scenarios import gis_site as site  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("site")
    case = site.build(folder, end=20.0, extra="gis = true")
    out = folder / "out"
    assert main(["run", str(case), "--out", str(out), "--quiet", "--no-plots"]) == 0
    assert main(["export", str(out), "--vtk"]) == 0
    return case, out


def test_crs_comes_from_the_dem_and_fields_nc_carries_it(run):
    import pyproj
    import rasterio

    case, out = run
    assert json.loads((out / "summary.json").read_text())["crs"] == site.CRS
    with xr.open_dataset(out / "fields.nc") as ds:
        assert ds.depth.attrs["grid_mapping"] == "crs"
        assert pyproj.CRS.from_cf(ds.crs.attrs).to_epsg() == 32610
        bed = ds.bed.values
        x, y = ds.x.values, ds.y.values
    # GDAL (hence QGIS) places the NetCDF fields: CRS and cell-corner transform
    with rasterio.open(f"netcdf:{out / 'fields.nc'}:bed") as r:
        assert r.crs.to_epsg() == 32610
        assert r.transform.c == pytest.approx(site.X0) and r.transform.a == site.CELL
        assert r.bounds.bottom == pytest.approx(site.Y0) and r.bounds.top == pytest.approx(
            site.Y0 + site.DOMAIN_Y[1])
    # the DEM, resampled from 1 m to the 2 m grid, is exact away from the channel banks
    exact = site.bed(x[None, :] - site.X0, y[:, None] - site.Y0)
    bank = np.any(np.abs((y - site.Y0)[:, None] - np.array(site.CHANNEL_Y)) < 1.5, axis=1)
    assert np.max(np.abs(bed - exact)[~bank]) < 1e-9
    assert bed.min() > 249.0


def test_structures_block_the_flow(run):
    case, out = run
    c = flotsim.load_case(case)
    names = [s.name for s in c.spec.structures]
    assert names == ["block", "courtyard", "west-half", "east-half", "twin-p1", "twin-p2"]
    labels = flotsim.build_model(c).flow.labels
    with xr.open_dataset(out / "fields.nc") as ds:
        depth = ds.depth.values
        x, y = ds.x.values - site.X0, ds.y.values - site.Y0
    hmax = depth.max(axis=0)
    for k, name in enumerate(names):
        inside = labels == k + 1
        assert inside.sum() >= 20, name
        assert np.all(depth[:, inside] == 0.0), f"water inside {name}"
    # the flood reaches the first building: water all along its west wall
    west = (np.abs(x - 119.0) < 0.5)[None, :] & ((y > 101) & (y < 115))[:, None]
    assert hmax[west].min() > 0.1
    # the courtyard (the polygon's hole) is fluid, walled in and stays dry
    yard = ((x > 169) & (x < 181))[None, :] & ((y > 105) & (y < 117))[:, None]
    assert np.all(labels[yard] == 0) and np.all(depth[:, yard] == 0.0)
    # two buildings sharing the wall x = 215 m, which runs through cell centres: no gap
    i = int(np.argmin(np.abs(x - 215.0)))
    assert x[i] == 215.0
    assert np.all(labels[(y > 100) & (y < 112), i] > 0)


def test_generated_cars_and_point_containers(run):
    case, out = run
    c = flotsim.load_case(case)
    cars = [b for b in c.spec.debris if b.name.startswith("car-")]
    boxes = [b for b in c.spec.debris if b.name.startswith("container-")]
    assert [b.name for b in cars] == [f"car-{k}" for k in range(1, 201)]
    assert [b.name for b in boxes] == ["container-1", "container-2", "container-3"]
    assert [b.length for b in boxes] == [6.0, 6.0, 12.0]  # column, column, column
    assert [b.heading for b in boxes] == [0.0, 30.0, 0.0]  # column, column, default
    assert all(b.width == 2.4 and b.density == 150.0 for b in boxes)  # the section's
    with xr.open_dataset(out / "fields.nc") as ds:
        assert list(ds.body.values) == [b.name for b in c.spec.debris]


def test_debris_gpkg_tracks_equal_debris_csv(run):
    _, out = run
    csv = pd.read_csv(out / "debris.csv")
    tracks = gpd.read_file(out / "debris.gpkg", layer="tracks")
    assert tracks.crs.to_epsg() == 32610
    assert len(tracks) == csv.body.nunique() == 203
    moved = 0.0
    for _, row in tracks.iterrows():
        rows = csv[csv.body == row.body]
        xy = np.asarray(row.geometry.coords)
        np.testing.assert_array_equal(xy[:, 0], rows.x.to_numpy())
        np.testing.assert_array_equal(xy[:, 1], rows.y.to_numpy())
        assert row.start_time == rows.time.iloc[0] and row.end_time == rows.time.iloc[-1]
        moved = max(moved, row.geometry.length)
    assert moved > 1.0  # the flood carries bodies
    points = gpd.read_file(out / "debris.gpkg", layer="points")
    assert len(points) == len(csv)
    np.testing.assert_array_equal(points.geometry.x.to_numpy(), csv.x.to_numpy())
    impacts = gpd.read_file(out / "debris.gpkg", layer="impacts")
    assert len(impacts) == len(pd.read_csv(out / "impacts.csv"))
    assert {"normal_force", "impulse", "target"} <= set(impacts.columns)


def test_map_geotiffs_equal_maxima_nc(run):
    _, out = run
    if not (out / "maxima.nc").exists():
        pytest.skip("maxima.nc not written (arrives with the maxima merge)")
    import rasterio

    with xr.open_dataset(out / "maxima.nc") as mx, xr.open_dataset(out / "fields.nc") as f:
        for name in ("max_depth", "max_speed", "max_momentum_flux", "arrival_time"):
            with rasterio.open(out / f"{name}.tif") as r:
                assert r.crs.to_epsg() == 32610
                assert r.transform.c == pytest.approx(float(f.x[0]) - 0.5 * site.CELL)
                assert r.transform.f == pytest.approx(float(f.y[-1]) + 0.5 * site.CELL)
                assert r.transform.a == site.CELL and r.transform.e == -site.CELL
                np.testing.assert_array_equal(r.read(1)[::-1], mx[name].values)


def test_vtk_series_has_the_surface_and_one_mesh_per_body(run):
    case, out = run
    reader = pv.get_reader(out / "vtk" / "flotsim.pvd")
    with xr.open_dataset(out / "fields.nc") as ds:
        times = ds.time.values
        k = len(times) - 1
        level = ds.level.values[k]
        depth = ds.depth.values[k]
        names = list(ds.body.values)
        bx, by = ds.body_x.values[k], ds.body_y.values[k]
        draft, heading = ds.body_draft.values[k], ds.body_heading.values[k]
        x, y = ds.x.values, ds.y.values
    np.testing.assert_allclose(reader.time_values, times)
    reader.set_active_time_value(reader.time_values[-1])
    frame = reader.read()[0]
    water, bodies = frame["water"], frame["bodies"]
    assert water.dimensions[:2] == (x.size, y.size)
    np.testing.assert_array_equal(water.point_data["depth"], depth.ravel())
    np.testing.assert_array_equal(water.points[:, 2], level.ravel())
    assert bodies.n_blocks == len(names) == 203
    assert list(bodies.keys()) == names
    c = flotsim.load_case(case)
    for b in (0, 150, 202):
        mesh = bodies[names[b]]
        spec = c.spec.debris[b]
        j = int(np.argmin(np.abs(y - by[b])))
        i = int(np.argmin(np.abs(x - bx[b])))
        x0, x1, y0, y1, z0, z1 = mesh.bounds
        # true draft: the bottom at the local level minus the draft, the box's height
        assert z0 == pytest.approx(level[j, i] - draft[b], abs=1e-9)
        assert z1 - z0 == pytest.approx(spec.height, abs=1e-9)
        # true orientation: the plan extent of the rotated box
        ch, sh = abs(np.cos(heading[b])), abs(np.sin(heading[b]))
        assert x1 - x0 == pytest.approx(spec.length * ch + spec.width * sh, abs=1e-6)
        assert y1 - y0 == pytest.approx(spec.length * sh + spec.width * ch, abs=1e-6)
        assert 0.5 * (x0 + x1) == pytest.approx(bx[b], abs=1e-6)
