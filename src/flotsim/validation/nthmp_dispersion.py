"""The Monai valley (NTHMP BP7) with the SGN dispersion off and on, side by side (issue 33).

``flotsim validate --only monai_dispersion`` runs the validation set-up of
:func:`flotsim.validation.nthmp.monai_model` twice on the same grid, with
``dispersion = "none"`` and with ``"sgn"`` (the defaults: alpha = 1.153,
``dispersion_off_depth`` = 0.01 m, ``breaking_criterion`` = 0.577), and judges both by the
single-grid thresholds (gauges 5, 7, 9 and the run-up): each metric of the hydrostatic run is
followed by the same metric of the dispersive run.  The last metric is the cost: the wall time
of a dispersive step against a hydrostatic one.

The grid is the data's 1.4 cm bed averaged over 2 x 2 cells (2.8 cm, 24,000 cells; the
``monai`` case runs the 1.4 cm grid): the pair then costs about as much as the one 1.4 cm
hydrostatic run.  ``benchmarks/nthmp_dispersion.py`` runs the same pair at any coarsening,
and Seaside's.
"""

from __future__ import annotations

import time
from pathlib import Path

from flotsim.swe.dispersion import DispersionParameters
from flotsim.validation.core import Context, Metric, validation_case
from flotsim.validation.nthmp import (
    MONAI,
    MonaiResult,
    monai_gauge_figure,
    monai_metrics,
    monai_model,
    run_monai,
)

NAME = "monai_dispersion"
#: data cells per cell of the pair's grid (2: 2.8 cm)
COARSEN = 2
#: bound of the dispersive step's wall time over the hydrostatic step's on this grid (with
#: the wet/dry fronts and the sloping valley the solve takes 3-5 iterations; 5 to 15 times
#: measured on a shared 2-core machine); a bound that only a broken solver (no convergence,
#: a hierarchy rebuilt every step) exceeds
MONAI_COST_MAX = 40.0


def _warm_up(folder: Path) -> None:
    """A few steps of a coarse dispersive Monai model: the first run in a process compiles
    the kernels (seconds), which would count against whichever run is timed first."""
    model = monai_model(folder, coarsen=8, dispersion=DispersionParameters())
    for _ in range(3):
        model.time_step(model.max_time_step(model.default_cfl))


def run_pair(folder: Path, coarsen: int = COARSEN) -> dict[str, tuple[MonaiResult, float]]:
    """The hydrostatic (``"none"``) and the dispersive (``"sgn"``) runs: result, seconds."""
    runs = {}
    for key, dispersion in (("none", None), ("sgn", DispersionParameters())):
        t0 = time.perf_counter()
        res = run_monai(folder, model=monai_model(folder, coarsen, dispersion=dispersion))
        runs[key] = (res, time.perf_counter() - t0)
    return runs


def pair_metrics(runs: dict[str, tuple[MonaiResult, float]], folder: Path) -> list[Metric]:
    """Each Monai metric of the hydrostatic run, then the dispersive run's, then the cost."""
    (off, t_off), (on, t_on) = runs["none"], runs["sgn"]
    out = []
    for a, b in zip(monai_metrics(off, folder), monai_metrics(on, folder), strict=True):
        for m, key in ((a, "none"), (b, "sgn")):
            out.append(Metric(NAME, f"dispersion {key}: {m.metric}", m.value, m.threshold,
                              m.comparison, m.units))
    per_off, per_on = t_off / off.steps, t_on / on.steps
    out.append(Metric(NAME, f"wall time of a step, sgn ({1e3 * per_on:.1f} ms, {on.steps} "
                      f"steps) / none ({1e3 * per_off:.1f} ms, {off.steps} steps)",
                      per_on / per_off, MONAI_COST_MAX))
    return out


@validation_case(NAME, "Monai valley (NTHMP BP7) on a 2.8 cm grid with the SGN dispersion off "
                 "and on, side by side: gauges 5, 7, 9, the run-up and the cost", data=MONAI)
def monai_dispersion_case(ctx: Context) -> list[Metric]:
    folder = ctx.data_folder(MONAI)
    _warm_up(folder)
    runs = run_pair(folder)
    if ctx.plotting:
        fig = monai_gauge_figure(folder, [("dispersion none", runs["none"][0], "C0-"),
                                          ("dispersion sgn", runs["sgn"][0], "C3--")])
        fig.suptitle(f"Monai valley, 2.8 cm grid: run-up {100 * runs['none'][0].runup:.2f} cm "
                     f"(none), {100 * runs['sgn'][0].runup:.2f} cm (sgn)")
        fig.tight_layout()
        ctx.save(fig, f"{NAME}.png")
    return pair_metrics(runs, folder)
