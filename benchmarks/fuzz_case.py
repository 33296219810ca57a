"""Fuzz the case loader longer than the test suite does.

    python benchmarks/fuzz_case.py [--examples N] [--seed S]

Mutates the built-in cases (and a raster-bed case) with the strategies of
``tests/cli/case_mutations.py`` and checks that every mutation builds a valid model or is
refused with one ``error:`` line.  Prints how many were built, valid (too large to build
here), refused, and the first failure (the mutated case and the traceback) if any.
"""

from __future__ import annotations

import argparse
import collections
import sys
import tempfile
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _extras import require_extra  # noqa: E402  (this script's folder is on sys.path)

require_extra(__file__, "test", "hypothesis")

from hypothesis import HealthCheck, given, seed, settings  # noqa: E402

from tests.cli.case_mutations import mutated_cases, outcome  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    """Run the fuzzing; exit code 1 when a mutation ended in a traceback."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--examples", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=int(time.time()))
    args = ap.parse_args(argv)
    folder = Path(tempfile.mkdtemp(prefix="flotsim-fuzz-"))
    counts: collections.Counter = collections.Counter()
    failures: list[str] = []

    def check_from(start: int, n: int) -> None:
        @seed(start)
        @settings(max_examples=n, deadline=None, database=None,
                  suppress_health_check=list(HealthCheck))
        @given(mutated_cases(folder))
        def check(tree):
            try:
                counts[outcome(tree, folder)] += 1
            except Exception:
                counts["failed"] += 1
                failures.append(f"{tree!r}\n{traceback.format_exc()}")
                raise

        try:
            check()
        except Exception:  # hypothesis re-raises the (shrunk) failure
            pass

    t0 = time.perf_counter()
    k = 0
    # hypothesis may end a run early (it judges the space explored): new seeds until done
    while sum(counts.values()) < args.examples and not failures and k < 1000:
        check_from(args.seed + k, min(1000, args.examples - sum(counts.values())))
        k += 1
    wall = time.perf_counter() - t0
    total = sum(counts.values())
    print(f"seed {args.seed}: {total} mutated cases in {wall:.1f} s: "
          + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    if failures:
        print("first failure:\n" + failures[-1])
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
