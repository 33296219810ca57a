"""A prescribed-level side on a bed far from zero: the level is absolute (m above the
datum of the case), not relative to the model's internal datum (the lowest bed)."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.grid import Grid
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel, SWEParameters


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_level_side_at_the_lake_level_keeps_it_at_rest(bed):
    grid = Grid(0.0, 20.0, 0.0, 4.0, 0.5)
    z = np.full((grid.ny, grid.nx), bed)
    model = ShallowWaterModel(grid, z, boundaries={"west": Boundary(
        "level", np.array([0.0]), np.array([bed + 1.0]))})
    model.set_state(bed + 1.0)
    for _ in range(50):
        model.time_step(model.max_time_step(0.5))
    assert model.time > 1.0
    assert np.max(np.abs(model.level - (bed + 1.0))) < 1e-12
    assert np.max(np.abs(model.u)) < 1e-12


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_a_raised_level_drives_the_basin_to_it(bed):
    """A west level 0.1 m above a closed basin's: the water next to the side follows the
    prescribed level (time mean over the seiche it excites), the basin gains water, and the
    volume gained equals the inflow through the side."""
    grid = Grid(0.0, 10.0, 0.0, 1.0, 0.25)
    z = np.full((grid.ny, grid.nx), bed)
    model = ShallowWaterModel(grid, z, boundaries={"west": Boundary(
        "level", np.array([0.0]), np.array([bed + 0.6]))},
        parameters=SWEParameters(manning=0.05))
    model.set_state(bed + 0.5)
    v0 = model.volume
    near = []
    while model.time < 300.0:
        model.time_step(model.max_time_step(0.5))
        if model.time > 100.0:
            near.append(model.level[0, 0])
    assert np.mean(near) == pytest.approx(bed + 0.6, abs=1e-3)
    gained = model.volume - v0
    assert gained == pytest.approx(-model.boundary_outflow, rel=1e-10)
    assert 0.5 < gained < 1.5  # 0.1 m over 10 m^2, give or take the slosh
