"""Sub-steps per contact cluster (``advance(..., clusters=True)``): each cluster from its own
stiffest contact, the bodies in no cluster in one step, and the same physics as sub-stepping
every body."""

from __future__ import annotations

import dataclasses

import numpy as np

from flotsim import dem
from flotsim.dem import SHAPE_DISC

from ._helpers import discs

#: a soft and a stiff body stiffness (N/m): sub-steps of a few ms and of a few tenths of a ms
SOFT, STIFF = 1.0e3, 1.0e5


def _pairs(k_left, k_right, gap=0.02, speed=1.0):
    """Two head-on pairs of 0.1 m discs 100 m apart, the left pair of stiffness ``k_left``,
    the right one of ``k_right``, each closing at 2 ``speed`` from a gap ``gap``."""
    x = [0.0, 0.2 + gap, 100.0, 100.2 + gap]
    return discs(x, [0.0] * 4, u=[speed, -speed, speed, -speed],
                 contact_stiffness=[k_left, k_left, k_right, k_right])  # fmt: skip


def _alone(state, idx):
    """A copy of ``state`` with only the bodies ``idx`` active."""
    sub = state.copy()
    sub.active[:] = False
    sub.active[idx] = True
    return sub


def test_two_clusters_take_their_own_substeps_and_conserve_momentum():
    """Two pairs 100 m apart, one 100 times stiffer: each takes the sub-steps of its own
    stable_substep (the report's body sub-steps are 2 n_soft + 2 n_stiff, its sub-steps the
    larger), and each pair's momentum is conserved to round-off through the whole impact."""
    st = _pairs(SOFT, STIFF)
    params = dem.DemParams(restitution=0.5, friction=0.4)
    dt = 0.02
    n_soft = int(np.ceil(dt / dem.stable_substep(_alone(st, [0, 1]), params) - 1e-9))
    n_stiff = int(np.ceil(dt / dem.stable_substep(_alone(st, [2, 3]), params) - 1e-9))
    assert n_stiff >= 8 * n_soft > 0
    p_left = st.mass[:2] @ st.u[:2]
    p_right = st.mass[2:] @ st.u[2:]
    scale = float(np.sum(st.mass * np.abs(st.u)))
    reports = [dem.advance(st, params, None, None, None, dt, clusters=True) for _ in range(25)]
    both = [r for r in reports if r.clusters == 2]
    assert both, "the two pairs were never sub-stepped in the same step"
    for r in both:
        assert r.contact_bodies == 4
        assert r.substeps == n_stiff
        assert r.body_substeps == 2 * n_soft + 2 * n_stiff
    assert st.u[0] < 0.0 < st.u[1] and st.u[2] < 0.0 < st.u[3]  # both pairs rebounded
    assert abs(st.mass[:2] @ st.u[:2] - p_left) <= 1e-12 * scale
    assert abs(st.mass[2:] @ st.u[2:] - p_right) <= 1e-12 * scale
    assert np.all(st.v == 0.0) and np.all(st.omega == 0.0)
    # the restitution of both pairs is the one asked for (2 %)
    assert abs((st.u[1] - st.u[0]) / 2.0 / 0.5 - 1.0) <= 0.02
    assert abs((st.u[3] - st.u[2]) / 2.0 / 0.5 - 1.0) <= 0.02


def test_a_free_body_takes_exactly_the_single_step_of_before():
    """A grounded body under a fluid force far from a colliding pair follows, bitwise, the one
    step per flow step the coupled model gave a step without any possible contact (the DEM
    with a sub-step as long as the step), while the pair is sub-stepped."""
    st = discs([0.0, 0.22, 50.0], [0.0, 0.0, 3.0], u=[1.0, -1.0, 0.4], v=[0.0, 0.0, -0.1],
               omega=[0.0, 0.0, 0.3])  # fmt: skip
    ref = discs([50.0], [3.0], u=[0.4], v=[-0.1], omega=[0.3])
    params = dem.DemParams(restitution=0.5, friction=0.4)
    one_step = dataclasses.replace(params, steps_per_period=1e-12)
    force = np.array([[0.0, 0.0], [0.0, 0.0], [1.5, -0.7]])
    torque = np.array([0.0, 0.0, 0.02])
    bed = np.array([0.0, 0.0, 0.8])
    sub = []
    for _ in range(40):
        r = dem.advance(st, params, force, torque, bed, 5e-3, clusters=True)
        sub.append(r.substeps)
        dem.advance(ref, one_step, force[2:], torque[2:], bed[2:], 5e-3)
        for name in ("x", "y", "heading", "u", "v", "omega"):
            assert getattr(st, name)[2] == getattr(ref, name)[0], name
    assert max(sub) > 1  # the pair was sub-stepped meanwhile


def test_head_on_impact_in_a_cluster_matches_global_substeps():
    """A disc hitting a wall and a head-on pair, with a far free body: the same restitution,
    peak force and impulse as sub-stepping every body, to 1e-9, when the sub-steps agree;
    and within 1 % when a much stiffer body elsewhere makes the global sub-step shorter."""
    params = dem.DemParams(restitution=0.5, friction=0.4)
    walls = dem.Walls(-5.0, 1.0, -5.0, 5.0)

    def scene(k_far):
        return discs([0.85, -2.0, -1.78, -3.0], [0.0, 0.0, 0.0, 3.0],
                     u=[1.0, 1.0, -1.0, 0.0],
                     contact_stiffness=[SOFT, SOFT, SOFT, k_far])  # fmt: skip

    def run(state, clusters):
        impacts = []
        for _ in range(60):
            r = dem.advance(state, params, None, None, None, 0.01, walls, clusters=clusters)
            impacts += r.impacts
        return impacts

    for k_far, tol in ((SOFT, 1e-9), (100.0 * SOFT, 1e-2)):
        a, b = scene(k_far), scene(k_far)
        ia, ib = run(a, True), run(b, False)
        assert len(ia) == len(ib) == 1 and ia[0].target == "wall_east"
        assert abs(ia[0].peak_force / ib[0].peak_force - 1.0) <= tol
        assert abs(ia[0].impulse / ib[0].impulse - 1.0) <= tol
        assert abs(a.u[0] / b.u[0] - 1.0) <= tol  # the wall's restitution
        assert abs((a.u[2] - a.u[1]) / (b.u[2] - b.u[1]) - 1.0) <= tol  # the pair's
        assert abs(-a.u[0] / 0.5 - 1.0) <= 0.02


def test_an_isolated_body_does_not_depend_on_the_other_clusters():
    """A disc bouncing off a wall follows the same trajectory, bitwise, whether or not other
    clusters collide elsewhere in the same steps (with its own sub-steps or others)."""
    params = dem.DemParams(restitution=0.5, friction=0.4)
    walls = dem.Walls(-50.0, 1.0, -5.0, 5.0)
    alone = discs([0.85], [0.0], u=[1.0], contact_stiffness=[SOFT])
    for k_others in (SOFT, 30.0 * SOFT):
        crowd = discs([0.85, -20.0, -19.78, -30.0, -29.78], [0.0, 1.0, 1.0, -2.0, -2.0],
                      u=[1.0, 1.0, -1.0, 2.0, -2.0],
                      contact_stiffness=[SOFT] + [k_others] * 4)  # fmt: skip
        ref = alone.copy()
        for _ in range(50):
            dem.advance(crowd, params, None, None, None, 0.01, walls, clusters=True)
            dem.advance(ref, params, None, None, None, 0.01, walls, clusters=True)
            for name in ("x", "y", "u", "v", "omega"):
                assert getattr(crowd, name)[0] == getattr(ref, name)[0], name
        assert crowd.u[0] < 0.0  # it bounced, and so did both pairs
        assert crowd.u[1] < 0.0 < crowd.u[2] and crowd.u[3] < 0.0 < crowd.u[4]


def test_a_body_knocked_out_of_its_bound_is_caught_and_redone():
    """A disc hits a resting one, which is knocked towards a third at rest: its travel leaves
    the bound it was clustered with, the step is redone with a wider bound, and the three
    follow the sub-stepping of every body (to 1e-9) and conserve momentum to round-off."""
    params = dem.DemParams(restitution=0.9, friction=0.4)

    def row():
        return discs([0.0, 0.205, 0.44], [0.0, 0.0, 0.0], u=[1.5, 0.0, 0.0],
                     contact_stiffness=[STIFF] * 3)  # fmt: skip

    a, b = row(), row()
    p0 = a.momentum()
    tries = []
    for _ in range(40):
        r = dem.advance(a, params, None, None, None, 0.02, clusters=True)
        tries.append(r.cluster_tries)
        dem.advance(b, params, None, None, None, 0.02)
    assert max(tries) >= 2 and max(tries) <= dem.integrator.CLUSTER_ATTEMPTS
    assert b.u[2] > 0.5  # the third disc was hit
    np.testing.assert_allclose(a.u, b.u, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(a.x, b.x, rtol=0.0, atol=1e-9)
    assert np.all(np.abs(a.momentum() - p0) <= 1e-12 * float(np.sum(a.mass) * 1.5))


def test_bodies_in_no_cluster_are_one_body_substep_each():
    """Spread-out bodies without any possible contact: no cluster, one step each."""
    x = np.arange(10) * 5.0
    st = dem.BodyState.from_arrays(np.full(10, SHAPE_DISC), np.tile([0.1, 0.05, 0.0], (10, 1)),
                                   x, np.zeros(10), density=500.0, u=np.full(10, 0.5))
    r = dem.advance(st, dem.DemParams(), None, None, None, 0.01, clusters=True)
    assert (r.clusters, r.contact_bodies, r.body_substeps, r.substeps) == (0, 0, 10, 1)
    np.testing.assert_array_equal(st.x, x + 0.01 * 0.5)
