"""Sleeping bodies (:mod:`flotsim.coupling.sleep`): skipped exactly over dry ground, within the
sleep speed in still water, woken by the flow."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.coupling import CoupledModel
from flotsim.errors import UserError
from flotsim.grid import Grid
from flotsim.io.checkpoint import decode_tree, encode_tree
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel, SWEParameters

from ._flows import coupled, run

BED = 250.0


def _never_sleep(model: CoupledModel) -> CoupledModel:
    """The reference: every body goes through the full exchange in every step."""
    model._sleep_speed = -1.0
    return model


def _cars(xs, ys, density=300.0):
    return [dict(name=f"car{k}", shape="box", length=4.5, width=1.8, height=1.5,
                 density=density, x=float(x), y=float(y), heading=0.3 * k)
            for k, (x, y) in enumerate(zip(xs, ys, strict=True))]


def _flood_over_a_car_park() -> ShallowWaterModel:
    """A 2 m deep reservoir at +250 m released over a dry, gently sloping car park."""
    grid = Grid(0.0, 200.0, 0.0, 60.0, 2.0)
    xx, yy = grid.centres()
    bed = BED + 0.002 * xx + 0.05 * np.sin(yy / 7.0)
    flow = ShallowWaterModel(grid, bed, SWEParameters(manning=0.02),
                             {"east": Boundary("open")})
    flow.set_state(np.where(xx < 40.0, BED + 2.0, bed))
    return flow


def _state(model: CoupledModel) -> list[np.ndarray]:
    b = model.bodies
    qx, qy = model.flow.discharge
    return [model.flow.level, qx, qy, b.x, b.y, b.heading, b.u, b.v, b.omega,
            np.asarray(model.momentum_ledger()["fluid_impulse_on_bodies"]),
            np.asarray(model.momentum_ledger()["exchange_limited_impulse"])]


def test_cars_on_dry_ground_sleep_exactly_until_the_flood_wakes_them():
    """Over dry ground the skipped exchange is exactly zero, so a run whose cars sleep until
    the front reaches them is bitwise the run that computes every car in every step, and the
    cars do wake: they move with the flood."""
    xs = np.linspace(70.0, 180.0, 12)
    ys = 15.0 + 30.0 * (np.arange(12) % 2)
    runs = []
    for reference in (False, True):
        model = coupled(_flood_over_a_car_park(), _cars(xs, ys), sleep_speed=0.0)
        if reference:
            _never_sleep(model)
        asleep = []
        run(model, 12.0, cfl=0.5, record=lambda m, a=asleep: a.append(int(m._asleep.sum())))
        runs.append((model, asleep))
    (model, asleep), (ref, ref_asleep) = runs
    assert max(ref_asleep) == 0
    assert asleep[0] == 12 and asleep[-1] < 12  # all asleep at first, some woken by the front
    assert model.sleeping_body_steps == sum(asleep) > 100
    for a, b in zip(_state(model), _state(ref), strict=True):
        np.testing.assert_array_equal(a, b)
    moved = np.hypot(model.bodies.x - xs, model.bodies.y - ys)
    assert np.sum(moved > 1.0) >= 2


@pytest.mark.parametrize("bed", [BED, -30.0])
def test_bodies_at_rest_in_a_lake_sleep_and_stay_within_the_sleep_speed(bed):
    """A lake at rest over a bumpy bed far from zero: its round-off velocities (~1e-15 m/s)
    are far below the sleep speed, so every floating body sleeps in every step; against the
    full exchange the bodies' velocities differ by no more than the sleep speed, and the lake
    stays at rest."""
    grid = Grid(0.0, 60.0, 0.0, 40.0, 1.0)
    xx, yy = grid.centres()
    floor = bed + 0.3 * np.sin(xx / 5.0) * np.cos(yy / 4.0)
    bodies = _cars([12.0, 30.0, 47.0], [10.0, 25.0, 18.0], density=250.0)
    runs = []
    for reference in (False, True):
        flow = ShallowWaterModel(grid, floor)
        flow.set_state(bed + 3.0)
        model = coupled(flow, bodies, sleep_speed=1e-9)
        if reference:
            _never_sleep(model)
        run(model, 5.0, cfl=0.5)
        runs.append(model)
    model, ref = runs
    assert model.sleeping_body_steps == 3 * model.steps and model.steps > 20
    b, r = model.bodies, ref.bodies
    assert np.max(np.hypot(r.u, r.v)) > 0.0  # the full exchange does move them, by round-off
    assert np.max(np.abs(b.u - r.u)) <= 1e-9 and np.max(np.abs(b.v - r.v)) <= 1e-9
    assert np.max(np.abs(b.u)) == 0.0 and np.max(np.abs(b.omega)) == 0.0
    assert np.max(np.abs(model.flow.level - ref.flow.level)) <= 1e-12
    assert np.max(np.abs(model.flow.u)) <= 1e-12


def test_a_stream_wakes_the_bodies_and_the_run_follows_the_full_exchange():
    """Bodies asleep in still water ahead of a bore are woken as it reaches them; their
    paths then follow those of the full exchange to within what the sleep speed allows."""
    grid = Grid(0.0, 120.0, 0.0, 30.0, 1.0)
    xx, _ = grid.centres()
    runs = []
    for reference in (False, True):
        flow = ShallowWaterModel(grid, np.full(xx.shape, -30.0), SWEParameters(),
                                 {"east": Boundary("open")})
        flow.set_state(np.where(xx < 30.0, -27.0, -28.5))
        model = coupled(flow, _cars([50.0, 60.0, 70.0], [8.0, 15.0, 22.0], density=200.0),
                        sleep_speed=1e-9)
        if reference:
            _never_sleep(model)
        run(model, 12.0, cfl=0.5)
        runs.append(model)
    model, ref = runs
    assert model.sleeping_body_steps > 0 and not model._asleep.any()
    assert np.min(model.bodies.x - np.array([50.0, 60.0, 70.0])) > 1.0  # carried by the bore
    np.testing.assert_allclose(model.bodies.x, ref.bodies.x, rtol=0, atol=1e-6)
    np.testing.assert_allclose(model.bodies.y, ref.bodies.y, rtol=0, atol=1e-6)


def test_a_negative_sleep_speed_is_refused_by_name():
    flow = ShallowWaterModel(Grid(0.0, 10.0, 0.0, 10.0, 1.0), np.zeros((10, 10)))
    with pytest.raises(UserError, match="sleep_speed"):
        coupled(flow, _cars([5.0], [5.0]), sleep_speed=-1.0)


def test_a_checkpoint_from_before_the_entry_slots_resumes_bitwise():
    """A coupled model's checkpoint without the entry counts (written before they existed)
    restores, and the run goes on as the uninterrupted one, bit for bit."""
    def build():
        return coupled(_flood_over_a_car_park(), _cars([45.0, 52.0], [20.0, 35.0]))

    model = build()
    run(model, 3.0, cfl=0.5)
    state = decode_tree(*encode_tree(model.checkpoint_state()))
    for key in ("_count", "sleeping_body_steps"):
        del state[key]
    resumed = build()
    resumed.restore_state(state)
    for m in (model, resumed):
        run(m, 5.0, cfl=0.5)
    for a, b in zip(_state(model)[:9], _state(resumed)[:9], strict=True):
        np.testing.assert_array_equal(a, b)


def test_the_cell_box_holds_every_cell_of_the_footprint():
    """Every cell the footprint pass takes for a body lies in the box the sleep test reads
    (random shapes, sizes and headings, bodies across the grid's edges)."""
    from flotsim.coupling.bundles import body_arrays
    from flotsim.coupling.sleep import body_box
    from flotsim.dem import BodyState

    from .test_coupling_exchange import _body_entries, _water_under

    rng = np.random.default_rng(7)
    grid = Grid(0.0, 20.0, -30.0, -14.0, 0.5)
    xx, yy = grid.centres()
    flow = ShallowWaterModel(grid, -31.0 + 0.0 * xx)
    flow.set_state(-29.0)
    n = 400
    shape = rng.integers(0, 3, n)
    size = rng.uniform(0.2, 3.0, n)
    dims = np.stack([size, np.where(shape == 2, 0.4 * size, 0.2 * size), 0.3 + 0 * size], 1)
    state = BodyState.from_arrays(shape, dims, rng.uniform(-1.0, 21.0, n),
                                  rng.uniform(-31.0, -13.0, n), density=500.0,
                                  heading=rng.uniform(-np.pi, np.pi, n))
    entries = _water_under(state, flow)
    nx2 = grid.nx + 2
    arrays = body_arrays(state)
    for i in range(n):
        cells = _body_entries(entries, i)[0]
        assert cells.size > 0
        j0, j1, i0, i1, _ = body_box(flow.padded, arrays, i)
        rows, cols = cells // nx2, cells % nx2
        assert rows.min() >= j0 and rows.max() <= j1 and cols.min() >= i0 and cols.max() <= i1
