"""``flotsim compare`` against the debris.csv of a real coupled run (the contract between
the debris outputs and the video tools)."""

from __future__ import annotations

import numpy as np
import pandas as pd

import flotsim
from flotsim.cli import main


def test_compare_with_a_real_run(tmp_path, capsys):
    case = flotsim.load_case("xiong2018-case3-D3").replace(
        time={"end": 1.5, "output_interval": 0.5, "gauge_interval": 0.05})
    run = flotsim.run(case, out=tmp_path / "run", plots=False)
    debris = run.debris
    body = debris[debris["body"] == "D3"]
    assert body["x"].iloc[-1] > body["x"].iloc[0] + 0.1, "the log is carried downstream"
    # a "measured" trajectory: the simulated one shifted by 2 cm downstream
    traj = pd.DataFrame({"time": body["time"], "x": body["x"] + 0.02, "y": body["y"],
                         "pixel_u": np.nan, "pixel_v": np.nan, "detected": 1})
    traj.to_csv(tmp_path / "traj.csv", index=False)
    rc = main(["compare", str(tmp_path / "traj.csv"), str(tmp_path / "run"), "--body", "D3"])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "0.02" in out  # RMS and final x error of 2 cm are reported
