"""Cost of tracking maxima.nc at every step, against the flow step alone.

Three identical models are stepped in lockstep, so that at every step all three hold the
same state and meet the same machine.  The models (``--case``):

- ``dam-break`` (default): the standard wet/dry dam break of ``flotsim bench`` (N x N cells,
  1 m of water west of the dam, dry east of it): the worst case, since the whole
  rarefaction raises its speed maxima at every step and the bare step is the cheapest;
- ``town``: the generated town of ``bench_town.py`` (a 3 m bore up a 1:100 slope into 56
  blocks, 480,000 cells at 0.5 m);
- ``seaside``: the NTHMP Seaside case at ``--cell`` (needs the data: ``$FLOTSIM_DATA`` or
  ``--data``), from its start, as a run steps it.

The three modes:

- ``step alone``: no maxima;
- ``step + maxima``: the maxima raised inside the step kernel, row by row while the updated
  rows are in cache (:meth:`flotsim.swe.model.ShallowWaterModel.track_maxima`, what a run
  does);
- ``separate pass``: the step alone followed by the whole-grid pass
  :func:`flotsim.swe.maxima.update_maxima` (how the maxima were tracked before, for
  comparison).

Each step is timed on its own, the order of the three rotating from step to step.  Prints
the median step time (ms) of each over the steps after the first ``--skip``, and the extra
cost against the step alone, for the first 60 steps and for all of them (the wet area grows
as the dam break goes on).

Stepping one model and switching the tracking on and off between repeats gives about the
same figures; separate processes, one per mode, ran minutes apart and the machine's drift
swamped the difference.

    python benchmarks/bench_maxima.py [--case dam-break|town|seaside] [--cells N] [--steps S]
                                      [--skip K] [--wet] [--cell DX] [--data DIR]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from numba import get_num_threads

from flotsim.benchmark import dam_break_model, machine_description
from flotsim.swe.maxima import MaximaTracker

MODES = ("step alone", "step + maxima", "separate pass")


def _builder(a: argparse.Namespace):
    """A function that makes one model of ``a.case`` in its initial state, and its title."""
    if a.case == "town":
        sys.path.insert(0, str(Path(__file__).parent))
        from bench_town import town_model

        return (lambda: town_model(a.cell or 0.5, 30.0, "unsplit"),
                f"town of bench_town.py at {a.cell or 0.5} m")
    if a.case == "seaside":
        sys.path.insert(0, str(Path(__file__).parent))
        from _extras import require_extra

        require_extra(__file__, "gis", "rasterio", why="for --case seaside")
        from flotsim.validation import nthmp
        from flotsim.validation.core import default_data_dir

        data = Path(a.data) if a.data else default_data_dir()
        folder = data / nthmp.SEASIDE if data else None
        if folder is None or not folder.is_dir():
            raise SystemExit(f"error: no {nthmp.SEASIDE} data (set FLOTSIM_DATA or --data)")
        return (lambda: nthmp.seaside_model(folder, a.cell or 0.1),
                f"Seaside at {a.cell or 0.1} m")
    return (lambda: dam_break_model(a.cells, downstream=0.5 if a.wet else 0.0),
            f"{a.cells}x{a.cells} cells, {'wet' if a.wet else 'wet/dry'} dam break")


def _models(build) -> dict:
    """The three models (and the tracker of the separate pass), in their initial state."""
    models = {name: build() for name in MODES}
    MaximaTracker(models["step + maxima"])  # a tracker lets the model's steps raise it
    separate = MaximaTracker(models["separate pass"])
    # ... which the separate pass must not: its steps are those of the step alone
    models["separate pass"].track_maxima(None)
    return models, separate


def _step(name: str, model, separate: MaximaTracker) -> float:
    """Seconds for one step of ``model`` (with the separate pass in that mode)."""
    dt = model.max_time_step(0.5)
    t0 = time.perf_counter()
    model.time_step(dt)
    if name == "separate pass":
        ws = model.step_work
        separate._update(ws.row_lo, ws.row_hi)
    return time.perf_counter() - t0


def _report(times: dict, first: int, last: int) -> None:
    med = {name: statistics.median(v[first:last]) for name, v in times.items()}
    total = {name: sum(v[first:last]) for name, v in times.items()}
    p = med["step alone"]
    pt = total["step alone"]
    print(f"  steps {first + 1}-{min(last, len(times['step alone']))}: median step, and all "
          f"these steps together")
    for name, t in med.items():
        extra = "" if name == "step alone" else f" (+{100 * (t - p) / p:.1f} %)"
        extra_t = "" if name == "step alone" else f" (+{100 * (total[name] - pt) / pt:.1f} %)"
        print(f"    {name:<16}{t * 1e3:8.3f} ms{extra:<11}{total[name]:9.2f} s{extra_t}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=1000, help="cells per side (default 1000)")
    ap.add_argument("--steps", type=int, default=200, help="steps (default 200)")
    ap.add_argument("--skip", type=int, default=3,
                    help="first steps left out of the medians (compiling, first touch)")
    ap.add_argument("--wet", action="store_true", help="fully wet variant (0.5 m downstream)")
    ap.add_argument("--case", choices=("dam-break", "town", "seaside"), default="dam-break")
    ap.add_argument("--cell", type=float, default=None,
                    help="cell size (m) of town (default 0.5) or seaside (default 0.1)")
    ap.add_argument("--data", default=None, help="data folder (default $FLOTSIM_DATA)")
    a = ap.parse_args()
    build, title = _builder(a)
    models, separate = _models(build)
    print(f"{title}: {models['step alone'].grid.cells} cells; machine: {machine_description()}")
    times = {name: [] for name in MODES}
    for k in range(a.steps):
        order = MODES[k % 3:] + MODES[:k % 3]
        for name in order:
            times[name].append(_step(name, models[name], separate))
    print(f"{title}, {get_num_threads()} thread(s), three models in lockstep, medians of single "
          f"steps, to t = {models['step alone'].time:.2f} s")
    _report(times, a.skip, min(60, a.steps))
    if a.steps > 60:
        _report(times, a.skip, a.steps)


if __name__ == "__main__":
    main()
