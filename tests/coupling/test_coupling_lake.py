"""A lake at rest stays at rest with floating and grounded bodies in it (two-way coupled)."""

from __future__ import annotations

import numpy as np

from flotsim.grid import Grid
from flotsim.swe.model import ShallowWaterModel

from ._flows import coupled, run

BODIES_2D = [
    dict(name="log", shape="cylinder", length=0.5, radius=0.04, density=600.0, x=0.6, y=0.6,
         heading=0.3),
    dict(name="disc", shape="disc", radius=0.12, thickness=0.08, density=450.0, x=1.4, y=0.6),
    dict(name="box", shape="box", length=0.3, width=0.2, height=0.1, density=700.0, x=0.6,
         y=1.4, heading=-0.7),
    # grounded: draft 0.45 m > depth, on the flank of the bump
    dict(name="crate", shape="box", length=0.2, width=0.2, height=0.5, density=900.0, x=1.25,
         y=1.25, heading=0.2),
    dict(name="rock", shape="box", length=0.1, width=0.1, height=0.1, density=2500.0, x=1.5,
         y=1.5),
]


def _check_at_rest(model, level, u_tol=1e-10, w_tol=1e-8):
    flow = model.flow
    b = model.bodies
    wet = flow.depth > 0
    assert np.max(np.abs(flow.level[wet] - level)) <= u_tol
    assert np.max(np.abs(flow.u)) <= u_tol and np.max(np.abs(flow.v)) <= u_tol
    assert np.max(np.hypot(b.u, b.v)) <= w_tol
    assert np.max(np.abs(b.omega)) <= w_tol


def test_lake_at_rest_over_a_bump_with_floating_and_grounded_bodies_2d():
    grid = Grid(0.0, 2.0, 0.0, 2.0, 0.05)
    xx, yy = grid.centres()
    bed = 0.15 * np.exp(-((xx - 1.0) ** 2 + (yy - 1.0) ** 2) / 0.15)
    flow = ShallowWaterModel(grid, bed)
    flow.set_state(0.3)
    model = coupled(flow, BODIES_2D)
    start = np.stack([model.bodies.x.copy(), model.bodies.y.copy()])
    f0 = model.fluid_forces(0.0)
    assert list(f0.grounded) == [False, False, False, True, True]
    peak = {"w": 0.0}

    def record(m):
        peak["w"] = max(peak["w"], float(np.max(np.hypot(m.bodies.u, m.bodies.v))))

    run(model, 0.5, cfl=0.5, record=record)
    assert model.steps > 20
    _check_at_rest(model, 0.3)
    assert peak["w"] <= 1e-8
    assert np.max(np.abs(np.stack([model.bodies.x, model.bodies.y]) - start)) <= 1e-8


def test_lake_at_rest_with_a_shoreline_1d():
    grid = Grid(0.0, 4.0, 0.0, 1.0, 0.02, one_dimensional=True)
    bed = np.clip(0.2 * (grid.x - 2.0), 0.0, None)[None, :]  # beach from x = 2 m
    flow = ShallowWaterModel(grid, bed)
    flow.set_state(0.2)  # shoreline at x = 3 m
    bodies = [dict(name="log", shape="cylinder", length=0.3, radius=0.03, density=600.0,
                   x=1.0, y=0.5, heading=np.pi / 2),
              dict(name="boat", shape="box", length=0.3, width=0.3, height=0.2, density=300.0,
                   x=2.3, y=0.5),
              dict(name="stranded", shape="box", length=0.2, width=0.3, height=0.2,
                   density=600.0, x=2.8, y=0.5)]  # depth 0.04 m < draft 0.12 m
    model = coupled(flow, bodies)
    assert list(model.fluid_forces(0.0).grounded) == [False, False, True]
    run(model, 1.0)
    _check_at_rest(model, 0.2)
