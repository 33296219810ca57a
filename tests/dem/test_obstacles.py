"""Walls, polygon structures, impact events and bodies leaving through open sides."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flotsim import dem
from flotsim.errors import UserError

from ._helpers import discs, run

SQUARE = [(0.0, -0.25), (0.5, -0.25), (0.5, 0.25), (0.0, 0.25)]


def test_impact_on_a_structure_reports_target_peak_and_impulse():
    """A disc hitting a square pier head-on: one ImpactEvent named after the pier, impulse
    = m |Delta v| (1e-9 relative) = m (1 + e) v (2 %), peak force about the elastic estimate
    v sqrt(k m) (within 30 %), and the mean force on the pier over the steps balances."""
    e, v0 = 0.5, 2.0
    st = discs([-0.2], [0.0], u=[v0])
    pier = dem.Structures.from_polygons([SQUARE], names=["pier"])
    params = dem.DemParams(restitution=e)
    reports = run(st, params, 0.3, structures=pier, until=lambda s: s.u[0] < 0 and s.x[0] < -0.15)
    impacts = [i for r in reports for i in r.impacts]
    assert [i.target for i in impacts] == ["pier"]
    ev = impacts[0]
    m = st.mass[0]
    dv = v0 - st.u[0]
    assert abs(ev.impulse / (m * dv) - 1.0) <= 1e-9
    assert abs(ev.impulse / (m * (1.0 + e) * v0) - 1.0) <= 0.02
    k = reports[0].stiffness
    assert 0.7 <= ev.peak_force / (v0 * math.sqrt(k * m)) <= 1.3
    assert ev.body_name == st.names[0] and ev.t_end > ev.t_start
    # time-mean force on the pier times dt adds up to the impulse (x component)
    pushed = sum(r.structure_force[0, 1] * r.dt for r in reports)
    assert abs(pushed / (m * dv) - 1.0) <= 1e-9
    assert max(r.structure_peak_normal[0] for r in reports) == pytest.approx(ev.peak_force)


def test_thin_plate_is_not_tunnelled():
    """A disc (R = 0.1 m) bouncing on a plate 2 cm thick rebounds from the near side; the far
    side of the plate never pulls it through (regression: one-sided edges)."""
    plate = [(0.0, -1.0), (0.02, -1.0), (0.02, 1.0), (0.0, 1.0)]
    st = discs([-0.2], [0.3], u=[2.0])
    structures = dem.Structures.from_polygons([plate])
    params = dem.DemParams(restitution=0.8)
    run(st, params, 0.3, structures=structures, until=lambda s: s.u[0] < 0 and s.x[0] < -0.15)
    assert st.u[0] < 0.0 and st.x[0] < -0.1
    assert abs(-st.u[0] / 2.0 / 0.8 - 1.0) <= 0.02


def test_convex_corner_is_one_contact():
    """Hitting a square's corner along its diagonal: the rebound is along the diagonal with
    e recovered (2 %): the corner acts once, not once per edge."""
    e = 0.5
    c = 1.0 / math.sqrt(2.0)
    r = 0.1
    st = discs([-(r + 0.05) * c], [-0.25 - (r + 0.05) * c], u=[c], v=[c], radius=r)
    pier = dem.Structures.from_polygons([SQUARE], names=["pier"])
    reports = run(st, dem.DemParams(restitution=e, friction=0.0), 0.4, structures=pier,
                  until=lambda s: s.u[0] < 0 and s.x[0] < -0.2)  # fmt: skip
    assert abs(st.u[0] - st.v[0]) <= 1e-9
    assert abs(math.hypot(st.u[0], st.v[0]) / e - 1.0) <= 0.02
    assert len([i for rep in reports for i in rep.impacts]) == 1


def test_body_slides_along_a_structure_face():
    """Grazing a long wall-like structure at 10 degrees with friction: J_t <= mu J_n."""
    mu = 0.3
    block = [(-5.0, 0.0), (5.0, 0.0), (5.0, 1.0), (-5.0, 1.0)]
    a = math.radians(10.0)
    st = discs([-1.0], [-0.15], u=[2.0 * math.cos(a)], v=[2.0 * math.sin(a)])
    u0, v0 = st.u[0], st.v[0]
    structures = dem.Structures.from_polygons([block])
    params = dem.DemParams(restitution=0.5, friction=mu)
    run(st, params, 0.5, structures=structures, until=lambda s: s.v[0] < 0 and s.y[0] < -0.2)
    j_n = st.mass[0] * (v0 - st.v[0])
    j_t = st.mass[0] * abs(u0 - st.u[0])
    assert j_n > 0 and j_t <= mu * j_n * (1.0 + 1e-9)


def test_body_leaving_through_an_open_side_is_removed_and_reported():
    """East side open: the body is deactivated with an ExitRecord (no error), and never
    reported twice; the other body stays."""
    st = discs([9.8, 5.0], [0.5, 0.5], u=[1.0, 0.0])
    st.names[:] = ["D1", "D2"]
    walls = dem.Walls(0.0, 10.0, 0.0, 1.0, east="open")
    params = dem.DemParams()
    reports = run(st, params, 0.5, dt=0.01, walls=walls)
    exits = [x for r in reports for x in r.exits]
    assert len(exits) == 1
    ex = exits[0]
    assert (ex.index, ex.name, ex.side) == (0, "D1", "east")
    assert 0.19 <= ex.time <= 0.21  # centre crosses x = 10 at t = 0.2 s
    assert not st.active[0] and st.active[1]
    assert st.exit_side[0] == 1 and st.exit_time[0] == ex.time
    assert st.momentum()[0] == 0.0  # only active bodies count


def test_body_bounces_off_a_solid_side_but_leaves_through_an_open_one():
    st = discs([0.15, 0.15], [0.5, 0.5 + 0.5], u=[-1.0, 0.0], v=[0.0, 1.0])
    walls = dem.Walls(0.0, 10.0, 0.0, 1.2, north="open")
    reports = run(st, dem.DemParams(), 1.0, dt=0.01, walls=walls)
    assert st.active[0] and st.u[0] > 0  # west wall bounced it
    assert not st.active[1] and [x.side for r in reports for x in r.exits] == ["north"]
    assert any(i.target == "wall_west" for r in reports for i in r.impacts)


def test_walls_and_structures_validate_input():
    with pytest.raises(UserError):
        dem.Walls(1.0, 0.0, 0.0, 1.0)
    with pytest.raises(UserError):
        dem.Walls(0.0, 1.0, 0.0, 1.0, east="porous")
    with pytest.raises(UserError, match="pier"):
        dem.Structures.from_polygons([[(0, 0), (1, 1)]], names=["pier"])
    with pytest.raises(UserError):
        dem.DemParams(restitution=1.5)
    with pytest.raises(UserError):
        dem.DemParams(bed_friction=0.3, kinetic_bed_friction=0.4)


def test_structure_edges_link_to_the_previous_edge():
    s = dem.Structures.from_polygons([SQUARE, SQUARE[::-1]], names=["a", "b"])
    assert s.edge_prev.tolist() == [3, 0, 1, 2, 7, 4, 5, 6]
    # outward normals of both orientations point away from the centroid (0.25, 0)
    mid = 0.5 * (s.edge_start + s.edge_end)
    assert np.all(np.sum((mid - [0.25, 0.0]) * s.edge_normal, axis=1) > 0)


def test_no_bodies_and_no_active_bodies_are_fine():
    """An empty state and a state whose bodies have all left advance without error."""
    empty = dem.BodyState.from_bodies([])
    assert dem.advance(empty, dem.DemParams(), None, None, None, 0.01).exits == []
    st = discs([0.0], [0.0], u=[1.0])
    walls = dem.Walls(-1.0, 0.05, -1.0, 1.0, east="open")
    assert len(dem.advance(st, dem.DemParams(), None, None, None, 0.1, walls).exits) == 1
    rep = dem.advance(st, dem.DemParams(), None, None, None, 0.1, walls)
    assert rep.exits == [] and not st.active[0] and abs(st.time - 0.2) < 1e-12
