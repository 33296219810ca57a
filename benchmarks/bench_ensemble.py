"""Ensemble throughput: 16 small members on 1 and on 2 single-threaded Dask workers.

Each member is the test flume of ``tests/ensemble/flume_log.toml`` (one log, a pier) at
``--cell-size`` (default 2.5 cm: 6,400 cells) run for ``--end`` simulated seconds (default 10:
members of about 2.5 s alone).  The three
set-ups (1 worker, 2 workers, 1 worker with 2 Numba threads) run ``--repeats`` times,
alternating, so a machine shared with other jobs slows them alike; medians are printed:

- the wall time of each ensemble, end to end (``run_ensemble``: case checks, cluster start,
  members, aggregation and plots, cluster shut-down);
- its phases: cluster start, member phase (first submission to last member done) and
  aggregation (with plots);
- the speed-up of 2 workers over 1, end to end and of the member phase alone, from the
  medians and repeat by repeat (the two ran one after the other);
- the per-member overhead: the member phase beyond the members' own run time (scheduling,
  writing, worker start-up), and the aggregation per member, as a share of a 10 s member.

    python benchmarks/bench_ensemble.py [--members 16] [--end 10] [--cell-size 0.025]
                                        [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import statistics
import tempfile
import time
from pathlib import Path

from _extras import require_extra  # this script's folder is on sys.path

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
            "start": s["cluster_start_seconds"], "aggregate": s["aggregate_seconds"],
            "member_phase": s["run_seconds"] - s["cluster_start_seconds"]}


def _median(values: list[float]) -> float:
    return statistics.median(values)


SETUPS = (("1 worker  x 1 thread ", 1, 1), ("2 workers x 1 thread ", 2, 1),
          ("1 worker  x 2 threads", 1, 2))


def main() -> None:
    require_extra(__file__, "ensemble", "dask", "distributed")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--members", type=int, default=16)
    ap.add_argument("--end", type=float, default=10.0,
                    help="simulated seconds per member (10: members of ~2.5 s alone; 2.5: "
                    "~1 s, where the serial fixed costs of ~5 s weigh)")
    ap.add_argument("--cell-size", type=float, default=0.025,
                    help="m (0.025: 6,400 cells, members of ~2 s; 0.01: 40,000 cells, which "
                    "run the parallel kernels)")
    ap.add_argument("--repeats", type=int, default=3, help="alternating runs of each set-up")
    ap.add_argument("--no-warm", action="store_true",
                    help="skip the first ensemble that fills the Numba cache (already warm)")
    a = ap.parse_args()
    runs: dict[str, list[dict]] = {name: [] for name, _, _ in SETUPS}
    with tempfile.TemporaryDirectory(prefix="flotsim-bench-ens-") as tmp:
        tmp = Path(tmp)
        case = _case(tmp, a.members, a.end, a.cell_size)
        if not a.no_warm:
            _run(case, tmp / "warm", 1)  # fill the Numba cache
        for r in range(a.repeats):
            order = SETUPS if r % 2 == 0 else SETUPS[::-1]
            for name, workers, threads in order:
                out = tmp / f"run-{r}-{workers}-{threads}"
                runs[name].append(_run(case, out, workers, threads))
                shutil.rmtree(out)
                last = runs[name][-1]
                print(f"  repeat {r + 1}, {name}: {last['wall']:.2f} s (member phase "
                      f"{last['member_phase']:.2f} s)", flush=True)
    med = {name: {k: _median([x[k] for x in rs]) for k in ("wall", "start", "aggregate",
                                                           "member_phase")}
           for name, rs in runs.items()}
    for name, _, _ in SETUPS:
        m = med[name]
        members = [v for x in runs[name] for v in x["members"]]
        print(f"{name}: {a.members} members in {m['wall']:.2f} s end to end (median of "
              f"{a.repeats}); cluster start {m['start']:.2f} s, member phase "
              f"{m['member_phase']:.2f} s, aggregation and plots {m['aggregate']:.2f} s; "
              f"median member {_median(members):.2f} s")
    one, two, thr = (med[name] for name, _, _ in SETUPS)
    print(f"speed-up 2 workers / 1 worker: end to end {one['wall'] / two['wall']:.2f}x, "
          f"member phase {one['member_phase'] / two['member_phase']:.2f}x, aggregation "
          f"{one['aggregate'] / two['aggregate']:.2f}x")
    # the two set-ups of a repeat ran next to each other: their ratio is less exposed to the
    # machine's drift than the ratio of medians taken minutes apart
    pairs = [a["wall"] / b["wall"]
             for a, b in zip(runs[SETUPS[0][0]], runs[SETUPS[1][0]], strict=True)]
    print("speed-up 2 workers / 1 worker, repeat by repeat: "
          + ", ".join(f"{r:.2f}x" for r in pairs) + f"; median {_median(pairs):.2f}x")
    print(f"1 worker with 2 Numba threads / 1 worker: end to end "
          f"{one['wall'] / thr['wall']:.2f}x, member phase "
          f"{one['member_phase'] / thr['member_phase']:.2f}x")
    ones = runs[SETUPS[0][0]]
    overhead = _median([(x["member_phase"] - sum(x["members"])) / a.members for x in ones])
    agg = one["aggregate"] / a.members
    member = _median([v for x in ones for v in x["members"]])
    print(f"per-member overhead (1 worker: member phase - member run time, / members; "
          f"scheduling, writing, worker start): {overhead:.3f} s; with aggregation "
          f"{overhead + agg:.3f} s = {100 * (overhead + agg) / 10.0:.1f} % of a 10 s member "
          f"({100 * (overhead + agg) / member:.0f} % of these {member:.2f} s members)")


if __name__ == "__main__":
    main()
