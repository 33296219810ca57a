"""Many bodies: energy in a dense packing, cell list against brute force, threads, errors."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from flotsim import dem
from flotsim.dem import SHAPE_BOX, SHAPE_CYLINDER, SHAPE_DISC
from flotsim.errors import BlowUpError

from ._helpers import brute_force_pairs, disc_energy, history_pairs


def _packing(n_side=14, seed=3, speed=0.3):
    """n_side^2 discs (R 4.6-5 cm) on a jittered 10 cm lattice: dense, slightly overlapping,
    random velocities, inside solid walls."""
    rng = np.random.default_rng(seed)
    n = n_side * n_side
    r = rng.uniform(0.046, 0.050, n)
    ix, iy = np.meshgrid(np.arange(n_side), np.arange(n_side))
    x = ix.ravel() * 0.1 + rng.uniform(-0.001, 0.001, n)
    y = iy.ravel() * 0.1 + rng.uniform(-0.001, 0.001, n)
    st = dem.BodyState.from_arrays(
        np.full(n, SHAPE_DISC), np.c_[r, np.full(n, 0.05), np.zeros(n)], x, y, density=600.0,
        u=rng.normal(0.0, speed, n), v=rng.normal(0.0, speed, n),
    )  # fmt: skip
    side = (n_side - 1) * 0.1 + 0.05
    return st, dem.Walls(-0.05, side, -0.05, side)


def test_energy_is_conserved_in_an_elastic_frictionless_packing():
    """e = 1, mu = 0, ~17,000 sub-steps: kinetic + spring energy stays within 1 % of its start
    (bounded oscillation of the symplectic scheme) and ends within 0.2 %."""
    st, walls = _packing()
    params = dem.DemParams(restitution=1.0, friction=0.0)
    k_n = dem.contact_stiffness(st, params)
    k_t = params.tangential_stiffness_ratio * k_n
    e0 = disc_energy(st, walls, k_n, k_t)
    energies, substeps = [], 0
    for _ in range(200):
        substeps += dem.advance(st, params, None, None, None, 1e-3, walls).substeps
        energies.append(disc_energy(st, walls, k_n, k_t))
    energies = np.array(energies)
    assert substeps > 10_000
    assert np.max(np.abs(energies - e0)) <= 0.01 * e0
    assert abs(energies[-1] - e0) <= 0.002 * e0


def test_friction_never_creates_energy():
    """e = 1, mu = 0.5: only the Coulomb sliding dissipates; the energy (including the
    tangential springs) never exceeds its start by more than 1 % and falls overall."""
    st, walls = _packing()
    params = dem.DemParams(restitution=1.0, friction=0.5)
    k_n = dem.contact_stiffness(st, params)
    k_t = params.tangential_stiffness_ratio * k_n
    e0 = disc_energy(st, walls, k_n, k_t)
    energies = []
    for _ in range(60):
        dem.advance(st, params, None, None, None, 1e-3, walls)
        energies.append(disc_energy(st, walls, k_n, k_t))
    assert max(energies) <= 1.01 * e0
    assert energies[-1] < 0.9 * e0


def _random_capsules(n, seed, spread):
    rng = np.random.default_rng(seed)
    shape = rng.integers(0, 3, n)
    dims = np.zeros((n, 3))
    # plan-view extents (half-length + radius) of 8-10 cm: most pairs reach almost as far as
    # the cell size, so stale cells would lose contacts quickly
    dims[shape == SHAPE_DISC] = [0.1, 0.05, 0.0]
    dims[shape == SHAPE_CYLINDER] = [0.2, 0.03, 0.0]
    dims[shape == SHAPE_BOX] = [0.2, 0.08, 0.1]
    dims *= rng.uniform(0.8, 1.0, (n, 1))
    dims[:, 2] = np.where(shape == SHAPE_BOX, dims[:, 2], 0.0)
    x = rng.uniform(0.0, spread, n)
    y = rng.uniform(0.0, spread, n)
    st = dem.BodyState.from_arrays(
        shape, dims, x, y, density=500.0, heading=rng.uniform(0, 2 * np.pi, n),
        u=rng.uniform(-1.0, 1.0, n), v=rng.uniform(-1.0, 1.0, n),
        omega=rng.uniform(-3.0, 3.0, n),
    )  # fmt: skip
    return st


@pytest.mark.parametrize(("n", "spread", "outlier"), [(400, 3.0, False), (300, 3.0, True)])
def test_cell_list_finds_the_brute_force_contacts(n, spread, outlier):
    """Random discs, logs and boxes: the pairs in contact found through the cell list equal the
    O(N^2) check of every pair, after every flow step of 100 sub-steps in which the bodies
    move up to 14 cm (cells kept between rebuilds included).  The outlier case puts one body
    1e5 m away (a sparse domain: only occupied cells are stored)."""
    st = _random_capsules(n, seed=n, spread=spread)
    if outlier:
        st.x[0] = 1e5
    # weak springs: bodies pass through each other almost ballistically, so the contact set
    # changes all the time; one flow step = 100 sub-steps of 1 ms
    weak = dem.DemParams(stiffness=1e-6, contact_slots=64)
    steps = weak.steps_per_period * dem.stable_substep(st, weak) / 1e-3
    params = dem.DemParams(stiffness=1e-6, contact_slots=64, steps_per_period=steps)
    dt_sub = dem.stable_substep(st, params)
    assert abs(dt_sub - 1e-3) < 1e-12
    compared = 0
    for _ in range(6):
        # positions at the start of the last sub-step (the history is rebuilt there)
        rep = dem.advance(st, params, None, None, None, 100 * dt_sub, None)
        assert rep.substeps == 100
        probe = st.copy()
        probe.x -= rep.substep * probe.u
        probe.y -= rep.substep * probe.v
        probe.heading -= rep.substep * probe.omega
        touching, near = brute_force_pairs(probe, tol=1e-9)
        found = history_pairs(st)
        assert (found ^ touching) <= near
        compared += len(touching)
    assert compared > 500


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 threads")
def test_result_does_not_depend_on_the_thread_count():
    """2,500 bodies (parallel path): one and two threads give bit-identical states."""
    states = []
    before = numba.get_num_threads()
    try:
        for threads in (1, 2):
            numba.set_num_threads(threads)
            st, walls = _packing(n_side=50, seed=5)
            for _ in range(3):
                dem.advance(st, dem.DemParams(), None, None, None, 2e-4, walls)
            states.append(st)
    finally:
        numba.set_num_threads(before)
    a, b = states
    for f in ("x", "y", "u", "v", "omega", "heading"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f


def test_momentum_is_conserved_in_a_packing_without_walls():
    """Dense packing, no walls, friction: total momentum conserved to 1e-12 of sum |m w|."""
    st, _ = _packing(n_side=10, seed=11)
    p0 = st.momentum()
    scale = np.sum(st.mass * np.hypot(st.u, st.v))
    for _ in range(20):
        dem.advance(st, dem.DemParams(friction=0.5), None, None, None, 1e-3)
    assert np.all(np.abs(st.momentum() - p0) <= 1e-12 * scale)


def test_too_many_simultaneous_contacts_is_a_blow_up_not_a_crash():
    """Four discs piled on one another with one history slot each: a BlowUpError naming the
    slots, not a crash or a silently lost contact."""
    x = np.array([0.0, 0.19, 0.0, 0.19])
    y = np.array([0.0, 0.0, 0.19, 0.19])
    st = dem.BodyState.from_arrays(np.zeros(4, int), np.tile([0.1, 0.05, 0.0], (4, 1)), x, y,
                                   density=500.0)  # fmt: skip
    with pytest.raises(BlowUpError, match="contact_slots"):
        dem.advance(st, dem.DemParams(contact_slots=1), None, None, None, 1e-3)


def test_non_finite_fluid_force_is_rejected():
    st, _ = _packing(n_side=2)
    force = np.zeros((4, 2))
    force[2, 0] = np.nan
    with pytest.raises(BlowUpError):
        dem.advance(st, dem.DemParams(), force, None, None, 1e-3)


def test_substeps_resolve_the_contact_period():
    """dt_s = 2 pi sqrt(m_pair / k) / 50; an advance of dt uses ceil(dt / dt_s) sub-steps."""
    st, _ = _packing(n_side=3)
    params = dem.DemParams()
    k = dem.contact_stiffness(st, params)
    m_pair = 0.5 * np.min(dem.contact_mass(st))
    dt_s = dem.stable_substep(st, params)
    assert abs(dt_s - 2 * np.pi * np.sqrt(m_pair / k) / 50) <= 1e-15 * dt_s
    rep = dem.advance(st, params, None, None, None, 7.3 * dt_s)
    assert rep.substeps == 8 and abs(rep.substep * 8 - 7.3 * dt_s) <= 1e-15
