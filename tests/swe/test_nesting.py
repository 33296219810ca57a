"""Sides forced from another run (issue 30): a wave over a sloping bed through a west side
forced by stations of a larger run matches that run within the interpolation error,
converges as the stations get closer, and lets outgoing waves leave."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from flotsim.api import build_model
from flotsim.case.load import loads
from flotsim.validation.core import run_to

from ._nesting import AMPLITUDE, Nest


@pytest.fixture(scope="module")
def plane(tmp_path_factory):
    return Nest(tmp_path_factory.mktemp("plane"), theta=0.0)


@pytest.fixture(scope="module")
def oblique(tmp_path_factory):
    return Nest(tmp_path_factory.mktemp("oblique"), theta=30.0)


def _west(stations: str, still: float, velocity: bool = True) -> str:
    vel = ', u = "u", v = "v"' if velocity else ""
    return (f'{{ type = "wave", file = "{stations}", variable = "level"{vel}, '
            f"still_level = {still} }}")


@pytest.mark.parametrize("velocity", [True, False])
def test_a_plane_wave_through_5_stations_matches_the_large_run(plane, velocity):
    """Normal incidence over a bed sloping in x and y: the nested run's levels are within
    5 % of the amplitude of the large run's everywhere (1.2 % RMS) over 50 s (1.25 periods
    in), with or without the stations' velocities."""
    inner = plane.inner(_west(plane.stations(5), plane.still, velocity), f"in5{velocity}")
    worst, rms = plane.error(inner)
    assert worst < 0.05 and rms < 0.012, (worst, rms)


def test_an_oblique_wave_converges_at_second_order_as_the_stations_get_closer(oblique):
    """30 degrees: the difference from a run forced at every cell (41 stations) falls as the
    square of the station spacing (200, 100, 50 m): orders above 1.7; with 5 or more
    stations the large run is matched within 5 % of the amplitude, with 3 it is not."""
    dense = oblique.inner(_west(oblique.stations(41), oblique.still), "in41")
    rms = []
    for n in (3, 5, 9):
        inner = oblique.inner(_west(oblique.stations(n), oblique.still), f"in{n}")
        d = (inner.level.values - dense.level.values)[1:]
        rms.append(float(np.sqrt(np.mean(d**2))) / AMPLITUDE)
        worst, _ = oblique.error(inner)
        assert (worst < 0.05) == (n >= 5), (n, worst)
    orders = [math.log2(a / b) for a, b in zip(rms, rms[1:], strict=False)]
    assert min(orders) > 1.7, (rms, orders)


def test_a_grid_file_forces_the_side_like_the_stations(oblique, tmp_path):
    """The outer run's own fields.nc (a grid, every 2.5 s) as the file: the large run is
    matched within 7 % of the amplitude (the time interpolation of 2.5 s frames of a 40 s
    wave adds about 2 %)."""
    inner = oblique.inner('{ type = "wave", file = "outer/fields.nc", variable = "level", '
                          f'u = "u", v = "v", still_level = {oblique.still} }}', "ingrid")
    worst, _ = oblique.error(inner)
    assert worst < 0.07, worst


@pytest.mark.parametrize("base", [250.0, -30.0])
def test_outgoing_waves_leave_through_a_side_forced_at_rest(tmp_path, base):
    """A hump leaving through a west side forced by two stations at rest (level and zero
    velocity): under 2 % of it is reflected, and the mass balance closes."""
    still = base + 30.0
    t = np.array([0.0, 1000.0])
    ds = xr.Dataset({"eta": (("time", "station"), np.full((2, 2), still)),
                     "u": (("time", "station"), np.zeros((2, 2))),
                     "v": (("time", "station"), np.zeros((2, 2))),
                     "x": ("station", [-50.0, -50.0]), "y": ("station", [0.0, 400.0])},
                    coords={"time": ("time", t, {"units": "s"})})
    ds.to_netcdf(tmp_path / "rest.nc")
    case = loads(f"""
[time]
end = 700.0
[grid]
x = [0.0, 20000.0]
y = [0.0, 400.0]
cell_size = 100.0
[bed]
elevation = {base}
[[initial]]
level = {still}
[boundaries]
west = {{ type = "wave", file = "rest.nc", variable = "eta", u = "u", v = "v" }}
""", base_dir=tmp_path)
    flow = build_model(case)
    x = flow.grid.x
    eta = 0.1 * np.exp(-(((x - 6000.0) / 1000.0) ** 2))
    u = -2.0 * (np.sqrt(9.81 * (30.0 + eta)) - np.sqrt(9.81 * 30.0))
    ny = flow.grid.ny
    flow.set_state(np.tile(still + eta, (ny, 1)), np.tile(u, (ny, 1)))
    v0 = flow.volume
    run_to(flow, 700.0, 0.8)
    assert np.max(np.abs(flow.level - still)) / 0.1 < 0.02
    assert abs(flow.volume + flow.boundary_outflow - v0) <= 1e-10 * v0
    assert flow.boundary_outflow > 0.0
