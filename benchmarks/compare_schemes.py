"""The whole validation suite with another 2D scheme as the default, figure by figure.

    python benchmarks/compare_schemes.py [--scheme ctu|split|unsplit] [--riemann roe]
                                         [--data DIR] [--out DIR] [--only CASE ...]
                                         [--margin 0.02]

Issue 12 asks that a new default scheme keep every validation figure at least as good, and
that the figures be reported before and after.  This runs ``flotsim validate`` twice, each
in a process of its own: once as it is (``unsplit`` at its Courant number 0.5) and once with
``--scheme`` as the default of :class:`flotsim.swe.model.SWEParameters` (at that scheme's
default Courant number, 0.9).  Cases that set a scheme or a Courant number themselves keep
theirs, as they would under a new default.  It prints every figure that moved by more than
``--margin`` (relative, default 2 %), worse first, with its threshold and whether it still
passes, and the reports go to ``--out`` (``unsplit/`` and ``<scheme>/``).

``--riemann`` also makes that solver the one every model takes for ``hllc`` (the default)
in the second run (``unsplit --riemann roe``: the suite with Roe's flux, report folder
``unsplit+roe/``).

A figure is better when it moves away from its threshold: down for ``<=`` figures (errors),
up for ``>=`` figures (orders, minimum depths).  Figures at round-off level (below 1e-12)
are listed apart: their relative changes say little.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import pandas as pd
from _extras import require_extra  # this script's folder is on sys.path

#: run ``flotsim validate`` with ``SCHEME`` as the default of ``SWEParameters``
_CHILD = """
import sys
from dataclasses import fields

import flotsim.swe.model as model

names = [f.name for f in fields(model.SWEParameters)]
defaults = list(model.SWEParameters.__init__.__defaults__)
defaults[len(defaults) - len(names) + names.index("scheme")] = sys.argv[1]
model.SWEParameters.__init__.__defaults__ = tuple(defaults)
assert model.SWEParameters().scheme == sys.argv[1]
if sys.argv[2] != "-":  # every model asking for the default solver gets this one
    import flotsim.swe.kernels as kernels

    kernels.RIEMANN_SOLVERS["hllc"] = kernels.RIEMANN_SOLVERS[sys.argv[2]]

from flotsim.cli import main

sys.exit(main(["validate", *sys.argv[3:]]))
"""

#: the validation cases that read rasters (rasterio, the gis extra) when their data are there
RASTER_CASES = ("monai", "seaside")

#: figures whose values both lie below this are round-off figures
ROUND_OFF = 1e-12


def run_suite(scheme: str, out: Path, data: str | None, only: list[str],
              riemann: str | None = None) -> pd.DataFrame:
    """``flotsim validate`` with ``scheme`` as the default 2D scheme (and ``riemann`` for
    ``hllc``); its ``validation.csv``."""
    args = [sys.executable, "-c", _CHILD, scheme, riemann or "-", "--out", str(out),
            "--overwrite"]
    if data:
        args += ["--data", data]
    if only:
        args += ["--only", *only]
    print(f"validating with scheme = {scheme!r} -> {out}", flush=True)
    done = subprocess.run(args, capture_output=True, text=True)
    if not (out / "validation.csv").is_file():
        sys.stderr.write(done.stdout[-3000:] + done.stderr[-3000:])
        raise SystemExit(f"error: the {scheme} suite wrote no validation.csv")
    return pd.read_csv(out / "validation.csv")


def compare(base: pd.DataFrame, new: pd.DataFrame, margin: float) -> pd.DataFrame:
    """Figures of both runs side by side with their relative change ``worse`` (> 0: the
    new figure is further from good, i.e. nearer its threshold or past it)."""
    m = base.merge(new, on=["case", "metric"], suffixes=("_base", "_new"))
    up_is_good = m["comparison_base"] == ">="
    b = m["value_base"].abs()
    n = m["value_new"].abs()
    change = (n - b) / b.where(b > 0.0)
    change = change.fillna((n > 0.0).astype(float))  # from exactly 0 to anything: worse
    m["worse"] = change.where(~up_is_good, -change)
    m["round_off"] = (b < ROUND_OFF) & (n < ROUND_OFF)
    m["moved"] = m["worse"].abs() > margin
    return m


def _print(rows: pd.DataFrame, title: str) -> None:
    print(f"\n{title}: {len(rows)}")
    for _, r in rows.iterrows():
        status = "pass" if r["pass_new"] else "FAIL"
        print(f"  {r['case']:<20} {r['metric'][:58]:<58} {r['value_base']:10.4g} -> "
              f"{r['value_new']:10.4g} ({100 * r['worse']:+6.0f} %)  {r['comparison_base']} "
              f"{r['threshold_base']:g} {status}")


def _require_rasterio(data: str | None, only: list[str]) -> None:
    """Exit with one line (code 2) if the suite would run a case that reads a raster
    (:data:`RASTER_CASES`, their data folder present) and rasterio is missing."""
    from flotsim.validation import nthmp
    from flotsim.validation.core import default_data_dir

    folder = Path(data) if data else default_data_dir()
    folders = {"monai": nthmp.MONAI, "seaside": nthmp.SEASIDE}
    cases = [c for c in RASTER_CASES if (not only or c in only)
             and folder is not None and (folder / folders[c]).is_dir()]
    if cases:
        what = f"the {' and '.join(cases)} case{'s' if len(cases) > 1 else ''}"
        require_extra(__file__, "gis", "rasterio",
                      why=f"for {what} (or leave them out with --only)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheme", default="ctu", choices=("ctu", "split", "unsplit"))
    ap.add_argument("--data", default=None, help="data folder (default $FLOTSIM_DATA)")
    ap.add_argument("--out", default="scheme-comparison", help="folder of the two reports")
    ap.add_argument("--only", nargs="*", default=[], help="only these validation cases")
    ap.add_argument("--margin", type=float, default=0.02,
                    help="relative change listed (default 0.02)")
    ap.add_argument("--riemann", default=None, choices=("hll", "roe"),
                    help="the solver taken for hllc in the second run")
    a = ap.parse_args()
    _require_rasterio(a.data, a.only)
    out = Path(a.out)
    name = a.scheme + (f"+{a.riemann}" if a.riemann else "")
    base = run_suite("unsplit", out / "unsplit", a.data, a.only)
    new = run_suite(a.scheme, out / name, a.data, a.only, a.riemann)
    m = compare(base, new, a.margin)
    moved = m[m["moved"] & ~m["round_off"]].sort_values("worse", ascending=False)
    print(f"\n{len(m)} figures; with {name!r} as the default {int(new['pass'].sum())} pass "
          f"({int(base['pass'].sum())} with 'unsplit')")
    _print(moved[moved["worse"] > 0], f"worse by more than {100 * a.margin:g} %")
    _print(moved[moved["worse"] < 0].sort_values("worse"),
           f"better by more than {100 * a.margin:g} %")
    _print(m[m["moved"] & m["round_off"]], "round-off figures that moved (both below 1e-12)")


if __name__ == "__main__":
    main()
