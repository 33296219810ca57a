"""Bad GIS input: exit code 2, one ``error:`` line naming the key, nothing written."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

pytest.importorskip("rasterio")
gpd = pytest.importorskip("geopandas")

from flotsim.cli import main  # noqa: E402
from flotsim.scenarios import gis_site as site  # noqa: E402

pytestmark = [pytest.mark.filterwarnings("ignore::PendingDeprecationWarning"),
              pytest.mark.filterwarnings("ignore:'crs' was not provided:UserWarning")]


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("bad")
    site.build(folder, end=1.0)
    return folder


def _run(folder: Path, text: str, capsys, name: str) -> tuple[int, str, Path]:
    case = folder / f"{name}.toml"
    case.write_text(text)
    out = folder / f"out-{name}"
    rc = main(["run", str(case), "--out", str(out), "--quiet", "--no-plots"])
    return rc, capsys.readouterr().err, out


def _assert_error(rc: int, err: str, out: Path, *words: str) -> None:
    assert rc == 2, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert not out.exists(), "nothing is written for a bad case"


def _no_crs_layer(folder: Path) -> None:
    from shapely.geometry import Polygon

    gpd.GeoDataFrame({"name": ["a"]}, geometry=[Polygon(site.utm(site.CARPARK))]).to_file(
        folder / "nocrs.shp")  # a shapefile without .prj
    gpd.GeoDataFrame({"name": ["a"]}, geometry=[Polygon(site.utm(site.CARPARK))]).to_file(
        folder / "utm-as-degrees.geojson", driver="GeoJSON")  # GeoJSON means WGS84


def _far_dem(folder: Path) -> None:
    # a DEM in UTM zone 11 around a point 100 km away from the site
    site.write_dem(folder / "far.tif", crs="EPSG:32611", origin=(300_000.0, 4_180_000.0))


@pytest.mark.parametrize("name, edit, words", [
    ("missing-layer", ('layer = "buildings"', 'layer = "houses"'),
     ("structures[0].layer", "layer 'houses' is not in", "layers: buildings, roads")),
    ("wrong-geometry", ('layer = "buildings"', 'layer = "roads"'),
     ("structures[0].file", "LineString", "polygons")),
    ("no-crs", ('file = "buildings.gpkg"\nlayer = "buildings"', 'file = "nocrs.shp"'),
     ("structures[0].file", "has no CRS")),
    ("wrong-crs", ('file = "buildings.gpkg"\nlayer = "buildings"',
                   'file = "utm-as-degrees.geojson"'),
     ("structures[0].file", "cannot reproject", "EPSG:4326")),
    ("degrees", ("cell_size = 2.0", 'cell_size = 2.0\ncrs = "EPSG:4326"'),
     ("grid.crs", "needs a projected CRS in metres")),
    ("feet", ("cell_size = 2.0", 'cell_size = 2.0\ncrs = "EPSG:2227"'),
     ("grid.crs", "needs a projected CRS in metres")),
    ("far-raster", ('cell_size = 2.0\n[physics]\nmanning = 0.03\n[bed]\nfile = "dem.tif"',
                    'cell_size = 2.0\ncrs = "EPSG:32610"\n[physics]\nmanning = 0.03\n[bed]\n'
                    'file = "far.tif"'),
     ("bed.file", "does not cover the domain", "in its own CRS")),
    ("bad-where", ("where = \"kind = 'carpark'\"", 'where = "colour = 1"'),
     ("debris_source[0].where", "cannot read")),
    ("no-field", ('name_field = "name"', 'name_field = "owner"'),
     ("structures[0].name_field", "no attribute 'owner'")),
    ("point-layer-for-area", ('file = "carpark.gpkg"\nlayer = "areas"\nwhere = "kind = '
                              '\'carpark\'"', 'file = "containers.gpkg"'),
     ("debris_source[0].file", "Point", "polygons")),
])
def test_bad_gis_input(folder, capsys, name, edit, words):
    _no_crs_layer(folder)
    _far_dem(folder)
    old, new = edit
    text = site.case_text(1.0)
    assert old in text
    rc, err, out = _run(folder, text.replace(old, new, 1), capsys, name)
    _assert_error(rc, err, out, *words)


def test_dem_in_degrees(folder, capsys):
    site.write_dem(folder / "geo.tif", crs="EPSG:4326")
    text = site.case_text(1.0).replace('file = "dem.tif"', 'file = "geo.tif"')
    rc, err, out = _run(folder, text, capsys, "geo-dem")
    _assert_error(rc, err, out, "bed.file", "geographic", "needs a projected CRS in metres")


def test_nodata_in_the_dem(folder, capsys):
    site.write_dem(folder / "holes.tif", nodata_at=(150.0, 60.0))
    text = site.case_text(1.0).replace('file = "dem.tif"', 'file = "holes.tif"')
    rc, err, out = _run(folder, text, capsys, "holes")
    _assert_error(rc, err, out, "bed.file", "no data", "first at x = 5451")


def test_gis_output_without_a_crs(folder, capsys):
    text = """[time]
end = 0.1
[grid]
x = [0.0, 10.0]
y = [0.0, 5.0]
cell_size = 1.0
[output]
gis = true
"""
    rc, err, out = _run(folder, text, capsys, "gis-no-crs")
    _assert_error(rc, err, out, "output.gis", "coordinate system")


def test_a_gis_key_without_the_extra_names_it(folder, capsys, monkeypatch):
    for module in ("rasterio", "geopandas", "pyogrio", "pyproj"):
        monkeypatch.setitem(sys.modules, module, None)  # import fails as if not installed
    rc, err, out = _run(folder, site.case_text(1.0), capsys, "no-extra")
    _assert_error(rc, err, out, "needs", "flotsim[gis]")
