"""A small synthetic site built with rasterio and geopandas, in UTM zone 10 (EPSG:32610):

- ``dem.tif``: a 1 m GeoTIFF DEM, offset by half a cell from the 2 m model grid (so it is
  resampled): a floodplain at +252 m sloping gently east, cut by a river channel at +250 m
  along x (y from 50 to 80 m);
- ``buildings.gpkg``: layer ``buildings`` with a plain block, a courtyard block (a polygon
  with a hole), a two-part multipolygon and two blocks sharing a wall; layer ``roads``
  (lines, for the wrong-geometry error);
- ``carpark.gpkg``: layer ``areas`` with the car park polygon (``kind = 'carpark'``) and a
  quay polygon (``kind = 'quay'``);
- ``containers.gpkg``: a point layer of three containers with attribute columns.

Coordinates below are local (m from the site origin ``X0, Y0``); :func:`utm` adds it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

X0, Y0 = 545_000.0, 4_180_000.0
CRS = "EPSG:32610"
#: model domain (local m) and cell size
DOMAIN_X = (0.0, 300.0)
DOMAIN_Y = (0.0, 160.0)
CELL = 2.0
CHANNEL_Y = (50.0, 80.0)
FLOODPLAIN_Z = 252.0
CHANNEL_Z = 250.0
SLOPE = 0.001  # floodplain and channel fall eastwards

BUILDINGS = {  # name -> (exterior, holes)
    "block": ([(120, 100), (140, 100), (140, 116), (120, 116)], []),
    "courtyard": ([(160, 96), (190, 96), (190, 126), (160, 126)],
                  [[(168, 104), (182, 104), (182, 118), (168, 118)]]),
    "west-half": ([(205, 100), (215, 100), (215, 112), (205, 112)], []),
    "east-half": ([(215, 100), (225, 100), (225, 112), (215, 112)], []),
}
#: a two-part building (one feature, a MultiPolygon)
TWIN = [[(240, 100), (250, 100), (250, 110), (240, 110)],
        [(240, 116), (250, 116), (250, 126), (240, 126)]]
CARPARK = [(100, 2), (250, 2), (250, 46), (100, 46)]
QUAY = [(20, 130), (60, 130), (60, 150), (20, 150)]


def utm(points) -> list[tuple[float, float]]:
    """Local coordinates (m) to UTM."""
    return [(X0 + x, Y0 + y) for x, y in points]


def bed(x_local: np.ndarray, y_local: np.ndarray) -> np.ndarray:
    """The DEM (m) at local coordinates."""
    in_channel = (y_local >= CHANNEL_Y[0]) & (y_local <= CHANNEL_Y[1])
    return np.where(in_channel, CHANNEL_Z, FLOODPLAIN_Z) - SLOPE * x_local


def write_dem(path: Path, crs: str = CRS, origin=(X0, Y0), extent=(310.0, 170.0),
              nodata_at=None) -> Path:
    """The DEM as a 1 m GeoTIFF covering the domain with a margin (half-cell offset)."""
    import rasterio
    from rasterio.transform import from_origin

    cell = 1.0
    nx, ny = int(extent[0] / cell), int(extent[1] / cell)
    left, bottom = origin[0] - 5.5, origin[1] - 5.5
    xc = left + (np.arange(nx) + 0.5) * cell - origin[0]
    yc = bottom + (np.arange(ny) + 0.5) * cell - origin[1]
    z = bed(xc[None, :], yc[:, None])
    if nodata_at is not None:
        i = int(np.argmin(np.abs(xc - nodata_at[0])))
        j = int(np.argmin(np.abs(yc - nodata_at[1])))
        z[j - 2:j + 3, i - 2:i + 3] = -9999.0
    with rasterio.open(path, "w", driver="GTiff", width=nx, height=ny, count=1,
                       dtype="float64", crs=crs, nodata=-9999.0,
                       transform=from_origin(left, bottom + ny * cell, cell, cell)) as ds:
        ds.write(z[::-1], 1)
    return path


def write_layers(folder: Path) -> None:
    """``buildings.gpkg``, ``carpark.gpkg`` and ``containers.gpkg`` in ``folder``."""
    import geopandas as gpd
    from shapely.geometry import LineString, MultiPolygon, Point, Polygon

    names, geoms = [], []
    for name, (ext, holes) in BUILDINGS.items():
        names.append(name)
        geoms.append(Polygon(utm(ext), [utm(h) for h in holes]))
    names.append("twin")
    geoms.append(MultiPolygon([Polygon(utm(p)) for p in TWIN]))
    gpd.GeoDataFrame({"name": names, "use": ["shop"] * len(names)}, geometry=geoms,
                     crs=CRS).to_file(folder / "buildings.gpkg", layer="buildings")
    gpd.GeoDataFrame({"name": ["main street"]},
                     geometry=[LineString(utm([(0, 90), (300, 90)]))],
                     crs=CRS).to_file(folder / "buildings.gpkg", layer="roads")
    gpd.GeoDataFrame({"kind": ["carpark", "quay"]},
                     geometry=[Polygon(utm(CARPARK)), Polygon(utm(QUAY))],
                     crs=CRS).to_file(folder / "carpark.gpkg", layer="areas")
    pts = [(30, 135), (40, 140), (50, 145)]
    gpd.GeoDataFrame({"shape": ["box", "box", "box"], "length": [6.0, 6.0, 12.0],
                      "heading": [0.0, 30.0, None]},
                     geometry=[Point(p) for p in utm(pts)],
                     crs=CRS).to_file(folder / "containers.gpkg", layer="containers")


def case_text(end: float = 30.0, extra: str = "") -> str:
    """The case file of the site: a flood from the west over the floodplain and the car
    park, with the buildings, 200 cars and three containers."""
    x0, x1 = X0 + DOMAIN_X[0], X0 + DOMAIN_X[1]
    y0, y1 = Y0 + DOMAIN_Y[0], Y0 + DOMAIN_Y[1]
    return f'''name = "gis-site"
[time]
end = {end}
output_interval = {end / 3}
gauge_interval = 0.5
[grid]
x = [{x0}, {x1}]
y = [{y0}, {y1}]
cell_size = {CELL}
[physics]
manning = 0.03
[bed]
file = "dem.tif"
[[initial]]
x = [{x0}, {X0 + 90.0}]
level = 253.0
[boundaries]
east = "open"
[[structures]]
file = "buildings.gpkg"
layer = "buildings"
name_field = "name"
[[debris_source]]
name = "car"
file = "carpark.gpkg"
layer = "areas"
where = "kind = 'carpark'"
count = 200
shape = "box"
length = [4.0, 4.8]
width = [1.7, 1.9]
height = 1.5
density = [90.0, 130.0]
heading = [80.0, 100.0]
seed = 7
spacing = 0.5
[[debris_source]]
name = "container"
file = "containers.gpkg"
width = 2.4
height = 2.6
density = 150.0
[output]
plots = false
{extra}'''


def build(folder: Path, end: float = 30.0, extra: str = "") -> Path:
    """Write the site's inputs and case file into ``folder``; returns the case file."""
    write_dem(folder / "dem.tif")
    write_layers(folder)
    case = folder / "site.toml"
    case.write_text(case_text(end, extra))
    return case
