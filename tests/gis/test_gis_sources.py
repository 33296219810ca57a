"""``[[debris_source]]`` generators and ``[[structures]] file``, checked on the expanded case
(no run): no overlap, inside the area, sizes within the ranges, reproducible, clear errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("geopandas")
shapely = pytest.importorskip("shapely")

from shapely.geometry import Polygon  # noqa: E402

import flotsim  # noqa: E402
from flotsim.case.sources import _footprint  # noqa: E402
from flotsim.errors import CaseError  # noqa: E402
from flotsim.scenarios import gis_site as site  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("layers")
    site.write_dem(folder / "dem.tif")
    site.write_layers(folder)
    return folder


def _case(folder: Path, text: str, name: str = "case.toml"):
    path = folder / name
    path.write_text(text)
    return flotsim.load_case(path)


def _footprints(bodies) -> list:
    out = []
    for b in bodies:
        dims = np.array([b.length, b.width, b.height])
        out.append(_footprint("box", dims, b.x, b.y, np.radians(b.heading)))
    return out


def test_200_cars_in_the_car_park(folder):
    case = site.build(folder, end=1.0)
    spec = flotsim.load_case(case).spec
    cars = [b for b in spec.debris if b.name.startswith("car-")]
    assert len(cars) == 200
    area = Polygon(site.utm(site.CARPARK))
    feet = _footprints(cars)
    # inside the area, footprint and contact capsule together
    assert all(area.contains(f) for f in feet)
    # no two overlap, and the given spacing (0.5 m) is kept
    tree = shapely.STRtree(feet)
    for k, f in enumerate(feet):
        near = [i for i in tree.query(f.buffer(0.5 - 1e-9)) if i != k]
        assert all(f.distance(feet[i]) >= 0.5 - 1e-9 for i in near)
    # the ranges of the section, and spread over them
    for key, lo, hi in (("length", 4.0, 4.8), ("width", 1.7, 1.9), ("density", 90.0, 130.0),
                        ("heading", 80.0, 100.0)):
        v = np.array([getattr(b, key) for b in cars])
        assert v.min() >= lo and v.max() <= hi, key
        assert v.max() - v.min() > 0.8 * (hi - lo), key
    assert all(b.height == 1.5 and b.shape == "box" for b in cars)
    # the whole car park is used, not one corner of it
    xs = np.array([b.x for b in cars]) - site.X0
    assert xs.min() < 110.0 and xs.max() > 240.0


def test_same_seed_same_bodies_other_seed_other_bodies(folder):
    text = site.case_text(1.0)
    a = _case(folder, text, "a.toml").spec.debris
    b = _case(folder, text, "b.toml").spec.debris
    c = _case(folder, text.replace("seed = 7", "seed = 8"), "c.toml").spec.debris
    assert [(d.x, d.y, d.length) for d in a] == [(d.x, d.y, d.length) for d in b]
    assert a[0].x != c[0].x


def _generator(body: str, polygon: str = "[[0.0, 0.0], [20.0, 0.0], [20.0, 10.0], "
               "[0.0, 10.0]]") -> str:
    return f"""[time]
end = 1.0
[grid]
x = [0.0, 40.0]
y = [0.0, 20.0]
cell_size = 1.0
[[debris_source]]
name = "log"
polygon = {polygon}
{body}
"""


def test_random_headings_discs_and_cylinders_in_a_plain_polygon(folder):
    spec = _case(folder, _generator('count = 40\nshape = "cylinder"\nlength = [2.0, 3.0]\n'
                                    'radius = 0.15\ndensity = 600.0\nheading = "random"\n'
                                    'seed = 3')).spec
    h = np.array([b.heading for b in spec.debris])
    assert len(h) == 40 and h.min() >= 0.0 and h.max() < 360.0 and np.ptp(h) > 270.0
    assert [b.name for b in spec.debris][:2] == ["log-1", "log-2"]
    spec = _case(folder, _generator('count = 30\nshape = "disc"\nradius = [0.3, 0.5]\n'
                                    'thickness = 0.2\ndensity = 500.0')).spec
    r = np.array([b.radius for b in spec.debris])
    assert r.min() >= 0.3 and r.max() <= 0.5
    for b in spec.debris:  # discs inside the 20 x 10 m polygon
        assert b.radius <= b.x <= 20.0 - b.radius and b.radius <= b.y <= 10.0 - b.radius


def test_bodies_that_cannot_fit_are_an_error(folder):
    with pytest.raises(CaseError, match=r"debris_source\[0\].count: .*could place only \d+ of "
                       r"the 100 bodies of source 'log'"):
        _case(folder, _generator('count = 100\nshape = "box"\nlength = 4.0\nwidth = 2.0\n'
                                 'height = 1.0\ndensity = 300.0'))


def test_generated_bodies_avoid_structures(folder):
    text = _generator('count = 25\nshape = "box"\nlength = 1.0\nwidth = 1.0\nheight = 0.5\n'
                      'density = 300.0') + """[[structures]]
name = "kiosk"
polygon = [[5.0, 2.0], [15.0, 2.0], [15.0, 8.0], [5.0, 8.0]]
"""
    spec = _case(folder, text).spec
    kiosk = Polygon(spec.structures[0].polygon)
    assert all(not kiosk.intersects(f) for f in _footprints(spec.debris))


def test_structures_from_a_layer_with_where_and_default_names(folder):
    text = f"""[time]
end = 1.0
[grid]
x = [{site.X0}, {site.X0 + 300.0}]
y = [{site.Y0}, {site.Y0 + 160.0}]
cell_size = 2.0
crs = "EPSG:32610"
[[structures]]
file = "buildings.gpkg"
layer = "buildings"
where = "name IN ('block', 'courtyard')"
"""
    spec = _case(folder, text).spec
    assert [s.name for s in spec.structures] == ["buildings-1", "buildings-2"]
    court = Polygon(spec.structures[1].polygon)
    # the hole survives as a zero-width cut: the ring's area is the polygon's, grown by
    # 1 % of a cell (2 cm) on every wall
    assert court.area == pytest.approx(30.04**2 - 13.96**2, rel=1e-9)
    labels = flotsim.build_model(flotsim.load_case(folder / "case.toml")).labels
    assert (labels == 2).sum() == pytest.approx((30 * 30 - 14 * 14) / 4.0, rel=0.1)
