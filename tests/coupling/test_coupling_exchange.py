"""The bounded momentum exchange (coupling/exchange.py) and the water under a footprint
(coupling/spreading.py): the impulse is the projection onto the Thales disc, and the shares
give every wet cell under a body the same velocity increment."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.coupling.bundles import BodyArrays, Entries, body_arrays
from flotsim.coupling.exchange import limit_exchange, reduced_mass
from flotsim.coupling.spreading import (
    footprint_counts,
    footprint_water,
    footprint_water_serial,
    spread_counter_forces,
)
from flotsim.dem import BodyState
from flotsim.grid import Grid
from flotsim.swe.model import ShallowWaterModel


def _bodies(mass, u, v):
    """Body bundle with the fields the exchange bound reads (the rest are placeholders)."""
    n = mass.shape[0]
    z = np.zeros(n)
    return BodyArrays(np.zeros(n, np.int64), np.zeros((n, 3)), z, z, z, u, v, z, mass, z, z, z,
                      np.ones(n, bool))


def _limit(force, mass, w, water, dt=0.1, one_d=False, two_way=True):
    force = np.array(force, dtype=float).reshape(-1, 2)
    n = force.shape[0]
    torque = np.ones(n)
    removed = np.zeros(2)
    w = np.array(w, dtype=float).reshape(-1, 2)
    bodies = _bodies(np.full(n, mass), w[:, 0].copy(), w[:, 1].copy())
    count = limit_exchange(force, torque, bodies, np.array(water, dtype=float).reshape(-1, 3),
                           dt, one_d, two_way, removed)
    return force, torque, removed, count


def test_pure_drag_inside_the_disc_is_untouched():
    # relative flow r = (2, 0); an impulse along r of less than mu |r| keeps r' in [0, r]
    mu = reduced_mass(100.0, 300.0, True)
    f, tq, removed, count = _limit([0.9 * mu * 2.0 / 0.1, 0.0], 100.0, [0.0, 0.0],
                                   [300.0, 2.0, 0.0])
    assert count == 0 and tq[0] == 1.0
    np.testing.assert_array_equal(removed, 0.0)
    assert f[0, 0] == 0.9 * mu * 2.0 / 0.1


def test_no_exchange_without_relative_motion_or_water():
    f, _, removed, count = _limit([[5e3, -2e3], [5e3, 1e3]], 100.0, [[1.0, 0.5], [0.0, 0.0]],
                                  [[300.0, 1.0, 0.5], [0.0, 3.0, 0.0]])
    assert count == 2
    np.testing.assert_array_equal(f, 0.0)
    np.testing.assert_allclose(removed, [1e3, -0.1e3])


def test_projection_onto_the_thales_disc_random():
    rng = np.random.default_rng(7)
    n = 2000
    m = 10 ** rng.uniform(-1, 4, n)
    big = 10 ** rng.uniform(-3, 5, n)
    water = np.stack([big, rng.normal(0, 3, n), rng.normal(0, 3, n)], axis=1)
    w = rng.normal(0, 3, (n, 2))
    force = rng.normal(0, 1, (n, 2)) * 10 ** rng.uniform(-2, 6, (n, 1))
    dt = 0.05
    out = force.copy()
    torque = np.ones(n)
    limit_exchange(out, torque, _bodies(m, w[:, 0].copy(), w[:, 1].copy()), water, dt, False,
                   True, np.zeros(2))
    mu = 1.0 / (1.0 / m + 1.0 / big)
    r = water[:, 1:] - w
    r_new = r - out * dt / mu[:, None]
    # never reversed and never faster: r' . (r - r') >= 0  <=>  |r'| <= |r| and r'.r >= 0
    lhs = np.sum(r_new * (r - r_new), axis=1)
    scale = np.sum(r * r, axis=1)
    assert np.all(lhs >= -1e-9 * scale)
    assert np.all(np.hypot(*r_new.T) <= np.hypot(*r.T) * (1 + 1e-12))
    # the nearest admissible impulse: unchanged where it was admissible
    before = r - force * dt / mu[:, None]
    ok = np.sum(before * (r - before), axis=1) >= 0
    np.testing.assert_array_equal(out[ok], force[ok])
    assert 0.2 < ok.mean() < 0.9  # both branches exercised
    assert np.all(torque <= 1.0 + 1e-15) and np.all(torque >= 0.0)


def test_one_way_uses_the_body_mass_and_1d_uses_x_only():
    f, _, _, _ = _limit([1e4, 0.0], 2.0, [0.0, 0.0], [1e9, 1.0, 0.0], one_d=True,
                        two_way=False)
    # the body may at most reach the flow speed (mu = m = 2 kg, r = 1 m/s): J <= 2 N s
    assert abs(f[0, 0] * 0.1 - 2.0) < 1e-12 and f[0, 1] == 0.0


def _water_under(bodies, flow, n_bands=1, kernel=footprint_water):
    fa = flow.padded
    b = bodies if isinstance(bodies, BodyState) else BodyState.from_bodies(bodies)
    counts = footprint_counts(b.shape, b.dims, b.active, min(fa.dx, fa.dy), 16)
    cap = 4 * int(np.sum(counts[:, 0] * counts[:, 1])) + 1
    touched = np.zeros(cap, dtype=np.int64)
    share = np.zeros(cap)
    start = np.zeros(b.n + 1, dtype=np.int64)
    count = np.zeros(b.n, dtype=np.int64)
    water = np.zeros((b.n, 3))
    cw = np.zeros(fa.eta.size)
    entries = Entries(touched, share, start, count, water, cw)
    total = kernel(fa, body_arrays(b), counts, 1e-4, 1000.0, entries,
                   np.zeros(b.n, dtype=np.bool_), n_bands)
    assert np.all(cw == 0.0) and total == count.sum()
    return entries


def _body_entries(entries, i):
    """Cells and shares of body ``i``'s entries."""
    lo = entries.start[i]
    hi = lo + entries.count[i]
    return entries.touched[lo:hi], entries.share[lo:hi]


@pytest.mark.parametrize("one_d", [False, True])
def test_footprint_water_in_row_bands_is_the_serial_pass_bit_for_bit(one_d):
    """Bodies taken in parallel bands of rows (overlapping footprints, bodies across band
    edges and beyond the grid, inactive ones, some over dry bed) give the entries, shares
    and water of one serial pass over the bodies, bit for bit; also in a 1D flume (one
    row: every body in the first band)."""
    rng = np.random.default_rng(3)
    grid = Grid(0.0, 30.0, 250.0, 251.5 if one_d else 262.0, 0.25, one_dimensional=one_d)
    xx, yy = grid.centres()
    bed = 249.0 + 0.05 * xx + 0.3 * np.sin(yy)
    flow = ShallowWaterModel(grid, bed)
    flow.set_state(np.maximum(bed, 250.2 + 0.01 * yy), u=0.8, v=0.0 if one_d else -0.3)
    n = 300
    shape = rng.integers(0, 3, n)
    dims = np.where(shape[:, None] == 0, [0.4, 0.2, 0.0],
                    np.where(shape[:, None] == 1, [2.0, 0.15, 0.0], [1.5, 0.8, 0.6]))
    state = BodyState.from_arrays(shape, dims, rng.uniform(-1.0, 31.0, n),
                                  rng.uniform(249.5, 262.5, n), density=500.0,
                                  heading=rng.uniform(0.0, np.pi, n))
    state.active[::17] = False
    serial = _water_under(state, flow, 1, footprint_water_serial)
    assert serial.count.sum() > 1000 and np.count_nonzero(serial.water[:, 0]) > 200
    for n_bands in (2, 3, 7, 48):
        banded = _water_under(state, flow, n_bands)
        for a, b in zip(serial, banded, strict=True):
            np.testing.assert_array_equal(a, b)


def test_footprint_water_mass_shares_and_velocity():
    grid = Grid(100.0, 140.0, -20.0, 10.0, 1.0)
    xx, yy = grid.centres()
    bed = -30.0 + 0.02 * (xx - 100.0)  # a harbour floor at -30 m
    flow = ShallowWaterModel(grid, bed)
    level = -29.0 + 0.0 * xx
    flow.set_state(level, u=1.5, v=-0.5)
    bodies = [dict(name="big", shape="box", length=8.0, width=3.0, height=1.0, density=300.0,
                   x=110.3, y=-5.2, heading=0.3),
              dict(name="chip", shape="disc", radius=0.1, thickness=0.05, density=500.0,
                   x=130.5, y=2.5)]
    entries = _water_under(bodies, flow)
    water = entries.water
    for i in range(2):
        np.testing.assert_allclose(_body_entries(entries, i)[1].sum(), 1.0, rtol=1e-14)
    np.testing.assert_allclose(water[:, 1], 1.5, rtol=1e-13)
    np.testing.assert_allclose(water[:, 2], -0.5, rtol=1e-13)
    h = flow.depth
    # a body over many cells: about the water under its footprint (8 x 3 m, 0.8-1 m deep)
    under = 1000.0 * 24.0 * h[grid.cell_index(110.3, -5.2)]
    assert 0.7 * under < water[0, 0] < 1.3 * under
    # the exchange mass is what it says: an impulse J spread this way changes the velocity
    # of the cell that changes most by exactly J / M
    force = np.array([[3.0e3, -1.0e3], [2.0, 1.0]])
    spread_counter_forces(force, np.ones(2, bool), entries, 1000.0, flow.padded)
    sx = flow.padded.source_x
    sy = flow.padded.source_y
    hh = flow.padded.eta - flow.padded.z
    for i in range(2):
        cells = np.unique(_body_entries(entries, i)[0])
        du = np.hypot(sx.ravel()[cells], sy.ravel()[cells]) / hh.ravel()[cells]
        np.testing.assert_allclose(du.max(), np.hypot(*force[i]) / water[i, 0], rtol=1e-12)
    total_x = 1000.0 * grid.dx * grid.dy * sx.sum()
    np.testing.assert_allclose(total_x, -force[:, 0].sum(), rtol=1e-13)


def test_thin_layer_gets_a_thin_share():
    grid = Grid(0.0, 10.0, 0.0, 4.0, 1.0)
    xx, _ = grid.centres()
    flow = ShallowWaterModel(grid, 250.0 + 0.0 * xx)
    flow.set_state(np.where(xx < 5.0, 250.5, 250.0005))
    touched, share = _body_entries(_water_under(
        [dict(name="car", shape="box", length=4.0, width=1.8, height=1.5, density=300.0,
              x=5.0, y=2.0)], flow), 0)
    hc = flow.padded.eta.ravel()[touched] - flow.padded.z.ravel()[touched]
    thin = hc < 0.01
    assert thin.any() and (~thin).any()
    assert share[thin].sum() < 0.01
