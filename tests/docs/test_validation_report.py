"""The committed validation report the docs' validation page is generated from covers every
registered validation case, so a case added to the suite cannot be missing from the page."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from flotsim.validation.core import CASES
from flotsim.validation.nthmp_dispersion import KNOWN_FAILURES, known_failure
from flotsim.validation.suite import select_cases

REPORT = Path(__file__).resolve().parents[2] / "docs" / "validation" / "report"


def test_the_committed_report_covers_every_validation_case_and_passed_but_the_known():
    about = json.loads((REPORT / "about.json").read_text(encoding="utf-8"))
    assert [c["name"] for c in about["cases"]] == select_cases(None)
    assert set(select_cases(None)) == set(CASES)
    assert about["data"], "the report was made without the measured data sets"
    assert not [c["name"] for c in about["cases"] if c["skipped"]]
    table = pd.read_csv(REPORT / "validation.csv")
    assert len(table) > 0
    failed = table[~table["pass"].astype(bool)]
    unexpected = [(c, m) for c, m in zip(failed["case"], failed["metric"], strict=True)
                  if not known_failure(c, m)]
    assert not unexpected, unexpected
    assert len(failed) == len(KNOWN_FAILURES), "a known failure now passes: update the list"
    # a case may name its metrics by variant (radial_wet, radial_dry)
    assert all(any(str(c).startswith(name) for name in CASES) for c in table["case"])
    for case in about["cases"]:
        for plot in case["plots"]:
            assert (REPORT / plot).is_file(), plot
