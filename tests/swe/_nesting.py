"""A nested pair of runs for the tests: an outer run of a sloping basin with its west side
200 m farther out, and inner runs forced along their west side by stations the outer run
wrote (``[[gauge_lines]]`` -> ``gauges.csv``), or by its ``fields.nc`` (every 2.5 s)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from flotsim.api import run
from flotsim.case.load import loads

AMPLITUDE = 0.2  # m
PERIOD = 40.0  # s
END = 50.0  # s
DX = 10.0  # m
#: the outer run's gauges along the inner west side's ghost-cell centres (x = -5 m)
STATION_ROW = "w"

CASE = """
[time]
end = {end}
output_interval = {interval}
gauge_interval = 0.25
[grid]
x = [{x0}, 600.0]
y = [0.0, 410.0]
cell_size = {dx}
[bed]
file = "{bed}"
[[initial]]
level = {still}
[boundaries]
west = {west}
east = {{ type = "wave", level = {still} }}
[output]
plots = false
maxima = false
"""


def write_bed(folder: Path, base: float) -> Path:
    """A raster bed ``z = base + 0.02 x + 0.01 y`` (m) covering both runs."""
    xs = np.arange(-300.0, 700.0, 5.0) + 2.5
    ys = np.arange(-100.0, 510.0, 5.0) + 2.5
    z = base + 0.02 * xs[None, :] + 0.01 * ys[:, None]
    path = folder / "bed.asc"
    lines = [f"ncols {xs.size}", f"nrows {ys.size}", "xllcorner -300", "yllcorner -100",
             "cellsize 5"] + [" ".join(f"{v:.6f}" for v in row) for row in z[::-1]]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_offshore(folder: Path, theta: float, still: float, depth: float) -> Path:
    """The outer run's forcing: a line (time, y) of a wave entering at ``theta`` degrees."""
    t = np.arange(0.0, END + 1.0, 0.25)
    y = np.arange(0.0, 411.0, 5.0)
    c0 = np.sqrt(9.81 * depth)
    phase = t[:, None] - y[None, :] * np.sin(np.radians(theta)) / c0
    eta = AMPLITUDE * np.sin(2 * np.pi * phase / PERIOD) * np.clip(t / PERIOD, 0, 1)[:, None]
    ds = xr.Dataset({"eta": (("time", "y"), still + eta)},
                    coords={"time": ("time", t, {"units": "s"}), "y": y})
    path = folder / "offshore.nc"
    ds.to_netcdf(path)
    return path


class Nest:
    """The outer run of a case (made on construction) and inner runs forced from it."""

    def __init__(self, folder: Path, theta: float, base: float = -30.0):
        self.folder = folder
        self.still = base + 30.0
        self.bed = write_bed(folder, base)
        write_offshore(folder, theta, self.still, 34.0)
        self.outer_text = CASE.format(
            end=END, x0=-200.0, dx=DX, bed=self.bed, still=self.still, interval=2.5,
            west=f'{{ type = "wave", file = "offshore.nc", variable = "eta", '
                 f'still_level = {self.still} }}') + f"""
[[gauge_lines]]
name = "{STATION_ROW}"
from = [-5.0, 5.0]
to = [-5.0, 405.0]
spacing = 10.0
"""
        run(loads(self.outer_text, base_dir=folder, source="outer"), folder / "outer",
            overwrite=True)
        with xr.open_dataset(folder / "outer" / "fields.nc") as ds:
            self.outer = ds.load()

    def stations(self, n: int) -> str:
        """A gauges.csv of ``n`` of the outer stations, evenly spaced (with the outer run's
        case.toml beside it): its path relative to the folder."""
        step = 400.0 / (n - 1)
        keep = [f"{STATION_ROW}-{int(round(k * step / DX)) + 1}" for k in range(n)]
        table = pd.read_csv(self.folder / "outer" / "gauges.csv")
        sub = self.folder / f"stations{n}"
        sub.mkdir(exist_ok=True)
        table[table.gauge.isin(keep)].to_csv(sub / "gauges.csv", index=False)
        (sub / "case.toml").write_text(self.outer_text)
        return f"stations{n}/gauges.csv"

    def inner(self, west: str, name: str) -> xr.Dataset:
        """The inner run (x from 0 m) with the west side ``west``: its fields."""
        text = CASE.format(end=END, x0=0.0, dx=DX, bed=self.bed, still=self.still, west=west,
                           interval=10.0)
        run(loads(text, base_dir=self.folder, source=name), self.folder / name,
            overwrite=True)
        with xr.open_dataset(self.folder / name / "fields.nc") as ds:
            return ds.load()

    def error(self, inner: xr.Dataset) -> tuple[float, float]:
        """Largest and RMS difference of the inner run's levels from the outer run's on the
        inner cells, over the fields after t = 0, relative to the amplitude."""
        outer = self.outer.level.sel(x=inner.x, method="nearest").sel(time=inner.time)
        assert np.allclose(outer.x, inner.x)
        d = np.abs(inner.level.values - outer.values)[1:]
        return float(d.max()) / AMPLITUDE, float(np.sqrt(np.mean(d**2))) / AMPLITUDE
