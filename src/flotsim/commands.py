"""The verbs of the ``flotsim`` command line: run, drift, cases, validate, bench, plot,
animate, ensemble."""

from __future__ import annotations

import argparse
from pathlib import Path

from flotsim.cli import registrar


@registrar
def _add_run(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run a case file or a built-in case",
                       description="Run a case. With no CASE, runs the default built-in case "
                       "into ./flotsim-out/<case>/.")
    p.add_argument("case", nargs="?", help="path of a .toml case file or a built-in name")
    p.add_argument("--out", type=Path, help="output folder (default ./flotsim-out/<case>)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the outputs of an earlier run in the output folder")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in --out from its checkpoint.npz (same case)")
    p.add_argument("--checkpoint-every", type=float, metavar="SECONDS",
                   help="write a checkpoint every SECONDS of wall-clock time")
    p.set_defaults(func=cmd_run)


def cmd_run(args: argparse.Namespace) -> int:
    """``flotsim run``."""
    from flotsim.api import run
    from flotsim.case.builtin import DEFAULT_CASE
    from flotsim.case.load import load_case
    from flotsim.compiling import compile_notice
    from flotsim.parallel.comm import launched_ranks

    if args.resume and args.overwrite:
        from flotsim.errors import UserError

        raise UserError("--resume and --overwrite exclude each other")
    # a first run compiles the kernels for a minute or two (the case checks use some too)
    with compile_notice(enabled=not args.quiet):
        case = load_case(args.case or DEFAULT_CASE)
        out = args.out or Path("flotsim-out") / case.spec.name
        if launched_ranks() > 1:  # under mpiexec: one run over the ranks
            from flotsim.parallel.run import run_parallel

            result = run_parallel(case, out, overwrite=args.overwrite,
                                  progress=not args.quiet,
                                  plots=False if args.no_plots else None, resume=args.resume,
                                  checkpoint_every=args.checkpoint_every)
        else:
            result = run(case, out, overwrite=args.overwrite, progress=not args.quiet,
                         plots=False if args.no_plots else None, resume=args.resume,
                         checkpoint_every=args.checkpoint_every)
    if result is None:  # a rank other than 0: rank 0 reports
        return 0
    if not args.quiet:
        s = result.summary
        print(f"{case.spec.name}: {s['steps']} steps to t = {s['simulated_time']:.4g} s in "
              f"{s['wall_seconds']:.2f} s ({s['cell_updates_per_second'] / 1e6:.1f} M cell "
              f"updates/s), relative mass error {s['relative_mass_error']:.2e}")
        for hot in s.get("hot_start", []):
            change = ("the file's volume is not known (no depth)"
                      if hot["source_volume"] is None else
                      f"{hot['source_volume']:.6g} m^3 in the file, change "
                      f"{hot['relative_volume_change']:+.2e}")
            print(f"hot start from {hot['file']} at t = {hot['time']:g} s: water volume "
                  f"{hot['volume']:.6g} m^3 on the grid ({change})")
        print(f"outputs in {result.out}/")
    return 0


@registrar
def _add_drift(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("drift", help="move a case's bodies through a stored flow (one-way)",
                       description="Move the bodies of CASE through the flow of FLOW (a "
                       "fields.nc, or a CF NetCDF of level or depth and u, v over time on "
                       "the case's grid), one-way, with the case's force and contact models; "
                       "writes a run's debris outputs into --out.")
    p.add_argument("flow", type=Path, help="the stored flow (.nc)")
    p.add_argument("case", help="path of a .toml case file or a built-in name")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the outputs of an earlier run in the output folder")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.set_defaults(func=cmd_drift)


def cmd_drift(args: argparse.Namespace) -> int:
    """``flotsim drift``."""
    from flotsim.compiling import compile_notice
    from flotsim.coupling.drift import run_drift

    with compile_notice(enabled=not args.quiet):
        s = run_drift(args.flow, args.case, args.out, overwrite=args.overwrite,
                      progress=not args.quiet, plots=False if args.no_plots else None)
    if not args.quiet:
        print(f"{s['case']}: drift on {args.flow}: {s['steps']} steps to t = "
              f"{s['simulated_time']:.4g} s in {s['wall_seconds']:.2f} s, "
              f"{s['bodies_in_domain']} of {s['bodies']} bodies in the domain")
        print(f"outputs in {args.out}/")
    return 0


@registrar
def _add_cases(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("cases", help="list the built-in cases, or show one as TOML")
    p.add_argument("action", nargs="?", choices=["show"], help="show one case")
    p.add_argument("name", nargs="?", help="built-in case name")
    p.set_defaults(func=cmd_cases)


def cmd_cases(args: argparse.Namespace) -> int:
    """``flotsim cases`` and ``flotsim cases show NAME``."""
    from flotsim.case import builtin
    from flotsim.errors import UserError

    if args.action == "show":
        if not args.name:
            raise UserError("cases show: give a case name (see `flotsim cases`)")
        if args.name not in builtin.names():
            raise UserError(f"cases show: no built-in case {args.name!r} (see `flotsim cases`)")
        print(builtin.text(args.name), end="")
        return 0
    names = builtin.names()
    width = max(len(n) for n in names)
    for name in names:
        mark = "*" if name == builtin.DEFAULT_CASE else " "
        print(f"{mark} {name:<{width}}  {builtin.summary(name)}")
    print("\n* default of `flotsim run`; `flotsim cases show NAME` prints one to copy and edit")
    return 0


@registrar
def _add_validate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="run the validation suite and write a report",
                       description="Run the analytic validation cases (and, with --data, the "
                       "measured data sets), print a table and write a report with plots.")
    p.add_argument("--data", type=Path,
                   help="folder of measured data sets (default $FLOTSIM_DATA, or "
                   "../shared/data when present)")
    p.add_argument("--out", type=Path, default=Path("flotsim-validation"),
                   help="report folder (default ./flotsim-validation)")
    p.add_argument("--only", nargs="*", help="run only these validation cases")
    p.add_argument("--overwrite", action="store_true", help="replace an earlier report")
    p.set_defaults(func=cmd_validate)


def cmd_validate(args: argparse.Namespace) -> int:
    """``flotsim validate``: exit 0 when every metric passes, 1 otherwise."""
    from flotsim.validation.suite import run_suite

    report = run_suite(data=args.data, out=args.out, only=args.only, overwrite=args.overwrite,
                       echo=True)
    print(report.table())
    print(f"\nreport: {report.path}")
    return 0 if report.passed else 1


@registrar
def _add_bench(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="throughput of a standard 2D dam break (cell updates/s)")
    p.add_argument("--cells", type=int, default=1000, help="cells per side (default 1000)")
    p.add_argument("--steps", type=int, default=20, help="timed steps (default 20)")
    p.add_argument("--repeats", type=int, default=3, help="timed repeats (default 3)")
    p.set_defaults(func=cmd_bench)


def cmd_bench(args: argparse.Namespace) -> int:
    """``flotsim bench``."""
    from flotsim.benchmark import print_report, run_benchmark

    if args.cells < 4 or args.steps < 1 or args.repeats < 1:
        from flotsim.errors import UserError

        raise UserError("bench: --cells must be >= 4 and --steps, --repeats >= 1")
    print_report(run_benchmark(args.cells, args.steps, args.repeats))
    return 0


@registrar
def _add_plot(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plot", help="(re)make the PNG plots of a run folder")
    p.add_argument("run_dir", type=Path)
    p.set_defaults(func=cmd_plot)
    a = sub.add_parser("animate", help="write an animation of a run folder")
    a.add_argument("run_dir", type=Path)
    a.add_argument("--out", type=Path, help="animation file (.mp4 or .gif)")
    a.add_argument("--fps", type=float, default=10.0, help="frames per second")
    a.set_defaults(func=cmd_animate)


def _check_run_dir(path: Path) -> None:
    from flotsim.errors import UserError

    if not path.is_dir():
        raise UserError(f"run folder {path} not found")
    if not any((path / n).exists() for n in ("fields.nc", "gauges.csv", "debris.csv")):
        raise UserError(f"{path} holds no flotsim outputs (fields.nc, gauges.csv)")


def cmd_plot(args: argparse.Namespace) -> int:
    """``flotsim plot DIR``."""
    from flotsim.plotting import plot_run

    _check_run_dir(args.run_dir)
    for path in plot_run(args.run_dir):
        print(path)
    return 0


def cmd_animate(args: argparse.Namespace) -> int:
    """``flotsim animate DIR``."""
    from flotsim.errors import UserError
    from flotsim.plotting import animate

    _check_run_dir(args.run_dir)
    if not (args.run_dir / "fields.nc").exists():
        raise UserError(f"{args.run_dir}/fields.nc not found: animate needs the fields")
    print(animate(args.run_dir, out=args.out, fps=args.fps))
    return 0


@registrar
def _add_ensemble(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("ensemble", help="run an ensemble of a case on Dask and aggregate it",
                       description="Run the members of an ensemble case ([ensemble] and "
                       "[[ensemble.vary]]) on a Dask cluster (a LocalCluster of one "
                       "single-threaded worker per core by default), each into "
                       "DIR/members/NNNN/, and write DIR/ensemble.nc, "
                       "DIR/ensemble_summary.json and plots.")
    p.add_argument("case", type=Path, help="ensemble case file (.toml)")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.add_argument("--scheduler", help="address of a running Dask scheduler "
                   "(e.g. tcp://host:8786); default: a local cluster")
    p.add_argument("--workers", type=int, help="worker processes of the local cluster "
                   "(default: one per core)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted ensemble in --out: complete members are kept")
    p.add_argument("--keep", choices=["fields", "minimal"], default="minimal",
                   help="what members keep: minimal (default; no fields.nc) or fields")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_ensemble)


def cmd_ensemble(args: argparse.Namespace) -> int:
    """``flotsim ensemble``."""
    from flotsim.ensemble import run_ensemble

    run_ensemble(args.case, args.out, scheduler=args.scheduler, workers=args.workers,
                 resume=args.resume, keep=args.keep, progress=not args.quiet,
                 echo=(lambda *a: None) if args.quiet else print)
    return 0


@registrar
def _add_export(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="GIS files (GeoTIFF maps, debris.gpkg) or a ParaView "
                       "series of a run folder",
                       description="Make the GIS files (--gis: max_depth.tif, max_speed.tif, "
                       "max_momentum_flux.tif, arrival_time.tif from maxima.nc; debris.gpkg "
                       "from debris.csv and impacts.csv) or the ParaView time series (--vtk: "
                       "vtk/flotsim.pvd) of an existing run folder. Needs flotsim[gis].")
    p.add_argument("run_dir", type=Path)
    p.add_argument("--gis", action="store_true", help="GeoTIFF maps and debris.gpkg")
    p.add_argument("--vtk", action="store_true", help="ParaView .pvd series (RUN_DIR/vtk/)")
    p.set_defaults(func=cmd_export)


def cmd_export(args: argparse.Namespace) -> int:
    """``flotsim export RUN_DIR --gis --vtk``."""
    from flotsim.errors import UserError
    from flotsim.io.export import export_gis, export_vtk

    if not (args.gis or args.vtk):
        raise UserError("export: give --gis, --vtk or both")
    if args.gis:
        written = export_gis(args.run_dir)
        for path in written:
            print(path)
        if not (args.run_dir / "maxima.nc").exists():
            print(f"note: {args.run_dir}/maxima.nc not found: no GeoTIFF maps")
    if args.vtk:
        print(export_vtk(args.run_dir))
    return 0
