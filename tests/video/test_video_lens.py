"""Lens distortion: ``flotsim calibrate-lens`` and undistortion before the floor homography."""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest

from flotsim.video import fit_homography, load_calibration, preset_target, track_video
from flotsim.video.lens import load_lens
from flotsim.video.synthetic import FLUME_WIDTH, TAPE_X, camera_homography, project
from flotsim.video.synthetic_lab import BARREL, BODIES, write_calibration

cv2 = pytest.importorskip("cv2")

TRUTH = {b.name: b for b in BODIES}
COLOURS = ("red", "green", "wood", "white")


def _line_residual(points: np.ndarray) -> float:
    """Largest distance (px) of points from their least-squares straight line."""
    centred = points - points.mean(axis=0)
    normal = np.linalg.svd(centred)[2][1]
    return float(np.abs(centred @ normal).max())


@pytest.fixture(scope="module")
def lens_file(lens_lab):
    from flotsim.cli import main

    out = lens_lab.root / "lens.toml"
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(["calibrate-lens", *map(str, lens_lab.boards), "--board", "9x6",
                     "--square", "0.025", "--out", str(out)])
    assert code == 0
    return out, buffer.getvalue()


def test_calibrate_lens_recovers_the_distortion(lens_file, lens_lab):
    out, stdout = lens_file
    assert "board found in 10 of 10 input(s)" in stdout
    rms = float(stdout.split("RMS reprojection error ")[1].split()[0])
    assert rms < 0.3
    lens = load_lens(out)
    assert lens.image_size == lens_lab.camera.size
    np.testing.assert_allclose(lens.camera_matrix, lens_lab.camera.k, atol=3.0)
    np.testing.assert_allclose(lens.distortion[:4], BARREL[:4], atol=0.01)
    # the foot of each wall (where the tape marks are) is a straight line: bent by the lens,
    # straight again once undistorted with the recovered lens
    x = np.linspace(4.5, 8.0, 50)
    for y in (0.0, FLUME_WIDTH):
        seen = lens_lab.camera.to_pixel(np.column_stack([x, np.full_like(x, y)]))
        raw, straight = _line_residual(seen), _line_residual(lens.undistort(seen))
        print(f"wall y = {y:g} m: {raw:.2f} px off a straight line, {straight:.3f} px undistorted")
        assert raw > 3.0 and straight < 0.5


def test_positions_need_the_lens(lens_file, lens_lab):
    rng = np.random.default_rng(2)
    plain = write_calibration(lens_lab.camera, lens_lab.root / "plain.toml", rng=rng,
                              max_error=30.0)
    rng = np.random.default_rng(2)
    with_lens = write_calibration(lens_lab.camera, lens_lab.root / "wide.toml", rng=rng,
                                  extra='lens = "lens.toml"\n')
    assert load_calibration(with_lens).lens is not None
    errors = {}
    for name, calib in (("pinhole", plain), ("lens", with_lens)):
        result = track_video(lens_lab.video, calib, [preset_target(c) for c in COLOURS])
        assert list(result.trajectories) == list(TRUTH)
        per_body = {}
        for body, df in result.trajectories.items():
            t = df["time"].to_numpy()
            x, y, _ = TRUTH[body].pose(t)
            err = np.hypot(df["x"] - x, df["y"] - y).to_numpy().copy()
            err[df["detected"].to_numpy() == 0] = np.nan
            per_body[body] = err
        errors[name] = per_body
    far = {b: errors["pinhole"][b] >= 0.05 for b in TRUTH}
    assert sum(int(f.sum()) for f in far.values()) >= 20  # the pinhole fit is 5+ cm off
    for body in TRUTH:
        e = errors["lens"][body]
        rms = np.sqrt(np.nanmean(e**2))
        print(f"{body}: pinhole max {1000 * np.nanmax(errors['pinhole'][body]):.0f} mm, "
              f"with the lens RMS {1000 * rms:.1f} mm, max {1000 * np.nanmax(e):.1f} mm")
        assert rms < 0.01
        assert np.all(e[far[body]] < 0.01), body


def test_own_homography_fit_agrees_with_opencv():
    """On exact points the two fits are the same map; with clicking noise they differ by
    their cost (ours: the error in pixels, where the noise is; OpenCV's: on the floor)."""
    h = camera_homography()
    world = np.array([[x, y] for x in TAPE_X for y in (0.0, 0.5, FLUME_WIDTH)])
    floor = np.array([[x, y] for x in np.linspace(4, 7.5, 8) for y in (0.1, 0.5, 0.9)])
    uv = project(h, floor)
    for sigma, tol in ((0.0, 1e-7), (0.3, 5e-3)):
        pixel = project(h, world) + np.random.default_rng(4).normal(0, sigma, world.shape)
        ours = fit_homography(pixel, world)
        theirs, _ = cv2.findHomography(pixel, world, 0)
        gap = np.abs(project(ours, uv) - project(theirs / theirs[2, 2], uv)).max()
        print(f"click noise {sigma} px: flotsim and cv2.findHomography {1000 * gap:.3f} mm apart")
        assert gap < tol


def _assert_one_error_line(code, err, *needles):
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, err


def test_bad_lens_inputs(lens_lab, run_cli, tmp_path):
    empty = tmp_path / "floor.png"
    cv2.imwrite(str(empty), np.full((540, 768, 3), 200, np.uint8))
    code, _, err = run_cli("calibrate-lens", empty, empty, "--board", "9x6", "--square",
                           "0.025", "--out", tmp_path / "l.toml")
    _assert_one_error_line(code, err, "checkerboard of 9 x 6 inner corners not found in any")
    code, _, err = run_cli("calibrate-lens", *lens_lab.boards[:2], "--board", "9x6",
                           "--square", "0.025", "--out", tmp_path / "l.toml")
    _assert_one_error_line(code, err, "only 2 image(s)", "at least 3")
    code, _, err = run_cli("calibrate-lens", empty, "--board", "nine", "--square", "0.025",
                           "--out", tmp_path / "l.toml")
    _assert_one_error_line(code, err, "--board needs the inner corners")
    code, _, err = run_cli("calibrate-lens", tmp_path / "none.png", "--board", "9x6",
                           "--square", "0.025", "--out", tmp_path / "l.toml")
    _assert_one_error_line(code, err, "image not found", "none.png")
    # a calibration naming a missing or malformed lens file, or one of another resolution
    calib = tmp_path / "c.toml"
    write_calibration(lens_lab.camera, calib, rng=np.random.default_rng(0),
                      extra='lens = "missing.toml"\n')
    code, _, err = run_cli("track", lens_lab.video, "--calibration", calib, "--out",
                           tmp_path / "t.csv", "--colour", "red")
    _assert_one_error_line(code, err, "lens file not found", "missing.toml")
    (tmp_path / "bad.toml").write_text("camera_matrix = [[1, 0], [0, 1]]\ndistortion = [0, 0, "
                                       "0, 0]\nimage_size = [768, 540]\n")
    calib.write_text(calib.read_text().replace("missing.toml", "bad.toml"))
    code, _, err = run_cli("track", lens_lab.video, "--calibration", calib, "--out",
                           tmp_path / "t.csv", "--colour", "red")
    _assert_one_error_line(code, err, "bad.toml", "camera_matrix must be a 3 x 3")
    (tmp_path / "small.toml").write_text(
        "camera_matrix = [[560, 0, 384], [0, 560, 270], [0, 0, 1]]\n"
        f"distortion = {list(BARREL)}\nimage_size = [640, 480]\n")
    calib.write_text(calib.read_text().replace("bad.toml", "small.toml"))
    code, _, err = run_cli("track", lens_lab.video, "--calibration", calib, "--out",
                           tmp_path / "t.csv", "--colour", "red")
    _assert_one_error_line(code, err, "640 x 480", "768 x 540")
