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
from flotsim.swe.kernels.update import DEPTH_RESOLUTION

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
    # the time of the maximum: the last step whose depth rose more than DEPTH_RESOLUTION
    # above the depth at the time recorded before
    t_max = np.full(depth.shape[1:], np.nan)
    at_t_max = np.full(depth.shape[1:], -1.0)
    for k in range(len(t)):
        moved = depth[k] > at_t_max + DEPTH_RESOLUTION
        t_max[moved] = t[k]
        at_t_max[moved] = depth[k][moved]
    t_max[~wet] = np.nan
    np.testing.assert_array_equal(m["time_of_max_depth"], t_max)
    got = np.argmax(t[:, None, None] == m["time_of_max_depth"].values[None], axis=0)
    depth_then = np.take_along_axis(depth, got[None], axis=0)[0]
    assert np.all(depth_then[wet] >= depth.max(axis=0)[wet] - DEPTH_RESOLUTION)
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
    tm, htm, ar = np.zeros(n), h.copy(), np.zeros(n)
    raise_maxima_row(e, z, a, b, mh, ms2, mf, tm, htm, ar, 0.0, 1e-6, 0.01)  # the state
    exact = {"depth": mh.copy(), "speed": ms2.copy(), "flux": mf.copy()}
    k = 57
    target = {"depth": mh, "speed": ms2, "flux": mf}[which]
    target[k] = exact[which][k] * (1.0 - 1e-14)
    tm[:] = -1.0
    raise_maxima_row(e, z, a, b, mh, ms2, mf, tm, htm, ar, 9.0, 1e-6, 0.01)
    assert target[k] == exact[which][k]
    for name, got in (("depth", mh), ("speed", ms2), ("flux", mf)):
        np.testing.assert_array_equal(got, exact[name])
    # a depth rise of 1e-14 m is far below DEPTH_RESOLUTION: no time is written
    assert (tm == -1.0).all()


def test_round_off_rises_do_not_move_the_time_of_the_maximum_depth():
    """The depth of a cell rising in steps (bed at +250 m, depth 1.3 m): rises of one unit
    in the last place of the level (round-off in still water) move the maximum depth but not
    its time; a rise of 2e-9 m moves both; a slow rise of 0.6e-9 m a step moves the time
    every second step, so that the depth at the recorded time stays within
    DEPTH_RESOLUTION of the maximum."""
    from flotsim.swe.kernels import raise_maxima_row

    z = np.array([250.0])
    e = z + 1.3
    q = np.zeros(1)
    mh, ms2, mf, tm, htm, ar = (np.array([v]) for v in (-1.0, 0.0, 0.0, np.nan, -1.0, np.nan))

    def step(level, t):
        e[0] = level
        raise_maxima_row(e, z, q, q, mh, ms2, mf, tm, htm, ar, t, 1e-6, 0.01)

    step(e[0], 0.0)
    assert tm[0] == 0.0 and ar[0] == 0.0
    for k in range(1, 4):  # one ulp of 251.3 m (5.7e-14 m) a step
        step(np.nextafter(e[0], np.inf), float(k))
    assert mh[0] > 1.3 and mh[0] - 1.3 < 1e-12 and tm[0] == 0.0
    step(e[0] + 2e-9, 4.0)
    assert tm[0] == 4.0 and htm[0] == mh[0]
    times = []
    for k in range(5, 11):
        step(e[0] + 0.6e-9, float(k))
        times.append(tm[0])
        assert mh[0] - htm[0] <= DEPTH_RESOLUTION
    assert times == [4.0, 6.0, 6.0, 8.0, 8.0, 10.0]


def test_still_water_keeps_its_time_of_max_depth_while_a_wave_runs_elsewhere():
    """A lake at rest over a bumpy bed at +250 m with a dam break in one corner, for 2 s.
    Ahead of the wave the step's stencil carries round-off (a rise of one unit in the last
    place of the level) a cell or two a step, faster than the water: there the maximum depth
    moves by less than 1e-12 m, and its time must stay the start of the run, as it does
    where nothing moved at all; where the wave ran, the time moves."""
    from flotsim.grid import Grid
    from flotsim.swe.maxima import MaximaTracker
    from flotsim.swe.model import ShallowWaterModel

    grid = Grid(0.0, 60.0, 0.0, 40.0, 0.5)
    xx, yy = grid.centres()
    bed = BED + 0.3 * np.sin(0.7 * xx) * np.cos(0.9 * yy) + 0.2 * np.sin(1.3 * yy + 0.4)
    level = np.where((xx < 8.0) & (yy < 8.0), BED + 3.0, BED + 1.0)
    model = ShallowWaterModel(grid, bed)
    model.set_state(level)
    start = model.depth.copy()
    tracker = MaximaTracker(model)
    while model.time < 2.0:
        model.time_step(model.max_time_step(0.5))
    got = tracker.fields()
    rise = got["max_depth"] - start
    t_max = got["time_of_max_depth"]
    tiny = (rise > 0.0) & (rise < 1e-12)
    assert tiny.sum() > 50  # round-off did raise the maximum depth of these cells ...
    assert np.all(t_max[tiny] == 0.0)  # ... but not its time
    assert np.all(t_max[rise == 0.0] == 0.0)
    assert (rise > 0.1).sum() > 100 and np.all(t_max[rise > 0.1] > 0.0)  # the wave did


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
    # a checkpoint from before depth_at_time_of_max was tracked: the maximum depth stands in
    older = {k: v for k, v in state.items() if k != "depth_at_time_of_max"}
    again.restore_state(older)
    np.testing.assert_array_equal(again.arrays["depth_at_time_of_max"],
                                  tracker.arrays["max_depth"])
    state["max_depth"][:] = 99.0  # a copy: the tracker keeps its own arrays
    assert tracker.arrays["max_depth"].max() < 1.0


def test_maxima_maps(tmp_path):
    from flotsim.plotting import plot_maxima

    case = loads(_dam_break(0.05, 0.2, 0.2))
    flotsim.run(case, out=tmp_path, overwrite=True)
    paths = plot_maxima(tmp_path)
    assert [p.name for p in paths] == ["max_depth.png", "arrival_time.png"]
    assert all(p.stat().st_size > 5000 for p in paths)
