"""Two-way momentum balance: in every step the flow loses exactly what the bodies gain.

Each step is repeated on a copy of the flow without the bodies' source; the difference of the
two flows' momenta is the impulse the counter-force gave the flow.  It must equal minus the
bodies' momentum gain (all afloat, no contacts) to round-off.
"""

from __future__ import annotations

import copy

import numpy as np

from flotsim.grid import Grid
from flotsim.swe.model import ShallowWaterModel

from ._flows import RHO, coupled


def _momentum_difference(a: ShallowWaterModel, b: ShallowWaterModel) -> np.ndarray:
    area = a.grid.dx * a.grid.dy
    qa = a.discharge
    qb = b.discharge
    return RHO * area * np.array([np.sum(qa[0] - qb[0]), np.sum(qa[1] - qb[1])])


def _check_balance(model, steps: int, cfl: float) -> float:
    worst = 0.0
    active = 0
    b = model.bodies
    for _ in range(steps):
        dt = model.max_time_step(cfl)
        reference = copy.deepcopy(model.flow)
        reference.source_x[:] = 0.0
        reference.source_y[:] = 0.0
        p_bodies = np.array([np.sum(b.mass * b.u), np.sum(b.mass * b.v)])
        model.time_step(dt)
        reference.time_step(dt)
        gained = np.array([np.sum(b.mass * b.u), np.sum(b.mass * b.v)]) - p_bodies
        lost = -_momentum_difference(model.flow, reference)
        assert np.all(model.fluid_forces(0.0).grounded == 0)
        scale = np.abs(gained).sum()
        if scale == 0.0:  # the wave has not reached the bodies yet
            assert np.all(lost == 0.0)
            continue
        active += 1
        worst = max(worst, float(np.abs(lost - gained).sum() / scale))
        np.testing.assert_allclose(model.impulse_to_flow, -lost, rtol=1e-9,
                                   atol=1e-12 * scale)
    assert active >= steps // 2
    return worst


def test_momentum_balance_2d_every_step():
    grid = Grid(0.0, 3.0, 0.0, 2.0, 0.05)
    xx, yy = grid.centres()
    flow = ShallowWaterModel(grid, np.zeros(xx.shape))
    flow.set_state(0.3 + 0.1 * np.exp(-((xx - 1.0) ** 2 + (yy - 1.0) ** 2) / 0.1))
    bodies = [
        dict(name="log", shape="cylinder", length=0.5, radius=0.04, density=600.0, x=1.6,
             y=1.0, heading=1.2),
        dict(name="disc", shape="disc", radius=0.1, thickness=0.08, density=500.0, x=1.0,
             y=1.5),
        dict(name="box", shape="box", length=0.3, width=0.2, height=0.1, density=700.0,
             x=0.5, y=0.7, heading=0.4),
        dict(name="chip", shape="box", length=0.03, width=0.02, height=0.02, density=600.0,
             x=1.33, y=0.61),  # smaller than a cell
    ]
    model = coupled(flow, bodies)
    worst = _check_balance(model, 30, 0.5)
    assert worst < 1e-10, worst


def test_momentum_balance_1d_flume_width():
    grid = Grid(0.0, 4.0, 0.0, 0.8, 0.02, one_dimensional=True)
    flow = ShallowWaterModel(grid, np.zeros((1, grid.nx)))
    flow.set_state(np.where(grid.x < 1.5, 0.3, 0.15)[None, :])
    bodies = [dict(name="log", shape="cylinder", length=0.4, radius=0.03, density=600.0,
                   x=1.6, y=0.4, heading=np.pi / 2)]
    model = coupled(flow, bodies)
    worst = _check_balance(model, 40, 0.8)
    assert worst < 1e-10, worst
