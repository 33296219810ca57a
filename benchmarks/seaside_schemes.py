"""The 2D schemes at Seaside: skill against the measurements, and distance to a finer grid.

    python benchmarks/seaside_schemes.py [--data DIR] [--schemes unsplit ctu split]
                                         [--cell 0.1] [--fine 0.05] [--no-fine]

A scheme may name its Riemann solver after a ``+`` (``split+roe``; default HLLC).

Issue 12 asks whether a scheme at a Courant number of 0.9 can replace the unsplit step at
0.5 without losing a validation figure.  At Seaside the figures are normalised RMS errors
(Park et al. 2013) against measurements, which hold the model's own error (the
shallow-water equations, the forcing, the friction) as well as the scheme's.  This
benchmark separates the two.  Each scheme (at its default Courant number) runs the Seaside
case of ``flotsim validate`` on the ``--cell`` grid (10 cm, the CI grid) and on the
``--fine`` grid (5 cm, Park et al.'s), and prints:

- steps (the run's time steps), the sub-steps redone in halves (``scheme = "ctu"`` only:
  a step that would take a depth below the bed is undone and made as two half steps, each
  of which may be redone again, see :meth:`flotsim.swe.model.ShallowWaterModel.time_step`),
  and wall time (s, the whole run including gauge sampling, on this machine's threads);
- the validation figures of the coarse run: NRMSE of depth, u and h u^2 at B1, B4, B6, B9
  over 20-40 s against the measurements;
- the NRMSE of depth and h u^2 of each coarse run against each fine run (same gauges,
  same window, normalised by the fine run's range): the discretisation error the CI grid
  carries, which a better scheme makes smaller.  Where the fine runs of two schemes agree
  more closely with each other than with a third, those two are nearer the converged
  solution.

Needs the data (``$FLOTSIM_DATA`` or ``--data``, folder ``seaside_oregon_osu``).  About
40 s for the 10 cm runs and 3 minutes for the 5 cm runs on the development machine.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
from _extras import require_extra  # this script's folder is on sys.path

from flotsim.benchmark import machine_description
from flotsim.validation import nthmp

GAUGES = nthmp.SEASIDE_STREET_GAUGES


def _series(res: nthmp.SeasideResult, gauge: str, what: str) -> tuple[np.ndarray, np.ndarray]:
    """Time (s) and the depth (m) or h u^2 (m^3/s^2) at ``gauge`` of a run."""
    k = res.names.index(gauge)
    h = res.depth[:, k]
    return res.t, (h if what == "depth" else h * res.u[:, k] ** 2)


def distance(run: nthmp.SeasideResult, ref: nthmp.SeasideResult, gauge: str,
             what: str) -> float:
    """NRMSE of ``run`` against ``ref`` at ``gauge`` over the validation window: the RMS
    difference on the reference's times divided by the reference's range."""
    t, r = _series(ref, gauge, what)
    keep = (t >= nthmp.SEASIDE_WINDOW[0]) & (t <= nthmp.SEASIDE_WINDOW[1])
    tr, v = _series(run, gauge, what)
    return nthmp.nrmse(np.interp(t[keep], tr, v), r[keep])


def _run(folder: Path, cell: float, spec: str) -> tuple[nthmp.SeasideResult, float]:
    """The Seaside run of ``spec`` (``scheme`` or ``scheme+riemann``) and its wall time."""
    scheme, _, riemann = spec.partition("+")
    start = time.perf_counter()
    res = nthmp.run_seaside(folder, cell, scheme=scheme, riemann=riemann or None)
    return res, time.perf_counter() - start


def main() -> None:
    require_extra(__file__, "gis", "rasterio")  # the Seaside bed raster
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.environ.get("FLOTSIM_DATA"),
                    help="data folder holding seaside_oregon_osu (default $FLOTSIM_DATA)")
    ap.add_argument("--schemes", nargs="+", default=["unsplit", "ctu", "split"])
    ap.add_argument("--cell", type=float, default=nthmp.SEASIDE_CI_CELL)
    ap.add_argument("--fine", type=float, default=0.05)
    ap.add_argument("--no-fine", action="store_true", help="only the --cell runs")
    a = ap.parse_args()
    if not a.data or not (Path(a.data) / nthmp.SEASIDE).is_dir():
        raise SystemExit(f"error: --data: no {nthmp.SEASIDE} folder found (set FLOTSIM_DATA "
                         "or pass --data)")
    folder = Path(a.data) / nthmp.SEASIDE
    from flotsim.swe.model import DEFAULT_CFL

    coarse, fine = {}, {}
    print(f"machine: {machine_description()}")
    print(f"{'run':28s} {'steps':>6s} {'redone':>6s} {'wall s':>7s}")
    for scheme in a.schemes:
        grids = [(a.cell, coarse)] + ([] if a.no_fine else [(a.fine, fine)])
        for cell, into in grids:
            res, wall = _run(folder, cell, scheme)
            into[scheme] = res
            label = f"{scheme} (cfl {DEFAULT_CFL[scheme.partition('+')[0]]}), {cell * 100:g} cm"
            print(f"{label:28s} {res.steps:6d} {res.redone:6d} {wall:7.1f}", flush=True)

    print(f"\nNRMSE against the measurements, 20-40 s, {a.cell * 100:g} cm (validation "
          "figures; thresholds in flotsim.validation.nthmp.SEASIDE_NRMSE_MAX)")
    print(f"{'scheme':10s} {'quantity':8s} " + " ".join(f"{g:>7s}" for g in GAUGES))
    for scheme, res in coarse.items():
        metrics = {m.metric: m.value for m in nthmp.seaside_metrics(res, folder)}
        for label in ("depth", "u", "h u^2"):
            row = [metrics[f"{g} {label} NRMSE, 20-40 s"] for g in GAUGES]
            print(f"{scheme:10s} {label:8s} " + " ".join(f"{v:7.4f}" for v in row))
    if not fine:
        return
    for what in ("depth", "h u^2"):
        key = "depth" if what == "depth" else "flux"
        print(f"\n{what}: NRMSE of each {a.cell * 100:g} cm run against each "
              f"{a.fine * 100:g} cm run (mean over {', '.join(GAUGES)}; per gauge in brackets)")
        for ref_name, ref in fine.items():
            for scheme, res in coarse.items():
                per = [distance(res, ref, g, key) for g in GAUGES]
                print(f"  {scheme:8s} {a.cell * 100:g} cm vs {ref_name:8s} {a.fine * 100:g} cm: "
                      f"{np.mean(per):.4f}  [" + " ".join(f"{v:.4f}" for v in per) + "]")
        print(f"  the {a.fine * 100:g} cm runs against each other:")
        names = list(fine)
        for i, p in enumerate(names):
            for q in names[i + 1:]:
                per = [distance(fine[p], fine[q], g, key) for g in GAUGES]
                print(f"    {p:8s} vs {q:8s}: {np.mean(per):.4f}  ["
                      + " ".join(f"{v:.4f}" for v in per) + "]")


if __name__ == "__main__":
    main()
