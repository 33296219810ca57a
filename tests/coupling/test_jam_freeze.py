"""Frozen jams (:mod:`flotsim.coupling.freeze`): the jam of the backwater channel
(:mod:`tests.coupling.test_jam_backwater`, 12 logs at a rack of thin bars) with one more log
arriving late, run with the jams frozen while held (the default) and with
``freeze_jams = false``.

Physics: freezing takes the held logs out of the DEM but keeps their flow force and
counter-force, so the steady jam force and the upstream level are those of the sub-stepped
jam; the frozen jam's force on the rack (the balance of the cluster) closes the momentum
budget of the reach, and the bodies' momentum ledger closes with no bed friction (every log
floats).  The late log hits the frozen jam: the jam wakes, stops the log, and freezes again
with it.
"""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.dem import advance
from flotsim.dem.state import BodyState

from .test_jam_backwater import CHANNEL, LOGS, _run

LATE = """
[[debris]]
name = "late"
shape = "cylinder"
length = 1.8
radius = 0.15
density = 700.0
x = 1.0
y = 2.0
heading = 90.0
"""
FROZEN = CHANNEL + LOGS + LATE
UNFROZEN = FROZEN.replace("[debris_model]\n", "[debris_model]\nfreeze_jams = false\n")


@pytest.fixture(scope="module")
def runs():
    assert UNFROZEN != FROZEN
    return _run(FROZEN), _run(UNFROZEN)


def test_frozen_jam_keeps_the_jam_force_and_the_backwater(runs):
    """Steady jam force within 3 % and upstream level within 5 mm of the sub-stepped jam's;
    the frozen jam's force closes the reach's momentum budget within 3 %."""
    (budget, jam, level, _, model), (_, jam_dem, level_dem, _, dem) = runs
    assert model._freezer.frozen_body_steps > 0 and dem._freezer is None
    assert abs(jam - jam_dem) / jam_dem < 0.03, (jam, jam_dem)
    assert abs(level - level_dem) < 0.005, (level, level_dem)
    assert abs(budget - jam) / jam < 0.03, (budget, jam)


def test_frozen_jam_closes_the_momentum_ledger(runs):
    """Exchange residual at round-off (1e-12 of the exchanged impulse); the bodies' balance
    leaves no bed friction (all afloat: below 1e-9 of the fluid impulse), so the frozen
    jam's impulse all went to the rack."""
    model = runs[0][4]
    led = model.momentum_ledger()
    assert led["relative_exchange_residual"] < 1e-12
    fluid = np.abs(led["fluid_impulse_on_bodies"]).sum()
    assert np.abs(led["bed_friction_impulse_on_bodies"]).sum() < 1e-9 * fluid, led
    assert led["obstacle_contact_impulse_on_bodies"][0] < -0.5 * fluid


def test_late_log_wakes_the_frozen_jam_and_is_stopped(runs):
    """The late log wakes the frozen jam, is held upstream of the rack, and the jam (the log
    with it) freezes again; the frozen jam costs fewer DEM sub-steps than the sub-stepped
    one (at most half)."""
    model, dem = runs[0][4], runs[1][4]
    freezer = model._freezer
    b = model.bodies
    late = b.names.index("late")
    assert freezer.wakes >= 1 and freezer.freezes >= 2
    assert 23.0 < b.x[late] < 25.0 and np.hypot(b.u[late], b.v[late]) < 0.05
    assert freezer.frozen[late]
    assert model.dem_substeps < 0.5 * dem.dem_substeps, (model.dem_substeps, dem.dem_substeps)
    summary = model.summary()
    assert summary["debris_jam_wakes"] == freezer.wakes


def test_advance_holds_frozen_bodies_until_an_awake_one_comes_near():
    """``advance(..., frozen=...)``: a frozen disc is not moved by its force; a disc
    closing in on it shares its contact cluster and wakes it."""
    discs = [{"name": f"d{k}", "shape": "disc", "radius": 0.5, "thickness": 0.2,
              "density": 500.0, "x": x, "y": 0.0} for k, x in enumerate((0.0, 3.0))]
    state = BodyState.from_bodies(discs)
    force = np.array([[10.0, 0.0], [-10.0, 0.0]])
    frozen = np.array([True, False])
    advance(state, _params(), force, None, None, 0.01, clusters=True, frozen=frozen)
    assert state.x[0] == 0.0 and state.u[0] == 0.0 and frozen[0]
    assert state.u[1] < 0.0
    state.x[1] = 1.0 + 1e-3  # nearly touching
    state.u[1] = -1.0
    advance(state, _params(), force, None, None, 0.01, clusters=True, frozen=frozen)
    assert not frozen[0] and state.u[0] != 0.0


def _params():
    from flotsim.dem import DemParams

    return DemParams()
