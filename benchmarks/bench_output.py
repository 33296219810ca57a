"""Wall time a run spends in its outputs: fields.nc, maxima.nc and gauges.csv.

A generated square grid of ``--cells`` wet cells at 2 m (a dam break, 2 m of water behind
1 m, Manning 0.03, every cell wet from the start) runs for ``--minutes`` simulated minutes
through :class:`flotsim.simulation.Simulation`, as ``flotsim run`` runs a case: ``fields.nc``
every simulated minute (and at t = 0), ``maxima.nc`` tracked (its per-step part is inside
the step kernel, measured by ``bench_maxima.py``; here its file written on close), and
``--gauges`` gauges spread over the grid every ``--gauge-interval`` s (default 0.01, the
default of a case) in ``gauges.csv``.  Each output is wrapped in a timer of its calls
(``sample``, ``record``, ``write``, ``close``).  Prints the wall time of the run, the time
inside each output and its share of the wall time, the steps, the peak resident memory and
the machine.

The figures are measured, not extrapolated: a run of 1 minute writes 2 frames (t = 0 and
60 s), so the fields' share of a long run at a frame a minute is about half of it; the
per-frame time is printed too.

    python benchmarks/bench_output.py [--cells 1e7] [--minutes 1] [--gauges 1000]
                                      [--gauge-interval 0.01] [--out DIR]
"""

from __future__ import annotations

import argparse
import math
import resource
import tempfile
import time
from pathlib import Path

import numpy as np
from numba import get_num_threads

from flotsim.benchmark import machine_description
from flotsim.case.build import GaugeSet
from flotsim.grid import Grid
from flotsim.outputs import FieldOutput, GaugeOutput, MaximaOutput
from flotsim.simulation import Simulation
from flotsim.swe.maxima import MaximaTracker
from flotsim.swe.model import ShallowWaterModel, SWEParameters

CELL = 2.0  # m


class _Timed:
    """A scheduled output (``write``, ``close``) with its wall time added up."""

    def __init__(self, inner, name: str):
        self.inner = inner
        self.name = name
        self.interval = inner.interval
        self.seconds = 0.0
        self.calls = 0

    def _timed(self, method: str, *args):
        t0 = time.perf_counter()
        try:
            return getattr(self.inner, method)(*args)
        finally:
            self.seconds += time.perf_counter() - t0
            self.calls += method in ("write", "record")

    def write(self, model) -> None:
        self._timed("write", model)

    def close(self) -> None:
        self._timed("close")


class _TimedSeries(_Timed):
    """A time series (``sample``, ``record`` as well)."""

    def sample(self, model):
        return self._timed("sample", model)

    def record(self, t, before, after, weight) -> None:
        self._timed("record", t, before, after, weight)


class _TimedObserver(_Timed):
    """A per-step observer (``after_step``, ``close``)."""

    def __init__(self, inner, name: str):
        inner.interval = math.inf
        super().__init__(inner, name)

    def after_step(self, model) -> None:
        self._timed("after_step", model)


def _model(cells: float) -> ShallowWaterModel:
    n = max(int(round(math.sqrt(cells))), 8)
    grid = Grid(0.0, n * CELL, 0.0, n * CELL, CELL)
    model = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)),
                              SWEParameters(manning=0.03))
    model.set_state(np.broadcast_to(np.where(grid.x < 0.5 * n * CELL, 2.0, 1.0),
                                    (grid.ny, grid.nx)))
    return model


def _gauges(grid: Grid, count: int) -> GaugeSet:
    side = max(int(math.ceil(math.sqrt(count))), 1)
    k = np.arange(count)
    rows = ((k // side) + 0.5) * grid.ny // side
    cols = ((k % side) + 0.5) * grid.nx // side
    rows, cols = rows.astype(np.int64), cols.astype(np.int64)
    return GaugeSet([f"G{j}" for j in k], rows, cols, grid.x[cols], grid.y[rows])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=float, default=1e7, help="cells (default 1e7)")
    ap.add_argument("--minutes", type=float, default=1.0,
                    help="simulated minutes (default 1)")
    ap.add_argument("--gauges", type=int, default=1000, help="gauges (default 1000)")
    ap.add_argument("--gauge-interval", type=float, default=0.01,
                    help="gauge interval, s (default 0.01)")
    ap.add_argument("--out", default=None, help="folder of the files (default: temporary)")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(a.out or tmp)
        out.mkdir(parents=True, exist_ok=True)
        model = _model(a.cells)
        grid = model.grid
        end = 60.0 * a.minutes
        fields = _Timed(FieldOutput(out / "fields.nc", model, 60.0, "bench_output"), "fields")
        gauges = _TimedSeries(GaugeOutput(out / "gauges.csv", _gauges(grid, a.gauges),
                                          a.gauge_interval, model.parameters.dry_depth),
                              "gauges")
        maxima = _TimedObserver(MaximaOutput(out / "maxima.nc", model, 0.01,
                                             "bench_output"), "maxima")
        # compile (or load) the step kernels before the clock starts
        warm = _model(64)
        MaximaTracker(warm, 0.01)
        warm.time_step(warm.max_time_step(0.45))
        sim = Simulation(model, end, None, [fields, gauges], cells=grid.cells,
                         progress=False, observers=[maxima])
        t0 = time.perf_counter()
        stats = sim.run()
        wall = time.perf_counter() - t0
        sizes = {p.name: p.stat().st_size for p in out.iterdir()}
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"bench_output: {grid.nx} x {grid.ny} = {grid.cells:,} wet cells at {CELL} m, "
          f"{a.minutes:g} simulated min, {stats.steps} steps, {get_num_threads()} thread(s)")
    print(f"machine: {machine_description()}")
    print(f"wall {wall:.2f} s ({wall / stats.steps * 1e3:.1f} ms a step), "
          f"peak RSS {peak:,.0f} MiB")
    total = 0.0
    for o, what in ((fields, f"{fields.calls} frames"),
                    (maxima, "file written on close"),
                    (gauges, f"{a.gauges} gauges every {a.gauge_interval:g} s, "
                             f"{gauges.calls} row sets")):
        total += o.seconds
        per = f", {o.seconds / o.calls * 1e3:.2f} ms per call" if o.calls else ""
        print(f"  {o.name:<7}{o.seconds:8.2f} s {100 * o.seconds / wall:6.2f} % of wall "
              f"({what}{per})")
    print(f"  outputs{total:8.2f} s {100 * total / wall:6.2f} % of wall")
    print("  files: " + ", ".join(f"{k} {v / 2**20:.1f} MiB" for k, v in sorted(sizes.items())))


if __name__ == "__main__":
    main()
