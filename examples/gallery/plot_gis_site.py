"""
A GIS site: buildings, a car park and the maximum depth
=======================================================

A small synthetic site in UTM zone 10 (EPSG:32610), written with rasterio and geopandas by
:mod:`flotsim.scenarios.gis_site`: a 1 m GeoTIFF DEM of a floodplain at +252 m cut by a
river channel, building footprints in a GeoPackage (one with a courtyard, one in two parts),
and a car park polygon where ``[[debris_source]]`` places 200 cars at random, without
overlap. A flood from the west runs for 60 s on 2 m cells (12,000 cells). The case file
names the files; flotsim reads them with the ``gis`` extra, and with ``[output] gis = true``
writes the maxima as GeoTIFFs and the debris tracks as ``debris.gpkg``, which open in QGIS.
"""

# %%
# Build the site and run it
# -------------------------
from pathlib import Path

import geopandas as gpd
import matplotlib.pyplot as plt
import pandas as pd
import rasterio

import flotsim
from flotsim.scenarios import gis_site

folder = Path("gallery-runs/gis-site")
folder.mkdir(parents=True, exist_ok=True)
case_file = gis_site.build(folder, end=60.0, extra="gis = true")
print(case_file.read_text().split("[[structures]]")[1].split("[[debris_source]]")[0])
result = flotsim.run(case_file, out=folder / "run", overwrite=True)
print(f"{result.debris['body'].nunique()} bodies, {result.summary['steps']} steps")

# %%
# The maximum depth (GeoTIFF) with the buildings and the cars' tracks
# -------------------------------------------------------------------
# ``max_depth.tif`` and ``debris.gpkg`` carry the site's CRS, like the inputs.
run = folder / "run"
buildings = gpd.read_file(folder / "buildings.gpkg", layer="buildings")
tracks = gpd.read_file(run / "debris.gpkg", layer="tracks")
with rasterio.open(run / "max_depth.tif") as src:
    depth = src.read(1, masked=True)
    extent = (src.bounds.left, src.bounds.right, src.bounds.bottom, src.bounds.top)
fig, ax = plt.subplots(figsize=(10, 5.4), layout="constrained")
im = ax.imshow(depth, extent=extent, cmap="Blues", vmin=0, vmax=2.5)
buildings.plot(ax=ax, facecolor="0.4", edgecolor="k")
tracks.plot(ax=ax, color="tab:red", linewidth=0.6)
fig.colorbar(im, ax=ax, label="maximum depth (m)", shrink=0.8)
ax.set(xlabel="easting (m)", ylabel="northing (m)", title="EPSG:32610")

# %%
# The same in pandas: how far the cars went
# -----------------------------------------
debris = pd.read_csv(run / "debris.csv")
start = debris.groupby("body").first()
end = debris.groupby("body").last()
moved = ((end["x"] - start["x"]) ** 2 + (end["y"] - start["y"]) ** 2) ** 0.5
print(moved.describe().round(2))
plt.show()
