"""``flotsim validate``: run the registered validation cases, print a table, write a report.

The report folder holds ``report.md`` (the table and the plots), ``validation.csv`` (one row
per metric: case, metric, value, threshold, comparison, units, pass) and one PNG per case.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from flotsim.errors import UserError
from flotsim.io.outdir import prepare_output_dir
from flotsim.validation import (  # noqa: F401
    analytic,
    impacts,
    measured,
    nested,
    nthmp,
    nthmp_dispersion,
)
from flotsim.validation.core import CASES, Context, Metric, default_data_dir


@dataclass
class CaseOutcome:
    """The result of one validation case."""

    name: str
    title: str
    metrics: list[Metric] = field(default_factory=list)
    skipped: str | None = None
    seconds: float = 0.0
    plots: list[Path] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """All metrics pass (a skipped case counts as passing)."""
        return all(m.passed for m in self.metrics)


@dataclass
class Report:
    """The outcome of a validation run."""

    outcomes: list[CaseOutcome]
    path: Path | None

    @property
    def passed(self) -> bool:
        """Every metric of every case that ran passes."""
        return all(o.passed for o in self.outcomes)

    @property
    def metrics(self) -> list[Metric]:
        """All metrics, in case order."""
        return [m for o in self.outcomes for m in o.metrics]

    def rows(self) -> list[tuple[str, str, str, str, str]]:
        """Table rows (case, metric, value, threshold, pass) as strings."""
        out = []
        for o in self.outcomes:
            if o.skipped:
                out.append((o.name, o.skipped, "", "", "skipped"))
                continue
            for m in o.metrics:
                unit = f" {m.units}" if m.units else ""
                out.append((m.case, m.metric, f"{m.value:.3g}{unit}",
                            f"{m.comparison} {m.threshold:.3g}{unit}",
                            "pass" if m.passed else "FAIL"))
        return out

    def table(self) -> str:
        """A plain-text table: case, metric, value, threshold, pass."""
        header = ("case", "metric", "value", "threshold", "pass")
        rows = [header, *self.rows()]
        widths = [max(len(r[k]) for r in rows) for k in range(5)]
        lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
                 for r in rows]
        lines.insert(1, "  ".join("-" * w for w in widths))
        n_fail = sum(not m.passed for m in self.metrics)
        n_skip = sum(o.skipped is not None for o in self.outcomes)
        lines.append("")
        lines.append(f"{len(self.metrics)} metrics, {n_fail} failed, {n_skip} cases skipped")
        return "\n".join(lines)

    def markdown(self) -> str:
        """The report as Markdown (table, then the plots)."""
        lines = ["# flotsim validation report", "",
                 "| case | metric | value | threshold | pass |", "|---|---|---|---|---|"]
        lines += [f"| {' | '.join(r)} |" for r in self.rows()]
        lines.append("")
        for o in self.outcomes:
            lines.append(f"## {o.name}: {o.title}")
            lines.append("")
            lines.append(f"{o.skipped}" if o.skipped else f"Run time {o.seconds:.1f} s.")
            lines.append("")
            lines += [f"![{p.stem}]({p.name})" for p in o.plots]
            lines.append("")
        return "\n".join(lines)


def select_cases(only: list[str] | None) -> list[str]:
    """Names of the cases to run (all when ``only`` is empty); unknown names are an error."""
    if not only:
        return list(CASES)
    unknown = [n for n in only if n not in CASES]
    if unknown:
        raise UserError(f"validate --only: unknown case {unknown[0]!r} (cases: "
                        f"{', '.join(CASES)})")
    return list(only)


def run_case(name: str, data: Path | None, out: Path | None) -> CaseOutcome:
    """Run one validation case (skipping a data case whose folder is absent)."""
    case = CASES[name]
    outcome = CaseOutcome(name, case.title)
    ctx = Context(out=out, data=data)
    if case.data is not None and ctx.data_folder(case.data) is None:
        where = f"{data}/{case.data}" if data is not None else f"--data DIR/{case.data}"
        outcome.skipped = f"skipped: data folder {where} not found"
        return outcome
    t0 = time.perf_counter()
    outcome.metrics = case.func(ctx)
    outcome.seconds = time.perf_counter() - t0
    outcome.plots = list(ctx.plots)
    return outcome


def run_suite(data: Path | str | None = None, out: Path | str | None = "flotsim-validation",
              only: list[str] | None = None, overwrite: bool = False,
              echo: bool = False) -> Report:
    """Run the validation suite.

    Parameters
    ----------
    data : path, optional
        Folder of measured data sets (default ``$FLOTSIM_DATA`` or ``../shared/data`` when
        present); cases whose data set is missing are skipped.
    out : path or None
        Report folder (refused when non-empty unless ``overwrite``); None writes nothing.
    only : list of str, optional
        Run only these cases.
    overwrite : bool
        Replace an earlier report.
    echo : bool
        Print each case's name and time as it finishes.

    Returns
    -------
    Report
    """
    names = select_cases(only)
    data = Path(data) if data is not None else default_data_dir()
    if data is not None and not Path(data).is_dir():
        raise UserError(f"validate --data: folder {data} not found")
    path = None
    if out is not None:
        out = prepare_output_dir(Path(out), overwrite,
                                 extra_outputs=("report.md", "validation.csv", "about.json"))
        path = out / "report.md"
    outcomes = []
    for name in names:
        outcome = run_case(name, data, out)
        outcomes.append(outcome)
        if echo:
            state = outcome.skipped or ("pass" if outcome.passed else "FAIL")
            print(f"  {name:<22} {outcome.seconds:6.1f} s  {state}", flush=True)
    report = Report(outcomes, path)
    if out is not None:
        path.write_text(report.markdown(), encoding="utf-8")
        _write_csv(out / "validation.csv", report)
        _write_about(out / "about.json", report, data)
    return report


def _write_about(path: Path, report: Report, data: Path | None) -> None:
    """``about.json``: when, where and on what the report was made, and each case's title,
    run time and plots (what the documentation's validation page is generated from)."""
    import datetime
    import json

    from flotsim import __version__
    from flotsim.benchmark import machine_description

    about = {
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": machine_description(),
        "flotsim": __version__,
        "data": data is not None,
        "cases": [{"name": o.name, "title": o.title, "seconds": round(o.seconds, 1),
                   "skipped": o.skipped, "plots": [p.name for p in o.plots]}
                  for o in report.outcomes],
    }
    path.write_text(json.dumps(about, indent=1) + "\n", encoding="utf-8")


def _write_csv(path: Path, report: Report) -> None:
    import pandas as pd

    rows = [{"case": m.case, "metric": m.metric, "value": m.value, "threshold": m.threshold,
             "comparison": m.comparison, "units": m.units, "pass": m.passed}
            for m in report.metrics]
    pd.DataFrame(rows, columns=["case", "metric", "value", "threshold", "comparison", "units",
                                "pass"]).to_csv(path, index=False)
