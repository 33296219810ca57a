"""Plan-view geometry tests on body capsules (start-up checks of a case).

Every body is a capsule in plan view (segment swept by a radius, :func:`flotsim.dem.capsule`),
the shape the DEM's contacts use, so "overlapping at the start" means what the DEM would see as
an overlap.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["capsule_overlaps", "capsule_segments", "segment_distance", "structure_overlaps"]


def capsule_segments(x: ArrayLike, y: ArrayLike, heading: ArrayLike, half_length: ArrayLike,
                     axis_offset: ArrayLike) -> tuple[NDArray, NDArray]:
    """End points ``(p, q)``, each shape (n, 2) (m), of the capsule axes of bodies.

    Parameters
    ----------
    x, y : array_like, shape (n,)
        Centres (m).
    heading, axis_offset : array_like, shape (n,)
        Heading and capsule axis offset (rad).
    half_length : array_like, shape (n,)
        Capsule half-length (m).
    """
    ang = np.asarray(heading, float) + np.asarray(axis_offset, float)
    a = np.asarray(half_length, float)
    c = np.stack([np.asarray(x, float), np.asarray(y, float)], axis=1)
    e = np.stack([a * np.cos(ang), a * np.sin(ang)], axis=1)
    return c - e, c + e


def segment_distance(p1: ArrayLike, q1: ArrayLike, p2: ArrayLike, q2: ArrayLike
                     ) -> NDArray[np.float64]:
    """Shortest distance between segments ``p1-q1`` and ``p2-q2`` (m), broadcast over rows.

    Parameters
    ----------
    p1, q1, p2, q2 : array_like, shape (..., 2)
        Segment end points (m); a segment may be a single point.

    Returns
    -------
    ndarray, shape (...)
    """
    p1, q1, p2, q2 = (np.asarray(a, dtype=float) for a in (p1, q1, p2, q2))
    d1 = q1 - p1
    d2 = q2 - p2
    r = p1 - p2
    a = np.sum(d1 * d1, axis=-1)
    e = np.sum(d2 * d2, axis=-1)
    f = np.sum(d2 * r, axis=-1)
    c = np.sum(d1 * r, axis=-1)
    b = np.sum(d1 * d2, axis=-1)
    tiny = 1e-300
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > 1e-14 * np.maximum(a * e, tiny),
                     np.clip((b * f - c * e) / np.where(denom > 0, denom, 1.0), 0.0, 1.0), 0.0)
        s = np.where(e > tiny, s, np.clip(-c / np.where(a > tiny, a, 1.0), 0.0, 1.0))
        s = np.where(a > tiny, s, 0.0)
        t = np.where(e > tiny, (b * s + f) / np.where(e > tiny, e, 1.0), 0.0)
        # t outside [0, 1]: clamp and recompute s
        t_cl = np.clip(t, 0.0, 1.0)
        s = np.where((t != t_cl) & (a > tiny),
                     np.clip((t_cl * b - c) / np.where(a > tiny, a, 1.0), 0.0, 1.0), s)
    t = t_cl
    c1 = p1 + d1 * s[..., None]
    c2 = p2 + d2 * t[..., None]
    return np.sqrt(np.sum((c1 - c2) ** 2, axis=-1))


def capsule_overlaps(p: ArrayLike, q: ArrayLike, radius: ArrayLike, tolerance: float = 1e-9
                     ) -> list[tuple[int, int, float]]:
    """Pairs of capsules that overlap (closer than the sum of their radii).

    Parameters
    ----------
    p, q : array_like, shape (n, 2)
        Capsule axis end points (m).
    radius : array_like, shape (n,)
        Capsule radii (m).
    tolerance : float
        Relative tolerance: touching capsules (gap 0) do not count.

    Returns
    -------
    list of (i, j, overlap)
        Index pairs ``i < j`` and the overlap depth (m), sorted by ``i, j``.
    """
    from scipy.spatial import cKDTree

    p = np.asarray(p, float)
    q = np.asarray(q, float)
    r = np.asarray(radius, float)
    if p.shape[0] < 2:
        return []
    centre = 0.5 * (p + q)
    reach = 0.5 * np.hypot(*(q - p).T) + r
    pairs = cKDTree(centre).query_pairs(2.0 * float(reach.max()), output_type="ndarray")
    if pairs.size == 0:
        return []
    i, j = pairs[:, 0], pairs[:, 1]
    near = np.hypot(*(centre[i] - centre[j]).T) < reach[i] + reach[j]
    i, j = i[near], j[near]
    dist = segment_distance(p[i], q[i], p[j], q[j])
    depth = r[i] + r[j] - dist
    bad = depth > tolerance * (r[i] + r[j])
    out = sorted(zip(np.minimum(i, j)[bad].tolist(), np.maximum(i, j)[bad].tolist(),
                     depth[bad].tolist(), strict=True))
    return [(int(a), int(b), float(d)) for a, b, d in out]


def structure_overlaps(p: ArrayLike, q: ArrayLike, radius: ArrayLike,
                       polygons: list[ArrayLike]) -> list[tuple[int, int]]:
    """Bodies (capsules) that overlap a structure polygon: pairs (body, structure).

    A capsule overlaps a polygon when its axis comes closer than its radius to an edge, or its
    centre lies inside the polygon.
    """
    from matplotlib.path import Path as MplPath
    from scipy.spatial import cKDTree

    p = np.asarray(p, float)
    q = np.asarray(q, float)
    r = np.asarray(radius, float)
    out: list[tuple[int, int]] = []
    if p.shape[0] == 0:
        return out
    centre = 0.5 * (p + q)
    # only the bodies whose bounding circle reaches the polygon's can overlap it
    reach = float(np.max(0.5 * np.hypot(*(q - p).T) + r))
    tree = cKDTree(centre)
    for s, poly in enumerate(polygons):
        v = np.asarray(poly, float)
        mid = 0.5 * (v.min(axis=0) + v.max(axis=0))
        near = np.array(sorted(tree.query_ball_point(
            mid, float(np.max(np.hypot(*(v - mid).T))) + reach)), dtype=np.intp)
        if near.size == 0:
            continue
        w = np.roll(v, -1, axis=0)
        dist = segment_distance(p[near, None, :], q[near, None, :], v[None, :, :],
                                w[None, :, :])  # fmt: skip
        touching = np.min(dist, axis=1) < r[near] * (1.0 - 1e-9)
        inside = MplPath(v).contains_points(centre[near])
        for b in near[touching | inside]:
            out.append((int(b), s))
    return sorted(out)
