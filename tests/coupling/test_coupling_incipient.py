"""Incipient motion of a grounded body: it stays below the bed-friction threshold, slides above.

A box of density 800 kg/m^3 (draft 0.16 m) stands in a 5 cm deep uniform stream, so it is
grounded with the bed load N = g (m - rho V(h)) and feels the dynamic pressure
F = rho U^2 W h on its upstream face (no hydrostatic difference in a uniform stream).
"""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.grid import Grid
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel

from ._flows import RHO, G, coupled, run, uniform_channel

U = 1.0
DEPTH = 0.05
BOX = dict(name="box", shape="box", length=0.2, width=0.3, height=0.2, density=800.0, x=2.0,
           y=0.5)


def _threshold() -> tuple[float, float]:
    force = RHO * U**2 * BOX["width"] * DEPTH
    mass = BOX["density"] * BOX["length"] * BOX["width"] * BOX["height"]
    load = G * (mass - RHO * BOX["length"] * BOX["width"] * DEPTH)
    return force, load


def test_the_force_and_bed_load_of_the_grounded_box():
    force, load = _threshold()
    m = coupled(uniform_channel(DEPTH, U), [BOX], two_way=False)
    f = m.fluid_forces(0.0)
    assert f.grounded[0]
    assert f.force[0, 0] == pytest.approx(force, rel=1e-12)
    assert f.bed_load[0] == pytest.approx(load, rel=1e-12)


@pytest.mark.parametrize(("ratio", "moves"), [(1.2, False), (0.8, True)])
def test_grounded_box_stays_below_and_slides_above_the_friction_threshold(ratio, moves):
    force, load = _threshold()
    mu = ratio * force / load
    m = coupled(uniform_channel(DEPTH, U), [BOX], two_way=False, bed_friction=mu)
    run(m, 0.5)
    b = m.bodies
    if moves:
        # kinetic friction: m dw/dt = F(w) - mu N, so it accelerates from rest
        assert b.u[0] > 0.05 and b.x[0] > BOX["x"] + 0.01
    else:
        assert b.u[0] == 0.0 and b.x[0] == BOX["x"]


def test_a_grounded_log_refloats_when_the_water_rises():
    grid = Grid(0.0, 2.0, 0.0, 1.0, 0.02, one_dimensional=True)
    inflow = Boundary("discharge", np.zeros(1), np.array([0.03]))  # m^2/s, fills the flume
    flow = ShallowWaterModel(grid, np.zeros((1, grid.nx)), boundaries={"west": inflow})
    flow.set_state(0.01)
    m = coupled(flow, [dict(name="log", shape="cylinder", length=0.3, radius=0.02,
                            density=600.0, x=1.5, y=0.5, heading=np.pi / 2)])
    draft = m.bodies.draft[0]
    assert m.fluid_forces(0.0).grounded[0] and m.fluid_forces(0.0).bed_load[0] > 0.0
    states = []
    run(m, 2.0, record=lambda mm: states.append(mm.diagnostics().grounded[0]))
    f = m.fluid_forces(0.0)
    assert f.depth[0] > draft and not f.grounded[0] and f.bed_load[0] == 0.0
    assert f.immersion[0] == pytest.approx(draft)
    assert states[0] and not states[-1]
