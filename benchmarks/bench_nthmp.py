"""Speed of the NTHMP benchmark runs: Monai valley (BP7) and Seaside (prints figures; not a
test).

    python benchmarks/bench_nthmp.py DATA [--only monai|seaside] [--seaside-cell 0.05]
                                          [--monai-coarsen 1] [--gauge-interval 0.01]

``DATA`` is the folder holding ``monai_valley_bp7/`` and ``seaside_oregon_osu/`` (for example
``../shared/data``).  Each case runs exactly the set-up of the validation case
(:mod:`flotsim.validation.nthmp`) to its end time, with ``gauges.csv`` written every
``--gauge-interval`` seconds (0.01 s, the case-file default) at its gauges (3 at Monai, 36 at
Seaside) by the run loop's own :class:`flotsim.outputs.GaugeOutput`.  It prints the wall time,
the steps, the cells and the cell updates per second, the time spent in gauge output, and for
comparison the same gauge writes made the way they were before the gauges were sampled at
their cells (whole-grid depth, level and velocity arrays each write, then indexed), and the
validation metrics of the run.  A first run also compiles the kernels: run it twice.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from _extras import require_extra  # this script's folder is on sys.path
from bench_town import timed
from numba import get_num_threads

from flotsim.benchmark import dam_break_model
from flotsim.case.build import GaugeSet
from flotsim.outputs import GaugeOutput
from flotsim.validation import nthmp


class WholeGridGaugeOutput(GaugeOutput):
    """``gauges.csv`` written as before: whole-grid views, then indexed at the gauges."""

    def write(self, model) -> None:
        j, i = self.gauges.rows, self.gauges.cols
        self._writer.write_columns({
            "time": model.time, "gauge": self.gauges.names, "depth": model.depth[j, i],
            "level": model.level[j, i], "u": model.u[j, i], "v": model.v[j, i],
        })


def _gauge_set(model, names: list[str], points: np.ndarray) -> GaugeSet:
    idx = [model.grid.cell_index(x, y) for x, y in points]
    return GaugeSet(names, np.array([j for j, _ in idx]), np.array([i for _, i in idx]),
                    points[:, 0].copy(), points[:, 1].copy())


def timed_run(model, end: float, cfl: float, gauges: GaugeSet, interval: float) -> dict:
    """Run to ``end`` writing gauges every ``interval`` s (the next write at the first step
    ending past it, like the run loop without forcing its times), timing both outputs."""
    folder = Path(tempfile.mkdtemp(prefix="bench_nthmp_"))
    new = GaugeOutput(folder / "gauges.csv", gauges, interval)
    old = WholeGridGaugeOutput(folder / "gauges_old.csv", gauges, interval)
    spent = {"new": 0.0, "old": 0.0}
    writes = 0
    next_write = 0.0
    steps = 0
    t0 = time.perf_counter()
    while True:
        if model.time >= next_write - 1e-12:
            a = time.perf_counter()
            new.write(model)
            b = time.perf_counter()
            old.write(model)
            c = time.perf_counter()
            spent["new"] += b - a
            spent["old"] += c - b
            writes += 1
            next_write += interval
        if model.time >= end - 1e-9:
            break
        model.time_step(min(model.max_time_step(cfl), end - model.time))
        steps += 1
    wall = time.perf_counter() - t0 - spent["old"]  # the run as it is now
    new.close()
    old.close()
    return {"wall": wall, "steps": steps, "cells": model.grid.cells, "writes": writes,
            "gauge_new": spent["new"], "gauge_old": spent["old"]}


def _report(name: str, r: dict) -> None:
    flow = r["wall"] - r["gauge_new"]
    print(f"{name}: {r['cells']:,} cells, {r['steps']} steps, wall {r['wall']:.1f} s, "
          f"{r['cells'] * r['steps'] / r['wall'] / 1e6:.1f} M cell updates/s "
          f"({r['cells'] * r['steps'] / flow / 1e6:.1f} M/s without gauge output), "
          f"{get_num_threads()} threads")
    print(f"  gauge output, {r['writes']} writes: sampled at the gauge cells "
          f"{r['gauge_new']:.2f} s ({100 * r['gauge_new'] / r['wall']:.1f} % of the run); "
          f"whole-grid arrays as before {r['gauge_old']:.2f} s "
          f"({100 * r['gauge_old'] / (flow + r['gauge_old']):.1f} % of such a run)")


def bench_monai(folder: Path, coarsen: int, interval: float) -> None:
    model = nthmp.monai_model(folder, coarsen)
    names = list(nthmp.MONAI_GAUGES)
    r = timed_run(model, nthmp.MONAI_END, 0.5,
                  _gauge_set(model, names, np.array(list(nthmp.MONAI_GAUGES.values()))),
                  interval)
    _report(f"Monai (dx = {model.grid.dx:.3f} m)", r)
    _against_fully_wet(r)


def bench_seaside(folder: Path, cell: float, interval: float) -> None:
    model = nthmp.seaside_model(folder, cell)
    table = nthmp.seaside_gauges(folder)
    gauges = _gauge_set(model, list(table["gauge"]), table[["x_m", "y_m"]].to_numpy(float))
    r = timed_run(model, nthmp.SEASIDE_END, 0.5, gauges, interval)
    _report(f"Seaside (dx = {cell} m)", r)
    _against_fully_wet(r)


def _against_fully_wet(r: dict, steps: int = 40, repeats: int = 3) -> None:
    """The run's rate (without gauge output) against the fully wet dam break of ``flotsim
    bench`` on as many cells, at the same Courant number (issue 12 asks real cases for at
    least 80 % of it)."""
    n = int(round(r["cells"] ** 0.5))
    wet = timed(dam_break_model(n, downstream=0.5), 0.5, steps, repeats)
    rate = r["cells"] * r["steps"] / (r["wall"] - r["gauge_new"])
    print(f"  fully wet dam break, {n} x {n} cells: {wet / 1e6:.1f} M cell updates/s (median "
          f"of {repeats} x {steps} steps); this run / fully wet: {100 * rate / wet:.0f} %")


def metrics(data: Path, which: list[str], coarsen: int, cell: float) -> None:
    """The validation metrics of the same set-ups (a second run of each)."""
    if "monai" in which:
        folder = data / nthmp.MONAI
        for m in nthmp.monai_metrics(nthmp.run_monai(folder, coarsen), folder):
            print(f"  monai    {m.metric:72s} {m.value:8.4f}  {m.comparison} {m.threshold}")
    if "seaside" in which:
        folder = data / nthmp.SEASIDE
        for m in nthmp.seaside_metrics(nthmp.run_seaside(folder, cell), folder):
            print(f"  seaside  {m.metric:72s} {m.value:8.4f}  {m.comparison} {m.threshold}")


def main() -> None:
    require_extra(__file__, "gis", "rasterio")  # the bed rasters of both cases
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("data", type=Path, help="folder holding monai_valley_bp7/, "
                    "seaside_oregon_osu/")
    ap.add_argument("--only", choices=["monai", "seaside"], action="append")
    ap.add_argument("--seaside-cell", type=float, default=0.05, help="m (multiple of 0.05)")
    ap.add_argument("--monai-coarsen", type=int, default=1)
    ap.add_argument("--gauge-interval", type=float, default=0.01, help="s")
    ap.add_argument("--metrics", action="store_true", help="also print the validation "
                    "metrics (runs each case once more)")
    args = ap.parse_args()
    which = args.only or ["monai", "seaside"]
    for name in which:
        folder = args.data / (nthmp.MONAI if name == "monai" else nthmp.SEASIDE)
        if not folder.is_dir():
            raise SystemExit(f"error: {folder} not found")
    if "monai" in which:
        bench_monai(args.data / nthmp.MONAI, args.monai_coarsen, args.gauge_interval)
    if "seaside" in which:
        bench_seaside(args.data / nthmp.SEASIDE, args.seaside_cell, args.gauge_interval)
    if args.metrics:
        metrics(args.data, which, args.monai_coarsen, args.seaside_cell)


if __name__ == "__main__":
    main()
