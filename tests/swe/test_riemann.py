"""The face Riemann solvers on their own, for every registered solver (a new solver added to
``RIEMANN_SOLVERS`` is tested by being registered): consistency, mirror symmetry, positivity
and well-balancing, with beds far from zero."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.swe.kernels.riemann import RIEMANN_SOLVERS, face_flux, wall_momentum_flux

G = 9.81
SOLVERS = sorted(set(RIEMANN_SOLVERS.values()))
NAMES = {code: name for name, code in RIEMANN_SOLVERS.items()}


def _random_states(n, seed, datum=250.0):
    rng = np.random.default_rng(seed)
    z_l = datum + rng.uniform(-1.0, 1.0, n)
    z_r = datum + rng.uniform(-1.0, 1.0, n)
    h_l = rng.uniform(0.0, 3.0, n) * (rng.uniform(size=n) > 0.1)
    h_r = rng.uniform(0.0, 3.0, n) * (rng.uniform(size=n) > 0.1)
    un_l, un_r, ut_l, ut_r = (rng.normal(0.0, 2.0, n) for _ in range(4))
    return h_l, z_l + h_l, un_l, ut_l, z_l, h_r, z_r + h_r, un_r, ut_r, z_r


def _flux(args, solver):
    return np.array([face_flux(*(a[k] for a in args), G, solver)
                     for k in range(args[0].shape[0])])


@pytest.mark.parametrize("solver", SOLVERS, ids=lambda c: NAMES[c])
@pytest.mark.parametrize("datum", [250.0, -30.0, 0.0])
def test_consistency(solver, datum):
    """F(q, q) = f(q): the physical pre-balanced flux of the state."""
    rng = np.random.default_rng(1)
    for _ in range(200):
        h = rng.uniform(1e-3, 4.0)
        z = datum + rng.uniform(-1, 1)
        eta = z + h
        un, ut = rng.normal(0, 3, 2)
        f0, f1, f2, *_ = face_flux(h, eta, un, ut, z, h, eta, un, ut, z, G, solver)
        scale = 1.0 + abs(eta) ** 2
        assert abs(f0 - un * h) <= 1e-12 * (1 + abs(un * h))
        assert abs(f1 - (un * un * h + 0.5 * G * (eta * eta - 2 * eta * z))) <= 1e-12 * G * scale
        assert abs(f2 - un * ut * h) <= 1e-12 * (1 + abs(un * ut * h))


@pytest.mark.parametrize("solver", SOLVERS, ids=lambda c: NAMES[c])
def test_mirror_symmetry(solver):
    """Swapping the sides and reversing the normal velocities reverses the mass and
    tangential fluxes and keeps the normal momentum flux."""
    args = _random_states(500, 2)
    h_l, e_l, un_l, ut_l, z_l, h_r, e_r, un_r, ut_r, z_r = args
    f = _flux(args, solver)
    m = _flux((h_r, e_r, -un_r, ut_r, z_r, h_l, e_l, -un_l, ut_l, z_l), solver)
    scale = 1.0 + np.abs(f).max(axis=0)
    np.testing.assert_allclose(m[:, 0], -f[:, 0], atol=1e-12 * scale[0])
    np.testing.assert_allclose(m[:, 1], f[:, 1], atol=1e-12 * scale[1])
    np.testing.assert_allclose(m[:, 2], -f[:, 2], atol=1e-12 * scale[2])


@pytest.mark.parametrize("solver", SOLVERS, ids=lambda c: NAMES[c])
def test_lake_at_rest_per_face(solver):
    """Still water over a bed step, also with the bed emerging on one side: no mass flux,
    and the momentum flux is the pressure of the rebuilt face state (balanced by the
    bed-slope source)."""
    rng = np.random.default_rng(3)
    for datum in (250.0, -30.0):
        for _ in range(300):
            eta = datum + rng.uniform(0.0, 2.0)
            z_l = datum + rng.uniform(-1.0, 2.5)
            z_r = datum + rng.uniform(-1.0, 2.5)
            h_l = max(eta - z_l, 0.0)
            h_r = max(eta - z_r, 0.0)
            e_l = z_l + h_l
            e_r = z_r + h_r
            f0, f1, f2, els, ers, zf = face_flux(h_l, e_l, 0.0, 0.0, z_l, h_r, e_r, 0.0,
                                                     0.0, z_r, G, solver)
            assert f0 == 0.0 and f2 == 0.0
            assert els == ers
            assert f1 == pytest.approx(0.5 * G * (els * els - 2 * els * zf), rel=1e-13)


@pytest.mark.parametrize("solver", SOLVERS, ids=lambda c: NAMES[c])
def test_positivity_of_the_depth(solver):
    """A first-order update of a cell between two faces keeps its depth >= 0 at a Courant
    number of 1/2 (flat bed, wet/dry neighbours, strong rarefactions)."""
    rng = np.random.default_rng(4)
    n = 3000
    h = rng.uniform(0.0, 2.0, (n, 3)) * (rng.uniform(size=(n, 3)) > 0.2)
    u = rng.normal(0.0, 4.0, (n, 3))
    z = 250.0
    worst = np.inf
    for k in range(n):
        west = face_flux(h[k, 0], z + h[k, 0], u[k, 0], 0.0, z, h[k, 1], z + h[k, 1],
                             u[k, 1], 0.0, z, G, solver)[0]
        east = face_flux(h[k, 1], z + h[k, 1], u[k, 1], 0.0, z, h[k, 2], z + h[k, 2],
                             u[k, 2], 0.0, z, G, solver)[0]
        speed = np.max(np.abs(u[k]) + 2.0 * np.sqrt(G * h[k]))
        if speed == 0.0:
            continue
        dt_dx = 0.5 / speed
        worst = min(worst, h[k, 1] - dt_dx * (east - west))
    assert worst >= -1e-14


def test_wall_flux_reflects_still_water_pressure():
    for h in (0.1, 1.0, 5.0):
        assert wall_momentum_flux(h, 0.0, G) == pytest.approx(0.5 * G * h * h, rel=1e-15)
    # water running into the wall presses harder than water leaving it
    assert wall_momentum_flux(1.0, 1.0, G) > wall_momentum_flux(1.0, -1.0, G) > 0.0
    assert wall_momentum_flux(0.0, 3.0, G) == 0.0
