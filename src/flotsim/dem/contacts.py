"""Contact detection and Cundall & Strack contact forces between plan-view capsules.

Every body is a capsule in plan view (segment of half-length ``a`` swept by radius ``r``, see
:mod:`flotsim.dem.shapes`).  Contacts are found with a cell list rebuilt every sub-step
(counting sort, cell size >= the largest capsule length, so the 3 x 3 neighbouring cells hold
every partner): O(N) time and memory, no cap on the number of bodies.

**Force law** (per contact, normal n from the body towards its partner, overlap delta > 0):

* normal: F_n = max(0, k_n delta + c_n d(delta)/dt), c_n = 2 zeta sqrt(m_eff k_n),
  m_eff = m_i m_j / (m_i + m_j) (m_i for walls and structures).  The force is clipped at zero
  (no attraction), so the bodies separate when it vanishes; the damping ratio zeta is the one
  that gives the coefficient of restitution e for exactly that contact law
  (:func:`flotsim.dem.damping_ratio`, after Schwager & Poeschel 2007);
* tangential: a linear spring on the accumulated tangential displacement xi (rotated into the
  current tangent plane every sub-step) with a dashpot of the same damping ratio,
  F_t = k_t xi + c_t v_t, limited by Coulomb |F_t| <= mu F_n; when sliding, xi is reset to
  F_t / k_t.  Since F_n >= 0 at every instant, the tangential impulse of a contact never
  exceeds mu times its normal impulse.

Contact points lie in the middle of the overlap; torques follow from them.

**Contacts per body pair.**  Body-body and body-edge contacts use the closest points of the
two segments (for parallel segments the middle of their overlap, so logs lying side by side
feel no spurious torque).  A capsule against a wall has one contact per segment end (a log
lying along a wall rests on both ends).

**Contact history.**  Each body has ``S`` slots (``DemParams.contact_slots``, default 12) of
(partner id, xi).  Partner ids: body j -> j; wall k (0 west, 1 east, 2 south, 3 north), end e
-> -1 - (2k + e); structure edge g -> -9 - g.  The slots are rebuilt every sub-step from the
contacts that still overlap; running out raises an error in :func:`flotsim.dem.advance`.
Pair forces are evaluated from both sides, each body summing its own, so the parallel loop
over bodies has no races.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from flotsim.dem.params import DemParams
from flotsim.dem.state import BodyState

WALL_PARTNER_BASE = -1
EDGE_PARTNER_BASE = -9
#: number of wall targets preceding the structures in target ids
N_WALL_TARGETS = 4


def default_stiffness(state: BodyState, params: DemParams) -> float:
    """Automatic normal stiffness k_n (N/m) of the active bodies.

    k_n = max_i m_i (v / (f r_i))^2 with v = ``params.impact_speed`` (2 m/s), f =
    ``params.overlap_fraction`` (1 %) and r_i the capsule radius: a body hitting a wall at v
    overlaps it by at most f r_i (undamped, pure translation); two equal bodies meeting at
    relative speed v overlap by f r / sqrt(2).
    """
    a = state.active
    if not np.any(a):
        return 1.0
    m = state.mass[a]
    r = state.radius[a]
    return float(np.max(m * (params.impact_speed / (params.overlap_fraction * r)) ** 2))


def contact_stiffness(state: BodyState, params: DemParams) -> float:
    """Normal stiffness k_n (N/m) in use: ``params.stiffness`` or :func:`default_stiffness`."""
    return default_stiffness(state, params) if params.stiffness is None else float(params.stiffness)


def contact_mass(state: BodyState) -> np.ndarray:
    """Smallest effective mass (kg) a contact can see on each body, shape (n,).

    m_c = 1 / (1/m + l^2 / I) with the lever arm l = a + r (half-length + radius): a blow at the
    tip of a log is resisted by translation and yaw together.
    """
    lever = state.half_length + state.radius
    return 1.0 / (1.0 / state.mass + lever**2 / state.inertia)


def stable_substep(state: BodyState, params: DemParams, stiffness: float | None = None) -> float:
    """Largest DEM sub-step (s): dt = 2 pi sqrt(m_pair / k_n) / ``params.steps_per_period``.

    m_pair = min_i m_c,i / 2 (:func:`contact_mass`, two such bodies in series) is the smallest
    effective mass of any contact, so the stiffest oscillator is resolved by
    ``steps_per_period`` (50) steps per period, i.e. 25 per collision (the symplectic scheme is
    stable below 2 / omega, i.e. 3.2 steps per period; the margin buys accurate restitution).
    """
    k_n = contact_stiffness(state, params) if stiffness is None else stiffness
    a = state.active
    if not np.any(a):
        return math.inf
    m_pair = 0.5 * float(np.min(contact_mass(state)[a]))
    return 2.0 * math.pi * math.sqrt(m_pair / k_n) / params.steps_per_period


# ---------------------------------------------------------------------------------------------
# neighbour search
# ---------------------------------------------------------------------------------------------
@njit(cache=True)
def build_cell_list(x, y, active, cell_size, max_cells):
    """Counting-sort the active bodies into square cells.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Body centres (m).
    active : ndarray of bool, shape (n,)
        Inactive bodies are left out (their cell is -1).
    cell_size : float
        Requested cell size h (m); enlarged if the grid would exceed ``max_cells`` cells.
    max_cells : int
        Cap on nx * ny (memory stays O(n) however spread out the bodies are).

    Returns
    -------
    cell_start : ndarray of int64, shape (nx ny + 1,)
        Bodies of cell c are ``cell_bodies[cell_start[c]:cell_start[c + 1]]``.
    cell_bodies : ndarray of int64, shape (n_active,)
    body_cell : ndarray of int64, shape (n,)
        Cell of each body, ix + nx iy (-1 when inactive).
    x0, y0, h : float
        Grid origin and cell size (m).
    nx, ny : int
    """
    n = x.shape[0]
    xmin = np.inf
    ymin = np.inf
    xmax = -np.inf
    ymax = -np.inf
    n_act = 0
    for i in range(n):
        if active[i]:
            n_act += 1
            xmin = min(xmin, x[i])
            xmax = max(xmax, x[i])
            ymin = min(ymin, y[i])
            ymax = max(ymax, y[i])
    body_cell = np.full(n, -1, dtype=np.int64)
    if n_act == 0:
        return (
            np.zeros(2, dtype=np.int64),
            np.zeros(0, dtype=np.int64),
            body_cell,
            0.0,
            0.0,
            1.0,
            1,
            1,
        )
    h = max(cell_size, 1e-12)
    nx = int((xmax - xmin) / h) + 1
    ny = int((ymax - ymin) / h) + 1
    if nx * ny > max_cells:
        h *= np.sqrt(nx * ny / max_cells) * 1.001
        nx = int((xmax - xmin) / h) + 1
        ny = int((ymax - ymin) / h) + 1
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    for i in range(n):
        if active[i]:
            ix = min(int((x[i] - xmin) / h), nx - 1)
            iy = min(int((y[i] - ymin) / h), ny - 1)
            c = ix + nx * iy
            body_cell[i] = c
            start[c + 1] += 1
    for c in range(nx * ny):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    bodies = np.empty(n_act, dtype=np.int64)
    for i in range(n):
        c = body_cell[i]
        if c >= 0:
            bodies[fill[c]] = i
            fill[c] += 1
    return start, bodies, body_cell, xmin, ymin, h, nx, ny


# ---------------------------------------------------------------------------------------------
# geometry
# ---------------------------------------------------------------------------------------------
@njit(cache=True)
def _clamp01(v):
    return 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)


@njit(cache=True)
def closest_points(p1x, p1y, q1x, q1y, p2x, p2y, q2x, q2y):
    """Parameters (s, t) in [0, 1]^2 of the closest points of segments p1-q1 and p2-q2.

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


# ---------------------------------------------------------------------------------------------
# force law
# ---------------------------------------------------------------------------------------------
@njit(cache=True)
def spring_dashpot(overlap, nx, ny, vrx, vry, xix, xiy, inv_m, k_n, k_t, zeta, mu, dt, new):
    """Tension-free spring-dashpot normal force and Coulomb-limited tangential spring.

    The dashpots are integrated with the trapezoidal rule over the sub-step in the contact's
    own frame: with omega = sqrt(k / m_eff) and gamma = zeta omega dt, the force of a spring
    F_s and a dashpot c v (c = 2 zeta m_eff omega) is (F_s + c v) / (1 + gamma), which is what
    one velocity update with the mean of the old and new relative velocities gives for an
    isolated pair.  On the first sub-step of a contact (``new``) the dashpot acts over the part
    of the previous half step since the surfaces met, tau = min(delta / v_approach, dt), plus
    the coming half step: its force is weighted by w = (tau + dt/2) / dt (at most
    (1 + gamma) / (2 gamma), so that a stiff dashpot cannot reverse the approach in one step),
    and the tangential displacement starts at v_t tau.  Both corrections remove the O(dt)
    error of the recovered restitution (see ``tests/dem``).

    In plan view the tangent is t = (-n_y, n_x); the stored displacement is projected onto the
    current tangent every sub-step (its rotation with the contact normal).

    Parameters
    ----------
    overlap : float
        delta > 0 (m).
    nx, ny : float
        Unit normal from the body towards its partner.
    vrx, vry : float
        Velocity of the partner relative to the body at the contact point (m/s).
    xix, xiy : float
        Accumulated tangential displacement from the previous sub-step (m).
    inv_m : float
        Inverse effective mass 1/m_eff = 1/m_i + 1/m_j (1/m_i for walls) (1/kg).
    k_n, k_t : float
        Normal and tangential stiffness (N/m).
    zeta : float
        Damping ratio.
    mu : float
        Coulomb coefficient.
    dt : float
        Sub-step (s).
    new : bool
        True on the first sub-step of the contact (no history).

    Returns
    -------
    fx, fy : float
        Contact force on the body (N).
    fn : float
        Normal force (N, >= 0, positive in compression).
    xix, xiy : float
        Updated tangential displacement (m).
    """
    vn = vrx * nx + vry * ny  # > 0 separating
    tx = -ny
    ty = nx
    vt = vrx * tx + vry * ty
    onset = new and vn < 0.0
    tau = min(overlap / -vn, dt) if onset else dt
    xi = vt * tau if new else xix * tx + xiy * ty + vt * dt
    if zeta > 0.0:
        # omega_t = r omega_n with r = sqrt(k_t / k_n); one division for both dashpots
        om = math.sqrt(k_n * inv_m)
        r = math.sqrt(k_t / k_n)
        gam = zeta * om * dt
        weight = 1.0
        if onset:
            weight = min((tau + 0.5 * dt) / dt, (1.0 + gam) / (2.0 * gam))
        damp = 2.0 * zeta * weight
        qn = 1.0 + gam
        qt = 1.0 + r * gam
        inv = 1.0 / (om * qn * qt)
        fn = k_n * (overlap * om - damp * vn) * qt * inv
        ft = k_t * (xi * r * om + damp * vt) * qn * inv / r
    else:
        fn = k_n * overlap
        ft = k_t * xi
    # no tension (the contact lets go when the force vanishes) and the Coulomb limit, written
    # as min/max selections: these branches are unpredictable in a dense pack
    fn = max(fn, 0.0)
    limit = mu * fn
    ftc = min(max(ft, -limit), limit)
    xi = xi if ftc == ft else ftc / k_t
    ft = ftc
    return -fn * nx + ft * tx, -fn * ny + ft * ty, fn, xi * tx, xi * ty


@njit(cache=True, inline='always')
def _history(count, partner, disp, i, pid, guess):
    """Stored tangential displacement of body i with partner ``pid``; (0, 0, True) if new.

    Slot ``guess`` is tried first: contacts are enumerated in the same order every sub-step,
    so a persisting contact usually sits where it was (a predictable branch instead of a scan).
    """
    if guess < count[i] and partner[i, guess] == pid:
        return disp[i, guess, 0], disp[i, guess, 1], False
    for k in range(count[i]):
        if partner[i, k] == pid:
            return disp[i, k, 0], disp[i, k, 1], False
    return 0.0, 0.0, True


@njit(cache=True, inline='always')
def _touch(touch_count, touch_target, touch_force, i, target, fn, fx, fy):
    """Add a wall/structure contact to body i's target list; False if the list is full."""
    nt = touch_count[i]
    for k in range(nt):
        if touch_target[i, k] == target:
            touch_force[i, k, 0] += fn
            touch_force[i, k, 1] += fx
            touch_force[i, k, 2] += fy
            return True
    if nt >= touch_target.shape[1]:
        return False
    touch_target[i, nt] = target
    touch_force[i, nt, 0] = fn
    touch_force[i, nt, 1] = fx
    touch_force[i, nt, 2] = fy
    touch_count[i] = nt + 1
    return True


@njit(cache=True, parallel=True)
def contact_forces(
    x, y, heading, u, v, omega, inv_mass, radius, half_length, axis_offset, active,
    cell_start, cell_bodies, body_cell, nx, ny,
    wall_pos, wall_closed,
    edge_a, edge_b, edge_normal, edge_structure, edge_prev,
    eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
    k_n, k_t, zeta, mu, dt,
    old_count, old_partner, old_disp, new_count, new_partner, new_disp,
    force, torque, touch_count, touch_target, touch_force, max_overlap, overflow,
    axis_x, axis_y,
):  # fmt: skip
    """Contact forces and torques on every body; rebuilds the contact history.

    A first parallel loop over the bodies resets the outputs and adds the wall and structure
    contacts.  Body-body pairs are then evaluated once each (Newton's third law) over the
    forward half of the 3 x 3 cell neighbourhood -- the rest of the own cell and the cells
    (+1, 0), (-1, +1), (0, +1), (+1, +1) -- by the body that comes first (its *owner*, which
    also keeps the pair's history), in two parallel phases over strips of cells that never
    write to the same body (no races; the result does not depend on the number of threads).

    Parameters
    ----------
    x, y, heading, u, v, omega, inv_mass, radius, half_length, axis_offset, active : ndarray (n,)
        Body state and constants (SI; ``inv_mass`` = 1 / mass, 1/kg).
    cell_start, cell_bodies, body_cell, nx, ny :
        Cell list of :func:`build_cell_list` with cells no smaller than the largest centre
        distance of two touching capsules, built at positions from which no body has moved by
        more than half the difference (inactive bodies listed in it are skipped).
    wall_pos : ndarray, shape (4,)
        x_min, x_max, y_min, y_max (m).
    wall_closed : ndarray of bool, shape (4,)
        Solid sides.
    edge_a, edge_b, edge_normal : ndarray, shape (E, 2)
        Structure edges and unit outward normals.
    edge_structure, edge_prev : ndarray of int64, shape (E,)
        Owning structure and previous edge of each edge.
    eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges :
        Edge grid (:class:`flotsim.dem.obstacles.EdgeGrid`).
    k_n, k_t, zeta, mu, dt : float
        Stiffnesses (N/m), damping ratio, contact friction, sub-step (s).
    old_count, old_partner, old_disp : ndarray (n,), (n, S), (n, S, 2)
        Contact history of the previous sub-step (read).
    new_count, new_partner, new_disp : same shapes
        Contact history of this sub-step (written).
    force : ndarray, shape (n, 2)
        Output: total contact force on each body (N).
    torque : ndarray, shape (n,)
        Output: contact torque (N m, counter-clockwise).
    touch_count, touch_target, touch_force : ndarray (n,), (n, T), (n, T, 3)
        Output: walls (ids 0-3) and structures (4 + s) touched by each body with the summed
        normal force and the force (x, y) exerted ON the target (N).
    max_overlap : ndarray, shape (n,)
        Output: largest overlap / smaller radius of each body's contacts.
    overflow : ndarray of int64, shape (n,)
        Output: 1 where the history slots (2 the target slots) ran out.
    axis_x, axis_y : ndarray, shape (n,)
        Scratch: half axis vector of each capsule (m), filled here.
    """
    n = x.shape[0]
    n_slots = new_partner.shape[1]
    n_edges = edge_a.shape[0]
    # one pass over the bodies: half axis vectors (no trigonometry in the pair loop), outputs
    # reset, walls and structure edges
    for i in prange(n):
        if half_length[i] > 0.0:
            ang = heading[i] + axis_offset[i]
            axis_x[i] = half_length[i] * math.cos(ang)
            axis_y[i] = half_length[i] * math.sin(ang)
        else:
            axis_x[i] = 0.0
            axis_y[i] = 0.0
        force[i, 0] = 0.0
        force[i, 1] = 0.0
        torque[i] = 0.0
        touch_count[i] = 0
        new_count[i] = 0
        max_overlap[i] = 0.0
        overflow[i] = 0
        if not active[i]:
            continue
        xi_ = x[i]
        yi_ = y[i]
        ri = radius[i]
        ai = half_length[i]
        inv_mi = inv_mass[i]
        ex = axis_x[i]
        ey = axis_y[i]
        p0x = xi_ - ex
        p0y = yi_ - ey
        p1x = xi_ + ex
        p1y = yi_ + ey
        ui = u[i]
        vi = v[i]
        wi = omega[i]
        fx = 0.0
        fy = 0.0
        tq = 0.0
        nh = new_count[i]
        mov = max_overlap[i]
        # ---------------------------------------------------------------- walls
        n_ends = 2 if ai > 0.0 else 1
        for k in range(4):
            if not wall_closed[k]:
                continue
            for e in range(n_ends):
                px = p0x if e == 0 else p1x
                py = p0y if e == 0 else p1y
                if k == 0:
                    dist = px - wall_pos[0]
                    nnx, nny = -1.0, 0.0
                elif k == 1:
                    dist = wall_pos[1] - px
                    nnx, nny = 1.0, 0.0
                elif k == 2:
                    dist = py - wall_pos[2]
                    nnx, nny = 0.0, -1.0
                else:
                    dist = wall_pos[3] - py
                    nnx, nny = 0.0, 1.0
                overlap = ri - dist
                if overlap <= 0.0:
                    continue
                ccx = px + nnx * (ri - 0.5 * overlap)
                ccy = py + nny * (ri - 0.5 * overlap)
                rix = ccx - xi_
                riy = ccy - yi_
                vrx = -(ui - wi * riy)
                vry = -(vi + wi * rix)
                pid = WALL_PARTNER_BASE - (2 * k + e)
                hx, hy, fresh = _history(old_count, old_partner, old_disp, i, pid, nh)
                cfx, cfy, fn, hx, hy = spring_dashpot(
                    overlap, nnx, nny, vrx, vry, hx, hy, inv_mi, k_n, k_t, zeta, mu, dt, fresh
                )
                if nh < n_slots:
                    new_partner[i, nh] = pid
                    new_disp[i, nh, 0] = hx
                    new_disp[i, nh, 1] = hy
                    nh += 1
                else:
                    overflow[i] = 1
                fx += cfx
                fy += cfy
                tq += rix * cfy - riy * cfx
                if overlap > mov * ri:
                    mov = overlap / ri
                if not _touch(touch_count, touch_target, touch_force, i, k, fn, -cfx, -cfy):
                    overflow[i] = 2
        # ---------------------------------------------------------------- structure edges
        if n_edges > 0:
            gx = int(math.floor((xi_ - eg_x0) / eg_h))
            gy = int(math.floor((yi_ - eg_y0) / eg_h))
            if 0 <= gx < eg_nx and 0 <= gy < eg_ny:
                gc = gx + eg_nx * gy
                for kk in range(eg_start[gc], eg_start[gc + 1]):
                    g = eg_edges[kk]
                    ax_ = edge_a[g, 0]
                    ay_ = edge_a[g, 1]
                    bx_ = edge_b[g, 0]
                    by_ = edge_b[g, 1]
                    s, t = closest_points(p0x, p0y, p1x, p1y, ax_, ay_, bx_, by_)
                    if t >= 1.0:  # the end vertex belongs to the next edge
                        continue
                    pix = p0x + s * (p1x - p0x)
                    piy = p0y + s * (p1y - p0y)
                    onx = edge_normal[g, 0]
                    ony = edge_normal[g, 1]
                    # signed distance of the body point from the edge line (> 0 outside)
                    side = (pix - ax_) * onx + (piy - ay_) * ony
                    if side <= 0.0:  # behind the line: the far side of the structure
                        continue
                    if t <= 0.0:  # start vertex: only past the end of the previous edge
                        g0 = edge_prev[g]
                        if (pix - ax_) * (edge_b[g0, 0] - edge_a[g0, 0]) + (piy - ay_) * (
                            edge_b[g0, 1] - edge_a[g0, 1]
                        ) < 0.0:
                            continue
                    qx = ax_ + t * (bx_ - ax_)
                    qy = ay_ + t * (by_ - ay_)
                    dx = qx - pix
                    dy = qy - piy
                    dist = math.sqrt(dx * dx + dy * dy)
                    overlap = ri - dist
                    if overlap <= 0.0:
                        continue
                    if dist > 1e-12 * ri:
                        nnx = dx / dist
                        nny = dy / dist
                    else:
                        nnx = -onx
                        nny = -ony
                    ccx = pix + nnx * (ri - 0.5 * overlap)
                    ccy = piy + nny * (ri - 0.5 * overlap)
                    rix = ccx - xi_
                    riy = ccy - yi_
                    vrx = -(ui - wi * riy)
                    vry = -(vi + wi * rix)
                    pid = EDGE_PARTNER_BASE - g
                    hx, hy, fresh = _history(old_count, old_partner, old_disp, i, pid, nh)
                    cfx, cfy, fn, hx, hy = spring_dashpot(
                        overlap, nnx, nny, vrx, vry, hx, hy, inv_mi, k_n, k_t, zeta, mu, dt, fresh
                    )
                    if nh < n_slots:
                        new_partner[i, nh] = pid
                        new_disp[i, nh, 0] = hx
                        new_disp[i, nh, 1] = hy
                        nh += 1
                    else:
                        overflow[i] = 1
                    fx += cfx
                    fy += cfy
                    tq += rix * cfy - riy * cfx
                    if overlap > mov * ri:
                        mov = overlap / ri
                    target = N_WALL_TARGETS + edge_structure[g]
                    if not _touch(
                        touch_count, touch_target, touch_force, i, target, fn, -cfx, -cfy
                    ):
                        overflow[i] = 2
        force[i, 0] += fx
        force[i, 1] += fy
        torque[i] += tq
        new_count[i] = nh
        max_overlap[i] = mov
    # ------------------------------------------------------------------ body-body, each pair once
    # The grid is cut into about 64 strips of w rows (or w >= 2 columns, along the longer
    # side).  A strip writes to the bodies of its own cells and of the row above (row strips)
    # or of the columns on either side (column strips), so strips of the same parity never
    # write to the same body: two parallel phases without races.  The strips do not depend on
    # the number of threads, so neither does the summation order.
    by_rows = ny >= nx
    if by_rows:
        w = max(1, -(-ny // 64))
        n_strips = -(-ny // w)
    else:
        w = max(2, -(-nx // 64))
        n_strips = -(-nx // w)
    for parity in range(2):
        for ks in prange((n_strips - parity + 1) // 2):
            strip = parity + 2 * ks
            lo0 = strip * w
            hi0 = min(lo0 + w, ny if by_rows else nx)
            span = hi0 - lo0
            for kc in range(span * (nx if by_rows else ny)):
                if by_rows:
                    cx = kc % nx
                    cy = lo0 + kc // nx
                else:
                    cx = lo0 + kc % span
                    cy = kc // span
                c = cx + nx * cy
                b_end = cell_start[c + 1]
                # the rest of the own cell and the cell to the right are contiguous
                same_hi = cell_start[c + 2] if cx + 1 < nx else b_end
                if cy + 1 < ny:
                    up_lo = cell_start[max(cx - 1, 0) + nx * (cy + 1)]
                    up_hi = cell_start[min(cx + 1, nx - 1) + nx * (cy + 1) + 1]
                else:
                    up_lo = 0
                    up_hi = 0
                for ka in range(cell_start[c], b_end):
                    i = cell_bodies[ka]
                    if not active[i]:
                        continue
                    xi_ = x[i]
                    yi_ = y[i]
                    ri = radius[i]
                    ai = half_length[i]
                    inv_mi = inv_mass[i]
                    ex = axis_x[i]
                    ey = axis_y[i]
                    p0x = xi_ - ex
                    p0y = yi_ - ey
                    p1x = xi_ + ex
                    p1y = yi_ + ey
                    ext_i = ai + ri
                    ui = u[i]
                    vi = v[i]
                    wi = omega[i]
                    fx = 0.0
                    fy = 0.0
                    tq = 0.0
                    nh = new_count[i]
                    mov = max_overlap[i]
                    for part in range(2):
                        lo = ka + 1 if part == 0 else up_lo
                        hi = same_hi if part == 0 else up_hi
                        for kk in range(lo, hi):
                            j = cell_bodies[kk]
                            if not active[j]:
                                continue
                            xj_ = x[j]
                            yj_ = y[j]
                            dxc = xj_ - xi_
                            dyc = yj_ - yi_
                            rj = radius[j]
                            aj = half_length[j]
                            reach = ext_i + aj + rj
                            if dxc * dxc + dyc * dyc >= reach * reach:
                                continue
                            if ai == 0.0 and aj == 0.0:  # two discs: the centres
                                pix = xi_
                                piy = yi_
                                dx = dxc
                                dy = dyc
                            else:
                                exj = axis_x[j]
                                eyj = axis_y[j]
                                q0x = xj_ - exj
                                q0y = yj_ - eyj
                                q1x = xj_ + exj
                                q1y = yj_ + eyj
                                s, t = closest_points(p0x, p0y, p1x, p1y, q0x, q0y, q1x, q1y)
                                pix = p0x + s * (p1x - p0x)
                                piy = p0y + s * (p1y - p0y)
                                dx = (q0x + t * (q1x - q0x)) - pix
                                dy = (q0y + t * (q1y - q0y)) - piy
                            rr = ri + rj
                            d2 = dx * dx + dy * dy
                            if d2 >= rr * rr:
                                continue
                            dist = math.sqrt(d2)
                            if dist > 1e-12 * rr:
                                inv_d = 1.0 / dist
                                nnx = dx * inv_d
                                nny = dy * inv_d
                            else:  # segments cross: push along the centre line
                                dc = math.sqrt(dxc * dxc + dyc * dyc)
                                if dc > 0.0:
                                    nnx = dxc / dc
                                    nny = dyc / dc
                                else:
                                    nnx = 1.0
                                    nny = 0.0
                            overlap = rr - dist
                            ccx = pix + nnx * (ri - 0.5 * overlap)
                            ccy = piy + nny * (ri - 0.5 * overlap)
                            rix = ccx - xi_
                            riy = ccy - yi_
                            rjx = ccx - xj_
                            rjy = ccy - yj_
                            wj = omega[j]
                            vrx = (u[j] - wj * rjy) - (ui - wi * riy)
                            vry = (v[j] + wj * rjx) - (vi + wi * rix)
                            # history: kept by the owner; the pair may have changed owner
                            hx, hy, fresh = _history(old_count, old_partner, old_disp, i, j, nh)
                            if fresh:
                                hx, hy, fresh = _history(old_count, old_partner, old_disp, j, i, 0)
                                hx = -hx
                                hy = -hy
                            cfx, cfy, fn, hx, hy = spring_dashpot(
                                overlap, nnx, nny, vrx, vry, hx, hy, inv_mi + inv_mass[j],
                                k_n, k_t, zeta, mu, dt, fresh,
                            )  # fmt: skip
                            if nh < n_slots:
                                new_partner[i, nh] = j
                                new_disp[i, nh, 0] = hx
                                new_disp[i, nh, 1] = hy
                                nh += 1
                            else:
                                overflow[i] = 1
                            fx += cfx
                            fy += cfy
                            tq += rix * cfy - riy * cfx
                            force[j, 0] -= cfx
                            force[j, 1] -= cfy
                            torque[j] -= rjx * cfy - rjy * cfx
                            rmin = min(ri, rj)
                            if overlap > mov * rmin:
                                mov = overlap / rmin
                            if overlap > max_overlap[j] * rmin:
                                max_overlap[j] = overlap / rmin
                    force[i, 0] += fx
                    force[i, 1] += fy
                    torque[i] += tq
                    new_count[i] = nh
                    max_overlap[i] = mov
