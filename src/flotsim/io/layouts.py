"""The columns of flotsim's CSV outputs, declared once (public contract).

The writers take their headers from here (:data:`GAUGE_COLUMNS` gives ``gauges.csv`` its
header, and so on), and the documentation's output reference is generated from the same
declarations (:func:`output_reference_markdown`), together with the CF attributes of the
NetCDF variables (:data:`flotsim.io.netcdf.FIELD_VARIABLE_ATTRS`,
:data:`flotsim.io.maxima.MAXIMA_VARIABLE_ATTRS`), so a column cannot be missing from the docs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

__all__ = ["Column", "CSV_OUTPUTS", "DEBRIS_COLUMNS", "GAUGE_COLUMNS", "IMPACT_COLUMNS",
           "SUMMARY_KEYS", "STRUCTURE_BRIDGE_COLUMNS", "STRUCTURE_COLUMNS",
           "STRUCTURE_DEBRIS_COLUMNS", "TRACK_COLUMNS", "FRONT_COLUMNS", "CULVERT_COLUMNS",
           "JAM_COLUMNS",
           "header", "output_reference_markdown"]


@dataclass(frozen=True)
class Column:
    """One column of a CSV output: its name, SI unit (empty for names and flags) and
    meaning."""

    name: str
    unit: str
    meaning: str


GAUGE_COLUMNS = (
    Column("time", "s", "simulated time (every `[time] gauge_interval`)"),
    Column("gauge", "", "gauge name (`[[gauges]] name`)"),
    Column("depth", "m", "water depth"),
    Column("level", "m", "water level, absolute (bed + depth)"),
    Column("u", "m s-1", "depth-averaged velocity, x component (0 where dry)"),
    Column("v", "m s-1", "depth-averaged velocity, y component (0 where dry)"),
)

STRUCTURE_COLUMNS = (
    Column("time", "s", "simulated time"),
    Column("structure", "", "structure name"),
    Column("fx", "N", "horizontal force on the structure, x component (water and debris)"),
    Column("fy", "N", "horizontal force on the structure, y component (water and debris)"),
)

#: the column ``structure_forces.csv`` adds in a case with bridges (after ``fy``)
STRUCTURE_BRIDGE_COLUMNS = (
    Column("fz", "N", "vertical force of the water on a bridge deck, upwards (uplift: the "
                      "buoyancy of its submerged part); 0 for the other structures"),
)

#: the columns ``structure_forces.csv`` adds in a case with debris
STRUCTURE_DEBRIS_COLUMNS = (
    Column("fx_fluid", "N", "force of the water, x component"),
    Column("fy_fluid", "N", "force of the water, y component"),
    Column("fx_debris", "N", "force of the bodies in contact, x component"),
    Column("fy_debris", "N", "force of the bodies in contact, y component"),
)

DEBRIS_COLUMNS = (
    Column("time", "s", "simulated time"),
    Column("body", "", "body name (`[[debris]] name`)"),
    Column("x", "m", "body centre, x"),
    Column("y", "m", "body centre, y"),
    Column("heading", "degree", "heading of the log axis or box length, counter-clockwise "
                                "from +x"),
    Column("u", "m s-1", "body velocity, x component"),
    Column("v", "m s-1", "body velocity, y component"),
    Column("omega", "rad s-1", "yaw rate, counter-clockwise"),
    Column("draft", "m", "draft below the water surface"),
    Column("grounded", "", "1 while the body rests on the bed, else 0"),
)

IMPACT_COLUMNS = (
    Column("time", "s", "time the contact event began (its first touching sub-step)"),
    Column("body", "", "body name"),
    Column("target", "", "what it struck: a structure's name or a side (`wall_west`, "
                         "`wall_east`, `wall_south`, `wall_north`)"),
    Column("normal_force", "N", "peak normal contact force of the event"),
    Column("impulse", "N s", "normal impulse of the whole event"),
    Column("contact_stiffness", "N m-1", "the normal stiffness k of that contact; an "
                                         "undamped impact at speed v peaks at v √(k m)"),
)

CULVERT_COLUMNS = (
    Column("time", "s", "simulated time (every `[time] gauge_interval`)"),
    Column("culvert", "", "culvert name (`[[culverts]] name`)"),
    Column("discharge", "m3 s-1", "discharge of the step ending there, inlet to outlet "
                                  "(negative: reverse flow)"),
    Column("headwater", "m", "level of the inlet cells, absolute"),
    Column("tailwater", "m", "level of the outlet cells, absolute"),
    Column("control", "", "`inlet` or `outlet` (the HDS-5 control that set the discharge), "
                          "`none` when nothing flowed"),
    Column("blocked_fraction", "", "blocked fraction of the inlet area (fixed `blockage` and "
                                   "bodies at the inlet together)"),
)

JAM_COLUMNS = (
    Column("time", "s", "simulated time (every `fields.nc` interval)"),
    Column("structure", "", "structure name, rack name (its bars together), bridge name (its "
                            "deck and its piers together; each pier also has its own row) or "
                            "culvert name"),
    Column("kind", "", "`structure`, `rack`, `bridge` or `culvert`"),
    Column("bodies", "", "bodies held: slow (below 0.05 m/s) and in contact with it or with a "
                         "held body (at a culvert: those blocking its inlet)"),
    Column("plan_area", "m2", "their footprints' total plan area"),
    Column("frontal_area", "m2", "their total area facing the flow (width across the local "
                                 "flow times draft)"),
    Column("blocked_fraction", "", "blocked fraction of the opening: a rack's clear gaps, a "
                                   "bridge's span below the soffit (bodies held at its deck "
                                   "or piers), a culvert's inlet area (empty for a plain "
                                   "structure)"),
    Column("fx", "N", "force of the bodies in contact on it, x component (mean over the last "
                      "step)"),
    Column("fy", "N", "force of the bodies in contact on it, y component"),
)

#: ``flotsim track``'s trajectory file
TRACK_COLUMNS = (
    Column("time", "s", "frame index / fps, counted from the first frame of the video"),
    Column("body", "", "body name: its colour (`red`), or `red-1`, `red-2`, ... for several "
                       "bodies of one colour, numbered by initial x along the flume"),
    Column("x", "m", "floor position of the body, x (the calibration's flume coordinates; "
                     "empty in a long gap)"),
    Column("y", "m", "floor position of the body, y"),
    Column("yaw", "degree", "direction of the body's long axis, counter-clockwise from +x, "
                            "unwrapped over time (empty for a blob that is not elongated)"),
    Column("detected", "", "1 when the body was found in the frame; 0 when not (a short gap "
                           "is filled by linear interpolation)"),
    Column("camera", "", "the camera that saw the body (the calibration's `camera`); empty "
                         "without a position"),
)

#: ``flotsim track-front``'s bore front
FRONT_COLUMNS = (
    Column("time", "s", "frame index / fps, counted from the first frame of the video"),
    Column("x_front", "m", "the wet/dry front along the flume: where the wet share of the "
                           "floor falls through one half (empty: all dry, or wet to the end "
                           "of the view)"),
)

#: the top-level keys of ``summary.json`` (nested tables are described in their meaning)
SUMMARY_KEYS = (
    Column("case", "", "the case's name"),
    Column("status", "", "`completed`, `interrupted`, `blew up` or `failed`"),
    Column("mode", "", "`flotsim drift` only: one-way on a stored flow"),
    Column("flow_file", "", "`flotsim drift` only: the stored flow the bodies moved through"),
    Column("error", "", "the blow-up or write error, when there was one"),
    Column("interruption", "", "the signal that stopped the run, when it was interrupted"),
    Column("dimensions", "", "1 or 2"),
    Column("grid", "", "`nx`, `ny` (cells) and `cell_size` (m)"),
    Column("cells", "", "number of cells"),
    Column("crs", "", "the case's coordinate reference system (GIS cases)"),
    Column("steps", "", "time steps taken"),
    Column("redone_steps", "", "`ctu` steps redone as two half steps (0 for other schemes)"),
    Column("simulated_time", "s", "time reached"),
    Column("wall_seconds", "s", "wall time of the run loop"),
    Column("compile_ahead_seconds", "s", "kernels compiled ahead by a cold run (0 when cached)"),
    Column("cell_updates_per_second", "s-1", "cells × steps / wall_seconds"),
    Column("min_time_step", "s", "smallest stable (CFL) step, before shortening to outputs"),
    Column("max_time_step", "s", "largest stable (CFL) step"),
    Column("min_step_taken", "s", "smallest step taken, shortened ones included"),
    Column("initial_volume", "m3", "water volume at the start (m² in 1D, per metre of width)"),
    Column("final_volume", "m3", "water volume at the end"),
    Column("boundary_outflow_volume", "m3", "net volume that left through the sides"),
    Column("clipped_volume", "m3", "volume added by clipping negative depths (round-off)"),
    Column("relative_mass_error", "", "(final − initial + outflow) / initial volume"),
    Column("hot_start", "", "a hot start's file, time and the volume (m3) the interpolation "
                            "changed"),
    Column("numba_threads", "", "`adaptive`, `max_threads`, `changes` and "
                                "`wall_seconds_by_threads`: the threads the run held"),
    Column("parallel", "", "under MPI: process grid, load balance, halo, processes, threads"),
    Column("impulse_on_bridges", "N s", "cases with `[[bridges]]` and no debris: [x, y] "
                                        "impulse of the water on the bridge decks over the "
                                        "run (with debris: in `debris_momentum_ledger`)"),
    Column("bodies", "", "number of bodies at the start"),
    Column("bodies_in_domain", "", "bodies still in the domain at the end"),
    Column("bodies_removed", "", "bodies that left through open sides"),
    Column("debris_two_way", "", "whether the bodies acted on the flow"),
    Column("debris_force_model", "", "`pressure` or `drag`"),
    Column("debris_contact_stiffness", "", "the global contact stiffness (N m-1), where it "
                                           "came from, and the range of the bodies' own"),
    Column("debris_impacts", "", "rows of impacts.csv"),
    Column("debris_impulse_to_flow", "N s", "[x, y] impulse the bodies gave the flow"),
    Column("debris_unbalanced_impulse", "N s", "[x, y] exchange residual"),
    Column("debris_relative_momentum_imbalance", "", "exchange residual over the exchanged "
                                                     "impulse"),
    Column("debris_momentum_ledger", "N s", "the terms that close the flow–body and the "
                                            "bodies' momentum balances, [x, y] each"),
    Column("debris_sleeping_body_steps", "", "body steps that skipped the exchange"),
    Column("debris_frozen_body_steps", "", "body steps held still in a frozen jam (cases "
                                           "with racks or bridges)"),
    Column("debris_jam_freezes", "", "times a jam froze"),
    Column("debris_jam_wakes", "", "times a frozen jam woke"),
    Column("debris_phase_seconds", "s", "wall time of flow, forces, counter_forces and dem"),
    Column("dem_substeps", "", "DEM sub-steps taken"),
    Column("dem_contact_steps", "", "flow steps with a contact"),
    Column("dem_max_substeps_per_step", "", "largest number of sub-steps in one flow step"),
    Column("max_overlap_ratio", "", "largest contact overlap over the body's radius"),
    Column("culverts", "", "cases with culverts: `count`, `volume_carried` (m3) and "
                           "`impulse_through_culverts` (N s, [x, y])"),
)

#: every CSV output: (file, when it is written, columns)
CSV_OUTPUTS: tuple[tuple[str, str, Sequence[Column]], ...] = (
    ("gauges.csv", "cases with `[[gauges]]`; long format, one row per gauge and time",
     GAUGE_COLUMNS),
    ("structure_forces.csv", "cases with `[[structures]]` or `[[bridges]]` (a row per "
     "structure, then per bridge deck; piers are structures); `fz` only with bridges, the "
     "four `_fluid`/`_debris` columns only with debris",
     STRUCTURE_COLUMNS + STRUCTURE_BRIDGE_COLUMNS + STRUCTURE_DEBRIS_COLUMNS),
    ("debris.csv", "cases with debris; rows while the body is in the domain",
     DEBRIS_COLUMNS),
    ("impacts.csv", "cases with debris; one row per contact event of a body with a wall "
     "or a structure", IMPACT_COLUMNS),
    ("culverts.csv", "cases with `[[culverts]]`; one row per culvert and time",
     CULVERT_COLUMNS),
    ("jams.csv", "cases with debris and structures, racks, bridges or culverts; one row per "
     "structure (each rack one row), bridge, culvert and `fields.nc` time", JAM_COLUMNS),
    ("TRAJ.csv", "written by `flotsim track`; one row per body and video frame", TRACK_COLUMNS),
    ("front.csv", "written by `flotsim track-front`; one row per video frame", FRONT_COLUMNS),
)


def header(columns: Sequence[Column]) -> list[str]:
    """The header row of a CSV output: its column names, in order."""
    return [c.name for c in columns]


def _variables_table(attrs: Mapping[str, Mapping[str, str]], dims: str) -> list[str]:
    lines = ["| variable | dims | units | long_name | standard_name |",
             "|---|---|---|---|---|"]
    for name, a in attrs.items():
        lines.append(f"| `{name}` | {dims} | {a.get('units', '')} | {a.get('long_name', '')} | "
                     f"{a.get('standard_name', '')} |")
    return lines


def output_reference_markdown() -> str:
    """The output reference as MyST Markdown: every CSV column and NetCDF variable."""
    from flotsim.io.maxima import MAXIMA_VARIABLE_ATTRS
    from flotsim.io.netcdf import BODY_VARIABLE_ATTRS, CONSERVED_SCALAR_ATTRS, FIELD_VARIABLE_ATTRS

    lines = ["# Output reference", "",
             "Generated from the declarations the writers use (`flotsim.io.layouts`, and the "
             "CF attributes of `flotsim.io.netcdf` and `flotsim.io.maxima`) when the "
             "documentation is built. What each file is for, and how output times work, is "
             "in the [user guide](/guide/outputs.md).", ""]
    for name, when, columns in CSV_OUTPUTS:
        lines += [f"## `{name}`", "", when[0].upper() + when[1:] + ".", "",
                  "| column | unit | meaning |", "|---|---|---|"]
        lines += [f"| `{c.name}` | {c.unit} | {c.meaning} |" for c in columns]
        lines.append("")
    lines += ["## `fields.nc`", "",
              "NetCDF4, CF-1.8, float64; dims `(time, y, x)` (1D: `(time, x)`), cell-centre "
              "coordinates `x`, `y` (m) and `time` (s). With debris also the bodies: "
              "`body` (names) and `body_<key>` on `(time, body)`, static `body_<key>` on "
              "`(body,)`.", ""]
    fields = {k: v for k, v in FIELD_VARIABLE_ATTRS.items() if k != "bed"}
    lines += _variables_table({"bed": FIELD_VARIABLE_ATTRS["bed"]}, "(y, x)")
    lines += _variables_table(fields, "(time, y, x)")[2:]
    lines += _variables_table(CONSERVED_SCALAR_ATTRS, "(time,)")[2:]
    lines += ["", "`hu`, `hv`, `steps` and `wave_speed_ratio` are written only with "
              "`[output] conserved = true`, which also stores `level` relative to the model's "
              "datum with a CF `add_offset` (decoded by xarray, GDAL and QGIS).", ""]
    lines += ["Body variables (`body_` + name):", ""]
    lines += _variables_table(BODY_VARIABLE_ATTRS, "(time, body) or (body,)")
    lines += ["", "## `maxima.nc`", "",
              "Written once at the end of the run (also after a blow-up), to a temporary name "
              "then renamed; on `(y, x)` (1D: `(x,)`), with `bed` and the coordinates as in "
              "`fields.nc`; global attribute `arrival_depth` (m).", ""]
    lines += _variables_table(MAXIMA_VARIABLE_ATTRS, "(y, x)")
    lines += ["", "## `summary.json`", "",
              "Written at the end of the run, and after a blow-up, an interruption or a write "
              "error (with `status` and `error` saying which).", "",
              "| key | unit | meaning |", "|---|---|---|"]
    lines += [f"| `{c.name}` | {c.unit} | {c.meaning} |" for c in SUMMARY_KEYS]
    lines.append("")
    return "\n".join(lines)
