"""Rigid body shapes of floating debris: volumes, inertia, draft, wetted faces, footprint.

Three shapes are supported, each with a fixed row layout of the ``dims`` array (shape (n, 3), m):

=============  ====  ================================  ==========================================
shape          code  ``dims`` row                      geometry
=============  ====  ================================  ==========================================
``disc``       0     (radius R, thickness T, 0)        vertical-axis cylinder (a puck, a tank)
``cylinder``   1     (length L, radius R, 0)           a log lying horizontally, axis along the
                                                       heading
``box``        2     (length L, width W, height H)     container / car, length along the heading
=============  ====  ================================  ==========================================

The heading θ (rad) is measured counter-clockwise from +x.  Every body rests with its bottom on
the bed when grounded; the *draft* d is the immersion depth at which it floats freely
(Archimedes).  Bodies denser than water never float: their draft is their full height.

**Plan-view contact geometry.**  For contacts every body is a spherocylinder (capsule) in plan
view: a segment of half-length ``a`` along its axis, swept by a disc of radius ``r``:

* disc:      a = 0,                r = R (exact);
* cylinder:  a = max(L/2 - R, 0),  r = R (ends rounded; exact total length L and width 2R);
* box:       a = max(L/2 - W/2, 0), r = W/2 (the rectangle's short ends are rounded, i.e. its
  four corners are cut by quarter circles of radius W/2; exact total length and width).  A box
  wider than long (W > L) gets its capsule axis across the heading (a = (W - L)/2, r = L/2).

One contact kernel then serves every shape.  Fluid-force geometry (projected widths, face
sample points, footprint polygons) uses the exact rectangle / circle footprints instead.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

SHAPE_DISC = 0
SHAPE_CYLINDER = 1
SHAPE_BOX = 2

#: shape names accepted by the constructors, mapped to their codes ("log" = "cylinder").
SHAPE_CODES: dict[str, int] = {
    "disc": SHAPE_DISC,
    "cylinder": SHAPE_CYLINDER,
    "log": SHAPE_CYLINDER,
    "box": SHAPE_BOX,
}
#: canonical name of each shape code.
SHAPE_NAMES: dict[int, str] = {SHAPE_DISC: "disc", SHAPE_CYLINDER: "cylinder", SHAPE_BOX: "box"}
#: dimension keys each shape requires (by canonical name), in the order of the columns of
#: ``dims`` (m): disc (radius, thickness), cylinder (length, radius), box (length, width,
#: height).  The one table of them: the case schema, the case checks and the body
#: constructors read it.
SHAPE_DIMENSIONS: dict[str, tuple[str, ...]] = {
    "disc": ("radius", "thickness"),
    "cylinder": ("length", "radius"),
    "box": ("length", "width", "height"),
}


def _full(a: ArrayLike, n: int) -> NDArray[np.float64]:
    """``a`` broadcast to shape (n,) as a fresh C-ordered, writable float64 array."""
    return np.array(np.broadcast_to(np.asarray(a, dtype=np.float64), (n,)), order="C")


def _as_arrays(shape: ArrayLike, dims: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Return ``shape`` as int64 (n,) and ``dims`` as float64 (n, 3), validated."""
    # fresh C-ordered, writable copies: the kernels then always see the same array types (a
    # read-only or strided input would compile, and cache, another specialisation)
    code = np.array(np.atleast_1d(np.asarray(shape, dtype=np.int64)), order="C")
    d = np.array(np.atleast_2d(np.asarray(dims, dtype=np.float64)), order="C")
    if d.shape[1] != 3 or d.shape[0] != code.shape[0]:
        raise ValueError(f"dims must have shape (n, 3) with n = {code.shape[0]}, got {d.shape}")
    if np.any((code < 0) | (code > 2)):
        raise ValueError("unknown shape code (0 disc, 1 cylinder, 2 box)")
    return code, d


# ---------------------------------------------------------------------------------------------
# circular segment of a horizontal cylinder
# ---------------------------------------------------------------------------------------------
@njit(cache=True)
def _segment_area(radius: float, depth: float) -> float:
    """Area (m^2) of the part of a circle of ``radius`` below a chord at ``depth`` above its bottom.

    A(d) = R^2 acos((R - d)/R) - (R - d) sqrt(2 R d - d^2), with d clipped to [0, 2R].
    """
    if depth <= 0.0:
        return 0.0
    if depth >= 2.0 * radius:
        return np.pi * radius * radius
    q = 1.0 - depth / radius
    return radius * radius * (np.arccos(q) - q * np.sqrt(max(1.0 - q * q, 0.0)))


@njit(cache=True)
def _segment_depth(fraction: float) -> float:
    """Depth ratio d/R at which the circular segment holds ``fraction`` of the circle's area.

    Solves acos(1 - s) - (1 - s) sqrt(2 s - s^2) = fraction * pi for s in [0, 2] by Newton's
    method safeguarded by bisection (the left side is increasing, derivative 2 sqrt(2s - s^2)).
    Starts at s = 1, so fraction = 1/2 returns exactly 1.
    """
    if fraction <= 0.0:
        return 0.0
    if fraction >= 1.0:
        return 2.0
    target = fraction * np.pi
    lo = 0.0
    hi = 2.0
    s = 1.0
    for _ in range(200):
        q = 1.0 - s
        root = np.sqrt(max(1.0 - q * q, 0.0))
        f = np.arccos(q) - q * root - target
        if f == 0.0:
            return s
        if f > 0.0:
            hi = s
        else:
            lo = s
        df = 2.0 * root
        s_new = s - f / df if df > 0.0 else 0.5 * (lo + hi)
        if not (lo < s_new < hi):
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) <= 1e-15 * max(s, 1e-300) or hi - lo <= 1e-16:
            return s_new
        s = s_new
    return s


@njit(cache=True)
def ray_through_box(hl: float, hw: float, ox: float, oy: float, dbx: float,
                    dby: float) -> tuple[float, float]:
    """Entry and exit parameters of the line ``(ox, oy) + t (dbx, dby)`` through the
    rectangle ``|x| <= hl, |y| <= hw`` (body frame, m); entry > exit when it misses."""
    t_in = -np.inf
    t_out = np.inf
    if abs(dbx) > 1e-14:
        ta = (-hl - ox) / dbx
        tb = (hl - ox) / dbx
        t_in = max(t_in, min(ta, tb))
        t_out = min(t_out, max(ta, tb))
    if abs(dby) > 1e-14:
        ta = (-hw - oy) / dby
        tb = (hw - oy) / dby
        t_in = max(t_in, min(ta, tb))
        t_out = min(t_out, max(ta, tb))
    return t_in, t_out


# ---------------------------------------------------------------------------------------------
# scalar kernels (one body)
# ---------------------------------------------------------------------------------------------
@njit(cache=True)
def _volume(code: int, d0: float, d1: float, d2: float) -> float:
    if code == SHAPE_DISC:
        return np.pi * d0 * d0 * d1
    if code == SHAPE_CYLINDER:
        return np.pi * d1 * d1 * d0
    return d0 * d1 * d2


@njit(cache=True)
def _height(code: int, d0: float, d1: float, d2: float) -> float:
    if code == SHAPE_DISC:
        return d1
    if code == SHAPE_CYLINDER:
        return 2.0 * d1
    return d2


@njit(cache=True)
def _footprint(code: int, d0: float, d1: float, d2: float) -> tuple[float, float]:
    """Plan-view (length along heading, width across heading) of the footprint (m)."""
    if code == SHAPE_DISC:
        return 2.0 * d0, 2.0 * d0
    if code == SHAPE_CYLINDER:
        return d0, 2.0 * d1
    return d0, d1


@njit(cache=True)
def _volume_below(code: int, d0: float, d1: float, d2: float, level: float) -> float:
    """Volume (m^3) of the body below ``level`` (m) above its bottom."""
    if level <= 0.0:
        return 0.0
    if code == SHAPE_DISC:
        return np.pi * d0 * d0 * min(level, d1)
    if code == SHAPE_CYLINDER:
        return d0 * _segment_area(d1, level)
    return d0 * d1 * min(level, d2)


@njit(cache=True)
def _draft(code: int, d0: float, d1: float, d2: float, ratio: float) -> float:
    """Floating draft (m) for ``ratio`` = rho_body / rho_water (full height if ratio >= 1)."""
    h = _height(code, d0, d1, d2)
    if ratio >= 1.0:
        return h
    if code == SHAPE_CYLINDER:
        return d1 * _segment_depth(ratio)
    return ratio * h


@njit(cache=True)
def _draft_kernel(code, dims, ratio, out):
    for i in range(code.shape[0]):
        out[i] = _draft(code[i], dims[i, 0], dims[i, 1], dims[i, 2], ratio[i])


@njit(cache=True)
def _volume_below_kernel(code, dims, level, out):
    for i in range(code.shape[0]):
        out[i] = _volume_below(code[i], dims[i, 0], dims[i, 1], dims[i, 2], level[i])


@njit(cache=True)
def _face_area_kernel(code, dims, heading, direction, level, width_out, area_out):
    for i in range(code.shape[0]):
        length, width = _footprint(code[i], dims[i, 0], dims[i, 1], dims[i, 2])
        alpha = direction[i] - heading[i]
        ca = abs(np.cos(alpha))
        sa = abs(np.sin(alpha))
        hs = level[i]
        if code[i] == SHAPE_DISC:
            b = 2.0 * dims[i, 0]
            width_out[i] = b
            area_out[i] = b * hs
        elif code[i] == SHAPE_CYLINDER:
            width_out[i] = length * sa + width * ca
            area_out[i] = length * sa * hs + _segment_area(dims[i, 1], hs) * ca
        else:
            b = length * sa + width * ca
            width_out[i] = b
            area_out[i] = b * hs


# ---------------------------------------------------------------------------------------------
# public vectorised functions
# ---------------------------------------------------------------------------------------------
def volume(shape: ArrayLike, dims: ArrayLike) -> NDArray[np.float64]:
    """Volume of each body.

    Parameters
    ----------
    shape : array_like of int, shape (n,)
        Shape codes (0 disc, 1 cylinder, 2 box).
    dims : array_like, shape (n, 3)
        Dimensions (m), row layout as in the module docstring.

    Returns
    -------
    ndarray, shape (n,)
        Volume (m^3): disc pi R^2 T, cylinder pi R^2 L, box L W H.
    """
    code, d = _as_arrays(shape, dims)
    return np.where(
        code == SHAPE_DISC,
        np.pi * d[:, 0] ** 2 * d[:, 1],
        np.where(
            code == SHAPE_CYLINDER, np.pi * d[:, 1] ** 2 * d[:, 0], d[:, 0] * d[:, 1] * d[:, 2]
        ),
    )


def mass_from_density(shape: ArrayLike, dims: ArrayLike, density: ArrayLike) -> NDArray[np.float64]:
    """Mass (kg), shape (n,), of bodies of ``density`` (kg/m^3, shape (n,) or scalar)."""
    return volume(shape, dims) * np.asarray(density, dtype=np.float64)


def height(shape: ArrayLike, dims: ArrayLike) -> NDArray[np.float64]:
    """Vertical extent (m), shape (n,): disc T, cylinder 2R, box H."""
    code, d = _as_arrays(shape, dims)
    return np.where(
        code == SHAPE_DISC, d[:, 1], np.where(code == SHAPE_CYLINDER, 2.0 * d[:, 1], d[:, 2])
    )


def footprint_size(shape: ArrayLike, dims: ArrayLike) -> tuple[NDArray, NDArray]:
    """Plan-view footprint length (along heading) and width (across), each shape (n,), m.

    Disc (2R, 2R), cylinder (L, 2R), box (L, W).
    """
    code, d = _as_arrays(shape, dims)
    length = np.where(code == SHAPE_DISC, 2.0 * d[:, 0], d[:, 0])
    width = np.where(
        code == SHAPE_DISC, 2.0 * d[:, 0], np.where(code == SHAPE_CYLINDER, 2.0 * d[:, 1], d[:, 1])
    )
    return length, width


def footprint_area(shape: ArrayLike, dims: ArrayLike) -> NDArray[np.float64]:
    """Plan-view footprint area (m^2), shape (n,): disc pi R^2, cylinder 2 R L, box L W."""
    code, _ = _as_arrays(shape, dims)
    length, width = footprint_size(shape, dims)
    return np.where(code == SHAPE_DISC, 0.25 * np.pi * length * width, length * width)


def yaw_inertia(shape: ArrayLike, dims: ArrayLike, mass: ArrayLike) -> NDArray[np.float64]:
    """Moment of inertia about the vertical axis through the centre of mass (kg m^2), shape (n,).

    Disc m R^2 / 2; cylinder (axis horizontal) m (L^2/12 + R^2/4); box m (L^2 + W^2) / 12.
    """
    code, d = _as_arrays(shape, dims)
    m = np.asarray(mass, dtype=np.float64)
    return m * np.where(
        code == SHAPE_DISC,
        0.5 * d[:, 0] ** 2,
        np.where(
            code == SHAPE_CYLINDER,
            d[:, 0] ** 2 / 12.0 + d[:, 1] ** 2 / 4.0,
            (d[:, 0] ** 2 + d[:, 1] ** 2) / 12.0,
        ),
    )


def equilibrium_draft(
    shape: ArrayLike, dims: ArrayLike, density: ArrayLike, water_density: float = 1000.0
) -> NDArray[np.float64]:
    """Immersion depth at which each body floats freely (Archimedes), shape (n,), m.

    Disc and box: d = (rho_b / rho_w) * height.  Cylinder (log lying horizontally): the root of
    A(d) L = (rho_b / rho_w) pi R^2 L with the circular-segment area
    A(d) = R^2 acos((R - d)/R) - (R - d) sqrt(2 R d - d^2), found by safeguarded Newton
    iteration to machine precision.  Bodies with rho_b >= rho_w never float: draft = height.

    Parameters
    ----------
    shape : array_like of int, shape (n,)
    dims : array_like, shape (n, 3)
        Dimensions (m).
    density : array_like, shape (n,) or scalar
        Body density (kg/m^3).
    water_density : float
        Water density rho_w (kg/m^3).
    """
    code, d = _as_arrays(shape, dims)
    ratio = _full(np.asarray(density, dtype=np.float64) / water_density, code.shape[0])
    out = np.empty(code.shape[0])
    _draft_kernel(code, d, ratio, out)
    return out


def volume_below(shape: ArrayLike, dims: ArrayLike, level: ArrayLike) -> NDArray[np.float64]:
    """Geometric volume (m^3), shape (n,), of each body below ``level`` (m) above its bottom."""
    code, d = _as_arrays(shape, dims)
    lv = _full(level, code.shape[0])
    out = np.empty(code.shape[0])
    _volume_below_kernel(code, d, lv, out)
    return out


def submerged_volume(
    shape: ArrayLike,
    dims: ArrayLike,
    depth: ArrayLike,
    density: ArrayLike,
    water_density: float = 1000.0,
) -> NDArray[np.float64]:
    """Volume of water displaced by bodies standing on the bed in water of ``depth``, shape (n,).

    If the depth reaches the draft the body floats and displaces V = m / rho_w; otherwise it sits
    on the bed immersed to ``depth``: V = V(h) (volume below the level h above its bottom).

    Parameters
    ----------
    shape, dims : see :func:`volume`.
    depth : array_like, shape (n,) or scalar
        Local water depth h (m); negative values count as dry.
    density : array_like, shape (n,) or scalar
        Body density (kg/m^3).
    water_density : float
        rho_w (kg/m^3).

    Returns
    -------
    ndarray, shape (n,)
        Displaced volume (m^3).
    """
    draft = equilibrium_draft(shape, dims, density, water_density)
    h = np.broadcast_to(np.asarray(depth, dtype=np.float64), draft.shape)
    return volume_below(shape, dims, np.minimum(np.maximum(h, 0.0), draft))


def bed_normal_load(
    shape: ArrayLike,
    dims: ArrayLike,
    depth: ArrayLike,
    density: ArrayLike,
    gravity: float = 9.81,
    water_density: float = 1000.0,
) -> NDArray[np.float64]:
    """Normal load on the bed, N = max(0, m g - rho_w g V_sub(h)) (N), shape (n,).

    Exactly zero where the body floats (h >= draft).  A convenience for the coupling, which
    passes the result to :func:`flotsim.dem.advance` as ``bed_normal_load``.
    """
    code, d = _as_arrays(shape, dims)
    rho = np.broadcast_to(np.asarray(density, dtype=np.float64), code.shape)
    draft = equilibrium_draft(code, d, rho, water_density)
    h = np.broadcast_to(np.asarray(depth, dtype=np.float64), code.shape)
    vsub = volume_below(code, d, np.minimum(np.maximum(h, 0.0), draft))
    load = gravity * (rho * volume(code, d) - water_density * vsub)
    floating = (h >= draft) & (rho < water_density)
    return np.where(floating, 0.0, np.maximum(load, 0.0))


def submerged_height(depth: ArrayLike, draft: ArrayLike) -> NDArray[np.float64]:
    """Wetted height of the body's faces, min(max(h, 0), draft) (m), broadcast shape."""
    return np.minimum(np.maximum(np.asarray(depth, dtype=np.float64), 0.0), draft)


def projected_width(
    shape: ArrayLike, dims: ArrayLike, heading: ArrayLike, direction: ArrayLike
) -> NDArray[np.float64]:
    """Width B of the footprint seen by a flow along ``direction`` (normal to the flow), m.

    For a rectangular footprint L x W (cylinder: W = 2R) at heading theta and flow direction phi,
    B = L |sin(phi - theta)| + W |cos(phi - theta)|; a disc gives 2R.

    Parameters
    ----------
    shape, dims : see :func:`volume`.
    heading : array_like, shape (n,)
        Body heading theta (rad, counter-clockwise from +x).
    direction : array_like, shape (n,) or scalar
        Flow direction phi (rad, counter-clockwise from +x).

    Returns
    -------
    ndarray, shape (n,)
    """
    b, _ = _face_geometry(shape, dims, heading, direction, 0.0)
    return b


def submerged_face_area(
    shape: ArrayLike, dims: ArrayLike, heading: ArrayLike, direction: ArrayLike, level: ArrayLike
) -> NDArray[np.float64]:
    """Wetted area S of the face seen by a flow along ``direction`` (projected area), m^2.

    ``level`` is the wetted height h_s = min(h, draft) (see :func:`submerged_height`).  Disc and
    box: S = B h_s.  Cylinder: the projection of the part of the log below h_s,
    S = L |sin(phi - theta)| h_s + A(h_s) |cos(phi - theta)| (side rectangle + end segment).
    The back (upstream) and front (downstream) faces have the same projected area S.

    Returns
    -------
    ndarray, shape (n,)
    """
    _, s = _face_geometry(shape, dims, heading, direction, level)
    return s


def _face_geometry(shape, dims, heading, direction, level):
    code, d = _as_arrays(shape, dims)
    n = code.shape[0]

    def full(a):
        return _full(a, n)

    width = np.empty(n)
    area = np.empty(n)
    _face_area_kernel(code, d, full(heading), full(direction), full(level), width, area)
    return width, area


@njit(cache=True)
def _face_points_kernel(code, dims, x, y, heading, direction, back, front, strip):
    n_pts = back.shape[1]
    for i in range(code.shape[0]):
        length, width = _footprint(code[i], dims[i, 0], dims[i, 1], dims[i, 2])
        dx = np.cos(direction[i])
        dy = np.sin(direction[i])
        nx = -dy
        ny = dx
        if code[i] == SHAPE_DISC:
            r = dims[i, 0]
            b = 2.0 * r
        else:
            ch = np.cos(heading[i])
            sh = np.sin(heading[i])
            # flow direction and its normal in the body frame (axis 0 along the heading)
            dbx = dx * ch + dy * sh
            dby = -dx * sh + dy * ch
            nbx = nx * ch + ny * sh
            nby = -nx * sh + ny * ch
            hl = 0.5 * length
            hw = 0.5 * width
            b = length * abs(dby) + width * abs(dbx)
        w = b / n_pts
        strip[i] = w
        for k in range(n_pts):
            s = -0.5 * b + (k + 0.5) * w
            if code[i] == SHAPE_DISC:
                t_out = np.sqrt(max(r * r - s * s, 0.0))
                t_in = -t_out
            else:
                t_in, t_out = ray_through_box(hl, hw, s * nbx, s * nby, dbx, dby)
                if t_in > t_out:  # cannot happen for s strictly inside the projected width
                    t_in = 0.0
                    t_out = 0.0
            px = x[i] + s * nx
            py = y[i] + s * ny
            back[i, k, 0] = px + t_in * dx
            back[i, k, 1] = py + t_in * dy
            front[i, k, 0] = px + t_out * dx
            front[i, k, 1] = py + t_out * dy


def face_points(
    shape: ArrayLike,
    dims: ArrayLike,
    x: ArrayLike,
    y: ArrayLike,
    heading: ArrayLike,
    direction: ArrayLike,
    n: int = 8,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Sample points on the back (upstream) and front (downstream) faces of each footprint.

    The projected width B (see :func:`projected_width`) is cut into ``n`` strips of equal width
    B/n normal to the flow; for each strip the ray through its centre line along the flow enters
    the exact footprint (circle or rectangle) at the back point and leaves it at the front point.
    Summing ``p * strip_width * h_s`` over the points approximates the pressure force of
    Eq. (6) on a face, however long it is.

    Parameters
    ----------
    shape, dims : see :func:`volume`.
    x, y : array_like, shape (nb,)
        Body centres (m).
    heading : array_like, shape (nb,)
        Heading (rad).
    direction : array_like, shape (nb,) or scalar
        Flow direction phi (rad), the flow moving along (cos phi, sin phi).
    n : int
        Points per face (>= 1).

    Returns
    -------
    back : ndarray, shape (nb, n, 2)
        Points (m) on the upstream face, ordered by lateral offset along (-sin phi, cos phi).
    front : ndarray, shape (nb, n, 2)
        The matching points on the downstream face.
    strip_width : ndarray, shape (nb,)
        Width B/n (m) that each point represents.
    """
    if n < 1:
        raise ValueError("n must be >= 1")
    code, d = _as_arrays(shape, dims)
    nb = code.shape[0]

    def full(a):
        return _full(a, nb)

    back = np.empty((nb, n, 2))
    front = np.empty((nb, n, 2))
    strip = np.empty(nb)
    _face_points_kernel(
        code, d, full(x), full(y), full(heading), full(direction), back, front, strip
    )
    return back, front, strip


@njit(cache=True)
def _polygon_kernel(code, dims, x, y, heading, out):
    m = out.shape[1]
    for i in range(code.shape[0]):
        ch = np.cos(heading[i])
        sh = np.sin(heading[i])
        if code[i] == SHAPE_DISC:
            r = dims[i, 0]
            for k in range(m):
                a = heading[i] + 2.0 * np.pi * k / m
                out[i, k, 0] = x[i] + r * np.cos(a)
                out[i, k, 1] = y[i] + r * np.sin(a)
            continue
        length, width = _footprint(code[i], dims[i, 0], dims[i, 1], dims[i, 2])
        hl = 0.5 * length
        hw = 0.5 * width
        per_side = m // 4
        k = 0
        for side in range(4):
            cnt = per_side + (1 if side < m - 4 * per_side else 0)
            for j in range(cnt):
                f = j / cnt
                if side == 0:  # from (+hl, -hw) to (+hl, +hw)
                    bx, by = hl, -hw + 2.0 * hw * f
                elif side == 1:  # to (-hl, +hw)
                    bx, by = hl - 2.0 * hl * f, hw
                elif side == 2:  # to (-hl, -hw)
                    bx, by = -hl, hw - 2.0 * hw * f
                else:  # back to (+hl, -hw)
                    bx, by = -hl + 2.0 * hl * f, -hw
                out[i, k, 0] = x[i] + bx * ch - by * sh
                out[i, k, 1] = y[i] + bx * sh + by * ch
                k += 1


def footprint_polygon(
    shape: ArrayLike,
    dims: ArrayLike,
    x: ArrayLike,
    y: ArrayLike,
    heading: ArrayLike,
    n_vertices: int = 16,
) -> NDArray[np.float64]:
    """Counter-clockwise polygon of each exact plan-view footprint, shape (nb, n_vertices, 2), m.

    Discs are sampled at ``n_vertices`` points on the circle; rectangles (cylinder, box) have
    their four corners first on each side followed by points spread along the sides, so every
    polygon has the same vertex count (the corners are all present when ``n_vertices`` >= 4).
    """
    if n_vertices < 4:
        raise ValueError("n_vertices must be >= 4")
    code, d = _as_arrays(shape, dims)
    nb = code.shape[0]

    def full(a):
        return _full(a, nb)

    out = np.empty((nb, n_vertices, 2))
    _polygon_kernel(code, d, full(x), full(y), full(heading), out)
    return out


def capsule(
    shape: ArrayLike, dims: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Plan-view capsule of each body: half-length a (m), radius r (m), axis offset (rad).

    The capsule axis points along heading + offset (offset pi/2 only for boxes wider than
    long).  See the module docstring for the approximation.

    Returns
    -------
    half_length, radius, axis_offset : ndarray, each shape (n,)
    """
    code, d = _as_arrays(shape, dims)
    length, width = footprint_size(code, d)
    across = width > length
    radius = np.where(code == SHAPE_DISC, d[:, 0], 0.5 * np.minimum(length, width))
    half = np.where(code == SHAPE_DISC, 0.0, 0.5 * np.abs(length - width))
    # a cylinder wider than long (L < 2R) has a = 0 (clipped): a disc of radius R
    half = np.where((code == SHAPE_CYLINDER) & across, 0.0, half)
    radius = np.where((code == SHAPE_CYLINDER) & across, d[:, 1], radius)
    offset = np.where((code == SHAPE_BOX) & across, 0.5 * np.pi, 0.0)
    return half, radius, offset


#: scalar (one-body) shape kernels, callable from other compiled code (the coupling's force
#: kernels use them, so fluid forces and contacts see the same geometry)
segment_area_scalar = _segment_area
height_scalar = _height
footprint_scalar = _footprint
volume_below_scalar = _volume_below
