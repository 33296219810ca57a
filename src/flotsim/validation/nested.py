"""The Monai valley (NTHMP BP7) nested, the way a site study is built (issue 30).

- The **outer run** covers the whole basin in 2.8 cm cells, forced at x = 0 by the incident
  wave as the single-grid run is (:func:`flotsim.validation.nthmp.monai_model`).
- The **inner run** covers the valley and Muen Island (x from :data:`INNER_X0`, the whole
  width) in the data's 1.4 cm cells.  Its west side is a ``wave`` side forced along it by
  stations of the outer run: level and velocity after every outer step at the centres of
  the inner ghost cells (x = INNER_X0 - 0.7 cm; linear between the two outer columns around
  it), one station per outer row (:class:`~flotsim.swe.forcing_files.SideProfile`).  The
  other sides are the flume's walls.

Both are judged by the single-grid thresholds (gauges 5, 7, 9 and the run-up), and the
report gives the single 1.4 cm run's figures beside them and the wall times.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from flotsim.grid import Grid
from flotsim.io.gis import read_grid_values
from flotsim.swe.boundaries import Boundary
from flotsim.swe.forcing_files import SideProfile
from flotsim.swe.model import ShallowWaterModel, SWEParameters
from flotsim.validation.core import Context, Metric, validation_case
from flotsim.validation.nthmp import (
    MONAI,
    MONAI_END,
    monai_metrics,
    monai_model,
    run_monai,
    run_recording,
)

#: west edge (m) of the inner run: 0.23 m seaward of Muen Island (x = 3.23-3.53 m), on a
#: face of both grids
INNER_X0 = 3.0
#: the single-grid run's results by data folder (one run per process, shared with ``monai``)
_SINGLE: dict = {}


def outer_stations(folder: Path, x_ghost: float) -> tuple[SideProfile, float, int, int]:
    """Run the 2.8 cm basin to the end, recording level and velocity at ``x = x_ghost`` on
    every row after each step: the inner side's profile, the wall time (s), the steps and
    the cells."""
    outer = monai_model(folder, coarsen=2)
    g = outer.grid
    i = int(np.floor((x_ghost - g.x0) / g.dx - 0.5))  # the column west of x_ghost
    w = (x_ghost - g.x[i]) / g.dx
    times, level, u, v = [], [], [], []

    def every(m: ShallowWaterModel) -> None:
        lv = m.level[:, i:i + 2]
        h = m.depth[:, i:i + 2]
        qx, qy = m.discharge
        wet = h > m.parameters.dry_depth
        safe = np.where(wet, h, 1.0)
        ux = np.where(wet, qx[:, i:i + 2] / safe, 0.0)
        vy = np.where(wet, qy[:, i:i + 2] / safe, 0.0)
        times.append(m.time)
        level.append((1 - w) * lv[:, 0] + w * lv[:, 1])
        u.append((1 - w) * ux[:, 0] + w * ux[:, 1])
        v.append((1 - w) * vy[:, 0] + w * vy[:, 1])

    t0 = time.perf_counter()
    steps = run_recording(outer, MONAI_END, outer.default_cfl, every)
    seconds = time.perf_counter() - t0
    profile = SideProfile(np.asarray(times), g.y.copy(), np.array(level), np.array(u),
                          np.array(v))
    return profile, seconds, steps, g.cells


def inner_model(folder: Path, profile: SideProfile) -> ShallowWaterModel:
    """The 1.4 cm valley and island from :data:`INNER_X0`, its west side forced by
    ``profile``."""
    raster = read_grid_values(folder / "bed_elevation.asc")
    dx = raster.cellsize
    x0 = float(raster.x[0] - 0.5 * dx)
    y0 = float(raster.y[0] - 0.5 * dx)
    first = int(round((INNER_X0 - x0) / dx))
    bed = raster.values[:, first:]
    ny, nx = bed.shape
    grid = Grid(x0 + first * dx, x0 + (first + nx) * dx, y0, y0 + ny * dx, dx)
    west = Boundary("wave", profile.times, profile.value.max(axis=1), still_level=0.0,
                    profile=profile)
    model = ShallowWaterModel(grid, bed, SWEParameters(), {"west": west})
    model.set_state(0.0)
    return model


def run_nested(folder: Path) -> dict:
    """Outer and inner runs: the inner run's :class:`MonaiResult` and the costs."""
    raster = read_grid_values(folder / "bed_elevation.asc")
    x_ghost = INNER_X0 - 0.5 * raster.cellsize
    profile, outer_seconds, outer_steps, outer_cells = outer_stations(folder, x_ghost)
    t0 = time.perf_counter()
    res = run_monai(folder, model=inner_model(folder, profile))
    inner_seconds = time.perf_counter() - t0
    return {"result": res, "outer_seconds": outer_seconds, "inner_seconds": inner_seconds,
            "outer_steps": outer_steps, "outer_cells": outer_cells}


def _warm_up(folder: Path) -> None:
    """A few steps of a coarse Monai model: the first run in a process loads the compiled
    kernels (seconds), which would count against whichever run is timed first."""
    model = monai_model(folder, coarsen=8)
    for _ in range(3):
        model.time_step(model.max_time_step(model.default_cfl))


def single_run(folder: Path) -> dict:
    """The single-grid 1.4 cm run and its wall time (s), once per process."""
    key = str(folder.resolve())
    if key not in _SINGLE:
        t0 = time.perf_counter()
        res = run_monai(folder)
        _SINGLE[key] = {"result": res, "seconds": time.perf_counter() - t0}
    return _SINGLE[key]


@validation_case("monai_nested", "Monai valley nested: a 2.8 cm basin run feeding a 1.4 cm "
                 "run of the valley and Muen Island through stations along its west side",
                 data=MONAI)
def monai_nested_case(ctx: Context) -> list[Metric]:
    folder = ctx.data_folder(MONAI)
    _warm_up(folder)
    single = single_run(folder)
    nested = run_nested(folder)
    res = nested["result"]
    out = [Metric("monai_nested", m.metric, m.value, m.threshold, m.comparison, m.units)
           for m in monai_metrics(res, folder)]
    ref = {m.metric: m.value for m in monai_metrics(single["result"], folder)}
    for m in out[:]:
        if m.metric in ref:
            out.append(Metric("monai_nested", f"{m.metric}: single 1.4 cm grid (reference)",
                              ref[m.metric], m.threshold, m.comparison, m.units))
    # the cost: cell updates (deterministic) and wall time (on a shared machine, noisy)
    one = single["result"]
    work = nested["outer_steps"] * nested["outer_cells"] + res.steps * res.cells
    out.append(Metric("monai_nested", f"cell updates of outer + inner ({work / 1e6:.0f} M) / "
                      f"single 1.4 cm run ({one.steps * one.cells / 1e6:.0f} M)",
                      work / (one.steps * one.cells), 0.6))
    both = nested["outer_seconds"] + nested["inner_seconds"]
    out.append(Metric("monai_nested", f"wall time of outer + inner ({both:.1f} s) / single "
                      f"1.4 cm run ({single['seconds']:.1f} s)", both / single["seconds"],
                      1.5))
    _plot(ctx, folder, res, single["result"])
    return out


def _plot(ctx: Context, folder: Path, nested, single) -> None:
    if not ctx.plotting:
        return
    from flotsim.validation.nthmp import monai_gauge_figure

    fig = monai_gauge_figure(folder, [("single 1.4 cm", single, "C0-"),
                                      ("nested", nested, "C3--")])
    fig.suptitle(f"Monai valley nested: run-up {100 * nested.runup:.2f} cm (single grid "
                 f"{100 * single.runup:.2f} cm)")
    fig.tight_layout()
    ctx.save(fig, "monai_nested.png")
