"""Shapes: Archimedes drafts, masses and yaw inertia, wetted faces and footprints.

Every expected value is computed here from an independent closed form or quadrature, not
from the module under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flotsim import dem
from flotsim.dem import SHAPE_BOX, SHAPE_CYLINDER, SHAPE_DISC

RHO_W = 1000.0
DENSITIES = [50.0, 250.0, 500.0, 600.0, 750.0, 900.0, 990.0]


def _segment_area(r: float, d: float) -> float:
    """Area of a circle of radius r below a chord at height d above its bottom."""
    return r * r * math.acos((r - d) / r) - (r - d) * math.sqrt(2.0 * r * d - d * d)


def _submerged_volume_closed_form(shape: int, dims, draft: float) -> float:
    a, b, c = dims
    if shape == SHAPE_DISC:
        return math.pi * a * a * draft
    if shape == SHAPE_CYLINDER:
        return a * _segment_area(b, draft)
    return a * b * draft


SHAPES = [
    (SHAPE_DISC, (0.3, 0.12, 0.0)),  # radius, thickness
    (SHAPE_CYLINDER, (0.10, 0.02, 0.0)),  # length, radius (debris D2)
    (SHAPE_CYLINDER, (1.5, 0.2, 0.0)),
    (SHAPE_BOX, (6.06, 2.44, 2.59)),  # a 20 ft container
]


@pytest.mark.parametrize(("shape", "dims"), SHAPES)
@pytest.mark.parametrize("rho", DENSITIES)
def test_equilibrium_draft_obeys_archimedes(shape, dims, rho):
    """rho_b V = rho_w V_sub(draft) to 1e-10 relative (cylinder: circular segment)."""
    draft = float(dem.equilibrium_draft([shape], [dims], [rho], RHO_W)[0])
    volume = float(dem.volume([shape], [dims])[0])
    v_sub = _submerged_volume_closed_form(shape, dims, draft)
    assert 0.0 < draft < float(dem.height([shape], [dims])[0])
    assert abs(rho * volume - RHO_W * v_sub) <= 1e-10 * rho * volume
    # the module's own submerged volume in deep water agrees
    v_mod = float(dem.submerged_volume([shape], [dims], [10.0], [rho], RHO_W)[0])
    assert abs(v_mod - v_sub) <= 1e-12 * v_sub


def test_half_density_log_floats_at_its_axis():
    """A log of half the water density floats with its axis at the surface (d = R exactly)."""
    r = 0.037
    d = dem.equilibrium_draft([SHAPE_CYLINDER], [(0.5, r, 0.0)], [500.0], RHO_W)[0]
    assert abs(d - r) <= 1e-15 * r


@pytest.mark.parametrize(("shape", "dims"), SHAPES)
def test_dense_bodies_never_float(shape, dims):
    """rho_b >= rho_w: the draft is the full height and the bed carries m g - rho_w g V."""
    h = float(dem.height([shape], [dims])[0])
    for rho in (1000.0, 2400.0):
        assert dem.equilibrium_draft([shape], [dims], [rho], RHO_W)[0] == h
    vol = float(dem.volume([shape], [dims])[0])
    load = dem.bed_normal_load([shape], [dims], [5.0 * h], [2400.0], 9.81, RHO_W)[0]
    assert abs(load - 9.81 * (2400.0 - RHO_W) * vol) <= 1e-12 * load


@pytest.mark.parametrize(("shape", "dims"), SHAPES)
def test_bed_normal_load(shape, dims):
    """N = m g - rho_w g V(h) for h below the draft, exactly zero from the draft up."""
    rho, g = 600.0, 9.81
    draft = float(dem.equilibrium_draft([shape], [dims], [rho], RHO_W)[0])
    vol = float(dem.volume([shape], [dims])[0])
    m = rho * vol
    depths = np.array([-0.1, 0.0, 0.25 * draft, 0.5 * draft, 0.999 * draft])
    load = dem.bed_normal_load([shape] * 5, [dims] * 5, depths, rho, g, RHO_W)
    for h, n_load in zip(depths, load, strict=True):
        v_sub = _submerged_volume_closed_form(shape, dims, max(h, 0.0))
        expect = g * (m - RHO_W * v_sub)
        assert abs(n_load - expect) <= 1e-12 * m * g
    floating = dem.bed_normal_load([shape] * 3, [dims] * 3, [draft, 1.5 * draft, 9.0], rho, g)
    assert np.all(floating == 0.0)


def _gauss(n: int, a: float, b: float):
    t, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (b - a) * t + 0.5 * (b + a), 0.5 * (b - a) * w


def _inertia_by_quadrature(shape: int, dims, rho: float) -> tuple[float, float]:
    """Mass and I_zz by tensor Gauss-Legendre quadrature over the solid (independent check)."""
    a, b, c = dims
    if shape == SHAPE_DISC:  # polar (r, phi) x thickness; I_zz = int r^2 dm
        r, wr = _gauss(20, 0.0, a)
        mass = rho * b * 2.0 * math.pi * np.sum(wr * r)
        izz = rho * b * 2.0 * math.pi * np.sum(wr * r**3)
        return mass, izz
    if shape == SHAPE_CYLINDER:  # axis along x; cross-section polar (s, phi) in (y, z)
        x, wx = _gauss(20, -a / 2, a / 2)
        s, ws = _gauss(20, 0.0, b)
        n_phi = 64
        phi = 2.0 * math.pi * np.arange(n_phi) / n_phi
        wphi = 2.0 * math.pi / n_phi
        yy = s[:, None] * np.cos(phi)[None, :]
        area_w = (ws * s)[:, None] * np.full(n_phi, wphi)[None, :]
        mass = rho * np.sum(wx) * np.sum(area_w)
        izz = rho * (np.sum(wx * x**2) * np.sum(area_w) + np.sum(wx) * np.sum(area_w * yy**2))
        return mass, izz
    x, wx = _gauss(4, -a / 2, a / 2)
    y, wy = _gauss(4, -b / 2, b / 2)
    mass = rho * c * np.sum(wx) * np.sum(wy)
    izz = rho * c * (np.sum(wx * x**2) * np.sum(wy) + np.sum(wx) * np.sum(wy * y**2))
    return mass, izz


@pytest.mark.parametrize(("shape", "dims"), SHAPES)
def test_mass_and_yaw_inertia(shape, dims):
    """Mass and vertical-axis inertia: closed forms and quadrature, to 1e-12 relative.

    disc m = rho pi R^2 T, I = m R^2 / 2; log m = rho pi R^2 L, I = m (L^2/12 + R^2/4);
    box m = rho L W H, I = m (L^2 + W^2) / 12.
    """
    rho = 650.0
    a, b, c = dims
    if shape == SHAPE_DISC:
        m = rho * math.pi * a * a * b
        i_zz = 0.5 * m * a * a
    elif shape == SHAPE_CYLINDER:
        m = rho * math.pi * b * b * a
        i_zz = m * (a * a / 12.0 + b * b / 4.0)
    else:
        m = rho * a * b * c
        i_zz = m * (a * a + b * b) / 12.0
    state = dem.BodyState.from_arrays([shape], [dims], [0.0], [0.0], density=rho)
    assert abs(state.mass[0] - m) <= 1e-12 * m
    assert abs(state.inertia[0] - i_zz) <= 1e-12 * i_zz
    mq, iq = _inertia_by_quadrature(shape, dims, rho)
    assert abs(mq - m) <= 1e-12 * m
    assert abs(iq - i_zz) <= 1e-12 * i_zz
    assert abs(dem.mass_from_density([shape], [dims], rho)[0] - m) <= 1e-12 * m


def test_from_bodies_mass_or_density():
    """A body given by mass gets the same density, mass, inertia and draft as by density."""
    by_rho = dem.BodyState.from_bodies(
        [{"name": "c", "shape": "box", "length": 6.0, "width": 2.4, "height": 2.6,
          "density": 300.0, "x": 0.0, "y": 0.0}]
    )  # fmt: skip
    m = 300.0 * 6.0 * 2.4 * 2.6
    by_mass = dem.BodyState.from_bodies(
        [{"name": "c", "shape": "box", "length": 6.0, "width": 2.4, "height": 2.6,
          "mass": m, "x": 0.0, "y": 0.0}]
    )  # fmt: skip
    for f in ("mass", "density", "inertia", "draft"):
        a, b = getattr(by_rho, f)[0], getattr(by_mass, f)[0]
        assert abs(a - b) <= 1e-12 * abs(a), f


@pytest.mark.parametrize(
    "body",
    [
        {"shape": "sphere", "radius": 1.0, "thickness": 1.0, "density": 500.0},
        {"shape": "disc", "radius": -1.0, "thickness": 1.0, "density": 500.0},
        {"shape": "disc", "radius": 1.0, "thickness": 1.0, "density": 0.0},
        {"shape": "disc", "radius": 1.0, "density": 500.0},
        {"shape": "box", "length": 1.0, "width": 1.0, "height": 1.0, "density": 1.0,
         "radius": 2.0},
    ],
)  # fmt: skip
def test_bad_bodies_raise_user_error_naming_the_body(body):
    from flotsim.errors import UserError

    with pytest.raises(UserError, match="body"):
        dem.BodyState.from_bodies([{"name": "B7", "x": 0.0, "y": 0.0, **body}])


def test_face_area_and_width():
    """Wetted face S and width B seen by the flow for the three shapes."""
    hs = 0.05
    # box L x W: along the flow (alpha = 0) the face is W wide, across it L wide
    box = (2.0, 0.5, 1.0)
    s = dem.submerged_face_area([SHAPE_BOX] * 2, [box] * 2, [0.0, 0.0], [0.0, math.pi / 2], hs)
    assert np.allclose(s, [0.5 * hs, 2.0 * hs], rtol=1e-14)
    assert np.allclose(dem.projected_width([SHAPE_BOX], [box], [0.3], [0.3]), [0.5])
    # log of length L, radius R across the flow: L h_s; along it: the circular segment
    log = (0.1, 0.02, 0.0)
    s = dem.submerged_face_area(
        [SHAPE_CYLINDER] * 2, [log] * 2, [math.pi / 2, 0.0], [0.0, 0.0], 0.015
    )
    assert abs(s[0] - 0.1 * 0.015) <= 1e-14
    assert abs(s[1] - _segment_area(0.02, 0.015)) <= 1e-14
    disc = (0.2, 0.1, 0.0)
    s_disc = dem.submerged_face_area([SHAPE_DISC], [disc], [1.0], [2.0], hs)[0]
    assert abs(s_disc - 0.4 * hs) < 1e-15


def test_face_points_of_a_box_and_a_disc():
    """Back/front points lie on the upstream/downstream faces; strips cover the width."""
    back, front, strip = dem.face_points(
        [SHAPE_BOX], [(2.0, 0.5, 1.0)], [10.0], [3.0], [0.0], [0.0], n=4
    )
    assert np.allclose(back[0, :, 0], 9.0) and np.allclose(front[0, :, 0], 11.0)
    assert np.allclose(np.sort(back[0, :, 1]), 3.0 + np.array([-0.1875, -0.0625, 0.0625, 0.1875]))
    assert abs(strip[0] * 4 - 0.5) < 1e-15
    back, front, strip = dem.face_points([SHAPE_DISC], [(0.2, 0.1, 0.0)], [0.0], [0.0], [0.0],
                                         [math.pi / 2], n=8)  # fmt: skip
    # flow along +y: back points on the lower half circle, front on the upper
    assert np.allclose(np.hypot(back[0, :, 0], back[0, :, 1]), 0.2)
    assert np.all(back[0, :, 1] < 0) and np.all(front[0, :, 1] > 0)


@pytest.mark.parametrize(("shape", "dims"), SHAPES)
def test_footprint_polygon_area(shape, dims):
    """Shoelace area of the footprint polygon: exact for rectangles, converging for discs."""
    poly = dem.footprint_polygon([shape], [dims], [1.0], [2.0], [0.7], n_vertices=256)[0]
    x, y = poly[:, 0], poly[:, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)  # > 0: counter-clockwise
    exact = float(dem.footprint_area([shape], [dims])[0])
    tol = 1e-12 if shape != SHAPE_DISC else 2e-4
    assert abs(area - exact) <= tol * exact


def test_capsules():
    """Plan-view capsules: exact length and width of discs, logs and boxes."""
    half, radius, offset = dem.capsule(
        [SHAPE_DISC, SHAPE_CYLINDER, SHAPE_BOX, SHAPE_BOX],
        [(0.3, 0.1, 0), (1.0, 0.1, 0), (6.0, 2.0, 2.0), (1.0, 3.0, 1.0)],
    )
    assert np.allclose(half, [0.0, 0.4, 2.0, 1.0])
    assert np.allclose(radius, [0.3, 0.1, 1.0, 0.5])
    assert np.allclose(offset, [0.0, 0.0, 0.0, math.pi / 2])
