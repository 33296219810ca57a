"""Colour masks, blobs, centroids and gap filling."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.errors import UserError
from flotsim.video import COLOUR_PRESETS, Calibration, fill_gaps, parse_hsv, preset_target
from flotsim.video.detection import (
    HSVRange,
    clean_mask,
    floor_mask,
    largest_blob,
    world_centroid,
)
from flotsim.video.synthetic import camera_homography, log_corners, project

cv2 = pytest.importorskip("cv2")


def _hsv_pixels(*hsv: tuple[int, int, int]) -> np.ndarray:
    return np.array([list(hsv)], dtype=np.uint8)


def test_red_wraps_around_hue_zero():
    red = COLOUR_PRESETS["red"]
    assert red.wraps
    img = _hsv_pixels((175, 200, 200), (3, 200, 200), (90, 200, 200), (27, 255, 230))
    np.testing.assert_array_equal(red.mask(img)[0], [255, 255, 0, 0])


def test_explicit_wrapping_hsv_range():
    rng = parse_hsv("170, 80, 50, 10, 255, 255")
    assert rng == HSVRange((170, 80, 50), (10, 255, 255)) and rng.wraps
    img = _hsv_pixels((179, 90, 60), (0, 90, 60), (10, 90, 60), (11, 90, 60), (169, 90, 60))
    np.testing.assert_array_equal(rng.mask(img)[0], [255, 255, 255, 0, 0])


@pytest.mark.parametrize(
    ("bgr", "expected"),
    [
        ((30, 30, 200), "red"),
        ((40, 170, 40), "green"),
        ((245, 245, 245), "white"),
        ((60, 120, 190), "wood"),
        ((0, 210, 230), None),  # the yellow floor is none of them
        ((110, 110, 110), None),  # nor the grey walls
    ],
)
def test_presets_separate_debris_from_the_yellow_floor(bgr, expected):
    hsv = cv2.cvtColor(np.array([[bgr]], dtype=np.uint8), cv2.COLOR_BGR2HSV)
    hits = {name: bool(rng.mask(hsv)[0, 0]) for name, rng in COLOUR_PRESETS.items()}
    assert hits == {name: name == expected for name in COLOUR_PRESETS}


def test_preset_aliases_and_unknown_names():
    assert preset_target("nude").name == "wood"
    assert preset_target("RED").colour == COLOUR_PRESETS["red"]
    with pytest.raises(UserError, match="unknown colour preset 'blue'.*available: .*wood"):
        preset_target("blue")


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("1,2,3", "six integers"),
        ("a,b,c,d,e,f", "six integers"),
        ("0,0,0,180,255,255", "H2 = 180 is outside 0-179"),
        ("0,0,0,179,256,255", "S2 = 256"),
        ("0,200,0,179,100,255", "must not exceed"),
    ],
)
def test_bad_hsv_bounds(text, match):
    with pytest.raises(UserError, match=match):
        parse_hsv(text)


def test_opening_removes_specks_and_min_area_rejects_small_blobs():
    mask = np.zeros((60, 80), np.uint8)
    mask[10:30, 10:40] = 255  # the debris, 600 px
    mask[50, 70] = 255  # a noise speck
    mask[45:48, 5:8] = 255  # a 9 px blob
    cleaned = clean_mask(mask, 3)
    assert cleaned[50, 70] == 0 and cleaned[20, 20] == 255
    u, v = largest_blob(cleaned, min_area=20)
    assert 590 <= len(u) <= 600 and u.min() == 10 and v.max() == 29  # corners rounded off
    assert largest_blob(mask[40:, :20], min_area=20) is None


def test_world_centroid_is_perspective_correct():
    """The centroid of a log's pixels, weighted by floor area, is the log's centre."""
    scale = np.diag([20.0, 20.0, 1.0])  # 20x the video resolution: small discretisation
    h = scale @ camera_homography()
    cal = Calibration(np.linalg.inv(h), np.zeros((4, 2)), np.zeros((4, 2)), (0.0, 1.0))
    big = np.zeros((360 * 20, 512 * 20), np.uint8)
    corners = project(h, log_corners(6.0, 0.4, 0.5))
    cv2.fillPoly(big, [np.round(corners * 16).astype(np.int32)], 255, cv2.LINE_8, shift=4)
    v, u = np.nonzero(big)
    x, y = world_centroid(cal, u, v)
    assert abs(x - 6.0) < 5e-4 and abs(y - 0.4) < 5e-4
    # the plain pixel centroid mapped to the floor is biased towards the camera (~2 mm)
    x_naive, _ = cal.pixel_to_world([u.mean(), v.mean()])
    assert x_naive - 6.0 < -1.5e-3


def test_floor_mask_excludes_walls():
    h = camera_homography()
    cal = Calibration(np.linalg.inv(h), project(h, [[5, 0], [5, 1]]), np.array([[5, 0], [5, 1]]),
                      (0.0, 1.0), x_range=(4.5, 6.0))
    mask = floor_mask(cal, (360, 512), margin=0.0)
    for (x, y), inside in [((5.0, 0.5), True), ((5.0, -0.1), False), ((5.0, 1.1), False),
                           ((4.2, 0.5), False), ((6.3, 0.5), False)]:
        u, v = np.round(project(h, [x, y])).astype(int)
        assert bool(mask[v, u]) is inside, (x, y)


def test_fill_gaps_interpolates_short_gaps_only():
    n = 20
    pos = np.column_stack([np.arange(n, dtype=float), 2.0 * np.arange(n)])
    detected = np.ones(n, bool)
    detected[[0, 5, 6, 7, 12, 13, 14, 15, 16, 17, 19]] = False
    pos[~detected] = np.nan
    filled, interp = fill_gaps(pos, detected, max_gap=3)
    np.testing.assert_array_equal(np.flatnonzero(interp), [5, 6, 7])
    np.testing.assert_allclose(filled[5:8], [[5, 10], [6, 12], [7, 14]])
    # leading, trailing and the six-frame gap stay empty
    assert np.isnan(filled[[0, 12, 17, 19]]).all()
    filled, interp = fill_gaps(pos, detected, max_gap=0)
    assert not interp.any()
