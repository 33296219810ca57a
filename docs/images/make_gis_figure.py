"""The README's "from GIS data" picture: the synthetic site of ``tests/gis/site.py`` run for
60 s, its maximum depth and the debris tracks.

Run from the repository root: ``python docs/images/make_gis_figure.py [OUT_DIR]``.  The maximum
depth is the maximum over the 1 s records of ``fields.nc`` (``maxima.nc``, tracked at every
step, replaces it where the maxima writer is merged: then ``max_depth.tif`` is drawn).
"""

from __future__ import annotations

import sys
from pathlib import Path

import geopandas as gpd
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from flotsim.cli import main  # noqa: E402
from flotsim.scenarios import gis_site as site  # noqa: E402


def figure(out_dir: Path) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    case = site.build(out_dir, end=60.0, extra="gis = true")
    text = case.read_text().replace("output_interval = 20.0", "output_interval = 1.0")
    case.write_text(text)
    run = out_dir / "run"
    assert main(["run", str(case), "--out", str(run), "--overwrite", "--quiet",
                 "--no-plots"]) == 0
    with xr.open_dataset(run / "fields.nc") as ds:
        x, y = ds.x.values - site.X0, ds.y.values - site.Y0
        hmax = ds.depth.max("time").values
    hmax = np.where(hmax > 0.01, hmax, np.nan)
    buildings = gpd.read_file(out_dir / "buildings.gpkg", layer="buildings")
    tracks = gpd.read_file(run / "debris.gpkg", layer="tracks")
    fig, ax = plt.subplots(figsize=(9, 5.2))
    im = ax.pcolormesh(x, y, hmax, cmap="Blues", vmin=0.0, vmax=3.0, shading="nearest")
    fig.colorbar(im, ax=ax, label="maximum depth (m)", shrink=0.8)
    buildings.translate(-site.X0, -site.Y0).plot(ax=ax, color="0.35", edgecolor="k")
    for geom in tracks.geometry.translate(-site.X0, -site.Y0):
        xy = np.asarray(geom.coords)
        ax.plot(xy[:, 0], xy[:, 1], color="tab:red", lw=0.7)
        ax.plot(xy[-1, 0], xy[-1, 1], "o", color="tab:red", ms=1.5)
    ax.set_aspect("equal")
    ax.set_xlim(0, 300)
    ax.set_ylim(0, 160)
    ax.set_xlabel(f"easting - {site.X0:.0f} m (EPSG:32610)")
    ax.set_ylabel(f"northing - {site.Y0:.0f} m")
    ax.set_title("GIS site: maximum depth over 60 s (from fields.nc, 1 s records), "
                 "buildings and 203 debris tracks", fontsize=9)
    path = Path(__file__).parent / "gis-site.png"
    fig.savefig(path, dpi=110, bbox_inches="tight")
    return path


if __name__ == "__main__":
    print(figure(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("flotsim-out/gis-site")))
