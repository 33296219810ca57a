"""Floating and grounded bodies in lakes far from zero: a river at +250 m, a harbour at -30 m.

The flow stores levels relative to its lowest bed; the coupling samples those.  A body at rest
in a lake at any elevation must float at its Archimedes draft and stay at rest.
"""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.grid import Grid
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel

from ._flows import RHO, G, coupled, run

BODIES = [
    dict(name="box", shape="box", length=0.4, width=0.3, height=0.2, density=600.0, x=1.0,
         y=1.0, heading=0.3),
    dict(name="log", shape="cylinder", length=0.6, radius=0.05, density=700.0, x=2.2, y=1.0,
         heading=1.1),
    # grounded: draft 0.9 * 0.5 = 0.45 m > depth 0.3 m
    dict(name="crate", shape="box", length=0.3, width=0.3, height=0.5, density=900.0, x=1.6,
         y=2.2),
]


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_bodies_at_rest_in_a_lake_far_from_zero(bed):
    grid = Grid(0.0, 3.2, 0.0, 3.2, 0.05)
    xx, yy = grid.centres()
    z = bed + 0.02 * np.exp(-((xx - 2.6) ** 2 + (yy - 2.6) ** 2) / 0.1)  # not flat
    level = bed + 0.3
    flow = ShallowWaterModel(grid, z, boundaries={
        "west": Boundary("level", np.zeros(1), np.array([level]))})
    flow.set_state(level)
    model = coupled(flow, BODIES)
    f = model.fluid_forces(0.0)
    assert list(f.grounded) == [False, False, True]
    # Archimedes draft of the box: height * density / rho, to round-off
    assert abs(f.immersion[0] - 0.2 * 600.0 / RHO) <= 1e-12
    # the log's draft gives a submerged volume of mass / rho
    r = 0.05
    d = f.immersion[1]
    segment = r * r * np.arccos((r - d) / r) - (r - d) * np.sqrt(2 * r * d - d * d)
    assert abs(segment * 0.6 - 700.0 * np.pi * r * r * 0.6 / RHO) <= 1e-9 * segment * 0.6
    # the grounded crate: its bed load is its weight less the buoyancy of 0.3 m of water
    mass = 900.0 * 0.3 * 0.3 * 0.5
    h = f.depth[2]
    assert h == pytest.approx(0.3, abs=1e-6)  # the bump lifts the bed there by 2e-7 m
    assert f.bed_load[2] == pytest.approx(G * (mass - RHO * 0.3 * 0.3 * h), rel=1e-12)
    assert f.immersion[2] == pytest.approx(h, abs=1e-12)
    assert np.max(np.abs(f.force)) <= 1e-9
    start = np.stack([model.bodies.x.copy(), model.bodies.y.copy()])
    peak = {"w": 0.0}

    def record(m):
        peak["w"] = max(peak["w"], float(np.max(np.hypot(m.bodies.u, m.bodies.v))))

    run(model, 1.0, cfl=0.5, record=record)
    assert model.steps > 20
    assert peak["w"] <= 1e-8
    assert np.max(np.abs(np.stack([model.bodies.x, model.bodies.y]) - start)) <= 1e-8
    assert np.max(np.abs(model.flow.level[model.flow.depth > 0] - level)) <= 1e-10
    assert np.max(np.hypot(model.flow.u, model.flow.v)) <= 1e-10
