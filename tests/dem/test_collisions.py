"""Cundall-Strack contacts: restitution, momentum, overlap, Coulomb friction, rotation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flotsim import dem
from flotsim.dem import SHAPE_BOX, SHAPE_CYLINDER, SHAPE_DISC

from ._helpers import discs, run


@pytest.mark.parametrize("e", [0.2, 0.5, 0.9])
def test_head_on_restitution_momentum_overlap(e):
    """Two unequal discs meeting head-on at 2 m/s.

    Thresholds: recovered e within 2 % of the input, momentum conserved to 1e-12 relative,
    largest overlap below 5 % of the radius.
    """
    st = dem.BodyState.from_arrays(
        [SHAPE_DISC, SHAPE_DISC], [(0.1, 0.05, 0), (0.08, 0.05, 0)], [0.0, 0.3], [0.0, 0.0],
        density=[500.0, 800.0], u=[1.5, -0.5],
    )  # fmt: skip
    params = dem.DemParams(restitution=e, friction=0.4)
    p0 = st.momentum()
    scale = np.sum(st.mass * np.abs(st.u))
    reports = run(st, params, 0.2)
    rel = st.u[1] - st.u[0]
    e_rec = rel / 2.0
    assert abs(e_rec / e - 1.0) <= 0.02, e_rec
    assert np.all(np.abs(st.momentum() - p0) <= 1e-12 * scale)
    overlap = max(r.max_overlap_ratio for r in reports)
    assert 0.0 < overlap <= 0.05
    assert np.all(st.omega == 0.0) and np.all(st.v == 0.0)


@pytest.mark.parametrize("e", [0.2, 0.5, 0.9])
def test_disc_rebounds_off_a_wall(e):
    """Normal wall impact: rebound speed e v (2 %) and impact impulse m (1 + e) v (1 %)."""
    st = discs([0.85], [0.0], u=[1.0])
    walls = dem.Walls(-5.0, 1.0, -5.0, 5.0)
    params = dem.DemParams(restitution=e)
    reports = run(st, params, 0.3, walls=walls, until=lambda s: s.u[0] < 0 and s.x[0] < 0.899)
    assert abs(-st.u[0] / e - 1.0) <= 0.02
    impacts = [i for r in reports for i in r.impacts]
    assert len(impacts) == 1 and impacts[0].target == "wall_east"
    m = st.mass[0]
    assert abs(impacts[0].impulse / (m * (1.0 - st.u[0])) - 1.0) <= 1e-9
    assert abs(impacts[0].impulse / (m * (1.0 + e)) - 1.0) <= 0.01
    assert impacts[0].peak_force > 0.0


@pytest.mark.parametrize(
    ("shape", "dims", "heading", "gap"),
    [
        (SHAPE_CYLINDER, (0.5, 0.05, 0.0), 0.0, 0.5),  # logs end to end, on a common axis
        (SHAPE_CYLINDER, (0.5, 0.05, 0.0), math.pi / 2, 0.1),  # logs side by side (parallel)
        (SHAPE_BOX, (1.0, 0.4, 0.3), 0.0, 1.0),
        (SHAPE_BOX, (1.0, 0.4, 0.3), math.pi / 2, 0.4),  # boxes side by side
    ],
)
def test_capsule_restitution_without_spurious_spin(shape, dims, heading, gap):
    """Central impacts of logs and boxes: e within 2 %, no torque (|omega| < 1e-9 rad/s)."""
    e = 0.5
    st = dem.BodyState.from_arrays(
        [shape, shape], [dims, dims], [0.0, gap + 0.2], [0.0, 0.0], density=600.0,
        heading=heading, u=[1.0, -1.0],
    )  # fmt: skip
    run(st, dem.DemParams(restitution=e), 0.4)
    assert abs((st.u[1] - st.u[0]) / 2.0 / e - 1.0) <= 0.02
    assert np.all(np.abs(st.omega) < 1e-9)
    assert np.all(np.abs(st.v) < 1e-12)


def _oblique(mu, v_tangential, e=0.5):
    """A disc (R = 0.1 m) hitting the east wall at 1 m/s with a tangential velocity."""
    st = discs([0.85], [0.0], u=[1.0], v=[v_tangential])
    walls = dem.Walls(-5.0, 1.0, -5.0, 5.0)
    reports = run(st, dem.DemParams(restitution=e, friction=mu), 0.3, walls=walls,
                  until=lambda s: s.u[0] < 0 and s.x[0] < 0.899)  # fmt: skip
    m, inertia, r = st.mass[0], st.inertia[0], st.radius[0]
    j_n = m * (1.0 - st.u[0])
    j_t = m * (v_tangential - st.v[0])
    slip_after = st.v[0] + st.omega[0] * r  # velocity of the contact point along the wall
    return st, reports, j_n, j_t, slip_after, inertia, r


def test_oblique_impact_sliding_obeys_coulomb():
    """Gross sliding (mu = 0.1, slip 2 m/s): J_t = mu J_n (<= to 1e-9, >= 99 %), the slip keeps
    its sign, and the spin is I omega = -J_t (R - delta/2) (1 %)."""
    mu = 0.1
    st, _, j_n, j_t, slip_after, inertia, r = _oblique(mu, 2.0)
    assert j_t <= mu * j_n * (1.0 + 1e-9)
    assert j_t >= 0.99 * mu * j_n
    assert slip_after > 0.0
    assert st.omega[0] < 0.0  # friction on the east side pushes -y: clockwise spin
    assert abs(-inertia * st.omega[0] / (j_t * r) - 1.0) <= 0.01


@pytest.mark.parametrize(("mu", "slip"), [(1.0, 0.1), (0.5, 0.3)])
def test_oblique_impact_sticking_stays_inside_the_cone(mu, slip):
    """Small slip, large mu: the tangential spring sticks (J_t < 0.5 mu J_n), the contact point
    rebounds tangentially (slip reverses) and the disc spins, I omega = -J_t R (1 %)."""
    st, _, j_n, j_t, slip_after, inertia, r = _oblique(mu, slip)
    assert 0.0 < j_t < 0.5 * mu * j_n
    assert slip_after < 0.0
    assert abs(-inertia * st.omega[0] / (j_t * r) - 1.0) <= 0.01


def test_tangential_impulse_never_exceeds_coulomb_over_many_angles():
    """For impact angles from 5 to 85 degrees and mu in {0.2, 0.6}: J_t <= mu J_n (1e-9)."""
    for mu in (0.2, 0.6):
        for deg in (5, 20, 45, 70, 85):
            a = math.radians(deg)
            st = discs([0.85], [0.0], u=[math.cos(a)], v=[math.sin(a) * 2.0])
            u0, v0 = st.u[0], st.v[0]
            walls = dem.Walls(-5.0, 1.0, -5.0, 5.0)
            params = dem.DemParams(restitution=0.5, friction=mu)
            run(st, params, 2.0, walls=walls, until=lambda s: s.u[0] < 0 and s.x[0] < 0.899)
            j_n = st.mass[0] * (u0 - st.u[0])
            j_t = st.mass[0] * abs(v0 - st.v[0])
            assert j_n > 0.0
            assert j_t <= mu * j_n * (1.0 + 1e-9), (mu, deg)


def test_log_hit_off_centre_turns():
    """A disc hitting the end of a log sideways makes it turn and translate; linear and
    angular momentum (about the origin) are conserved to 1e-12 and 1e-9 relative."""
    st = dem.BodyState.from_arrays(
        [SHAPE_CYLINDER, SHAPE_DISC], [(1.0, 0.05, 0), (0.05, 0.05, 0)], [0.0, 0.45],
        [0.0, -0.3], density=[600.0, 900.0], heading=[0.0, 0.0], v=[0.0, 2.0],
    )  # fmt: skip

    def ang_mom(s):
        return float(np.sum(s.inertia * s.omega + s.mass * (s.x * s.v - s.y * s.u)))

    p0, l0 = st.momentum(), ang_mom(st)
    run(st, dem.DemParams(restitution=0.5, friction=0.3), 0.3)
    assert st.omega[0] > 0.1  # hit at +x end from below: counter-clockwise
    assert st.v[0] > 0.0
    scale = st.mass[1] * 2.0
    assert np.all(np.abs(st.momentum() - p0) <= 1e-12 * scale)
    assert abs(ang_mom(st) - l0) <= 1e-9 * scale * 0.5


def test_restitution_law():
    """The damping ratio reproduces e for the tension-free dashpot (round trip 1e-12)."""
    from flotsim.dem.params import MAX_DAMPING_RATIO, restitution_from_damping

    for e in (0.05, 0.1, 0.2, 0.5, 0.9, 0.99):
        assert abs(restitution_from_damping(dem.damping_ratio(e)) - e) <= 1e-12
    assert dem.damping_ratio(1.0) == 0.0
    assert dem.damping_ratio(0.0) == MAX_DAMPING_RATIO
    assert abs(restitution_from_damping(1.0) - math.exp(-2.0)) < 1e-15
    z = np.linspace(0.0, MAX_DAMPING_RATIO, 400)
    e = [restitution_from_damping(v) for v in z]
    assert np.all(np.diff(e) < 0.0)
