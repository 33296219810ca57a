"""The committed validation report the docs' validation page is generated from covers every
registered validation case, so a case added to the suite cannot be missing from the page."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from flotsim.validation.core import CASES
from flotsim.validation.suite import select_cases

REPORT = Path(__file__).resolve().parents[2] / "docs" / "validation" / "report"

#: the metrics the committed report fails, each with its reason (issue 33, open): a new
#: failure fails this test, and so does one of these that now passes (drop it from here)
KNOWN_FAILURES = {
    ("monai_dispersion", "dispersion none: run-up"):
        "the 2.8 cm grid's run-up (6.6 cm) falls short of the measured 8-10 cm in both runs",
    ("monai_dispersion", "dispersion sgn: run-up"):
        "the 2.8 cm grid's run-up (6.6 cm) falls short of the measured 8-10 cm in both runs",
    ("monai_dispersion", "dispersion sgn: gauge 7 main crest height"):
        "the dispersive run's crest at gauge 7 is 15 % high (threshold 10 %), not explained",
}


def _known(case: str, metric: str) -> bool:
    return any(case == c and metric.startswith(m) for c, m in KNOWN_FAILURES)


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
                  if not _known(c, m)]
    assert not unexpected, unexpected
    assert len(failed) == len(KNOWN_FAILURES), "a known failure now passes: update the list"
    # a case may name its metrics by variant (radial_wet, radial_dry)
    assert all(any(str(c).startswith(name) for name in CASES) for c in table["case"])
    for case in about["cases"]:
        for plot in case["plots"]:
            assert (REPORT / plot).is_file(), plot
