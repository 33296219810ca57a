"""Compiled kernels of the DEM sub-step loop (numba), by concern.

========================  ==================================================================
``bundles``               argument bundles (flat NamedTuples), codes, rows of ``Bodies.f``
``law``                   the contact force law (:func:`spring_dashpot`)
``geometry``              closest points of two segments, capsule ends
``neighbours``            cell list, pair list, pair history
``fixed``                 contacts with walls and structure edges (one ``_fixed_contact``)
``pairs``                 body-body contacts, each pair once
``motion``                semi-implicit Euler, bed friction, exits
``bookkeeping``           impact events, target sums, first body in error
``order``                 renumbering of the bodies in cell order
``substeps``              the sub-step loop :func:`run_substeps`
``clusters``              travel bounds, contact clusters of a flow step, their sub-steps
``groups``                sub-steps per group of clusters, one step for the other bodies
========================  ==================================================================

The physics is described in :mod:`flotsim.dem.contacts` (contact detection and force law)
and :mod:`flotsim.dem.integrator` (time integration, bed friction, exits, impact events).
Every parallel kernel has a serial twin (``*_serial``) used below
:data:`flotsim.dem.integrator.SERIAL_BELOW` bodies; both give the same results.  The Numba
cache is keyed by a hash of the kernel sources (:mod:`flotsim._jit`), so kernels inlined from
another file of this package never run stale.
"""

from flotsim.dem.kernels.bookkeeping import bookkeeping, first_bad
from flotsim.dem.kernels.bundles import (
    CHUNK,
    EDGE_PARTNER_BASE,
    N_BODY_ROWS,
    N_WALL_TARGETS,
    WALL_PARTNER_BASE,
    Alternates,
    Bodies,
    Capsules,
    CellList,
    ContactLaw,
    EdgeGrid,
    Events,
    History,
    Loads,
    Obstacles,
    PairList,
    StateArrays,
    Status,
    SubSteps,
    Touches,
    Work,
)
from flotsim.dem.kernels.clusters import (
    cluster_groups,
    contact_clusters,
    swept_gap,
    travel_bound,
)
from flotsim.dem.kernels.fixed import fixed_contacts, fixed_contacts_serial
from flotsim.dem.kernels.geometry import closest_points
from flotsim.dem.kernels.groups import run_clusters
from flotsim.dem.kernels.law import spring_dashpot
from flotsim.dem.kernels.motion import (
    free_step,
    integrate_and_walls,
    integrate_and_walls_serial,
    integrate_substep,
    integrate_substep_serial,
)
from flotsim.dem.kernels.neighbours import (
    build_cell_list,
    build_pair_list,
    load_pair_history,
    pair_list,
    store_pair_history,
    store_pairs,
)
from flotsim.dem.kernels.order import cell_order, gather_bodies, move_history, scatter_bodies
from flotsim.dem.kernels.pairs import pair_contacts, pair_contacts_serial
from flotsim.dem.kernels.substeps import run_substeps, run_substeps_serial

__all__ = [
    "CHUNK",
    "EDGE_PARTNER_BASE",
    "N_BODY_ROWS",
    "N_WALL_TARGETS",
    "WALL_PARTNER_BASE",
    "Alternates",
    "Bodies",
    "Capsules",
    "CellList",
    "ContactLaw",
    "EdgeGrid",
    "Events",
    "History",
    "Loads",
    "Obstacles",
    "PairList",
    "StateArrays",
    "Status",
    "SubSteps",
    "Touches",
    "Work",
    "bookkeeping",
    "build_cell_list",
    "build_pair_list",
    "cell_order",
    "closest_points",
    "cluster_groups",
    "contact_clusters",
    "first_bad",
    "fixed_contacts",
    "fixed_contacts_serial",
    "free_step",
    "gather_bodies",
    "integrate_and_walls",
    "integrate_and_walls_serial",
    "integrate_substep",
    "integrate_substep_serial",
    "load_pair_history",
    "move_history",
    "pair_contacts",
    "pair_contacts_serial",
    "pair_list",
    "run_clusters",
    "run_substeps",
    "run_substeps_serial",
    "scatter_bodies",
    "spring_dashpot",
    "store_pair_history",
    "store_pairs",
    "swept_gap",
    "travel_bound",
]
