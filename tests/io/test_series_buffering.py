"""Buffered time series in a run (issue 28): an error in the middle of a run leaves
gauges.csv with whole rows up to the last step, readable by pandas."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from flotsim.case.build import GaugeSet
from flotsim.grid import Grid
from flotsim.outputs import GaugeOutput
from flotsim.simulation import Simulation
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel


class _Fails:
    """A per-step observer that raises after ``steps`` steps, keeping the time reached."""

    def __init__(self, steps: int):
        self.steps = steps
        self.time = None

    def after_step(self, model) -> None:
        if model.steps >= self.steps:
            self.time = model.time
            raise RuntimeError("boom")

    def close(self) -> None:
        pass


def _run(path, fail_after: int | None):
    grid = Grid(0.0, 10.0, 0.0, 1.0, 0.05, one_dimensional=True)
    model = ShallowWaterModel(grid, np.zeros((1, grid.nx)),
                              boundaries={"west": Boundary("wall"), "east": Boundary("wall")})
    model.set_state(np.where(grid.x < 5.0, 1.0, 0.5)[None, :])
    cols = np.arange(0, grid.nx, 10)
    gauges = GaugeSet([f"G{k}" for k in range(cols.size)], np.zeros(cols.size, dtype=int),
                      cols, grid.x[cols], np.full(cols.size, 0.5))
    fails = _Fails(fail_after) if fail_after else None
    sim = Simulation(model, 1.0, None, [GaugeOutput(path, gauges, 0.001)], cells=grid.cells,
                     progress=False, observers=[fails] if fails else None)
    if fails:
        with pytest.raises(RuntimeError, match="boom"):
            sim.run()
    else:
        sim.run()
    return fails, cols.size


def test_an_error_mid_run_leaves_whole_rows_up_to_the_last_step(tmp_path):
    full, n = _run(tmp_path / "full.csv", None)
    fails, _ = _run(tmp_path / "cut.csv", 40)
    cut = (tmp_path / "cut.csv").read_bytes()
    assert cut.endswith(b"\n")
    table = pd.read_csv(tmp_path / "cut.csv")
    # every row set up to the step before the failing one's outputs, each with every gauge
    assert len(table) % n == 0 and len(table) > 20 * n
    assert table.notna().all().all()
    assert table["time"].max() < fails.time
    # the rows written are exactly the first rows of the uninterrupted run
    whole = (tmp_path / "full.csv").read_bytes()
    assert whole.startswith(cut) and len(whole) > len(cut)
