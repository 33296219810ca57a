"""Motion of the bodies: semi-implicit Euler with Coulomb bed friction, exits through open sides.

    m dw/dt = F_contact + F_fluid + F_bed,   I domega/dt = T_contact + T_fluid + T_bed,
    w' = w + dt F / m,  x' = x + dt w'

(the scheme and the bed-friction model are described in :mod:`flotsim.dem.integrator`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from flotsim._jit import INLINE, serial_twin
from flotsim.dem.kernels.bundles import (
    CHUNK,
    OVERFLOW_HISTORY,
    OVERFLOW_TARGETS,
    ROW_BED_LOAD,
    ROW_EXIT_TIME,
    ROW_FLUID_FX,
    ROW_FLUID_FY,
    ROW_FLUID_TORQUE,
    ROW_HEADING,
    ROW_INERTIA,
    ROW_MASS,
    ROW_OMEGA,
    ROW_U,
    ROW_V,
    ROW_X,
    ROW_Y,
    SERIAL,
)
from flotsim.dem.kernels.fixed import _fixed_range

__all__ = ["euler_body", "exit_side_of", "free_step", "integrate_and_walls",
           "integrate_and_walls_serial", "integrate_substep", "integrate_substep_serial"]


@njit(**INLINE)
def euler_body(x, y, heading, u, v, omega, m, inert, fx, fy, tq, load, mu_s, mu_k, dt,
               one_dimensional):  # fmt: skip
    """w' = w + dt (F - friction) / m, x' = x + dt w' (yaw alike) of one body.

    The semi-implicit Euler step of :func:`integrate_substep` under the total force (F_x, F_y)
    and torque T (contacts and fluid), with Coulomb bed friction for a bed normal load
    ``load`` > 0 (static ``mu_s``, kinetic ``mu_k``).  In one dimension the y force, the
    torque, v and omega are taken as zero.  Returns (x, y, heading, u, v, omega) after it
    (heading wrapped into (-2 pi, 2 pi) once beyond).
    """
    if one_dimensional:
        fy = 0.0
        tq = 0.0
    ui = u
    vi = v
    if one_dimensional:
        vi = 0.0
    if load > 0.0:
        if ui == 0.0 and vi == 0.0 and math.sqrt(fx * fx + fy * fy) <= mu_s * load:
            pass  # static friction holds: stays exactly at rest
        else:
            ut = ui + dt * fx / m
            vt = vi + dt * fy / m
            speed = math.sqrt(ut * ut + vt * vt)
            dv = dt * mu_k * load / m
            if speed <= dv:
                ui = 0.0
                vi = 0.0
            else:
                scale = 1.0 - dv / speed
                ui = ut * scale
                vi = vt * scale
    else:
        ui += dt * fx / m
        vi += dt * fy / m
    w = omega
    if one_dimensional:
        w = 0.0
    else:
        if load > 0.0:
            lever = (2.0 / 3.0) * math.sqrt(2.0 * inert / m)
            if not (w == 0.0 and abs(tq) <= mu_s * load * lever):
                wt = w + dt * tq / inert
                dw = dt * mu_k * load * lever / inert
                if abs(wt) <= dw:
                    w = 0.0
                else:
                    w = wt - math.copysign(dw, wt)
        else:
            w += dt * tq / inert
    xn = x + dt * ui
    yn = y
    hn = heading
    if not one_dimensional:
        yn = y + dt * vi
        hn = heading + dt * w
        if abs(hn) > 2.0 * math.pi:
            hn -= 2.0 * math.pi * np.round(hn / (2.0 * math.pi))
    return xn, yn, hn, ui, vi, w


@njit(**INLINE)
def exit_side_of(x, y, wall_pos, wall_open):
    """The open side (0 west, 1 east, 2 south, 3 north) a centre (x, y) lies beyond, or -1."""
    if wall_open[0] and x < wall_pos[0]:
        return 0
    if wall_open[1] and x > wall_pos[1]:
        return 1
    if wall_open[2] and y < wall_pos[2]:
        return 2
    if wall_open[3] and y > wall_pos[3]:
        return 3
    return -1


@njit(**SERIAL)
def _advance_range(lo, hi, bodies, work, obstacles, law, one_dimensional, t_end, touches):
    """w' = w + dt F / m, x' = x + dt w' for lo <= i < hi (serial part of
    :func:`integrate_substep`; same returns)."""
    f = bodies.f
    x = f[ROW_X]
    y = f[ROW_Y]
    heading = f[ROW_HEADING]
    u = f[ROW_U]
    v = f[ROW_V]
    omega = f[ROW_OMEGA]
    mass = f[ROW_MASS]
    inertia = f[ROW_INERTIA]
    fluid_fx = f[ROW_FLUID_FX]
    fluid_fy = f[ROW_FLUID_FY]
    fluid_torque = f[ROW_FLUID_TORQUE]
    bed_load = f[ROW_BED_LOAD]
    exit_time = f[ROW_EXIT_TIME]
    active = bodies.active
    exit_side = bodies.exit_side
    contact_force = work.force
    contact_torque = work.torque
    max_overlap = work.max_overlap
    x_ref = work.x_ref
    y_ref = work.y_ref
    overflow = touches.overflow
    wall_pos = obstacles.wall_pos
    wall_open = obstacles.wall_open
    mu_s = law.mu_s
    mu_k = law.mu_k
    dt = law.dt
    n_hist = 0
    n_targ = 0
    n_bad = 0
    d2 = 0.0
    mov = 0.0
    for i in range(lo, hi):
        if overflow[i] == OVERFLOW_HISTORY:
            n_hist += 1
        elif overflow[i] == OVERFLOW_TARGETS:
            n_targ += 1
        mov = max(mov, max_overlap[i])
        if not active[i]:
            continue
        fx = contact_force[i, 0] + fluid_fx[i]
        fy = contact_force[i, 1] + fluid_fy[i]
        tq = contact_torque[i] + fluid_torque[i]
        xi, yi, hi_, ui, vi, wi = euler_body(x[i], y[i], heading[i], u[i], v[i], omega[i],
                                             mass[i], inertia[i], fx, fy, tq, bed_load[i],
                                             mu_s, mu_k, dt, one_dimensional)  # fmt: skip
        u[i] = ui
        x[i] = xi
        if not one_dimensional:
            v[i] = vi
            omega[i] = wi
            y[i] = yi
            heading[i] = hi_
        side = exit_side_of(x[i], y[i], wall_pos, wall_open)
        if side >= 0:
            active[i] = False
            exit_side[i] = side
            exit_time[i] = t_end
            u[i] = 0.0
            v[i] = 0.0
            omega[i] = 0.0
        elif not (
            math.isfinite(x[i]) and math.isfinite(y[i]) and math.isfinite(heading[i])
            and math.isfinite(u[i]) and math.isfinite(v[i]) and math.isfinite(omega[i])
        ):  # fmt: skip
            n_bad += 1
        else:
            dx = x[i] - x_ref[i]
            dy = y[i] - y_ref[i]
            d2 = max(d2, dx * dx + dy * dy)
    return n_hist, n_targ, n_bad, d2, mov


@njit(parallel=True, **SERIAL)
def integrate_substep(bodies, work, obstacles, law, one_dimensional, t_end, touches):
    """w' = w + dt (F - friction) / m, x' = x + dt w' for every active body (bed friction:
    w' = 0 while |F| <= mu_s N at rest, else the impulse mu_k N dt opposes the trial w).

    One semi-implicit Euler step over chunks of :data:`CHUNK` bodies (the forces are
    ``work.force``, ``work.torque`` and the fluid rows of ``bodies.f``); bodies whose centre
    crosses an open side are deactivated with exit time ``t_end`` (s).  The same pass checks
    the sub-step.

    Returns
    -------
    n_hist, n_targ, n_bad : int
        Bodies whose history slots overflowed, whose target slots overflowed
        (``touches.overflow``), and active bodies with a non-finite state after the step.
    d2 : float
        Largest squared displacement (m^2) of an active body since the cell list was built
        (``work.x_ref``, ``work.y_ref``).
    mov : float
        Largest overlap ratio of the sub-step (``work.max_overlap``).
    """
    n_hist = 0
    n_targ = 0
    n_bad = 0
    d2 = 0.0
    mov = 0.0
    n = bodies.active.shape[0]
    for c in prange((n + CHUNK - 1) // CHUNK):
        c_hist, c_targ, c_bad, c_d2, c_mov = _advance_range(
            c * CHUNK, min(n, (c + 1) * CHUNK), bodies, work, obstacles, law, one_dimensional,
            t_end, touches,
        )  # fmt: skip
        n_hist += c_hist
        n_targ += c_targ
        n_bad += c_bad
        d2 = max(d2, c_d2)
        mov = max(mov, c_mov)
    return n_hist, n_targ, n_bad, d2, mov


@njit(parallel=True, **SERIAL)
def integrate_and_walls(bodies, work, obstacles, grid, law, one_dimensional, t_end, touches,
                        old, new, touches_next):  # fmt: skip
    """(w, x) <- Euler(F, dt), then F <- F_fixed(x) of the next sub-step, body by body.

    :func:`integrate_substep`, then :func:`flotsim.dem.kernels.fixed_contacts` of the next
    sub-step, in one pass over the bodies (the wall and structure contacts of a body depend on
    it alone).

    The returns are those of :func:`integrate_substep` (the checks are of this sub-step);
    ``work.force``, ``work.torque`` and ``work.max_overlap`` are then reset and filled with
    the wall and structure contacts of the next sub-step (``old`` the history of this
    sub-step, ``new`` and ``touches_next`` other arrays than this sub-step's).
    """
    n_hist = 0
    n_targ = 0
    n_bad = 0
    d2 = 0.0
    mov = 0.0
    n = bodies.active.shape[0]
    for c in prange((n + CHUNK - 1) // CHUNK):
        lo = c * CHUNK
        hi = min(n, lo + CHUNK)
        c_hist, c_targ, c_bad, c_d2, c_mov = _advance_range(
            lo, hi, bodies, work, obstacles, law, one_dimensional, t_end, touches
        )
        n_hist += c_hist
        n_targ += c_targ
        n_bad += c_bad
        d2 = max(d2, c_d2)
        mov = max(mov, c_mov)
        _fixed_range(lo, hi, bodies, work, obstacles, grid, law, old, new, touches_next)
    return n_hist, n_targ, n_bad, d2, mov


@njit(**SERIAL)
def free_step(label, state, loads, obstacles, law, one_dimensional, dt, t_end):
    """w' = w + dt (F_fluid - friction) / m, x' = x + dt w' of every active body in no cluster.

    The bodies with ``label`` -1, which cannot touch anything during the step
    (:func:`flotsim.dem.kernels.contact_clusters`), take one step of the whole ``dt`` (s)
    under the fluid loads alone, by index in ``state`` (:class:`StateArrays`): the arithmetic
    of a call of :func:`integrate_substep` with one sub-step and no contact, so the same
    numbers.  Bodies whose centre crosses an open side are deactivated with exit time
    ``t_end``.  Returns (number of bodies with a non-finite state after the step, the first
    of them or -1).
    """
    x = state.x
    y = state.y
    heading = state.heading
    u = state.u
    v = state.v
    omega = state.omega
    active = state.active
    n_bad = 0
    first = -1
    for i in range(label.shape[0]):
        if label[i] >= 0 or not active[i]:
            continue
        xi, yi, hi_, ui, vi, wi = euler_body(
            x[i], y[i], heading[i], u[i], v[i], omega[i], state.mass[i], state.inertia[i],
            0.0 + loads.force[i, 0], 0.0 + loads.force[i, 1], 0.0 + loads.torque[i],
            loads.bed[i], law.mu_s, law.mu_k, dt, one_dimensional,
        )  # fmt: skip
        u[i] = ui
        x[i] = xi
        if not one_dimensional:
            v[i] = vi
            omega[i] = wi
            y[i] = yi
            heading[i] = hi_
        side = exit_side_of(x[i], y[i], obstacles.wall_pos, obstacles.wall_open)
        if side >= 0:
            active[i] = False
            state.exit_side[i] = side
            state.exit_time[i] = t_end
            u[i] = 0.0
            v[i] = 0.0
            omega[i] = 0.0
        elif not (
            math.isfinite(x[i]) and math.isfinite(y[i]) and math.isfinite(heading[i])
            and math.isfinite(u[i]) and math.isfinite(v[i]) and math.isfinite(omega[i])
        ):  # fmt: skip
            n_bad += 1
            if first < 0:
                first = i
    return n_bad, first


integrate_substep_serial = serial_twin(integrate_substep, "integrate_substep_serial")
integrate_and_walls_serial = serial_twin(integrate_and_walls, "integrate_and_walls_serial")
