"""Time series outputs shorten no step (issue 28): gauges are interpolated in time between
the states around each output time, the steps land only on fields.nc times and the end, and
summary.json reports the range of the stable (CFL) steps.

Written from the physics: the steps of a run do not depend on its gauge interval; the
interpolated gauge series of a smooth simple wave over a bed at +250 m is as close to the
exact solution as the series of a run whose steps land on every gauge time (closer, in fact:
shortened steps run at a lower Courant number and diffuse more), and the two series agree to
O(dt^2); ``min_time_step`` is the smallest CFL step, not a shortened one.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import flotsim
from flotsim import analytic
from flotsim.case.build import GaugeSet
from flotsim.grid import Grid
from flotsim.outputs import GaugeOutput
from flotsim.simulation import Simulation
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel

BED = 250.0  # a river far above the datum
WAVE = {"h0": 1.0, "amp": 0.1, "length": 1.0}
GAUGES_X = np.array([0.25, 0.5, 0.75])  # m, inside the part boundaries do not reach


class _Landing:
    """An output that writes nothing, on whose times the steps land: with the gauge
    interval, it makes the step-cut reference run (the behaviour before issue 28)."""

    def __init__(self, interval: float):
        self.interval = interval

    def write(self, model) -> None:
        pass

    def close(self) -> None:
        pass


class _StepRecorder:
    """A per-step observer keeping the time and the gauge cells' state after every step
    (and of the initial state, when called before the run)."""

    def __init__(self, gauges: GaugeSet):
        self.gauges = gauges
        self.times: list[float] = []
        self.states: list[dict] = []

    def after_step(self, model) -> None:
        self.times.append(model.time)
        self.states.append(model.sample_conserved(self.gauges.rows, self.gauges.cols))

    def close(self) -> None:
        pass


def _wave_run(n: int, interval: float, cut: bool, path: Path, record: bool = False):
    """The smooth simple wave on [-1, 2] m with ``n`` cells per metre, over a flat bed at
    +250 m, to half its breaking time, gauges every ``interval`` s into ``path``; with
    ``cut`` the steps land on every gauge time.  Returns the run figures, the gauge table,
    the exact depth and velocity at the gauge cells and times, and (with ``record``) the
    gauge cells' state at every step (:class:`_StepRecorder`)."""
    grid = Grid(-1.0, 2.0, 0.0, 1.0, 1.0 / n, one_dimensional=True)
    model = ShallowWaterModel(grid, np.full((1, grid.nx), BED),
                              boundaries={"west": Boundary("open"), "east": Boundary("open")})
    h, u = analytic.simple_wave(grid.x, 0.0, **WAVE)
    model.set_state(BED + h[None, :], u[None, :])
    cols = np.array([grid.cell_index(x, 0.5)[1] for x in GAUGES_X])
    gauges = GaugeSet(["a", "b", "c"], np.zeros(3, dtype=int), cols, GAUGES_X,
                      np.full(3, 0.5))
    outputs = [GaugeOutput(path, gauges, interval, model.parameters.dry_depth)]
    if cut:
        outputs.append(_Landing(interval))
    recorder = _StepRecorder(gauges) if record else None
    if recorder:
        recorder.after_step(model)
    end = 0.5 * analytic.simple_wave_breaking_time(**WAVE)
    sim = Simulation(model, end, None, outputs, cells=grid.cells, progress=False,
                     observers=[recorder] if recorder else None)
    stats = sim.run()
    table = pd.read_csv(path)
    t = table["time"].to_numpy().reshape(-1, 3)
    he, ue = analytic.simple_wave(grid.x[cols][None, :], t, **WAVE)
    return stats, table, he, ue, recorder


def _series(table: pd.DataFrame, name: str) -> np.ndarray:
    return table[name].to_numpy().reshape(-1, 3)


# ------------------------------------------------------------------ (1) steps
def _dam_break(tmp_path: Path, interval: float) -> flotsim.RunResult:
    case = flotsim.load_case("dam-break-1d").replace(
        time={"end": 1.5, "output_interval": 0.5, "gauge_interval": interval},
        output={"plots": False})
    return flotsim.run(case, out=tmp_path / f"gauges-{interval}", overwrite=True)


def test_steps_and_final_state_do_not_depend_on_the_gauge_interval(tmp_path):
    """The 1D dam break with gauges every 0.01 s and every 0.1 s: the same steps (before
    issue 28: 32 % more steps at 0.01 s), bitwise the same fields.nc and maxima.nc, gauge
    rows at exactly the stated times, and the 0.1 s rows equal to the 0.01 s rows."""
    import xarray as xr

    fine, coarse = _dam_break(tmp_path, 0.01), _dam_break(tmp_path, 0.1)
    assert fine.summary["steps"] == coarse.summary["steps"]
    for key in ("min_time_step", "max_time_step", "min_step_taken", "final_volume"):
        assert fine.summary[key] == coarse.summary[key], key
    for name in ("fields.nc", "maxima.nc"):
        with xr.open_dataset(fine.out / name) as a, xr.open_dataset(coarse.out / name) as b:
            for var in a.data_vars:
                assert np.array_equal(a[var].values, b[var].values, equal_nan=True), var
    for result, interval in ((fine, 0.01), (coarse, 0.1)):
        g = result.gauges
        times = np.unique(g["time"].to_numpy())
        expected = np.round(np.arange(len(times)) * interval, 6)
        assert len(times) == round(1.5 / interval) + 1
        assert np.array_equal(times, expected)
        assert list(g.columns) == ["time", "gauge", "depth", "level", "u", "v"]
    both = coarse.gauges.merge(fine.gauges, on=["time", "gauge"], suffixes=("", "_fine"))
    assert len(both) == len(coarse.gauges)
    for name in ("depth", "level", "u"):
        np.testing.assert_allclose(both[name], both[f"{name}_fine"], rtol=1e-8, atol=1e-12)
    # the front passed the gauge downstream of the gate: the series are not still
    assert (coarse.gauges.query("gauge == 'G2'")["depth"] > 0.03).any()


# ------------------------------------------------------------------ (2) accuracy
@pytest.fixture(scope="module")
def wave_runs(tmp_path_factory):
    """Interpolated and step-cut gauge series at 100, 200 and 400 cells per metre, the gauge
    interval at a fixed 0.37 of a cell's travel time at 1 m/s (0.83 of the stable step: most
    steps cross one gauge time, some two)."""
    root = tmp_path_factory.mktemp("wave")
    runs = {}
    for n in (100, 200, 400):
        interval = 0.37 / n
        runs[n] = {cut: _wave_run(n, interval, cut, root / f"{n}-{cut}.csv")
                   for cut in (False, True)}
    return runs


def test_interpolated_gauges_match_the_exact_wave_as_well_as_step_cut_ones(wave_runs):
    """Mean absolute depth and velocity errors of the gauge series against the exact wave:
    the interpolated series' within 10 % of (measured: 0.66-0.67 times) the step-cut run's,
    and small in absolute terms (measured at 100 cells per metre: 4.8e-5 m, 1.5e-4 m/s)."""
    for n, by_cut in wave_runs.items():
        errors = {}
        for cut, (_, table, he, ue, _) in by_cut.items():
            errors[cut] = (np.abs(_series(table, "depth") - he).mean(),
                           np.abs(_series(table, "u") - ue).mean())
        for k in range(2):
            assert errors[False][k] <= 1.1 * errors[True][k], (n, k, errors)
        if n == 100:
            assert errors[False][0] < 1e-4 and errors[False][1] < 3e-4, errors
    # the interpolated run took no more steps than its stable steps need; the cut one did
    stats = {cut: wave_runs[100][cut][0] for cut in (False, True)}
    assert stats[True].steps > 1.15 * stats[False].steps


def test_interpolated_and_step_cut_gauges_agree_to_second_order(wave_runs):
    """The mean absolute difference between the interpolated and the step-cut depth series
    falls as dt^2 at a fixed Courant number (measured: by 3.7 and 3.7 per halving, orders
    1.9; 2 with the van Leer limiter); a series that held the state after each step instead
    of interpolating would fall as dt."""
    diffs = []
    for by_cut in wave_runs.values():
        tables = {cut: run[1] for cut, run in by_cut.items()}
        assert np.array_equal(tables[False]["time"], tables[True]["time"])
        diffs.append(np.abs(_series(tables[False], "depth")
                            - _series(tables[True], "depth")).mean())
    orders = np.log2(np.array(diffs[:-1]) / np.array(diffs[1:]))
    assert np.all(orders > 1.7), (diffs, orders)


def test_several_gauge_times_inside_one_step_lie_on_the_chord(tmp_path):
    """With a gauge interval a fifth of the stable step, every stated time k dt_g
    gets its rows, each the linear interpolation between the gauge cells' states after the
    steps on either side of it (velocity: interpolated discharge over interpolated depth)."""
    n = 100
    interval = 0.0431 / n  # the stable step is 0.223 / n
    stats, table, _, _, rec = _wave_run(n, interval, False, tmp_path / "g.csv", record=True)
    end = 0.5 * analytic.simple_wave_breaking_time(**WAVE)
    t = np.arange(int(end / interval) + 1) * interval  # the stated times
    assert np.array_equal(np.unique(table["time"]), np.round(t, 6))
    assert len(t) > 4 * stats.steps
    steps = np.array(rec.times)
    k = np.searchsorted(steps, t[1:], side="left")  # the step ending at or after each time
    assert np.any(np.diff(k) == 0)  # several gauge times inside one step
    w = ((t[1:] - steps[k - 1]) / (steps[k] - steps[k - 1]))[:, None]
    depth, u = _series(table, "depth")[1:], _series(table, "u")[1:]
    for name, got in (("depth", depth), ("qx", depth * u)):
        before = np.array([rec.states[j - 1][name] for j in k])
        after = np.array([rec.states[j][name] for j in k])
        # the CSV holds nine significant digits
        np.testing.assert_allclose(got, (1 - w) * before + w * after, rtol=0, atol=1e-8)


# ------------------------------------------------------------------ (3) summary
def test_min_time_step_is_the_smallest_stable_step(tmp_path, monkeypatch):
    """summary.json: ``min_time_step`` and ``max_time_step`` are the range of the CFL steps
    the run asked the model for, ``min_step_taken`` the smallest step it took (here the
    last, shortened to land on the end time); gauges every 0.01 s shorten none (before issue
    28 ``min_time_step`` was 1.4e-5 s for this case, a step cut to a gauge time)."""
    stable, taken = [], []
    max_time_step = ShallowWaterModel.max_time_step
    time_step = ShallowWaterModel.time_step

    def recording_max(self, cfl):
        dt = max_time_step(self, cfl)
        stable.append(dt)
        return dt

    def recording_step(self, dt):
        taken.append(dt)
        return time_step(self, dt)

    monkeypatch.setattr(ShallowWaterModel, "max_time_step", recording_max)
    monkeypatch.setattr(ShallowWaterModel, "time_step", recording_step)
    case = flotsim.load_case("dam-break-1d").replace(
        time={"end": 1.2345, "output_interval": 0.4, "gauge_interval": 0.01},
        output={"plots": False, "maxima": False})
    result = flotsim.run(case, out=tmp_path / "run", overwrite=True)
    s = json.loads((result.out / "summary.json").read_text())
    assert s["steps"] == len(taken) == len(stable)
    assert s["min_time_step"] == min(stable)
    assert s["max_time_step"] == max(stable)
    assert s["min_step_taken"] == min(taken) < 0.5 * s["min_time_step"]
    # a step is shortened only to land on a fields.nc time or the end
    landed = [k for k, (a, b) in enumerate(zip(stable, taken, strict=True)) if b < a]
    assert 1 <= len(landed) <= 4  # t = 0.4, 0.8, 1.2 (unless a step ends there) and 1.2345
    assert s["min_time_step"] > 1e-3  # the stable steps of this run: 2.3 to 4.6 ms
