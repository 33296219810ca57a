"""Grounded bodies (Coulomb bed friction), 1D mode, fluid forces and torques."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flotsim import dem
from flotsim.dem import SHAPE_BOX, SHAPE_CYLINDER

BOX = (2.0, 1.0, 1.0)


def _grounded_box(**kw):
    st = dem.BodyState.from_arrays([SHAPE_BOX], [BOX], [0.0], [0.0], density=800.0, **kw)
    # in 0.3 m of water the box (draft 0.8 m) sits on the bed
    load = dem.bed_normal_load([SHAPE_BOX], [BOX], [0.3], [800.0])
    return st, load


@pytest.mark.parametrize("direction", [0.0, 0.7, 2.5])
def test_grounded_body_below_static_friction_stays_at_rest(direction):
    """|F| = 0.95 mu_s N in any direction: |u|, |v| <= 1e-12 m/s over 200 flow steps."""
    st, load = _grounded_box()
    params = dem.DemParams(bed_friction=0.5, kinetic_bed_friction=0.4)
    f = 0.95 * 0.5 * load[0]
    force = [[f * math.cos(direction), f * math.sin(direction)]]
    for _ in range(200):
        dem.advance(st, params, force, [0.0], load, 0.01)
    assert abs(st.u[0]) <= 1e-12 and abs(st.v[0]) <= 1e-12
    assert st.x[0] == 0.0 and st.y[0] == 0.0


def test_grounded_body_above_static_friction_slides_with_kinetic_acceleration():
    """|F| = 1.2 mu_s N: it slides with a = (F - mu_k N) / m (1 %), along the force."""
    st, load = _grounded_box()
    params = dem.DemParams(bed_friction=0.5, kinetic_bed_friction=0.4)
    n_load = load[0]
    f = 1.2 * 0.5 * n_load
    direction = 0.3
    force = [[f * math.cos(direction), f * math.sin(direction)]]
    t_end = 2.0
    for _ in range(200):
        dem.advance(st, params, force, [0.0], load, t_end / 200)
    a = (f - 0.4 * n_load) / st.mass[0]
    speed = math.hypot(st.u[0], st.v[0])
    assert abs(speed / (a * t_end) - 1.0) <= 0.01
    assert abs(math.atan2(st.v[0], st.u[0]) - direction) <= 1e-12
    dist = math.hypot(st.x[0], st.y[0])
    assert abs(dist / (0.5 * a * t_end**2) - 1.0) <= 0.01


def test_kinetic_friction_stops_a_sliding_body_without_reversing_it():
    """A grounded box launched at 1 m/s stops after t = u / (mu_k g') and stays stopped."""
    st, load = _grounded_box(u=1.0)
    params = dem.DemParams(bed_friction=0.5, kinetic_bed_friction=0.4)
    decel = 0.4 * load[0] / st.mass[0]
    t_stop = 1.0 / decel
    dt = t_stop / 100
    for _ in range(99):
        dem.advance(st, params, None, None, load, dt)
    assert st.u[0] > 0.0
    for _ in range(100):
        dem.advance(st, params, None, None, load, dt)
    assert st.u[0] == 0.0
    assert abs(st.x[0] / (0.5 / decel) - 1.0) <= 0.01


def test_grounded_body_refloats_when_load_vanishes():
    """With bed_normal_load 0 the same force accelerates it freely: a = F / m (1e-12)."""
    st, load = _grounded_box()
    params = dem.DemParams()
    f = 0.4 * load[0]  # held by static friction (mu_s = 0.5) ...
    dem.advance(st, params, [[f, 0.0]], None, load, 0.1)
    assert st.u[0] == 0.0
    dem.advance(st, params, [[f, 0.0]], None, [0.0], 0.1)  # ... until the water lifts it
    assert abs(st.u[0] / (f / st.mass[0] * 0.1) - 1.0) <= 1e-12


def test_yaw_friction_holds_and_releases():
    """A torque below mu_s N r_f leaves a grounded body unturned; a larger one turns it."""
    st, load = _grounded_box()
    params = dem.DemParams(bed_friction=0.5, kinetic_bed_friction=0.5)
    r_f = (2.0 / 3.0) * math.sqrt(2.0 * st.inertia[0] / st.mass[0])
    limit = 0.5 * load[0] * r_f
    dem.advance(st, params, None, [0.9 * limit], load, 0.1)
    assert st.omega[0] == 0.0 and st.heading[0] == 0.0
    dem.advance(st, params, None, [1.5 * limit], load, 0.1)
    assert abs(st.omega[0] / (0.5 * limit / st.inertia[0] * 0.1) - 1.0) <= 1e-9


def test_floating_body_under_constant_force_and_torque():
    """Free floating body: u = F t / m and omega = T t / I to 1e-12 (symplectic Euler is exact
    for constant forces in the velocities)."""
    st = dem.BodyState.from_arrays([SHAPE_CYLINDER], [(1.0, 0.1, 0.0)], [0.0], [0.0],
                                   density=600.0)  # fmt: skip
    params = dem.DemParams()
    for _ in range(10):
        dem.advance(st, params, [[3.0, -2.0]], [0.5], None, 0.05)
    t = 0.5
    assert abs(st.u[0] - 3.0 * t / st.mass[0]) <= 1e-12 * abs(3.0 * t / st.mass[0])
    assert abs(st.v[0] + 2.0 * t / st.mass[0]) <= 1e-12 * abs(2.0 * t / st.mass[0])
    assert abs(st.omega[0] - 0.5 * t / st.inertia[0]) <= 1e-12 * (0.5 * t / st.inertia[0])
    assert abs(st.time - t) <= 1e-12


def test_one_dimensional_mode_keeps_y_v_heading_omega():
    """one_dimensional=True: y, v, heading and omega are left exactly as they were, even under
    transverse forces, torques and oblique contacts; x moves and bodies collide along x."""
    st = dem.BodyState.from_arrays(
        [SHAPE_CYLINDER, SHAPE_CYLINDER], [(0.1, 0.02, 0.0)] * 2, [0.0, 0.3], [0.5, 0.51],
        density=600.0, heading=[0.4, 1.2], u=[1.0, 0.0], v=[0.25, -0.1], omega=[0.5, 0.0],
    )  # fmt: skip
    before = {k: getattr(st, k).copy() for k in ("y", "v", "heading", "omega")}
    params = dem.DemParams(restitution=0.5)
    for _ in range(250):
        dem.advance(st, params, [[0.01, 5.0], [0.0, -3.0]], [0.2, -0.1], None, 2e-3,
                    one_dimensional=True)  # fmt: skip
    for k, val in before.items():
        assert np.array_equal(getattr(st, k), val), k
    assert st.u[1] > 0.0  # the collision happened, along x
    assert st.x[1] > 0.3
