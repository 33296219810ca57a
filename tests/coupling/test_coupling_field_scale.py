"""Field-scale two-way coupling: cars parked on dry ground in a valley at +250 m, picked up by a
dam-break flood at the wetting front (flotsim.scenarios.valley).  Before the bounded exchange
every such run blew up ("time step collapsed") within 12-16 s."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flotsim.scenarios.valley import ValleyFlood

H0 = 260.5 - 254.5  # reservoir depth at the dam (m): the dry-bed front runs at 2 sqrt(g h0)
FRONT_SPEED = 2.0 * math.sqrt(9.81 * H0)


def _run(scenario: ValleyFlood, end: float, cfl: float = 0.5, watch=None):
    """Step to ``end``; returns the model and figures of the run."""
    model = scenario.build()
    flow = model.flow
    v0 = flow.volume
    fig = {"dt_min": math.inf, "steps": 0, "max_flow_speed": 0.0}
    while model.time < end:
        dt = model.max_time_step(cfl)  # the stable step, not clipped to an output time
        fig["dt_min"] = min(fig["dt_min"], dt)
        model.time_step(min(dt, end - model.time))
        fig["steps"] += 1
        if watch is not None:
            watch(model)
    fig["max_flow_speed"] = float(np.max(np.hypot(flow.u, flow.v)))
    fig["mass_error"] = abs(flow.volume - v0 + flow.boundary_outflow) / v0
    return model, fig


class _Tracker:
    """Grounding, refloating, the speed bound and the peak flow speed along the run."""

    def __init__(self):
        self.was_grounded = None
        self.refloated = 0
        self.grounded_seen = 0
        self.peak_flow = 0.0
        self.worst_excess = -math.inf

    def __call__(self, model):
        f = model.last_forces
        b = model.bodies
        g = f.grounded & b.active
        if self.was_grounded is not None:
            self.refloated += int(np.sum(self.was_grounded & ~g & b.active))
        self.grounded_seen += int(g.sum())
        self.was_grounded = g
        flow = model.flow
        speed = np.hypot(flow.u, flow.v)
        self.peak_flow = max(self.peak_flow, float(speed.max()))
        # no body faster than the flow can carry it: |w| <= largest flow speed within
        # two cells of the body (it started at rest; contacts can add rebounds)
        free = b.active & (model.last_report.max_overlap_ratio == 0.0)
        if np.any(free):
            grid = flow.grid
            reach = 2.0 * grid.dx + b.half_length + b.radius
            for i in np.flatnonzero(free):
                sel_x = np.abs(grid.x - b.x[i]) <= reach[i]
                sel_y = np.abs(grid.y - b.y[i]) <= reach[i]
                local = speed[np.ix_(sel_y, sel_x)].max()
                self.worst_excess = max(self.worst_excess, math.hypot(b.u[i], b.v[i]) - local)


@pytest.mark.slow
def test_car_park_flood_two_way_completes_and_balances():
    """60 cars of three densities with random positions and headings on 4 m cells."""
    scenario = ValleyFlood(cars=60, cell_size=4.0, densities=(200.0, 300.0, 500.0),
                           x_range=(240.0, 330.0), y_range=(150.0, 250.0), seed=11)
    track = _Tracker()
    model, fig = _run(scenario, 45.0, watch=track)
    _, one_way = _run(ValleyFlood(**{**scenario.__dict__, "two_way": False}), 45.0)
    led = model.momentum_ledger()
    assert fig["mass_error"] <= 1e-12
    # the exchange closes to round-off: what the flow received is what the bodies lost
    assert led["relative_exchange_residual"] <= 1e-12
    assert np.abs(led["fluid_impulse_on_bodies"]).sum() > 1e5  # the cars were really pushed
    # the flood picked cars up at the front: they grounded, refloated and travelled
    assert track.grounded_seen > 0 and track.refloated > 0
    moved = np.hypot(model.bodies.x - scenario.bodies().x, model.bodies.y - scenario.bodies().y)
    assert np.sum(moved > 20.0) >= 5
    # no runaway velocities anywhere: below the dry-bed dam-break front speed 2 sqrt(g h0)
    assert track.peak_flow < FRONT_SPEED
    assert track.worst_excess < 0.05
    # the two-way coupling does not shrink the stable time step by more than a small factor
    assert fig["dt_min"] >= 0.5 * one_way["dt_min"], (fig["dt_min"], one_way["dt_min"])


@pytest.mark.slow
def test_row_of_cars_across_the_valley_at_the_front():
    """The narrowed-down failure: 10 grounded cars in one row across the valley, 4 m apart,
    on 2 m cells (blew up at t = 11.3 s with 50 m/s in 0.4 mm of water at a car's edge)."""
    scenario = ValleyFlood(cars=10, columns=10, cell_size=2.0, x_range=(247.0, 253.0),
                           y_range=(180.0, 220.0), heading_spread=0.0, densities=(300.0, 700.0))
    track = _Tracker()
    model, fig = _run(scenario, 20.0, watch=track)
    assert fig["mass_error"] <= 1e-12
    assert track.peak_flow < FRONT_SPEED
    assert model.momentum_ledger()["relative_exchange_residual"] <= 1e-12
    assert fig["dt_min"] > 0.02


def test_blow_up_message_names_the_cell_and_the_nearest_body():
    from flotsim.errors import BlowUpError
    from flotsim.simulation import Simulation

    model = ValleyFlood(cars=4, cell_size=8.0, x_range=(240.0, 270.0),
                        y_range=(170.0, 230.0)).build()
    # a step limit no real step meets stands in for a collapsing time step
    sim = Simulation(model, 5.0, 0.5, [], cells=model.flow.grid.cells, min_time_step=10.0,
                     progress=False)
    with pytest.raises(BlowUpError) as info:
        sim.run()
    msg = str(info.value)
    assert "fastest cell at x =" in msg and "nearest body 'car" in msg and "m from it" in msg


def test_a_longer_valley_holds_its_parking_area_and_keeps_the_upper_valley():
    """``length`` lengthens the grid and the sloping bed beyond 600 m; the first 600 m, the
    reservoir and the cars parked beyond 600 m are those of the same case, none outside."""
    short = ValleyFlood(cars=20, cell_size=8.0, x_range=(250.0, 560.0), y_range=(170.0, 230.0))
    long_ = ValleyFlood(**{**short.__dict__, "length": 1200.0,
                           "x_range": (250.0, 1100.0)})
    a, b = short.flow(), long_.flow()
    assert b.grid.nx == 150 and a.grid.nx == 75
    np.testing.assert_array_equal(b.bed[:, :75], a.bed)
    np.testing.assert_array_equal(b.depth[:, :75], a.depth)
    rows = slice(10, 40)  # y = 80-320 m, away from the walls
    fall = b.bed[rows, 75:].mean(axis=0)
    slope = np.polyfit(b.grid.x[75:], fall, 1)[0]
    assert slope == pytest.approx(-0.01, rel=0.2)  # the 1 % slope goes on beyond 600 m
    bodies = long_.bodies()
    assert bodies.x.max() > 600.0 and bodies.x.max() < 1100.0
    model = long_.build()
    assert int(model.bodies.active.sum()) == 20  # none starts outside the grid
