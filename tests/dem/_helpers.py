"""Helpers of the DEM tests: running the model, brute-force geometry, energies."""

from __future__ import annotations

import numpy as np

from flotsim import dem
from flotsim.dem import SHAPE_DISC


def run(state, params, duration, dt=2e-3, walls=None, structures=None, until=None, **kw):
    """Call :func:`flotsim.dem.advance` with flow steps ``dt`` for ``duration`` (s).

    ``until(state)`` may stop early.  Returns the list of step reports.
    """
    reports = []
    for _ in range(int(round(duration / dt))):
        reports.append(dem.advance(state, params, None, None, None, dt, walls, structures, **kw))
        if until is not None and until(state):
            break
    return reports


def discs(x, y, radius=0.1, thickness=0.05, density=500.0, **kw):
    """Disc bodies at (x, y) (arrays), same size."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    n = x.size
    return dem.BodyState.from_arrays(
        np.full(n, SHAPE_DISC),
        np.tile([radius, thickness, 0.0], (n, 1)),
        x,
        y,
        density=density,
        **kw,
    )


def segment_distance(p0, p1, q0, q1):
    """Distance between segments p0-p1 and q0-q1 (arrays of shape (..., 2)), brute force.

    Zero where they intersect, otherwise the smallest of the four end-point-to-segment
    distances.  Independent of the DEM's closest-point routine.
    """

    def point_segment(p, a, b):
        ab = b - a
        den = np.sum(ab * ab, axis=-1)
        t = np.where(den > 0, np.sum((p - a) * ab, axis=-1) / np.where(den > 0, den, 1.0), 0.0)
        t = np.clip(t, 0.0, 1.0)
        c = a + t[..., None] * ab
        return np.linalg.norm(p - c, axis=-1)

    def cross(o, a, b):
        return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (
            b[..., 0] - o[..., 0]
        )

    d = np.minimum(
        np.minimum(point_segment(p0, q0, q1), point_segment(p1, q0, q1)),
        np.minimum(point_segment(q0, p0, p1), point_segment(q1, p0, p1)),
    )
    d1, d2 = cross(q0, q1, p0), cross(q0, q1, p1)
    d3, d4 = cross(p0, p1, q0), cross(p0, p1, q1)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    return np.where(crossing, 0.0, d)


def brute_force_pairs(state, tol=0.0):
    """Overlapping capsule pairs (i < j) of the active bodies, and those within ``tol`` of
    touching (ambiguous), by checking every pair."""
    seg = state.capsule_segments()
    idx = np.flatnonzero(state.active)
    i, j = np.triu_indices(idx.size, k=1)
    i, j = idx[i], idx[j]
    d = segment_distance(seg[i, 0], seg[i, 1], seg[j, 0], seg[j, 1])
    gap = d - (state.radius[i] + state.radius[j])
    touching = {(int(a), int(b)) for a, b in zip(i[gap < -tol], j[gap < -tol], strict=True)}
    near = {(int(a), int(b)) for a, b in zip(i[abs(gap) <= tol], j[abs(gap) <= tol], strict=True)}
    return touching, near


def history_pairs(state):
    """Body-body pairs (i < j) in the contact history (each pair is kept by one body)."""
    pairs = set()
    for i in range(state.n):
        for k in range(int(state.hist_count[i])):
            j = int(state.hist_partner[i, k])
            if j >= 0:
                pairs.add((min(i, j), max(i, j)))
    return pairs


def disc_energy(state, walls, k_n, k_t):
    """Kinetic + normal spring + tangential spring energy (J) of discs inside ``walls``."""
    a = state.active
    x, y, r = state.x[a], state.y[a], state.radius[a]
    d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
    ov = r[:, None] + r[None, :] - d
    np.fill_diagonal(ov, 0.0)
    pe = 0.25 * k_n * np.sum(np.clip(ov, 0.0, None) ** 2)  # each pair twice
    if walls is not None:
        w = walls.position
        for dist in (x - w[0], w[1] - x, y - w[2], w[3] - y):
            pe += 0.5 * k_n * np.sum(np.clip(r - dist, 0.0, None) ** 2)
    used = np.arange(state.hist_partner.shape[1])[None, :] < state.hist_count[:, None]
    xi = np.where(used[:, :, None], state.hist_disp, 0.0)
    pe_t = 0.5 * k_t * np.sum(xi**2)
    return state.kinetic_energy() + pe + pe_t
