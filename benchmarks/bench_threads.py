"""Numba threads with and without a competing load (prints figures; not a test).

    python benchmarks/bench_threads.py [--layers omp workqueue omp-passive] [--repeats 5]

For each threading layer (a fresh process each: ``NUMBA_THREADING_LAYER``; ``omp-passive`` is
the OpenMP layer with ``OMP_WAIT_POLICY=PASSIVE``, ``omp-spin`` with ``GOMP_SPINCOUNT=20000``,
a short spin before sleeping) three workloads are timed with 1 and with
all threads, on a quiet machine and with a competing load that the benchmark starts itself
(one busy process per core but one, as a user's other program or a shared node; it is
stopped, by its process id, before the benchmark ends):

* ``flow``: the fully wet 1000 x 1000 dam break of ``flotsim bench`` (ms per step);
* ``dem``: 20,000 touching discs of ``bench_dem.py``, 40 contact sub-steps (ms per call);
* ``coupled``: 1,000 cars, containers and logs moving in a bore on 1000 x 1000 cells of 2 m
  (``bench_coupled.py --scenario bore --scale field``; ms per coupled step).

Each figure is the median of ``--repeats`` timed rounds, the thread counts alternating within
each round; ``auto`` lets :class:`flotsim.threads.ThreadGovernor` (what ``flotsim run`` uses)
choose before each call.  The issue's criterion (issue 28): with the other core busy, all
threads are never slower than one.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
LAYERS = {"omp": {"NUMBA_THREADING_LAYER": "omp"},
          "omp-passive": {"NUMBA_THREADING_LAYER": "omp", "OMP_WAIT_POLICY": "PASSIVE"},
          "omp-spin": {"NUMBA_THREADING_LAYER": "omp", "OMP_WAIT_POLICY": "",
                       "GOMP_SPINCOUNT": "20000"},
          "workqueue": {"NUMBA_THREADING_LAYER": "workqueue"},
          "tbb": {"NUMBA_THREADING_LAYER": "tbb"}}


def start_load(n: int) -> list[subprocess.Popen]:
    """``n`` busy processes (pure Python spin loops)."""
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]


def stop_load(procs: list[subprocess.Popen]) -> None:
    """Stop the busy processes by their ids and reap them."""
    for p in procs:
        if p.poll() is None:
            os.kill(p.pid, signal.SIGKILL)
        p.wait()


def _workloads():
    """Set-up and one timed call of each workload."""
    sys.path.insert(0, str(HERE))
    from bench_coupled import bodies_on_lattice, flow_model
    from bench_dem import lattice

    from flotsim.benchmark import dam_break_model
    from flotsim.coupling import CoupledModel, CouplingParams
    from flotsim.dem import DemParams, advance, stable_substep

    flow = dam_break_model(1000, downstream=0.5)

    def flow_step() -> None:
        flow.time_step(flow.max_time_step(0.5))

    state, walls = lattice(20_000)
    params = DemParams(restitution=0.5, friction=0.4)
    dt_dem = 40 * stable_substep(state, params) * (1.0 - 1e-6)

    def dem_call() -> None:
        advance(state, params, None, None, None, dt_dem, walls)

    cflow = flow_model(1000, "bore", "field")
    side = cflow.grid.x1
    bodies = bodies_on_lattice(1000, region=(0.1 * side, 0.9 * side, 0.1 * side, 0.9 * side),
                               scale="field")
    coupled = CoupledModel(cflow, bodies, DemParams(), CouplingParams())

    def coupled_step() -> None:
        coupled.time_step(coupled.max_time_step(0.5))

    return {"flow": flow_step, "dem": dem_call, "coupled": coupled_step}


def worker(repeats: int) -> dict:
    """Time every workload with 1 and all threads, quiet and loaded (in this process)."""
    import numba

    from flotsim.threads import ThreadGovernor

    most = numba.config.NUMBA_NUM_THREADS
    work = _workloads()
    counts = sorted({1, most})
    for f in work.values():  # compile, with every thread count
        for t in counts:
            numba.set_num_threads(t)
            f()
    out: dict = {"layer": None, "threads": counts}
    for loaded in (False, True):
        procs = start_load(max(os.cpu_count() - 1, 1)) if loaded else []
        try:
            time.sleep(0.2 if loaded else 0.0)
            times = {(k, t): [] for k in work for t in [*counts, "auto"]}
            for _ in range(repeats):
                for k, f in work.items():
                    for t in counts:
                        numba.set_num_threads(t)
                        t0 = time.perf_counter()
                        for _ in range(3):
                            f()
                        times[k, t].append((time.perf_counter() - t0) / 3)
                    numba.set_num_threads(most)
                    governor = ThreadGovernor(interval=0.2)
                    time.sleep(0.25)  # the governor's first reading of the machine
                    governor.after_step()
                    t0 = time.perf_counter()
                    for _ in range(3):
                        governor.after_step()
                        f()
                    times[k, "auto"].append((time.perf_counter() - t0) / 3)
                    governor.close()
        finally:
            stop_load(procs)
        key = "loaded" if loaded else "quiet"
        out[key] = {f"{k} {t}": 1e3 * statistics.median(v) for (k, t), v in times.items()}
    out["layer"] = numba.threading_layer()
    return out


def main() -> None:
    """Command line: see the module docstring."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layers", nargs="+", default=["omp", "omp-passive", "workqueue"],
                    choices=sorted(LAYERS))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        print(json.dumps(worker(a.repeats)))
        return
    from flotsim.benchmark import machine_description

    print("flotsim threads benchmark: 1 and all threads, quiet and with the other cores busy")
    print(f"  machine  {machine_description()}")
    for name in a.layers:
        env = {**os.environ, **LAYERS[name]}
        run = subprocess.run([sys.executable, __file__, "--worker", "--repeats",
                              str(a.repeats)], env=env, capture_output=True, text=True)
        if run.returncode != 0:
            last = (run.stderr.strip().splitlines() or ["?"])[-1]
            print(f"  {name}: failed ({last})")
            continue
        r = json.loads(run.stdout.strip().splitlines()[-1])
        t1, tn = r["threads"][0], r["threads"][-1]
        print(f"  layer {name} (numba: {r['layer']}), ms per call, {t1} / {tn} threads / "
              "auto (flotsim.threads.ThreadGovernor):")
        for k in ("flow", "dem", "coupled"):
            q, ld = r["quiet"], r["loaded"]
            print(f"    {k:8s} quiet {q[f'{k} {t1}']:7.2f} / {q[f'{k} {tn}']:7.2f} / "
                  f"{q[f'{k} auto']:7.2f}   loaded {ld[f'{k} {t1}']:7.2f} / "
                  f"{ld[f'{k} {tn}']:7.2f} / {ld[f'{k} auto']:7.2f}   (loaded: {tn} threads "
                  f"{ld[f'{k} {tn}'] / ld[f'{k} {t1}']:.2f}x the time of 1, auto "
                  f"{ld[f'{k} auto'] / ld[f'{k} {t1}']:.2f}x)")


if __name__ == "__main__":
    main()
