"""Frozen jams: bodies held at rest against a rack or a bridge are taken out of the DEM.

A jam at rest is quasi-static: the flow presses it onto the structure, the structure pushes
back, and nothing moves.  Sub-stepping it anyway costs the sub-steps of its stiffest contact
(hundreds per flow step for a dense jam) to compute a force that the balance of the cluster
gives directly.  So a held cluster is *frozen*, as rigid-body engines put islands of bodies at
rest to sleep (Box2D's ``b2_timeToSleep``, ``b2_linearSleepTolerance``; Bullet's
deactivation), with the force on the structure from the cluster's balance, as quasi-static
jam models do (the jam force equals the flow force on the accumulation, e.g. Schmocker &
Hager 2013, Schalko et al. 2019).

**Freezing.**  At the end of a step, a contact cluster of the DEM (the bodies that may
touch each other in the next step: :func:`flotsim.dem.kernels.contact_clusters`, with the
travel bounds and margin of :func:`flotsim.dem.advance`) is frozen, whole, when

* every member has drifted less than :data:`FREEZE_DRIFT` (``|c - c_a| + R |heading -
  heading_a|`` from where its rest began) for at least :data:`FREEZE_TIME` s, and is afloat
  (no bed load: bed friction would share the load);
* it touches a *holding* structure (a rack's bar, a bridge's pier or deck) and the
  obstacles it touches took a normal load in the step.

Freezing the DEM's cluster whole (bodies near it but not touching included) means the next
step's clusters do not wake it at once.  The rest is tested on the drift, not on the
velocity, which the contact oscillations of a stiff DEM jam keep at a few cm/s while the
jam stands.  The frozen cluster's velocities are set to zero (their momentum ``sum m w``
goes to the obstacles it touches, in the step's contact forces: the momentum ledger stays
closed) and its net fluid force ``F_0 = sum f_i`` is kept.

**While frozen** the members keep their position, contact history and open contacts, and
still receive the flow force and give its opposite to the flow (two-way coupling, so the
backwater stays), but the DEM neither sub-steps nor steps them, and their contacts set no
sub-step (``flotsim.dem.advance(..., frozen=...)``).  Their momentum does not change, so the
obstacles take the whole fluid force of the cluster:

    F_obstacle,t = alpha_t sum_(i in jam) f_i,   sum_t alpha_t = 1,

split over the obstacles ``t`` (walls and structures) it touches in proportion to the normal
contact load each took from it in the step it froze (each obstacle's normal load shared
among the clusters touching it by their contact counts).  That force enters the step's
contact forces (``structure_forces.csv`` ``_debris`` columns, ``jams.csv``) and the ledger's
``obstacle_contact_impulse_on_bodies``.

**Waking.**  A frozen cluster wakes (rejoins the DEM with zero velocities and its stored
contacts) when

* its net fluid force changes by more than :data:`FORCE_CHANGE` of ``|F_0|``,
  ``|F - F_0| > FORCE_CHANGE |F_0|`` (the flow turns, or it no longer pushes the jam onto the
  structure the way it did, or a rising flow presses harder);
* a member grounds (a bed load appears);
* an awake body may touch it within the step (it shares a contact cluster of the DEM with
  an awake body: a body hitting the jam).

A woken cluster must rest :data:`FREEZE_TIME` s again before it freezes again.  A frozen
jam under a bridge deck does not see the soffit's contact come and go with the level; the
force test wakes it when the level changes its flow force.  Freezing acts
only on cases with racks or bridges and ``debris_model.freeze_jams`` (default true); other
runs are untouched, bit for bit.  An open contact of a frozen body keeps its start, peak and
impulse of the sub-stepped part (``impacts.csv``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from flotsim.dem.integrator import TRAVEL_SAFETY
from flotsim.dem.kernels import (
    EDGE_PARTNER_BASE,
    N_WALL_TARGETS,
    WALL_PARTNER_BASE,
    Capsules,
    contact_clusters,
    travel_bound,
)

__all__ = ["FORCE_CHANGE", "FREEZE_DRIFT", "FREEZE_TIME", "JamFreezer"]

#: drift (m) a body's capsule may make while it rests: a mean speed below 0.01 m/s over
#: FREEZE_TIME (Box2D's linear sleep tolerance), tested on the displacement rather than the
#: velocity, which the contact oscillations of a stiff DEM jam keep at a few cm/s
FREEZE_DRIFT = 0.005
#: time (s) a cluster must rest before it freezes (Box2D's ``b2_timeToSleep``)
FREEZE_TIME = 0.5
#: relative change of a frozen cluster's net fluid force that wakes it
FORCE_CHANGE = 0.25


def _targets(partner: NDArray[np.int64], edge_structure: NDArray[np.int64]
             ) -> NDArray[np.int64]:
    """The obstacle target (walls 0-3, then ``N_WALL_TARGETS`` + structure) of each contact
    partner id (< 0), shape of ``partner``."""
    wall = (WALL_PARTNER_BASE - partner) // 2
    edge = np.maximum(EDGE_PARTNER_BASE - partner, 0)
    return np.where(partner <= EDGE_PARTNER_BASE, N_WALL_TARGETS + edge_structure[edge], wall)


class JamFreezer:
    """Which bodies are frozen in jams, and the load their clusters put on the obstacles
    (module docstring).  Part of :class:`flotsim.coupling.model.CoupledModel`.

    Parameters
    ----------
    n_bodies : int
    holding : ndarray of bool, shape (n_structures,)
        The structures that hold jams (a rack's bars, a bridge's piers and deck).
    structures : flotsim.dem.Structures
        The bodies' obstacles (their edges' structures and bounding boxes).
    walls : flotsim.dem.Walls
        The domain's sides.
    """

    def __init__(self, n_bodies: int, holding: NDArray[np.bool_], structures, walls):
        self.holding = np.asarray(holding, dtype=np.bool_)
        self.edge_structure = np.asarray(structures.edge_structure, dtype=np.int64)
        self.boxes = np.ascontiguousarray(structures.boxes, dtype=np.float64)
        self.wall_pos = np.asarray(walls.position, dtype=np.float64)
        self.wall_closed = np.asarray(walls.closed, dtype=np.bool_)
        #: frozen bodies
        self.frozen = np.zeros(n_bodies, dtype=np.bool_)
        #: each frozen body's cluster (the smallest member's index), -1 elsewhere
        self.jam = np.full(n_bodies, -1, dtype=np.int64)
        #: simulated time (s) each body has stayed within FREEZE_DRIFT of its anchor
        self.rest = np.zeros(n_bodies)
        #: where each body's rest began: x, y (m), heading (rad)
        self.anchor = np.full((n_bodies, 3), np.inf)
        #: net fluid force (N) of each cluster when it froze, by cluster index
        self.force0 = np.zeros((n_bodies, 2))
        #: the load shares: cluster, obstacle target, alpha (one row per pair)
        self.share_jam = np.zeros(0, dtype=np.int64)
        self.share_target = np.zeros(0, dtype=np.int64)
        self.share_alpha = np.zeros(0)
        self.frozen_body_steps = 0
        self.freezes = 0
        self.wakes = 0

    # ------------------------------------------------------------------ the step
    def before_step(self, force: NDArray[np.float64], bed_load: NDArray[np.float64]
                    ) -> NDArray[np.bool_]:
        """Wake the clusters the step's fluid forces release (:meth:`wake_by_forces`); the
        bodies to hold still in the DEM step (a copy, for ``advance(..., frozen=...)``)."""
        self.wake_by_forces(force, bed_load)
        return self.frozen.copy()

    def after_step(self, bodies, still: NDArray[np.bool_], force: NDArray[np.float64],
                   bed_load: NDArray[np.float64], report, dt: float) -> None:
        """After the DEM step of ``dt`` s: wake the clusters it woke, add the frozen ones'
        load to ``report``, then freeze the clusters that now qualify."""
        self.woken_in_step(still)
        self.add_load(report, force)
        self.freeze(bodies, force, bed_load, report, dt)

    def summary(self) -> dict[str, int]:
        """The figures of ``summary.json``: frozen body steps, freezes and wakes."""
        return {"debris_frozen_body_steps": self.frozen_body_steps,
                "debris_jam_freezes": self.freezes, "debris_jam_wakes": self.wakes}

    # ------------------------------------------------------------------ waking
    def _jam_forces(self, force: NDArray[np.float64]) -> NDArray[np.float64]:
        """Net fluid force (N) of each cluster, by cluster index, shape (n, 2)."""
        n = self.frozen.size
        j = self.jam[self.frozen]
        return np.column_stack([np.bincount(j, force[self.frozen, 0], minlength=n),
                                np.bincount(j, force[self.frozen, 1], minlength=n)])

    def wake(self, clusters: NDArray[np.bool_]) -> None:
        """Wake the clusters ``clusters`` ((n,) bool by cluster index)."""
        woken = self.frozen & clusters[np.maximum(self.jam, 0)]
        if not woken.any():
            return
        self.wakes += int(np.unique(self.jam[woken]).size)
        self.force0[self.jam[woken]] = 0.0
        self.frozen[woken] = False
        self.jam[woken] = -1
        self.rest[woken] = 0.0
        self.anchor[woken] = np.inf  # anchored again after the step
        keep = ~clusters[self.share_jam]
        self.share_jam = self.share_jam[keep]
        self.share_target = self.share_target[keep]
        self.share_alpha = self.share_alpha[keep]

    def wake_by_forces(self, force: NDArray[np.float64], bed_load: NDArray[np.float64]
                       ) -> None:
        """Wake the clusters whose net fluid force ``force`` (N, (n, 2)) moved more than
        :data:`FORCE_CHANGE` of ``|F_0|`` away from ``F_0``, or with a grounded member
        (``bed_load`` > 0, N)."""
        if not self.frozen.any():
            return
        change = np.hypot(*(self._jam_forces(force) - self.force0).T)
        bad = change > FORCE_CHANGE * np.hypot(*self.force0.T)
        grounded = self.frozen & (bed_load > 0.0)
        bad[self.jam[grounded]] = True
        self.wake(bad)

    def woken_in_step(self, still: NDArray[np.bool_]) -> None:
        """Wake the whole clusters of the bodies the DEM woke (frozen but not ``still``)."""
        gone = self.frozen & ~still
        if gone.any():
            clusters = np.zeros(self.frozen.size, dtype=np.bool_)
            clusters[self.jam[gone]] = True
            self.wake(clusters)

    # ------------------------------------------------------------------ the load
    def add_load(self, report, force: NDArray[np.float64]) -> None:
        """Add the frozen clusters' load ``alpha_t sum f_i`` (N) to the step's mean contact
        forces of ``report`` (normal column: its magnitude), in place."""
        if not self.frozen.any():
            return
        self.frozen_body_steps += int(np.count_nonzero(self.frozen))
        self._add(report, self._jam_forces(force))

    def _add(self, report, per_jam: NDArray[np.float64]) -> None:
        """Add ``alpha_t F_c`` of the clusters' forces ``per_jam`` (N, (n, 2)) to ``report``."""
        f = per_jam[self.share_jam] * self.share_alpha[:, None]
        load = np.zeros((N_WALL_TARGETS + report.structure_force.shape[0], 3))
        np.add.at(load[:, 0], self.share_target, np.hypot(f[:, 0], f[:, 1]))
        np.add.at(load[:, 1], self.share_target, f[:, 0])
        np.add.at(load[:, 2], self.share_target, f[:, 1])
        report.wall_force += load[:N_WALL_TARGETS]
        report.structure_force += load[N_WALL_TARGETS:]

    # ------------------------------------------------------------------ freezing
    def freeze(self, bodies, force: NDArray[np.float64], bed_load: NDArray[np.float64],
               report, dt: float) -> None:
        """After a step of ``dt`` s: update the rest times and freeze the clusters that
        qualify (module docstring); their stopped momentum goes into ``report``'s contact
        forces."""
        awake = bodies.active & ~self.frozen
        if not awake.any():
            return
        moved = awake & (self._drift(bodies) > FREEZE_DRIFT)
        self._anchor(bodies, moved)
        self.rest[awake & ~moved] += dt
        ready = awake & (self.rest >= FREEZE_TIME) & (bed_load <= 0.0)
        if not ready.any():
            return
        n = bodies.n
        lab = self._clusters(bodies, force, dt)
        lab = np.where(lab >= 0, lab, n)  # slot n: in no cluster
        bad = np.zeros(n + 1, dtype=np.bool_)
        bad[lab[bodies.active & ~ready]] = True  # a cluster freezes whole or not at all
        bad[n] = True
        used = np.arange(bodies.hist_partner.shape[1])[None, :] < bodies.hist_count[:, None]
        owner = np.broadcast_to(np.arange(n)[:, None], used.shape)[used]
        partner = bodies.hist_partner[used]
        obstacle = partner < 0
        target = _targets(partner[obstacle], self.edge_structure)
        comp = lab[owner[obstacle]]
        is_holding = target >= N_WALL_TARGETS
        holds = np.zeros(n + 1, dtype=np.bool_)
        np.logical_or.at(holds, comp[is_holding],
                         self.holding[target[is_holding] - N_WALL_TARGETS])
        mine = ~bad[comp]
        alpha_c, alpha_t, alpha = _shares(comp[mine], target[mine], target, report,
                                          N_WALL_TARGETS + self.holding.size)
        loaded = np.zeros(n + 1, dtype=np.bool_)
        loaded[alpha_c] = True
        good = holds & ~bad & loaded
        members = ready & good[lab]
        if not members.any():
            return
        keep = good[alpha_c]
        self._start(bodies, members, lab, force, alpha_c[keep], alpha_t[keep], alpha[keep],
                    report, dt)

    def _drift(self, bodies) -> NDArray[np.float64]:
        """How far (m) a point of each body's capsule has moved from its anchor,
        ``|c - c_a| + R |heading - heading_a|`` (``R`` half length plus radius)."""
        a = self.anchor
        turn = np.angle(np.exp(1j * (bodies.heading - np.where(np.isfinite(a[:, 2]),
                                                               a[:, 2], 0.0))))
        drift = (np.hypot(bodies.x - a[:, 0], bodies.y - a[:, 1])
                 + (bodies.half_length + bodies.radius) * np.abs(turn))
        return np.where(np.isfinite(a[:, 0]), drift, np.inf)

    def _anchor(self, bodies, which: NDArray[np.bool_]) -> None:
        """Anchor the bodies ``which`` where they are now, their rest time 0."""
        self.anchor[which] = np.column_stack([bodies.x, bodies.y, bodies.heading])[which]
        self.rest[which] = 0.0

    def _clusters(self, bodies, force: NDArray[np.float64], dt: float) -> NDArray[np.int64]:
        """The DEM's contact clusters of a step of ``dt`` s from the current state
        (:func:`flotsim.dem.kernels.contact_clusters`, with the travel bounds and margin of
        :func:`flotsim.dem.advance`), frozen bodies included: the bodies that may touch each
        other, labelled by their smallest member (-1: in no cluster).  A cluster freezes
        whole, so that the next step's clusters do not wake it at once."""
        reach = bodies.half_length + bodies.radius
        caps = Capsules(bodies.x, bodies.y, reach, bodies.heading, bodies.half_length,
                        bodies.radius, bodies.axis_offset, bodies.active)
        move = travel_bound(bodies.u, bodies.v, bodies.omega, np.ascontiguousarray(force),
                            bodies.mass, reach, bodies.active, float(dt), TRAVEL_SAFETY)
        label = np.empty(bodies.n, dtype=np.int64)
        contact_clusters(caps, move, self.wall_pos, self.wall_closed, self.boxes,
                         0.05 * float(np.min(bodies.radius)), bodies.hist_count,
                         bodies.hist_partner, bodies.event_count, label)
        return label

    def _start(self, bodies, members, lab, force, jam, target, alpha, report, dt) -> None:
        """Freeze ``members`` (clusters ``lab``) with their load shares; their momentum
        ``sum m w`` goes to the obstacles as a mean force over the step."""
        n = bodies.n
        j = lab[members]
        p = np.zeros((n + 1, 2))
        np.add.at(p, j, np.column_stack([bodies.mass[members] * bodies.u[members],
                                         bodies.mass[members] * bodies.v[members]]))
        f = np.zeros((n + 1, 2))
        np.add.at(f, j, force[members])
        saved = (self.share_jam, self.share_target, self.share_alpha)
        self.share_jam, self.share_target, self.share_alpha = jam, target, alpha
        self._add(report, p[:n] / dt)
        self.share_jam = np.r_[saved[0], jam]
        self.share_target = np.r_[saved[1], target]
        self.share_alpha = np.r_[saved[2], alpha]
        roots = np.unique(j)
        self.force0[roots] = f[roots]
        self.freezes += roots.size
        self.frozen[members] = True
        self.jam[members] = j
        bodies.u[members] = 0.0
        bodies.v[members] = 0.0
        bodies.omega[members] = 0.0


def _shares(comp: NDArray[np.int64], target: NDArray[np.int64], every: NDArray[np.int64],
            report, n_targets: int
            ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
    """The load shares of the clusters touching obstacles: for each (cluster ``comp``,
    target) pair, ``alpha = w / sum_t w`` with ``w = N_t n_ct / n_t`` (``N_t`` the target's
    normal load in the step, ``n_ct`` the cluster's contacts with it, ``n_t`` every body's:
    ``every`` lists the targets of all the obstacle contacts).

    Returns the pairs' clusters, targets and alphas (pairs of clusters with no load left out).
    """
    if comp.size == 0:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, np.zeros(0)
    normal = np.r_[report.wall_force[:, 0], report.structure_force[:, 0]]
    key = comp * n_targets + target
    pairs, n_ct = np.unique(key, return_counts=True)
    c, t = pairs // n_targets, pairs % n_targets
    n_t = np.bincount(every, minlength=n_targets)
    w = normal[t] * n_ct / n_t[t]
    total = np.zeros(int(c.max()) + 1)
    np.add.at(total, c, w)
    ok = total[c] > 0.0
    return c[ok], t[ok], w[ok] / total[c[ok]]
