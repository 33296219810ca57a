"""Plan-view capsule geometry: closest points of two segments, capsule ends.

    min over (s, t) in [0, 1]^2 of |p1 + s (q1 - p1) - p2 - t (q2 - p2)|
"""

from __future__ import annotations

from numba import njit

from flotsim._jit import INLINE

__all__ = ["capsule_ends", "closest_points"]


@njit(**INLINE)
def _clamp01(v):
    """min(max(v, 0), 1)."""
    return 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)


@njit(**INLINE)
def closest_points(p1x, p1y, q1x, q1y, p2x, p2y, q2x, q2y):
    """(s, t) = argmin over [0, 1]^2 of |p1 + s (q1 - p1) - p2 - t (q2 - p2)|.

    Parameters of the closest points of segments p1-q1 and p2-q2.

    Ericson's algorithm (Real-Time Collision Detection, 5.1.9); degenerate segments (points)
    are handled, and (near-)parallel segments (sin^2 of the angle < 1e-12) return the middle of
    the overlap of their projections instead of an arbitrary end.
    """
    d1x = q1x - p1x
    d1y = q1y - p1y
    d2x = q2x - p2x
    d2y = q2y - p2y
    rx = p1x - p2x
    ry = p1y - p2y
    a = d1x * d1x + d1y * d1y
    e = d2x * d2x + d2y * d2y
    f = d2x * rx + d2y * ry
    if a <= 1e-300 and e <= 1e-300:
        return 0.0, 0.0
    if a <= 1e-300:
        return 0.0, _clamp01(f / e)
    c = d1x * rx + d1y * ry
    if e <= 1e-300:
        return _clamp01(-c / a), 0.0
    b = d1x * d2x + d1y * d2y
    denom = a * e - b * b
    if denom > 1e-12 * a * e:
        s = _clamp01((b * f - c * e) / denom)
    else:
        s = 0.5 * (_clamp01(-c / a) + _clamp01((b - c) / a))
    t = (b * s + f) / e
    if t < 0.0:
        t = 0.0
        s = _clamp01(-c / a)
    elif t > 1.0:
        t = 1.0
        s = _clamp01((b - c) / a)
    return s, t


@njit(**INLINE)
def capsule_ends(x, y, ex, ey):
    """p_0 = c - e, p_1 = c + e: ends of the capsule segment of centre c and half axis e (m)."""
    return x - ex, y - ey, x + ex, y + ey
