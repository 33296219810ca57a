"""The 2D steps for a Courant number near 1 (issue 12): ``scheme = "ctu"`` (corner
transport upwind) and ``scheme = "split"`` (alternating x-y / y-x MUSCL-Hancock sweeps).

Both are stable at a 2D Courant number of 0.9, with little grid-orientation error on a
circular dam break, and keep the properties of the unsplit step: a lake at rest stays at rest
over emerged beds far from zero, mass is conserved to round-off through wet/dry fronts and
past structures, the external source acts once per step.  The CTU step is also exactly
mirror-symmetric in x and y, as the unsplit step is; the split step is not.  A CTU step that
would take a cell below its bed (a cell can drain through an x and a y face at once) is redone
as two half steps, so neither scheme clips a depth.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from flotsim import analytic
from flotsim.grid import Grid
from flotsim.swe.kernels.cfl import face_wave_speed
from flotsim.swe.maxima import MaximaTracker
from flotsim.swe.model import ShallowWaterModel, SWEParameters
from flotsim.swe.structures import Structure
from flotsim.validation.core import default_data_dir, run_to

RADII = np.linspace(1.0, 95.0, 300)
#: the schemes for a Courant number near 1
SCHEMES = ("ctu", "split")


def _radial(scheme: str, cfl: float, dx: float = 2.0, riemann: str = "roe"):
    """Circular dam break (r = 50 m, 10 m into 1 m, 200 m box) to t = 2 s; returns the model
    and the highest level and lowest depth over the run (m)."""
    grid = Grid(-100.0, 100.0, -100.0, 100.0, dx)
    xx, yy = grid.centres()
    model = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)),
                              SWEParameters(scheme=scheme, riemann=riemann))
    model.set_state(np.where(np.hypot(xx, yy) <= 50.0, 10.0, 1.0))
    extremes = [10.0, 1.0]

    def watch(m):
        extremes[0] = max(extremes[0], float(m.level.max()))
        extremes[1] = min(extremes[1], float(m.depth.min()))

    run_to(model, 2.0, cfl, watch)
    return model, extremes[0], extremes[1]


def _rays(model: ShallowWaterModel) -> tuple[np.ndarray, np.ndarray]:
    """Stage (m) at ``RADII`` along the x axis and along the diagonal (bilinear)."""
    g = model.grid
    f = RegularGridInterpolator((g.y, g.x), model.level)
    d = RADII / np.sqrt(2.0)
    return (f(np.column_stack([np.zeros_like(RADII), RADII])), f(np.column_stack([d, d])))


def test_sweep_order_alternates_and_1d_has_one_sweep():
    grid = Grid(0.0, 10.0, 0.0, 5.0, 0.5)
    m = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)), SWEParameters(scheme="split"))
    m.set_state(1.0)
    assert m.sweeps() == (1, 2)
    m.time_step(0.01)
    assert m.sweeps() == (2, 1)
    flume = ShallowWaterModel(Grid(0.0, 10.0, 0.0, 1.0, 0.5, one_dimensional=True),
                              np.zeros((1, 20)), SWEParameters(scheme="split"))
    assert flume.sweeps() == (0,)
    unsplit = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)),
                                SWEParameters(scheme="unsplit"))
    assert unsplit.sweeps() == (0,)
    ctu = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)), SWEParameters(scheme="ctu"))
    assert ctu.sweeps() == (3,)
    assert ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx))).sweeps() == (0,)  # default
    with pytest.raises(ValueError, match="scheme"):
        ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)), SWEParameters(scheme="weno"))


def test_stable_at_cfl_09_without_overshoot():
    """At Courant number 0.9 the CTU and split steps neither overshoot the initial 10 m
    column nor make negative depths, with either solver; the unsplit step with HLLC (the
    solver its limit of about 0.5 was found with) overshoots at the same Courant number.
    (With Roe's flux it does not overshoot in this short run, which shows no more than that:
    its default stays 0.5.)"""
    for scheme in SCHEMES:
        for riemann in ("roe", "hllc"):
            _, peak, low = _radial(scheme, 0.9, riemann=riemann)
            assert peak <= 10.0 + 1e-9 and low >= 0.0, (scheme, riemann)
    _, peak_unsplit, _ = _radial("unsplit", 0.9, riemann="hllc")
    assert peak_unsplit > 10.1


def test_ctu_is_mirror_symmetric():
    """The CTU step treats x and y alike: the circular dam break stays symmetric about the
    diagonal to round-off (the split step's sweep order breaks this symmetry)."""
    model, _, _ = _radial("ctu", 0.9)
    assert np.abs(model.depth - model.depth.T).max() < 1e-9
    split, _, _ = _radial("split", 0.9)
    assert np.abs(split.depth - split.depth.T).max() > 1e-3


@pytest.mark.parametrize("scheme", SCHEMES)
def test_small_grid_orientation_error(scheme):
    """Circular dam break on 1 m cells at Courant number 0.9: the stage along the diagonal
    follows the stage along the axis (L1 difference over 1-95 m; measured 0.0228 m with
    CTU, 0.0091 m split, and 0.0229 m for the unsplit step at its own stable Courant number
    0.5): below 0.025 m for both, and for the split step below half the unsplit step's."""
    model, _, _ = _radial(scheme, 0.9, dx=1.0)
    axis, diag = _rays(model)
    orientation = float(np.mean(np.abs(axis - diag)))
    assert orientation < 0.025
    if scheme == "split":
        unsplit, _, _ = _radial("unsplit", 0.5, dx=1.0)
        axis_u, diag_u = _rays(unsplit)
        assert orientation < 0.5 * float(np.mean(np.abs(axis_u - diag_u)))


@pytest.mark.parametrize(("scheme", "riemann"),
                         [("ctu", "hllc"), ("split", "hllc"), ("split", "roe")])
def test_diagonal_error_within_10_percent_of_axis_error(scheme, riemann):
    """Against the 1D radial reference (the shared data set; skipped without it), 1 m cells,
    Courant number 0.9: the diagonal L1 stage error within 10 % of the axis error.  (With
    Roe's flux the CTU step's diagonal error is 1.30 times its smaller axis error: README,
    "Riemann solvers".)"""
    data = default_data_dir()
    path = data / "radial_dam_break_reference" / "wet_t2.csv" if data else None
    if path is None or not path.is_file():
        pytest.skip(f"radial dam-break reference not found at {path}")
    ref = analytic.radial_dam_break_reference(path)
    r = ref.iloc[:, 0].to_numpy()
    order = np.argsort(r, kind="stable")
    stage = np.interp(RADII, r[order], ref.iloc[:, 1].to_numpy()[order])
    model, _, _ = _radial(scheme, 0.9, dx=1.0, riemann=riemann)
    axis, diag = _rays(model)
    e_axis = float(np.mean(np.abs(axis - stage)))
    e_diag = float(np.mean(np.abs(diag - stage)))
    assert e_axis < 0.06 and e_diag < 0.06
    assert abs(e_diag - e_axis) <= 0.1 * e_axis


def _rough_bed(xx: np.ndarray, yy: np.ndarray, base: float) -> np.ndarray:
    """A bed around ``base`` (m) with an emerged hump, a submerged ridge and steps."""
    return (base + 0.8 * np.exp(-((xx - 3.0) ** 2 + (yy - 2.0) ** 2) / 0.5)
            + 0.3 * np.sin(2.1 * xx) * np.cos(1.7 * yy) + np.where(xx + yy > 7.0, 0.2, 0.0))


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("base", [250.0, -30.0])
def test_lake_at_rest_over_emerged_bed_far_from_zero(base, scheme):
    """A lake at rest at ``base + 0.5`` m over a rough bed with emerged parts and a
    structure stays at rest at Courant number 0.9."""
    grid = Grid(0.0, 6.0, 0.0, 4.0, 0.1)
    xx, yy = grid.centres()
    bed = _rough_bed(xx, yy, base)
    pier = Structure("pier", np.array([[4.0, 1.0], [4.6, 1.0], [4.6, 1.5], [4.0, 1.5]]))
    m = ShallowWaterModel(grid, bed, SWEParameters(manning=0.03, scheme=scheme),
                          structures=[pier])
    level = base + 0.5
    m.set_state(level)
    wet = (m.depth > 0.0) & m.fluid
    assert 0.2 < wet.mean() < 0.95  # the bed really emerges
    for _ in range(200):
        m.time_step(m.max_time_step(0.9))
    assert np.abs(m.u).max() < 1e-10 and np.abs(m.v).max() < 1e-10
    assert np.abs(m.level[wet] - level).max() < 1e-10
    assert np.all(m.depth[~wet] == 0.0)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_mass_conserved_through_wet_dry_fronts_and_structures(scheme):
    """Wet/dry sloshing with friction past a structure in a closed box, 400 steps at
    Courant number 0.9: the volume is conserved to round-off, depths stay non-negative and no
    volume is added by clipping."""
    grid = Grid(0.0, 4.0, 0.0, 2.0, 0.02)
    xx, yy = grid.centres()
    bed = 0.3 * np.exp(-((xx - 2.5) ** 2 + (yy - 1.0) ** 2) / 0.1) + 0.05 * xx + 100.0
    block = Structure("block", np.array([[1.5, 0.2], [1.7, 0.2], [1.7, 0.6], [1.5, 0.6]]))
    m = ShallowWaterModel(grid, bed, SWEParameters(manning=0.02, scheme=scheme),
                          structures=[block])
    m.set_state(np.where((xx < 1.0) & (yy < 1.4), 100.5, bed))
    v0 = m.volume
    worst = 0.0
    for _ in range(400):
        m.time_step(m.max_time_step(0.9))
        worst = max(worst, abs(m.volume / v0 - 1.0))
    assert worst < 1e-12
    assert m.depth.min() >= 0.0 and m.clipped_volume / v0 < 1e-12
    assert np.abs(m.structure_forces()).max() > 0.0  # the water reached the block


@pytest.mark.parametrize("scheme", SCHEMES)
def test_thacker_bowl_at_cfl_09_is_conservative_without_clipping(scheme):
    """Thacker's planar oscillation (one period) in a bowl far from the origin and from
    zero (x + 300 m, bed - 30 m) at Courant number 0.9: no depth is clipped (before the CTU
    step redid the steps that would clip, 23 of 705 steps clipped and the relative mass
    error was 4.4e-8), the volume is conserved to round-off and the depth error is within the
    validation case's bound (0.025 of the volume)."""
    a, h0, eta, dx, x0 = 1.0, 0.1, 0.5, 0.02, 300.0
    grid = Grid(x0 - 2.0, x0 + 2.0, -2.0, 2.0, dx)
    xx, yy = grid.centres()
    bed = analytic.thacker_bed(xx - x0, yy, a=a, h0=h0) - 30.0
    m = ShallowWaterModel(grid, bed, SWEParameters(scheme=scheme))
    _, h, u, v = analytic.thacker_planar(xx - x0, yy, 0.0, a=a, h0=h0, eta=eta)
    m.set_state(bed + h, u, v)
    period = 2.0 * np.pi / analytic.thacker_planar_omega(a=a, h0=h0)
    v0 = m.volume
    tracker = MaximaTracker(m)
    deepest = m.depth.copy()

    def watch(model):
        np.maximum(deepest, model.depth, out=deepest)

    run_to(m, period, 0.9, watch)
    _, exact, _, _ = analytic.thacker_planar(xx - x0, yy, m.time, a=a, h0=h0, eta=eta)
    assert m.clipped_volume == 0.0 and m.depth.min() >= 0.0
    # the CTU steps that would have clipped were made again in halves, and counted
    assert (m.redone_steps > 0) == (scheme == "ctu")
    # the maxima hold every kept step, those made in halves too (seen here only whole)
    tracked = np.maximum(tracker.arrays["max_depth"], 0.0)
    assert (tracked >= deepest - 1e-14).all() and (tracked <= deepest + 1e-3).all()
    assert abs(m.volume / v0 - 1.0) < 1e-12
    assert np.abs(m.depth - exact).sum() * dx * dx / v0 < 0.025


@pytest.mark.parametrize("scheme", SCHEMES)
def test_momentum_source_acts_once_per_step(scheme):
    """A momentum source on a patch of still water: the total momentum gains exactly
    t * sum(S_p) A (the source is applied once per step, not once per sweep)."""
    grid = Grid(0.0, 10.0, 0.0, 10.0, 0.1)
    xx, yy = grid.centres()
    m = ShallowWaterModel(grid, np.full((grid.ny, grid.nx), -30.0),
                          SWEParameters(scheme=scheme))
    m.set_state(-29.5)
    patch = (np.abs(xx - 5.0) < 0.5) & (np.abs(yy - 5.0) < 0.3)
    m.source_x[...] = np.where(patch, 0.02, 0.0)
    m.source_y[...] = np.where(patch, -0.01, 0.0)
    run_to(m, 0.6, 0.9)
    area = grid.dx * grid.dy
    px, py = m.momentum
    assert abs(px - 0.02 * patch.sum() * area * m.time) < 1e-10 * abs(px)
    assert abs(py + 0.01 * patch.sum() * area * m.time) < 1e-10 * abs(py)


CASE_2D = """name = "scheme"
[time]
end = 0.1
[grid]
x = [0.0, 2.0]
y = [0.0, 1.0]
cell_size = 0.05
[physics]
scheme = "{scheme}"
[[initial]]
x = [0.0, 1.0]
level = 0.3
"""


def test_case_key_selects_the_scheme_and_its_default_cfl(tmp_path):
    from flotsim.case.build import build_flow_model
    from flotsim.case.load import load_case

    for scheme, cfl, sweeps in (("split", 0.9, (1, 2)), ("ctu", 0.9, (3,)),
                                ("unsplit", 0.5, (0,))):
        path = tmp_path / f"{scheme}.toml"
        path.write_text(CASE_2D.format(scheme=scheme))
        case = load_case(path)
        model = build_flow_model(case)
        assert model.sweeps() == sweeps
        assert model.default_cfl == cfl
    flume = tmp_path / "flume.toml"
    flume.write_text(CASE_2D.format(scheme="split").replace("y = [0.0, 1.0]\n", ""))
    model = build_flow_model(load_case(flume))
    assert model.default_cfl == 0.8 and model.sweeps() == (0,)


def test_bad_scheme_is_one_error_line_naming_the_key(tmp_path, capsys):
    from flotsim.cli import main

    path = tmp_path / "case.toml"
    path.write_text(CASE_2D.format(scheme="muscl"))
    rc = main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet", "--no-plots"])
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert rc == 2 and len(err) == 1 and err[0].startswith("error:")
    assert "physics.scheme" in err[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("scheme", ["unsplit", *SCHEMES])
def test_first_step_of_a_dam_break_keeps_the_courant_number(scheme):
    """The first step of a run has no speeds from a previous step; its time step also takes
    the Riemann wave speeds at the faces (:func:`flotsim.swe.kernels.cfl.face_wave_speed`).
    A 10 m / 1 m dam break's middle state moves faster than either initial state, so sized
    from the cells alone the step ran at 1.2 x the requested Courant number.  Checked: the
    Courant number of the wave speeds after the first step (cells and faces) stays within
    5 % of the requested one (the two-rarefaction estimate errs on the safe side), where the
    cells alone would give more than 1.15 x, at a bed of +250 m."""
    grid = Grid(0.0, 40.0, 0.0, 20.0, 0.5)
    xx, _ = grid.centres()
    bed = np.full((grid.ny, grid.nx), 250.0)
    model = ShallowWaterModel(grid, bed, SWEParameters(scheme=scheme))
    model.set_state(250.0 + np.where(xx < 20.0, 10.0, 1.0))
    cfl = model.default_cfl
    dt = model.max_time_step(cfl)
    assert dt == pytest.approx(cfl * grid.dx / face_wave_speed(10.0, 0.0, 1.0, 0.0, 9.81))
    model.time_step(dt)
    after = dt * model._kernels[1](model.padded, model._numerics)
    assert after <= 1.05 * cfl
    # the step sized from the cells alone (c = 9.9 m/s in the column) would have run at
    cell_only = after * (grid.dx / np.sqrt(9.81 * 10.0)) / (dt / cfl)
    assert cell_only > 1.15 * cfl
    # a wet/dry front: the dry-bed front speed 2 c of the wet side
    assert face_wave_speed(1.0, 0.0, 0.0, 0.0, 9.81) == pytest.approx(2.0 * np.sqrt(9.81))
    assert face_wave_speed(0.0, 0.0, 0.0, 0.0, 9.81) == 0.0


@pytest.mark.parametrize("scheme", SCHEMES)
def test_dry_bed_front_keeps_up_along_the_diagonal(scheme):
    """A circular dam break onto a dry bed (r = 20 m, 10 m deep, bed at +250 m, 1 m cells)
    at Courant number 0.9: after 1 s the front (depth > 1 mm) along the diagonal is within
    one cell of the front along the x axis.  Water must reach a dry cell diagonal to the wet
    ones within one step, through the transverse terms of the dry cells between them; with
    those cells keeping their dry time-n state at the faces, the CTU front moved at most one
    diagonal cell every two steps (0.79 of the fastest wave speed at this Courant number) and
    lagged 2.7 m behind the axis front, water piling up behind it."""
    base = 250.0
    grid = Grid(0.0, 100.0, 0.0, 100.0, 1.0)
    xx, yy = grid.centres()
    model = ShallowWaterModel(grid, np.full((grid.ny, grid.nx), base),
                              SWEParameters(scheme=scheme))
    model.set_state(np.where(np.hypot(xx - 50.0, yy - 50.0) <= 20.0, base + 10.0, base))
    v0 = model.volume
    run_to(model, 1.0, 0.9)
    h = model.depth
    c = 50  # the cell east and north of the centre
    axis = grid.x[c + np.nonzero(h[c, c:] > 1e-3)[0].max()] - 50.0
    k = np.nonzero(np.diagonal(h)[c:] > 1e-3)[0].max()
    diagonal = np.hypot(grid.x[c + k] - 50.0, grid.y[c + k] - 50.0)
    assert axis > 30.0  # the front really moved (from 20 m)
    assert abs(diagonal - axis) <= grid.dx
    assert abs(model.volume / v0 - 1.0) < 1e-12 and model.clipped_volume == 0.0
