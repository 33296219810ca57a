"""maxima.nc: per-cell maxima and arrival times against Ritter's dam break and against the
snapshots of fields.nc; the file layout; checkpointing of the tracker; the maps."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

import flotsim
from flotsim.analytic import ritter
from flotsim.case.load import loads
from flotsim.io.maxima import MAXIMA_VARIABLES

G = 9.81
H0 = 0.3
X0 = 4.0
BED = 250.0  # a river far above the datum
T_END = 1.0


def _dam_break(cell: float, end: float, output_interval: float, extra: str = "") -> str:
    return f"""
name = "maxima dam break"
[time]
end = {end}
output_interval = {output_interval}
gauge_interval = {output_interval}
[grid]
x = [0.0, 8.0]
y = [0.0, {3 * cell}]
cell_size = {cell}
[bed]
elevation = {BED}
[[initial]]
x = [0.0, {X0}]
level = {BED + H0}
[boundaries]
west = "wall"
east = "open"
[output]
plots = false
{extra}
"""


@pytest.fixture(scope="module")
def ritter_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("maxima_ritter")
    case = loads(_dam_break(0.01, T_END, T_END, "fields = false"))
    flotsim.run(case, out=out, overwrite=True)
    with xr.open_dataset(out / "maxima.nc") as ds:
        return ds.load()


def _at(ds: xr.Dataset, name: str, x: float) -> float:
    return float(ds[name].sel(x=x, method="nearest").isel(y=1))


@pytest.mark.parametrize("x", [4.3, 4.6, 5.0, 5.5, 6.0])
def test_max_depth_downstream_is_ritter_final_depth(ritter_run, x):
    # at a point downstream of the dam the Ritter depth only grows: its maximum is h(x, T)
    h_exact = float(ritter(np.array([x]), T_END, h0=H0, x0=X0)[0][0])
    # measured: within 0.6 mm (2e-3 h0) at dx = 1 cm
    assert _at(ritter_run, "max_depth", x) == pytest.approx(h_exact, abs=0.005 * H0)
    assert _at(ritter_run, "max_level", x) == pytest.approx(BED + h_exact, abs=0.005 * H0)
    assert _at(ritter_run, "time_of_max_depth", x) > 0.9 * T_END


@pytest.mark.parametrize("x", [1.0, 3.0, 3.9])
def test_max_depth_in_reservoir_is_initial_depth(ritter_run, x):
    assert _at(ritter_run, "max_depth", x) == pytest.approx(H0, abs=1e-9)
    assert _at(ritter_run, "arrival_time", x) == 0.0


@pytest.mark.parametrize("x", [5.0, 5.5, 6.0, 6.3])
def test_arrival_time_is_ritter(ritter_run, x):
    # Ritter: h = (2 c0 - xi)^2 / 9g with xi = (x - x0) / t reaches d at
    # t = (x - x0) / (2 c0 - 3 sqrt(g d))
    d = float(ritter_run.attrs["arrival_depth"])
    c0 = math.sqrt(G * H0)
    t_exact = (x - X0) / (2 * c0 - 3 * math.sqrt(G * d))
    # measured: 0.6-1.3 % late (the numerical front is smeared over a few cells)
    assert _at(ritter_run, "arrival_time", x) == pytest.approx(t_exact, rel=0.025)


@pytest.mark.parametrize("x", [4.3, 4.6])
def test_max_momentum_flux_is_ritter_peak(ritter_run, x):
    # h u^2 at a fixed point peaks at xi = c0 / 2, where it is g h0^2 / 4 (reached for
    # x - x0 < c0 T / 2); measured within 1.5e-5
    assert _at(ritter_run, "max_momentum_flux", x) == pytest.approx(G * H0**2 / 4, rel=1e-3)


@pytest.mark.parametrize("x", [2.5, 3.0, 3.5])
def test_max_speed_in_rarefaction_is_final_speed(ritter_run, x):
    # upstream of the dam the Ritter speed 2/3 (c0 + xi) grows with t: its maximum is u(x, T)
    u_exact = float(ritter(np.array([x]), T_END, h0=H0, x0=X0)[1][0])
    # measured within 3e-3 c0
    assert _at(ritter_run, "max_speed", x) == pytest.approx(u_exact, abs=0.01 * math.sqrt(G * H0))


def test_never_wet_cells_have_nan_arrival(ritter_run):
    far = ritter_run.sel(x=slice(7.7, None))
    assert np.all(np.isnan(far["arrival_time"]))
    assert np.all(np.isnan(far["time_of_max_depth"]))
    assert np.all(far["max_level"] == BED)


def test_layout_and_attributes(ritter_run):
    ds = ritter_run
    for name in MAXIMA_VARIABLES:
        assert ds[name].dims == ("y", "x")
        assert ds[name].dtype == np.float64
        assert "units" in ds[name].attrs and "long_name" in ds[name].attrs
    assert ds["x"].attrs["standard_name"] == "projection_x_coordinate"
    assert ds.attrs["Conventions"] == "CF-1.8"
    assert ds["max_momentum_flux"].attrs["units"] == "m3 s-2"


def test_maxima_equal_max_over_every_step_snapshot(tmp_path):
    # output times closer than the stable step: every step ends on a snapshot, so the
    # snapshots hold every state the tracker saw
    case = loads(_dam_break(0.05, 0.3, 0.002, "arrival_depth = 0.05"))
    r = flotsim.run(case, out=tmp_path, overwrite=True)
    assert r.summary["steps"] == 150
    f = r.fields
    with xr.open_dataset(tmp_path / "maxima.nc") as m:
        m = m.load()
    depth = f["depth"].values
    speed2 = f["u"].values ** 2 + f["v"].values ** 2
    np.testing.assert_allclose(m["max_depth"], depth.max(axis=0), rtol=0, atol=1e-13)
    np.testing.assert_allclose(m["max_level"], f["level"].values.max(axis=0), rtol=1e-14)
    np.testing.assert_allclose(m["max_speed"], np.sqrt(speed2.max(axis=0)), rtol=1e-12,
                               atol=1e-14)
    np.testing.assert_allclose(m["max_momentum_flux"], (depth * speed2).max(axis=0),
                               rtol=1e-12, atol=1e-14)
    t = f["time"].values
    wet = depth.max(axis=0) > 1e-6
    t_max = np.where(wet, t[np.argmax(depth, axis=0)], np.nan)
    np.testing.assert_array_equal(m["time_of_max_depth"], t_max)
    above = depth > 0.05
    arrival = np.where(above.any(axis=0), t[np.argmax(above, axis=0)], np.nan)
    np.testing.assert_array_equal(m["arrival_time"], arrival)
    assert np.isfinite(m["arrival_time"]).sum() > 20  # the front passed many cells


def test_maxima_in_the_step_hold_every_state_and_leave_the_flow_alone():
    """A 2D circular dam break on a bed at +250 m, stepped by a tracking model and an
    identical untracking one in lockstep: the flows agree bitwise, and the maxima raised
    inside the steps are the maxima over every step's state (computed here from the
    states themselves), so the skipping of chunks that cannot rise misses nothing."""
    from flotsim.grid import Grid
    from flotsim.swe.maxima import MaximaTracker
    from flotsim.swe.model import ShallowWaterModel

    grid = Grid(0.0, 40.0, 0.0, 30.0, 0.25)
    xx, yy = grid.centres()
    bed = BED + 0.01 * xx
    level = np.where((xx - 15.0) ** 2 + (yy - 14.0) ** 2 < 36.0, BED + 1.0, BED + 0.2)
    level = np.maximum(level, bed)  # dry land east of x = 20 m
    models = [ShallowWaterModel(grid, bed) for _ in range(2)]
    for m in models:
        m.set_state(level)
    tracker = MaximaTracker(models[0], arrival_depth=0.05)
    deepest = models[1].depth.copy()
    fastest = np.zeros_like(deepest)
    flux = np.zeros_like(deepest)
    for _ in range(60):
        dt = models[1].max_time_step(0.5)
        for m in models:
            m.time_step(dt)
        h = models[1].depth
        wet = h > models[1].parameters.dry_depth
        qx, qy = models[1].discharge
        q2 = qx ** 2 + qy ** 2
        f = np.where(wet, q2 / np.where(wet, h, 1.0), 0.0)
        np.maximum(deepest, h, out=deepest)
        np.maximum(fastest, f / np.where(wet, h, 1.0), out=fastest)
        np.maximum(flux, f, out=flux)
    np.testing.assert_array_equal(models[0].level, models[1].level)
    for tracked, untracked in zip(models[0].discharge, models[1].discharge, strict=True):
        np.testing.assert_array_equal(tracked, untracked)
    got = tracker.fields()
    np.testing.assert_array_equal(got["max_depth"], deepest)
    np.testing.assert_allclose(got["max_speed"] ** 2, fastest, rtol=1e-13, atol=0.0)
    np.testing.assert_allclose(got["max_momentum_flux"], flux, rtol=1e-13, atol=0.0)
    assert fastest.max() > 1.0 and (flux > 0.0).mean() > 0.3  # the flow spread and moved


@pytest.mark.parametrize("which", ["speed", "flux", "depth"])
def test_row_kernel_raises_a_rise_of_one_part_in_1e14(which):
    """The test that lets a chunk be skipped has no division; it must still see the
    smallest rise the exact comparison sees.  A row of 100 cells at their maxima, one of
    which is raised by a relative 1e-14 in one quantity only: exactly that maximum moves,
    to the exact value, and the times of other cells are not written."""
    from flotsim.swe.kernels import raise_maxima_row

    n = 100
    rng = np.random.default_rng(3)
    z = np.full(n, 250.0)
    h = rng.uniform(0.1, 2.0, n)
    e = z + h
    h = e - z  # as the kernel sees it
    a = rng.uniform(-1.0, 1.0, n)
    b = rng.uniform(-1.0, 1.0, n)
    mh, ms2, mf = h.copy(), np.zeros(n), np.zeros(n)
    tm, ar = np.zeros(n), np.zeros(n)
    raise_maxima_row(e, z, a, b, mh, ms2, mf, tm, ar, 0.0, 1e-6, 0.01)  # the state itself
    exact = {"depth": mh.copy(), "speed": ms2.copy(), "flux": mf.copy()}
    k = 57
    target = {"depth": mh, "speed": ms2, "flux": mf}[which]
    target[k] = exact[which][k] * (1.0 - 1e-14)
    tm[:] = -1.0
    raise_maxima_row(e, z, a, b, mh, ms2, mf, tm, ar, 9.0, 1e-6, 0.01)
    assert target[k] == exact[which][k]
    for name, got in (("depth", mh), ("speed", ms2), ("flux", mf)):
        np.testing.assert_array_equal(got, exact[name])
    assert (tm == -1.0).sum() == n - (which == "depth") and (tm[k] == 9.0) == (which == "depth")


def test_maxima_can_be_switched_off_and_1d_has_profiles(tmp_path):
    case = loads(_dam_break(0.05, 0.1, 0.1, "maxima = false"))
    flotsim.run(case, out=tmp_path / "off", overwrite=True)
    assert not (tmp_path / "off" / "maxima.nc").exists()
    text = _dam_break(0.05, 0.1, 0.1).replace("y = [0.0, 0.15", "# y = [0.0, 0.15")
    flotsim.run(loads(text), out=tmp_path / "1d", overwrite=True)
    with xr.open_dataset(tmp_path / "1d" / "maxima.nc") as ds:
        assert ds["max_depth"].dims == ("x",)
        assert float(ds["max_depth"].max()) == pytest.approx(H0)


def test_tracker_checkpoint_round_trip():
    from flotsim.api import build_model
    from flotsim.swe.maxima import MaximaTracker

    case = loads(_dam_break(0.05, 0.3, 0.3))
    model = build_model(case)
    tracker = MaximaTracker(model, 0.02)
    for _ in range(20):
        model.time_step(model.max_time_step(0.5))
    state = tracker.checkpoint_state()
    again = MaximaTracker(build_model(case), 0.5)
    again.restore_state(state)
    assert again.arrival_depth == 0.02
    for name, a in tracker.fields().items():
        np.testing.assert_array_equal(again.fields()[name], a)
    state["max_depth"][:] = 99.0  # a copy: the tracker keeps its own arrays
    assert tracker.arrays["max_depth"].max() < 1.0


def test_maxima_maps(tmp_path):
    from flotsim.plotting import plot_maxima

    case = loads(_dam_break(0.05, 0.2, 0.2))
    flotsim.run(case, out=tmp_path, overwrite=True)
    paths = plot_maxima(tmp_path)
    assert [p.name for p in paths] == ["max_depth.png", "arrival_time.png"]
    assert all(p.stat().st_size > 5000 for p in paths)
