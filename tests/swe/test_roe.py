"""``riemann = "roe"`` in the model: more accurate than HLLC at a Courant number of 0.9 on an
exact dam break, no expansion shock through a transonic rarefaction, a lake at rest over an
emerged rough bed stays at rest, and wet/dry sloshing past a structure conserves mass
without clipping.  Beds far from zero."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.analytic.dambreak import ritter, stoker
from flotsim.grid import Grid
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel, SWEParameters
from flotsim.swe.structures import Structure

G = 9.81
BED = 250.0
OPEN = {"west": Boundary(type="open"), "east": Boundary(type="open")}


def _dam_break_1d(riemann: str, h_right: float, cfl: float, limiter: str = "mc",
                  end: float = 4.0) -> tuple[np.ndarray, np.ndarray, ShallowWaterModel]:
    """A 1D dam break 10 m | ``h_right`` at x = 100 m on a 200 m flat bed at +250 m, 1 m
    cells, open ends; the cell centres and depths at ``end``."""
    grid = Grid(0.0, 200.0, 0.0, 1.0, 1.0, one_dimensional=True)
    m = ShallowWaterModel(grid, np.full((grid.ny, grid.nx), BED),
                          SWEParameters(limiter=limiter, riemann=riemann, gravity=G),
                          boundaries=OPEN)
    xx, _ = grid.centres()
    m.set_state(BED + np.where(xx < 100.0, 10.0, h_right))
    while m.time < end - 1e-12:
        m.time_step(min(m.max_time_step(cfl), end - m.time))
    return xx[0], m.depth[0], m


@pytest.mark.parametrize("cfl", [0.5, 0.9])
def test_roe_is_more_accurate_than_hllc_on_stokers_dam_break(cfl):
    """L1 depth error against Stoker (10 | 1 m, t = 4 s, MC): HLLC dissipates the slow
    acoustic wave at the speed of the fast one, Roe each wave at its own speed.  Measured:
    HLLC 1.56e-2 / 1.81e-2 m, Roe 1.26e-2 / 1.20e-2 m (0.81 and 0.66 of HLLC's)."""
    errors = {}
    for riemann in ("hllc", "roe"):
        x, h, _ = _dam_break_1d(riemann, 1.0, cfl)
        exact, _ = stoker(x, 4.0, h_left=10.0, h_right=1.0, x0=100.0, g=G)
        errors[riemann] = float(np.mean(np.abs(h - exact)))
    assert errors["roe"] < {0.5: 0.85, 0.9: 0.7}[cfl] * errors["hllc"]
    assert errors["roe"] < 1.3e-2


def test_roe_error_does_not_grow_from_cfl_05_to_09():
    errors = []
    for cfl in (0.5, 0.9):
        x, h, _ = _dam_break_1d("roe", 1.0, cfl)
        exact, _ = stoker(x, 4.0, h_left=10.0, h_right=1.0, x0=100.0, g=G)
        errors.append(float(np.mean(np.abs(h - exact))))
    assert errors[1] < 1.05 * errors[0]


@pytest.mark.parametrize("h_right", [0.5, 0.0])
def test_transonic_and_dry_bed_dam_breaks(h_right):
    """10 | 0.5 m (the rarefaction crosses the critical speed at the dam) and 10 m | dry
    (Ritter, the dry side's faces take HLLC's flux).  The depth beside the dam is within
    6 cm of the exact one (4/9 h_l = 4.44 m for Ritter, where the fan is critical; measured
    3.0 and 5.2 cm, HLLC 9.2 and 5.8 cm) and the L1 error is no worse than HLLC's
    (1.28e-2 against 1.90e-2 m, 2.20e-2 against 2.34e-2 m)."""
    errors = {}
    at_dam = {}
    for riemann in ("hllc", "roe"):
        x, h, m = _dam_break_1d(riemann, h_right, 0.9, end=3.0)
        if h_right > 0.0:
            exact, _ = stoker(x, 3.0, h_left=10.0, h_right=h_right, x0=100.0, g=G)
        else:
            exact, _ = ritter(x, 3.0, h0=10.0, x0=100.0, g=G)
        errors[riemann] = float(np.mean(np.abs(h - exact)))
        near = np.abs(x - 100.0) < 1.5
        at_dam[riemann] = float(np.abs(h[near] - exact[near]).max())
        assert m.clipped_volume == 0.0 and h.min() >= 0.0
    assert at_dam["roe"] < 0.06 and at_dam["roe"] <= 1.1 * at_dam["hllc"]
    assert errors["roe"] <= errors["hllc"]


@pytest.mark.parametrize("scheme", ["unsplit", "split", "ctu"])
@pytest.mark.parametrize("base", [250.0, -30.0])
def test_lake_at_rest_over_emerged_rough_bed_with_roe(base, scheme):
    """Still water at ``base + 0.5`` m over a rough bed with emerged parts and a structure
    stays at rest (the Roe flux of equal reconstructed levels and no velocity is the
    pressure alone, balanced by the bed source as HLL's)."""
    grid = Grid(0.0, 6.0, 0.0, 4.0, 0.1)
    xx, yy = grid.centres()
    bed = (base + 0.35 * np.sin(1.3 * xx) * np.cos(0.9 * yy) + 0.2 * np.cos(2.0 * yy)
           + 0.3 * np.sin(2.1 * xx) * np.cos(1.7 * yy) + np.where(xx + yy > 7.0, 0.2, 0.0))
    pier = Structure("pier", np.array([[4.0, 1.0], [4.6, 1.0], [4.6, 1.5], [4.0, 1.5]]))
    m = ShallowWaterModel(grid, bed, SWEParameters(manning=0.03, scheme=scheme,
                                                   riemann="roe"), structures=[pier])
    level = base + 0.5
    m.set_state(level)
    wet = (m.depth > 0.0) & m.fluid
    assert 0.2 < wet.mean() < 0.95
    for _ in range(150):
        m.time_step(m.max_time_step(m.default_cfl))
    assert np.abs(m.u).max() < 1e-10 and np.abs(m.v).max() < 1e-10
    assert np.abs(m.level[wet] - level).max() < 1e-10
    assert np.all(m.depth[~wet] == 0.0)


@pytest.mark.parametrize("scheme", ["unsplit", "split", "ctu"])
def test_roe_conserves_mass_through_wet_dry_fronts_and_structures(scheme):
    """Wet/dry sloshing with friction past a structure in a closed box at +100 m, 300 steps
    at each scheme's default Courant number: volume conserved to round-off, no depth
    below zero and none clipped."""
    grid = Grid(0.0, 4.0, 0.0, 2.0, 0.02)
    xx, yy = grid.centres()
    bed = 0.3 * np.exp(-((xx - 2.5) ** 2 + (yy - 1.0) ** 2) / 0.1) + 0.05 * xx + 100.0
    block = Structure("block", np.array([[1.5, 0.2], [1.7, 0.2], [1.7, 0.6], [1.5, 0.6]]))
    m = ShallowWaterModel(grid, bed, SWEParameters(manning=0.02, scheme=scheme,
                                                   riemann="roe"), structures=[block])
    m.set_state(np.where((xx < 1.0) & (yy < 1.4), 100.5, bed))
    v0 = m.volume
    worst = 0.0
    for _ in range(300):
        m.time_step(m.max_time_step(m.default_cfl))
        worst = max(worst, abs(m.volume / v0 - 1.0))
    assert worst < 1e-12
    assert m.depth.min() >= 0.0 and m.clipped_volume / v0 < 1e-12
    assert np.abs(m.structure_forces()).max() > 0.0


@pytest.mark.parametrize("limiter", ["none", "minmod"])
def test_transonic_rarefaction_opens_instead_of_an_expansion_shock(limiter):
    """Two states joined by a 1-rarefaction through the critical speed (h 1 | 0.25 m,
    u - c -1.70 | +3.00 m/s) whose Roe-averaged 1-wave stands still: Roe's linearisation
    alone keeps the jump as a stationary expansion shock (measured: a jump of 0.68 m first
    order, 0.33 m with minmod), so at such faces the flux is HLLC's and the fan opens (0.048
    and 0.031 m, as with HLLC).  1D, 0.5 m cells, bed at +250 m, t = 3 s."""
    h_l, h_r = 1.0, 0.25
    c_l, c_r = np.sqrt(G * h_l), np.sqrt(G * h_r)
    c_roe = np.sqrt(0.5 * G * (h_l + h_r))
    u_l = c_roe - np.sqrt(h_r) * 2.0 * (c_l - c_r) / (np.sqrt(h_l) + np.sqrt(h_r))
    u_r = u_l + 2.0 * (c_l - c_r)  # the 1-Riemann invariant u + 2c is the same
    assert u_l - c_l < 0.0 < u_r - c_r
    grid = Grid(0.0, 100.0, 0.0, 0.5, 0.5, one_dimensional=True)
    m = ShallowWaterModel(grid, np.full((grid.ny, grid.nx), BED),
                          SWEParameters(limiter=limiter, riemann="roe"), boundaries=OPEN)
    xx, _ = grid.centres()
    m.set_state(BED + np.where(xx < 50.0, h_l, h_r), u=np.where(xx < 50.0, u_l, u_r))
    while m.time < 3.0 - 1e-12:
        m.time_step(min(m.max_time_step(0.9), 3.0 - m.time))
    near = np.abs(xx[0] - 50.0) < 3.0
    assert np.abs(np.diff(m.depth[0][near])).max() < 0.1
