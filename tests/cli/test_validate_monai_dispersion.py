"""``flotsim validate --only monai_dispersion``: registered as a case of the Monai data, and
skipped cleanly (exit 0, one "skipped" row) when the data folder is absent."""

from __future__ import annotations

from flotsim.cli import main
from flotsim.validation.core import CASES
from flotsim.validation.nthmp import MONAI


def test_the_pair_is_a_monai_data_case():
    case = CASES["monai_dispersion"]
    assert case.data == MONAI and "off" in case.title and "on" in case.title


def test_it_skips_without_the_data(tmp_path, capsys):
    data = tmp_path / "data"
    data.mkdir()
    rc = main(["validate", "--only", "monai_dispersion", "--data", str(data),
               "--out", str(tmp_path / "v")])
    out = capsys.readouterr().out
    assert rc == 0
    rows = [ln for ln in out.splitlines() if ln.startswith("monai_dispersion")]
    assert rows and all("skipped" in ln for ln in rows), out
    assert "0 metrics, 0 failed, 1 cases skipped" in out
