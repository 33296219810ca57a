"""Grid-orientation error and time step of the 2D scheme (prints figures; not a test).

    python benchmarks/bench_isotropy.py [--dx 1.0] [--cfl 0.5 0.7 0.9] [--limiter minmod mc]
                                        [--scheme split unsplit]

The circular dam break of ``../shared/data/radial_dam_break_reference`` (issue 12): a column
of radius 50 m and 10 m of water collapsing into 1 m of still water on a flat bed, in a 200 m
square with walls, 1 m cells, to t = 2 s.  The stage is interpolated (bilinearly between cell
centres) at 300 radii over 1-95 m along the x axis and along the grid diagonal, and compared
with the 1D radial reference (the ``wet_t2.csv`` profile):

- ``axis``, ``diagonal``: L1 stage error (m) against the reference along each ray;
- ``axis vs diag``: L1 difference (m) between the two rays (the grid-orientation error);
- ``ratio``: diagonal error / axis error (issue 12 asks for within 10 %: <= 1.1);
- ``max level``: the highest level reached in the run (m; 10 m at t = 0: above it is an
  overshoot), then steps and wall time.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from flotsim import analytic
from flotsim.grid import Grid
from flotsim.swe.model import ShallowWaterModel, SWEParameters
from flotsim.validation.core import default_data_dir, run_to

RADII = np.linspace(1.0, 95.0, 300)


def reference_stage(r: np.ndarray) -> np.ndarray:
    """Stage (m) of the 1D radial reference at radii ``r`` (m), wet case, t = 2 s."""
    ref = analytic.radial_dam_break_reference(
        default_data_dir() / "radial_dam_break_reference" / "wet_t2.csv")
    r_ref = ref.iloc[:, 0].to_numpy()
    order = np.argsort(r_ref, kind="stable")
    return np.interp(r, r_ref[order], ref.iloc[:, 1].to_numpy()[order])


def radial_run(dx: float, cfl: float, limiter: str, scheme: str | None,
               riemann: str = "hllc"):
    """Run the wet circular dam break to t = 2 s; returns (model, steps, wall seconds (with
    the per-step maximum, a whole-grid pass), highest level over the run (m))."""
    grid = Grid(-100.0, 100.0, -100.0, 100.0, dx)
    xx, yy = grid.centres()
    kw = {} if scheme is None else {"scheme": scheme}
    model = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)),
                              SWEParameters(limiter=limiter, riemann=riemann, **kw))
    model.set_state(np.where(np.hypot(xx, yy) <= 50.0, 10.0, 1.0))
    peak = [float(model.level.max())]
    start = time.perf_counter()
    run_to(model, 2.0, cfl, lambda m: peak.append(float(np.nanmax(m.level))))
    return model, model.steps, time.perf_counter() - start, max(peak)


def ray_errors(model: ShallowWaterModel) -> dict[str, float]:
    """L1 stage errors along the axis and the diagonal, and between them (m)."""
    g = model.grid
    interp = RegularGridInterpolator((g.y, g.x), model.level, bounds_error=False,
                                     fill_value=None)
    axis = interp(np.column_stack([np.zeros_like(RADII), RADII]))
    d = RADII / np.sqrt(2.0)
    diag = interp(np.column_stack([d, d]))
    ref = reference_stage(RADII)
    a = float(np.mean(np.abs(axis - ref)))
    b = float(np.mean(np.abs(diag - ref)))
    return {"axis": a, "diagonal": b, "axis_vs_diag": float(np.mean(np.abs(axis - diag))),
            "ratio": b / a}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=1.0)
    parser.add_argument("--cfl", type=float, nargs="+", default=[0.5, 0.7, 0.9])
    parser.add_argument("--limiter", nargs="+", default=["minmod", "mc"])
    parser.add_argument("--scheme", nargs="+", default=[None],
                        help="SWEParameters.scheme values (default: the model's default)")
    parser.add_argument("--riemann", nargs="+", default=["hllc"],
                        help="SWEParameters.riemann values (hll, hllc, roe)")
    args = parser.parse_args()
    print(f"{'scheme':>8} {'riemann':>7} {'limiter':>8} {'cfl':>4} {'axis':>7} {'diagonal':>8} "
          f"{'axis vs diag':>12} {'ratio':>6} {'max level':>9} {'steps':>5} {'wall s':>6}")
    runs = [(s, r, lim, c) for s in args.scheme for r in args.riemann for lim in args.limiter
            for c in args.cfl]
    for scheme, riemann, limiter, cfl in runs:
        name = f"{scheme or 'default':>8} {riemann:>7} {limiter:>8} {cfl:4.2f}"
        try:
            model, steps, wall, peak = radial_run(args.dx, cfl, limiter, scheme, riemann)
            e = ray_errors(model)
        except Exception as exc:  # a blow-up is a result here
            print(f"{name}  failed: {exc}")
            continue
        print(f"{name} {e['axis']:7.4f} {e['diagonal']:8.4f} {e['axis_vs_diag']:12.4f} "
              f"{e['ratio']:6.2f} {peak:9.3f} {steps:5d} {wall:6.2f}")


if __name__ == "__main__":
    main()
