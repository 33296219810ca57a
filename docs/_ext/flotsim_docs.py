"""Sphinx extension: the pages of flotsim's documentation generated from the code.

At ``builder-inited`` it writes, under ``docs/reference/generated/``:

- ``case-file.md``: the case-file reference, from the schema
  (:func:`flotsim.case.reference.reference_markdown`);
- ``outputs.md``: every CSV column and NetCDF variable, from the declarations the writers use
  (:func:`flotsim.io.layouts.output_reference_markdown`);
- ``validation.md``: the table and the plots of the committed ``flotsim validate`` report in
  ``docs/validation/report/`` (remade with ``flotsim validate --data DIR --out
  docs/validation/report --overwrite``).
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

DOCS = Path(__file__).resolve().parent.parent
GENERATED = DOCS / "reference" / "generated"
REPORT = DOCS / "validation" / "report"


def validation_markdown(report: Path = REPORT) -> str:
    """The validation page: when and where the report was made, its table, its plots."""
    about = json.loads((report / "about.json").read_text(encoding="utf-8"))
    table = pd.read_csv(report / "validation.csv", keep_default_na=False)
    n_fail = int((table["pass"].astype(str) != "True").sum())
    lines = ["# Validation report", "",
             f"Made by `flotsim validate --data ../shared/data` on {about['date']} "
             f"(flotsim {about['flotsim']}, {about['machine']}): "
             f"**{len(table)} metrics, {n_fail} failed**. The test suite runs the same cases "
             "with the same thresholds. What each case checks, and the choices behind the "
             "thresholds, are in the [validation guide](../../guide/validation.md). Remake "
             "this page's data with `flotsim validate --data DIR --out docs/validation/report "
             "--overwrite`.", "",
             "| case | metric | value | threshold | pass |", "|---|---|---|---|---|"]
    for row in table.to_dict("records"):
        unit = f" {row['units']}" if row["units"] else ""
        ok = "pass" if str(row["pass"]) == "True" else "**FAIL**"
        metric = str(row["metric"]).replace("|", "\\|")
        lines.append(f"| {row['case']} | {metric} | {float(row['value']):.3g}{unit} | "
                     f"{row['comparison']} {float(row['threshold']):.3g}{unit} | {ok} |")
    lines.append("")
    for case in about["cases"]:
        lines += [f"## {case['name']}: {case['title']}", ""]
        if case["skipped"]:
            lines += [case["skipped"], ""]
            continue
        lines += [f"Run time {case['seconds']} s.", ""]
        lines += [f"![{p}](../../validation/report/{p})" for p in case["plots"]]
        lines.append("")
    return "\n".join(lines)


def generate(app=None) -> None:
    """Write the generated pages (only when their text changed, so rebuilds stay quick)."""
    from flotsim.case.reference import reference_markdown
    from flotsim.io.layouts import output_reference_markdown

    GENERATED.mkdir(parents=True, exist_ok=True)
    pages = {"case-file.md": reference_markdown(),
             "outputs.md": output_reference_markdown(),
             "validation.md": validation_markdown()}
    for name, text in pages.items():
        path = GENERATED / name
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")


def setup(app):
    app.connect("builder-inited", generate)
    return {"version": "1", "parallel_read_safe": True}
