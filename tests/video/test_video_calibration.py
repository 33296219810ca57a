"""Perspective calibration: the homography fit recovers the synthetic camera."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.video import (
    Calibration,
    CalibrationError,
    fit_homography,
    load_calibration,
    tape_mark_pairs,
)
from flotsim.video.synthetic import (
    FLUME_WIDTH,
    TAPE_X,
    camera_homography,
    project,
    write_tape_calibration,
)

#: floor points where the fitted and the true camera are compared, shape (n, 2).
FLOOR = np.array([[x, y] for x in np.linspace(4.0, 7.5, 15) for y in np.linspace(0, 1, 5)])


def _tape_points(sigma: float, seed: int = 1):
    h = camera_homography()
    rng = np.random.default_rng(seed)
    left = project(h, np.column_stack([TAPE_X, np.zeros_like(TAPE_X)]))
    right = project(h, np.column_stack([TAPE_X, np.full_like(TAPE_X, FLUME_WIDTH)]))
    left += rng.normal(0, sigma, left.shape)
    right += rng.normal(0, sigma, right.shape)
    return h, left, right


def test_exact_points_recover_the_homography():
    h, left, right = _tape_points(sigma=0.0)
    pixel, world = tape_mark_pairs(TAPE_X, left, right, FLUME_WIDTH)
    fitted = fit_homography(pixel, world)
    truth = np.linalg.inv(h)
    np.testing.assert_allclose(fitted, truth / truth[2, 2], rtol=1e-10, atol=1e-13)
    cal = Calibration.from_points(pixel, world)
    assert np.abs(cal.world_to_pixel(FLOOR) - project(h, FLOOR)).max() < 1e-6
    assert cal.reprojection_px.max() < 1e-6
    assert cal.reprojection_m.max() < 1e-8


@pytest.mark.parametrize("refine", [False, True])
def test_noisy_tape_marks_give_sub_pixel_projection(refine):
    h, left, right = _tape_points(sigma=0.3)
    pixel, world = tape_mark_pairs(TAPE_X, left, right, FLUME_WIDTH)
    cal = Calibration.from_points(pixel, world, refine=refine)
    # the fitted camera projects the whole floor within 0.3 px of the true camera (measured
    # 0.16 px), better than any single click: the fit averages the clicking noise
    assert np.abs(cal.world_to_pixel(FLOOR) - project(h, FLOOR)).max() < 0.3
    # and maps the true image of the floor back within 6 mm (far end: ~2 cm per pixel)
    assert np.abs(cal.pixel_to_world(project(h, FLOOR)) - FLOOR).max() < 0.006
    rms_px = np.sqrt(np.mean(cal.reprojection_px**2))
    assert 0.1 < rms_px < 0.5  # the clicking noise (0.3 px), seen through the fit


def test_refinement_does_not_increase_the_reprojection_error():
    _, left, right = _tape_points(sigma=0.5, seed=3)
    pixel, world = tape_mark_pairs(TAPE_X, left, right, FLUME_WIDTH)
    dlt = Calibration.from_points(pixel, world, refine=False)
    refined = Calibration.from_points(pixel, world, refine=True)
    assert np.sum(refined.reprojection_px**2) <= np.sum(dlt.reprojection_px**2) + 1e-12


def test_vanishing_point_is_where_the_floor_edges_meet():
    h, left, right = _tape_points(sigma=0.0)
    cal = Calibration.from_points(*tape_mark_pairs(TAPE_X, left, right, FLUME_WIDTH))
    u, v = cal.vanishing_point
    # one-point perspective: straight ahead, above the image (principal point (256, 180))
    assert u == pytest.approx(256.0, abs=1e-6)
    # both floor edges, extended, pass through it
    for edge in (left, right):
        d1, d2 = edge[-1] - edge[0], np.array([u, v]) - edge[0]
        assert abs(d1[0] * d2[1] - d1[1] * d2[0]) / np.linalg.norm(d1) < 1e-6


def test_round_trip_pixel_world_pixel():
    _, left, right = _tape_points(sigma=0.0)
    cal = Calibration.from_points(*tape_mark_pairs(TAPE_X, left, right, FLUME_WIDTH))
    uv = np.array([[250.0, 200.0], [300.0, 80.0]])
    np.testing.assert_allclose(cal.world_to_pixel(cal.pixel_to_world(uv)), uv, atol=1e-9)
    assert cal.pixel_to_world(uv[0]).shape == (2,)


def test_load_calibration_from_tape_marks_and_points(tmp_path):
    h, left, right = _tape_points(sigma=0.0)
    path = write_tape_calibration(tmp_path / "c.toml", left, right, extra="grid_spacing = 0.25\n")
    u, v = project(h, np.array([5.25, 0.5]))
    path.write_text(path.read_text() + f"\n[[points]]\npixel = [{u}, {v}]\nworld = [5.25, 0.5]\n")
    cal = load_calibration(path)
    assert len(cal.pixel) == 2 * len(TAPE_X) + 1
    assert cal.walls == (0.0, 1.0)
    assert cal.grid_spacing == 0.25
    assert cal.grid_x_range() == (4.0, 7.5)
    # the file holds pixels rounded to 0.01 px
    assert np.abs(cal.world_to_pixel(FLOOR) - project(h, FLOOR)).max() < 0.01


def test_too_few_points():
    with pytest.raises(CalibrationError, match="at least 4"):
        fit_homography([[0, 0], [1, 0], [0, 1]], [[0, 0], [1, 0], [0, 1]])


def test_collinear_points():
    pixel = [[100, 300], [110, 250], [120, 200], [130, 150], [140, 100]]
    world = [[4.0, 0.0], [4.5, 0.0], [5.0, 0.0], [5.5, 0.0], [6.0, 0.0]]
    with pytest.raises(CalibrationError, match="collinear"):
        fit_homography(pixel, world)


def test_three_of_four_points_on_a_line_is_degenerate():
    h = camera_homography()
    world = np.array([[4.0, 0.0], [5.0, 0.0], [6.0, 0.0], [5.0, 1.0]])
    with pytest.raises(CalibrationError, match="degenerate"):
        fit_homography(project(h, world), world)


@pytest.mark.parametrize(
    "world",
    [
        [[4.0, 0.0], [5.0, 0.0], [6.0, 0.0], [5.0, 1.0]],  # three of four on a line
        [[x, 0.0] for x in TAPE_X] + [[5.0, 1.0]],  # one wall's marks and one more point
    ],
)
def test_nearly_degenerate_clicked_points_are_refused(world):
    """With clicking noise the DLT system is no longer exactly singular, but the fit would
    be governed by that noise: it must still be refused."""
    world = np.array(world)
    pixel = project(camera_homography(), world)
    pixel += np.random.default_rng(5).normal(0.0, 0.3, pixel.shape)
    with pytest.raises(CalibrationError, match="degenerate"):
        fit_homography(pixel, world)


def test_a_general_oblique_view_from_points():
    """Not only one-point perspective: a rotated, off-centre camera and scattered points."""
    rng = np.random.default_rng(11)
    h = np.array([[310.0, -95.0, -900.0], [40.0, 120.0, -350.0], [0.09, 0.02, 1.0]])
    world = np.column_stack([rng.uniform(3.0, 8.0, 12), rng.uniform(0.0, 1.0, 12)])
    pixel = project(h, world)
    fitted = fit_homography(pixel, world)
    truth = np.linalg.inv(h)
    rel = np.abs(fitted - truth / truth[2, 2]).max() / np.abs(truth / truth[2, 2]).max()
    assert rel < 1e-9
    noisy = Calibration.from_points(pixel + rng.normal(0, 0.3, pixel.shape), world)
    assert np.abs(noisy.world_to_pixel(FLOOR) - project(h, FLOOR)).max() < 1.0


def test_inconsistent_point_is_named():
    h, left, right = _tape_points(sigma=0.0)
    pixel, world = tape_mark_pairs(TAPE_X, left, right, FLUME_WIDTH)
    world[3] = [world[3, 0] + 0.5, world[3, 1]]  # a mark given the next mark's position
    with pytest.raises(CalibrationError, match=r"inconsistent: point 4 .*max_reprojection_error"):
        Calibration.from_points(pixel, world)
    # a looser tolerance accepts it
    Calibration.from_points(pixel, world, max_reprojection_error=1000.0)
