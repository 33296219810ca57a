"""Ensemble throughput: 16 small members on 1 and on 2 single-threaded Dask workers.

Each member is the test flume of ``tests/ensemble/flume_log.toml`` (one log, a pier) at
``--cell-size`` (default 2.5 cm: 6,400 cells) run for ``--end`` simulated seconds.  Prints
the wall time of each ensemble (1 worker, 2 workers, and 1 worker with 2 Numba threads), the
speed-up of 2 workers over 1, and the per-member overhead: the ensemble's wall time beyond
the members' own run time, the cluster start and the aggregation (scheduling, writing,
worker start-up), and the aggregation per member, as a share of a 10 s member.

    python benchmarks/bench_ensemble.py [--members 16] [--end 2.5] [--cell-size 0.025]
"""

from __future__ import annotations

import argparse
import json
import re
import tempfile
import time
from pathlib import Path

from flotsim.ensemble import run_ensemble

CASE = Path(__file__).resolve().parents[1] / "tests" / "ensemble" / "flume_log.toml"


def _case(folder: Path, members: int, end: float, cell: float) -> Path:
    text = CASE.read_text().split("[ensemble]")[0]
    text = re.sub(r"cell_size = [0-9.]+", f"cell_size = {cell}", text, count=1)
    text = re.sub(r"end = [0-9.]+", f"end = {end}", text, count=1)
    text = re.sub(r"output_interval = [0-9.]+", f"output_interval = {end}", text, count=1)
    text += f"""
[ensemble]
members = {members}
seed = 1
[[ensemble.vary]]
key = "debris.L1.y"
uniform = [0.2, 0.8]
[[ensemble.vary]]
key = "debris.L1.density"
uniform = [500.0, 800.0]
"""
    path = folder / "bench.toml"
    path.write_text(text)
    return path


def _run(case: Path, out: Path, workers: int, threads: int = 1) -> dict:
    t0 = time.perf_counter()
    result = run_ensemble(case, out, workers=workers, progress=False, echo=lambda *a: None,
                          threads=threads)
    wall = time.perf_counter() - t0
    member_s = [json.loads(p.read_text())["wall_seconds"]
                for p in sorted(out.glob("members/*/member.json"))]
    s = result.summary
    return {"wall": wall, "members": member_s, "run": s["run_seconds"],
            "start": s["cluster_start_seconds"], "aggregate": s["aggregate_seconds"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--members", type=int, default=16)
    ap.add_argument("--end", type=float, default=2.5, help="simulated seconds per member")
    ap.add_argument("--cell-size", type=float, default=0.025,
                    help="m (0.025: 6,400 cells, members of ~2 s; 0.01: 40,000 cells, which "
                    "run the parallel kernels)")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="flotsim-bench-ens-") as tmp:
        tmp = Path(tmp)
        case = _case(tmp, a.members, a.end, a.cell_size)
        _run(case, tmp / "warm", 1)  # fill the Numba cache
        one = _run(case, tmp / "one", 1)
        two = _run(case, tmp / "two", 2)
        threads = _run(case, tmp / "threads", 1, threads=2)
    for name, r in (("1 worker  x 1 thread ", one), ("2 workers x 1 thread ", two),
                    ("1 worker  x 2 threads", threads)):
        median = sorted(r["members"])[len(r["members"]) // 2]
        print(f"{name}: {a.members} members in {r['wall']:.2f} s "
              f"(members {sum(r['members']):.2f} s of run time, first member "
              f"{r['members'][0]:.2f} s, median {median:.2f} s)")
    print(f"speed-up 2 workers / 1 worker: {one['wall'] / two['wall']:.2f}x; "
          f"1 worker with 2 Numba threads / 1 worker: {one['wall'] / threads['wall']:.2f}x")
    med = sorted(one["members"])[len(one["members"]) // 2]
    fixed = one["start"] + one["aggregate"]
    overhead = (one["wall"] - fixed - sum(one["members"])) / a.members
    agg = one["aggregate"] / a.members
    print(f"1 worker: cluster start {one['start']:.2f} s, aggregation and plots "
          f"{one['aggregate']:.2f} s ({agg:.3f} s a member)")
    print(f"per-member overhead (scheduling, writing, worker start; 1 worker: wall - cluster "
          f"start - aggregation - member run time, / members): {overhead:.3f} s; with "
          f"aggregation {overhead + agg:.3f} s = {100 * (overhead + agg) / 10.0:.1f} % of a "
          f"10 s member ({100 * (overhead + agg) / med:.0f} % of these {med:.2f} s members)")


if __name__ == "__main__":
    main()
