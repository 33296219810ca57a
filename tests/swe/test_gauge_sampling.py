"""Gauges are sampled at their cells only, with the values of the whole-grid views."""

from __future__ import annotations

import numpy as np

from flotsim.grid import Grid
from flotsim.swe.model import ShallowWaterModel
from flotsim.validation.core import run_to


def test_sample_cells_equals_the_whole_grid_views_far_from_zero():
    grid = Grid(0.0, 4.0, 0.0, 3.0, 0.1)
    xx, yy = grid.centres()
    bed = 250.0 + 0.8 * np.exp(-((xx - 2.0) ** 2 + (yy - 1.5) ** 2))  # emerged hill
    flow = ShallowWaterModel(grid, bed)
    flow.set_state(np.where(xx < 1.0, 250.6, 250.2))
    run_to(flow, 0.7, 0.5)
    rng = np.random.default_rng(3)
    rows = rng.integers(0, grid.ny, 40)
    cols = rng.integers(0, grid.nx, 40)
    rows[:2], cols[:2] = 15, 20  # the dry top of the hill
    got = flow.sample_cells(rows, cols)
    assert got["depth"][0] == 0.0
    for name in ("depth", "level", "u", "v"):
        want = getattr(flow, name)[rows, cols]
        assert np.array_equal(got[name], want), name
    assert np.any(got["u"] != 0.0)
