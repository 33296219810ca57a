"""Work arrays of the DEM sub-steps, named, kept from one call of ``advance`` to the next.

The kernels (:func:`flotsim.dem.kernels.run_substeps`) allocate nothing of size N but the
cell and pair lists; the arrays they work in live here, one :class:`DemWorkspace` per
:class:`~flotsim.dem.BodyState` (held by a weak reference, so the workspace goes with its
state, and not part of the physical state: :meth:`BodyState.copy` copies no work arrays).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from flotsim.dem.kernels import N_BODY_ROWS, Alternates, Bodies, History, Work
from flotsim.dem.state import TARGET_SLOTS, BodyState

__all__ = ["DemWorkspace", "workspace_for"]


@dataclass(eq=False)
class DemWorkspace:
    """The work arrays of ``n`` bodies with ``slots`` history slots.

    Attributes
    ----------
    bodies : Bodies
        The bodies in cell order (rows ``ROW_*`` of :mod:`flotsim.dem.kernels.bundles`).
    work : Work
        Per-body work arrays.
    alt : Alternates
        The two alternating touch sets and the spare contact history.
    """

    n: int
    slots: int
    bodies: Bodies
    work: Work
    alt: Alternates

    @classmethod
    def allocate(cls, n: int, slots: int) -> DemWorkspace:
        """Zeroed work arrays for ``n`` bodies and ``slots`` history slots."""
        def ints(*shape):
            return np.zeros(shape, dtype=np.int64)

        bodies = Bodies(np.zeros((N_BODY_ROWS, n)), np.zeros(n, dtype=np.bool_), ints(n))
        work = Work(
            force=np.zeros((n, 2)), torque=np.zeros(n), max_overlap=np.zeros(n),
            axis_x=np.zeros(n), axis_y=np.zeros(n), x_ref=np.zeros(n), y_ref=np.zeros(n),
            perm=ints(n), inv=ints(n), listed=ints(n),
        )  # fmt: skip
        alt = Alternates(
            touch_count=ints(n), touch_target=ints(n, TARGET_SLOTS),
            touch_force=np.zeros((n, TARGET_SLOTS, 3)), overflow=ints(n),
            next_count=ints(n), next_target=ints(n, TARGET_SLOTS),
            next_force=np.zeros((n, TARGET_SLOTS, 3)), next_overflow=ints(n),
            spare_count=ints(n), spare_partner=ints(n, slots), spare_disp=np.zeros((n, slots, 2)),
        )  # fmt: skip
        return cls(n, slots, bodies, work, alt)

    @property
    def spare(self) -> History:
        """The spare contact history (the kernels swap it with the current one)."""
        a = self.alt
        return History(a.spare_count, a.spare_partner, a.spare_disp)

    def keep_spare(self, history: History) -> None:
        """Make ``history`` the spare (after a call that left the current history in the
        spare arrays)."""
        self.alt = self.alt._replace(spare_count=history.count, spare_partner=history.partner,
                                       spare_disp=history.disp)  # fmt: skip


_WORKSPACES: weakref.WeakKeyDictionary[BodyState, DemWorkspace] = weakref.WeakKeyDictionary()


def workspace_for(state: BodyState) -> DemWorkspace:
    """The workspace of ``state``, (re)allocated when its number of bodies or history slots
    changed."""
    n, slots = state.n, int(state.hist_partner.shape[1])
    ws = _WORKSPACES.get(state)
    if ws is None or ws.n != n or ws.slots != slots:
        ws = DemWorkspace.allocate(n, slots)
        _WORKSPACES[state] = ws
    if np.shares_memory(ws.alt.spare_partner, state.hist_partner):
        raise AssertionError("contact history aliases its spare")
    return ws
