"""``flotsim track-front``: the bore's wet/dry front, and its comparison with a run."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from flotsim.video.front import front_position

cv2 = pytest.importorskip("cv2")


def bore(t):
    """The rendered front (m): enters the view at t = 0.2 s, 1.6 m/s."""
    return 4.3 + 1.6 * np.maximum(np.asarray(t, float) - 0.2, 0.0)


@pytest.fixture(scope="module")
def front_video(tmp_path_factory):
    from flotsim.video import synthetic_lab as sl

    root = tmp_path_factory.mktemp("front")
    renderer = sl.Renderer(sl.LAB_CAMERA, sl.BODIES[:3], column=False, front=bore)
    video = sl.write_video(renderer, root / "bore.avi", 70)
    calib = sl.write_calibration(sl.LAB_CAMERA, root / "bore.toml", rng=np.random.default_rng(1))
    from flotsim.cli import main

    out = root / "front.csv"
    assert main(["track-front", str(video), "--calibration", str(calib), "--out", str(out)]) == 0
    return video, calib, out


def test_front_within_2cm(front_video):
    _, _, out = front_video
    assert out.read_text().splitlines()[0] == "time,x_front"
    df = pd.read_csv(out)
    assert len(df) == 70
    seen = df["x_front"].notna()
    # the front is in view (past the first floor row, before the end) from about 0.32 s
    assert seen.sum() >= 50
    err_m = (df.loc[seen, "x_front"] - bore(df.loc[seen, "time"])).abs()
    print(f"front: {seen.sum()} frames, error RMS {1000 * np.sqrt(np.mean(err_m**2)):.1f} mm, "
          f"max {1000 * err_m.max():.1f} mm")
    assert err_m.max() < 0.02
    assert df.loc[df["time"] < 0.2, "x_front"].isna().all()  # dry: no front


def _fields(run_dir, t, x, y, front):
    depth = np.where(x[None, None, :] < front(t)[:, None, None], 0.05, 0.0)
    depth = np.broadcast_to(depth, (len(t), len(y), len(x)))
    run_dir.mkdir(parents=True, exist_ok=True)
    xr.Dataset({"depth": (("time", "y", "x"), depth)},
               coords={"time": t, "y": y, "x": x}).to_netcdf(run_dir / "fields.nc")
    return run_dir


def test_compare_front_with_the_simulated_one(front_video, run_cli, tmp_path):
    _, _, out = front_video
    # a simulation whose front runs 3 cm ahead of the rendered one, gate opening at 0.1 s
    x = np.arange(3.0, 9.0, 0.005) + 0.0025
    run = _fields(tmp_path / "run", np.arange(0.0, 1.5, 0.05), x, np.array([0.25, 0.75]),
                  lambda t: bore(t + 0.1) + 0.03)
    code, stdout, err = run_cli("compare", out, run, "--time-offset", "0.1")
    assert code == 0, err
    rms = float(stdout.split("RMS error ")[1].split()[0])
    print(stdout)
    assert abs(rms - 0.03) < 0.01
    code, _, err = run_cli("compare", out, tmp_path)
    assert code == 2 and "no fields.nc" in err and err.count("\n") == 1


def test_front_position_rule():
    x = np.arange(10) + 0.5
    assert front_position(x, np.array([1, 1, 1, 0.75, 0.25, 0, 0, 0, 0, 0.0])) == pytest.approx(4.0)
    assert np.isnan(front_position(x, np.zeros(10)))  # all dry
    assert np.isnan(front_position(x, np.ones(10)))  # wet to the end of the view
