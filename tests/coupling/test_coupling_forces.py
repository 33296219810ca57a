"""Flow sampling and fluid forces on single bodies (Eqs. 4-6), without time stepping."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.coupling import body_height, flow_arrays, fluid_forces, sample_points
from flotsim.coupling.forces import face_geometry, face_ray
from flotsim.dem import BodyState, bed_normal_load, face_points
from flotsim.grid import Grid
from flotsim.swe.model import ShallowWaterModel

from ._flows import RHO, G, uniform_channel


def _forces(flow, state, dt=0.0, beta=1.0, c=1.0, samples=5):
    return fluid_forces(state, flow_arrays(flow), water_density=RHO, gravity=G, beta=beta,
                        dynamic_coefficient=c, dt=dt, samples=samples)


def _basin(level, u=0.0, v=0.0, bed=0.0, n=40, size=2.0):
    grid = Grid(0.0, size, 0.0, size, size / n)
    flow = ShallowWaterModel(grid, np.broadcast_to(bed, (n, n)).copy())
    flow.set_state(level, u, v)
    return flow


def test_face_points_inside_kernel_match_the_dem():
    rng = np.random.default_rng(0)
    n, k = 30, 5
    code = rng.integers(0, 3, n)
    dims = rng.uniform(0.05, 0.5, (n, 3))
    x, y = rng.normal(size=(2, n))
    heading, direction = rng.uniform(-4.0, 4.0, (2, n))
    back, front, strip = face_points(code, dims, x, y, heading, direction, k)
    for i in range(n):
        ex, ey = np.cos(direction[i]), np.sin(direction[i])
        geo = face_geometry(code[i], *dims[i], heading[i], ex, ey, k)
        assert geo[0] == pytest.approx(strip[i], abs=1e-15)
        for j in range(k):
            off, t_in, t_out = face_ray(code[i], *dims[i], *geo, j, k)
            base = np.array([x[i] - off * ey, y[i] + off * ex])
            assert np.allclose(base + t_in * np.array([ex, ey]), back[i, j], atol=1e-14)
            assert np.allclose(base + t_out * np.array([ex, ey]), front[i, j], atol=1e-14)


def test_bed_load_matches_the_dem_and_buoyancy_carries_floating_bodies():
    bodies = [dict(name="disc", shape="disc", radius=0.1, thickness=0.05, density=700.0),
              dict(name="log", shape="cylinder", length=0.4, radius=0.03, density=600.0),
              dict(name="box", shape="box", length=0.3, width=0.2, height=0.1, density=800.0),
              dict(name="rock", shape="box", length=0.1, width=0.1, height=0.1,
                   density=2500.0)]
    for depth in (0.0, 0.01, 0.03, 0.2):
        flow = uniform_channel(max(depth, 0.0), 0.0, length=2.0)
        xs = np.linspace(0.4, 1.6, len(bodies))
        state = BodyState.from_bodies([{**b, "x": x, "y": 0.5} for b, x in zip(bodies, xs,
                                                                                  strict=True)])
        f = _forces(flow, state)
        ref = bed_normal_load(state.shape, state.dims, depth, state.density, G, RHO)
        assert np.allclose(f.bed_load, ref, rtol=1e-12, atol=1e-12)
        assert np.array_equal(f.grounded, (depth < state.draft) | (state.density >= RHO))
        assert np.all(f.bed_load[~f.grounded] == 0.0)
        wetted = np.minimum(depth, body_height(state))  # a submerged rock: its height
        np.testing.assert_allclose(f.immersion, np.where(f.grounded, wetted, state.draft),
                                   atol=1e-12)


def test_sampling_is_exact_for_linear_fields_and_wet_only_at_a_shore():
    grid = Grid(0.0, 2.0, 0.0, 1.0, 0.1)
    xx, yy = grid.centres()
    flow = ShallowWaterModel(grid, 0.1 * xx)  # a beach rising to the east
    flow.set_state(0.5 + 0.0 * xx, u=0.3 + 0.2 * xx - 0.1 * yy)
    pts = np.array([[0.52, 0.33], [0.77, 0.61], [1.01, 0.44]])
    s = sample_points(flow, pts)
    np.testing.assert_allclose(s["u"], 0.3 + 0.2 * pts[:, 0] - 0.1 * pts[:, 1], atol=1e-12)
    np.testing.assert_allclose(s["bed"], 0.1 * pts[:, 0], atol=1e-12)
    lake = ShallowWaterModel(grid, 0.1 * xx)
    lake.set_state(0.1)  # shoreline at x = 1 m
    s = sample_points(lake, np.array([[0.97, 0.5], [1.02, 0.5], [1.5, 0.5]]))
    assert s["level"][0] == pytest.approx(0.1, abs=1e-15)  # all corners wet
    assert s["level"][1] == pytest.approx(0.1, abs=1e-15)  # one side dry: wet corners only
    assert s["wet"][2] == 0.0 and s["depth"][2] == 0.0


def test_surface_slope_pushes_a_floating_box_by_minus_rho_g_v_grad_eta():
    a = 0.01  # surface slope
    grid = Grid(0.0, 2.0, 0.0, 2.0, 0.05)
    xx, _ = grid.centres()
    flow = ShallowWaterModel(grid, np.zeros(xx.shape))
    flow.set_state(0.3 + a * (xx - 1.0))
    state = BodyState.from_bodies([
        dict(name="box", shape="box", length=0.3, width=0.2, height=0.1, density=500.0,
             x=1.0, y=1.0),
        dict(name="disc", shape="disc", radius=0.15, thickness=0.1, density=500.0, x=1.0,
             y=0.5)])
    f = _forces(flow, state, samples=8)
    v_sub = state.mass / RHO
    expected = -RHO * G * v_sub * a
    assert f.force[0, 0] == pytest.approx(expected[0], rel=1e-9)
    assert f.force[1, 0] == pytest.approx(expected[1], rel=0.02)
    assert np.all(np.abs(f.force[:, 1]) < 1e-9 * np.abs(expected))


def test_drag_law_is_cd_over_two_times_the_pressure_model_for_a_body_at_rest():
    flow = uniform_channel(0.2, 0.6)
    state = BodyState.from_bodies([dict(name="log", shape="cylinder", length=0.3, radius=0.03,
                                        density=600.0, x=3.0, y=0.5, heading=np.pi / 2)])
    p = _forces(flow, state, c=1.0)
    d = _forces(flow, state, c=0.5 * 1.2)
    area = 0.3 * state.draft[0]  # log across the stream: side rectangle L x draft
    assert p.force[0, 0] == pytest.approx(RHO * 0.6**2 * area, rel=1e-12)
    assert d.force[0, 0] == pytest.approx(0.6 * p.force[0, 0], rel=1e-12)


def test_shear_flow_turns_a_log_and_uniform_flow_does_not():
    flow = _basin(0.3, u=0.5)
    log = dict(name="log", shape="cylinder", length=0.6, radius=0.03, density=600.0, x=1.0,
               y=1.0, heading=np.pi / 2)
    state = BodyState.from_bodies([log])
    assert abs(_forces(flow, state).torque[0]) < 1e-12
    grid = flow.grid
    _, yy = grid.centres()
    sheared = _basin(0.3, u=0.2 + 0.5 * yy)
    f = _forces(sheared, state)
    assert f.force[0, 0] > 0.0
    assert f.torque[0] < -1e-4  # faster flow at the north end turns it clockwise
