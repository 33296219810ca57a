"""What one-way coupling loses, on a built-in flume case (issue 30; docs/guide/nesting.md).

    python benchmarks/study_one_way.py [CASE] [--out DIR] [--interval S]

Three runs of the case (default ``xiong2018-case1-D2-2d``), fields every ``--interval`` s
(default 0.1):

* ``two-way``: the case as it is (two-way coupled);
* ``drift``: ``flotsim drift`` of the case's bodies through the two-way run's fields.nc;
* ``one-way``: the case run with ``two_way = false`` (the flow ignores the bodies), which
  separates the physics one-way drops from the frames' time interpolation.

Prints, for each body, the final position and the largest distance between the tracks, and
the time the body first passes each gauge's x.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd

from flotsim.api import run
from flotsim.case.load import load_case
from flotsim.coupling.drift import run_drift


def _tracks(path: Path) -> pd.DataFrame:
    return pd.read_csv(path / "debris.csv")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("case", nargs="?", default="xiong2018-case1-D2-2d")
    ap.add_argument("--out", type=Path, default=Path("flotsim-study-one-way"))
    ap.add_argument("--interval", type=float, default=0.1)
    args = ap.parse_args()
    case = load_case(args.case)
    case = case.replace(time={"output_interval": args.interval},
                        output={"plots": False, "maxima": False})
    seconds = {}
    t0 = time.perf_counter()
    run(case, args.out / "two-way", overwrite=True)
    seconds["two-way"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    run_drift(args.out / "two-way" / "fields.nc", case, args.out / "drift", overwrite=True,
              plots=False)
    seconds["drift"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    run(case.replace(debris_model={"two_way": False}), args.out / "one-way", overwrite=True)
    seconds["one-way"] = time.perf_counter() - t0
    ref = _tracks(args.out / "two-way")
    gauges = [g.x for g in case.spec.gauges]
    print(f"{case.spec.name}, fields every {args.interval:g} s; wall seconds: "
          + ", ".join(f"{k} {v:.1f}" for k, v in seconds.items()))
    for name in ("drift", "one-way"):
        other = _tracks(args.out / name)
        for body, a in ref.groupby("body"):
            b = other[other.body == body]
            d = np.hypot(a.x.to_numpy() - b.x.to_numpy(), a.y.to_numpy() - b.y.to_numpy())
            last_a, last_b = a.iloc[-1], b.iloc[-1]
            travel = last_a.x - a.iloc[0].x
            print(f"{name:8s} {body}: final x {last_b.x:.4f} m (two-way {last_a.x:.4f} m, "
                  f"travel {travel:.3f} m), largest track distance {d.max():.4f} m "
                  f"({d.max() / travel:.1%} of the travel)")
            for gx in gauges:
                ta = a.time[a.x >= gx].min()
                tb = b.time[b.x >= gx].min()
                print(f"           passes x = {gx:g} m at {tb:.3f} s (two-way {ta:.3f} s)")


if __name__ == "__main__":
    main()
