"""Exact and reference solutions of the shallow-water equations, for validation.

All functions take and return NumPy arrays (inputs broadcast against each other), use SI
units, and take gravity as the keyword ``g`` (default 9.81 m/s^2).

Dam breaks on a flat bed (:mod:`flotsim.analytic.dambreak`)
    :func:`ritter` (dry bed), :func:`stoker` and :func:`stoker_middle_state` (wet bed).
Thacker's oscillations in a paraboloid bowl (:mod:`flotsim.analytic.thacker`)
    :func:`thacker_bed`, :func:`thacker_planar`, :func:`thacker_radial` (bed datum: bottom of
    the bowl, ``z >= 0``), with their frequencies and volume.
Steady flows over a bump (:mod:`flotsim.analytic.bump`)
    :func:`bump_bed`, :func:`bump_steady`, :func:`bump_jump_position`,
    :func:`bump_bernoulli_head`.
Uniform flow with Manning friction (:mod:`flotsim.analytic.manning`)
    :func:`manning_normal_depth`, :func:`manning_velocity`, :func:`manning_friction_slope`.
Smooth periodic simple wave (:mod:`flotsim.analytic.smooth_wave`)
    :func:`simple_wave`, :func:`smooth_initial_wave`, :func:`simple_wave_breaking_time`.
Reference data (:mod:`flotsim.analytic.reference`)
    :func:`radial_dam_break_reference`.
"""

from flotsim.analytic.bump import (
    BUMP_CASES,
    BUMP_CHANNEL_LENGTH,
    BUMP_CREST_X,
    BUMP_CREST_Z,
    bump_bed,
    bump_bernoulli_head,
    bump_jump_position,
    bump_steady,
)
from flotsim.analytic.dambreak import ritter, stoker, stoker_middle_state
from flotsim.analytic.manning import (
    manning_friction_slope,
    manning_normal_depth,
    manning_velocity,
)
from flotsim.analytic.reference import RADIAL_DAM_BREAK_COLUMNS, radial_dam_break_reference
from flotsim.analytic.smooth_wave import (
    simple_wave,
    simple_wave_breaking_time,
    smooth_initial_wave,
)
from flotsim.analytic.thacker import (
    thacker_bed,
    thacker_planar,
    thacker_planar_omega,
    thacker_radial,
    thacker_radial_omega,
    thacker_volume,
)

__all__ = [
    "BUMP_CASES",
    "BUMP_CHANNEL_LENGTH",
    "BUMP_CREST_X",
    "BUMP_CREST_Z",
    "RADIAL_DAM_BREAK_COLUMNS",
    "bump_bed",
    "bump_bernoulli_head",
    "bump_jump_position",
    "bump_steady",
    "manning_friction_slope",
    "manning_normal_depth",
    "manning_velocity",
    "radial_dam_break_reference",
    "ritter",
    "simple_wave",
    "simple_wave_breaking_time",
    "smooth_initial_wave",
    "stoker",
    "stoker_middle_state",
    "thacker_bed",
    "thacker_planar",
    "thacker_planar_omega",
    "thacker_radial",
    "thacker_radial_omega",
    "thacker_volume",
]
