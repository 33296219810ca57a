"""``maxima.nc``: per-cell maxima and arrival times of a run (public contract).

Layout (2D run; a 1D run has the same variables on ``(x,)``), CF-1.8, float64:

=======================  ========  ==========  =================================================
variable                 dims      units       meaning
=======================  ========  ==========  =================================================
``x``, ``y``             (x,) (y,) m           cell centres, as in ``fields.nc``
``bed``                  (y, x)    m           bed elevation
``max_depth``            (y, x)    m           maximum water depth over the run
``max_level``            (y, x)    m           maximum water level (bed + max_depth)
``max_speed``            (y, x)    m s-1       maximum depth-averaged speed
``max_momentum_flux``    (y, x)    m3 s-2      maximum h |u|^2
``time_of_max_depth``    (y, x)    s           time the depth came within 1e-9 m of its
                                               maximum (round-off rises do not move it;
                                               NaN where the cell stayed dry)
``arrival_time``         (y, x)    s           first time the depth exceeded the global
                                               attribute ``arrival_depth`` (m); NaN where never
=======================  ========  ==========  =================================================

The file is written once at the end of the run (also after a blow-up), to a temporary name
that is then renamed, so a ``maxima.nc`` that exists is complete.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import netCDF4
import numpy as np

from flotsim.io.netcdf import FIELD_VARIABLE_ATTRS, _attr_value

__all__ = ["MAXIMA_VARIABLE_ATTRS", "MAXIMA_VARIABLES", "write_maxima"]

#: the variables of ``maxima.nc`` (besides the coordinates and ``bed``)
MAXIMA_VARIABLES = ("max_depth", "max_level", "max_speed", "max_momentum_flux",
                    "time_of_max_depth", "arrival_time")

#: CF attributes of the variables of ``maxima.nc``.
MAXIMA_VARIABLE_ATTRS: dict[str, dict[str, str]] = {
    "max_depth": {"units": "m", "long_name": "maximum water depth",
                  "cell_methods": "time: maximum"},
    "max_level": {"units": "m", "long_name": "maximum water surface level above reference datum",
                  "standard_name": "water_surface_height_above_reference_datum",
                  "cell_methods": "time: maximum"},
    "max_speed": {"units": "m s-1", "long_name": "maximum depth-averaged speed",
                  "standard_name": "sea_water_speed", "cell_methods": "time: maximum"},
    "max_momentum_flux": {"units": "m3 s-2",
                          "long_name": "maximum momentum flux per unit width h |u|^2",
                          "cell_methods": "time: maximum"},
    "time_of_max_depth": {"units": "s", "long_name": "simulated time of the maximum depth"},
    "arrival_time": {"units": "s",
                     "long_name": "first simulated time the depth exceeded arrival_depth"},
}


def write_maxima(path: str | Path, x: np.ndarray, y: np.ndarray | None, bed: np.ndarray,
                 fields: Mapping[str, np.ndarray], attrs: Mapping[str, Any] | None = None,
                 grid_mapping: Mapping[str, Any] | None = None) -> Path:
    """Write ``maxima.nc`` atomically (a temporary file renamed at the end).

    Parameters
    ----------
    path : str or Path
        File to write (replaced if it exists).
    x : (nx,) array
        Cell-centre x coordinates (m).
    y : (ny,) array or None
        Cell-centre y coordinates (m); None for a 1D run (then every array is (nx,)).
    bed : (ny, nx) or (nx,) array
        Bed elevation (m).
    fields : mapping
        The arrays named in :data:`MAXIMA_VARIABLES`, each shaped like ``bed``.
    attrs : mapping, optional
        Extra global attributes (``title``, ``arrival_depth``, ``structures_json`` ...).
    grid_mapping : mapping, optional
        CF attributes of the case's CRS (:func:`flotsim.io.gis.grid_mapping_attrs`): written
        as the ``crs`` variable named by every field's ``grid_mapping``.

    Returns
    -------
    Path
        The file written.
    """
    from flotsim import __version__

    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    dims = ("x",) if y is None else ("y", "x")
    base = {"Conventions": "CF-1.8", "title": "flotsim maxima",
            "source": f"flotsim {__version__}"}
    with netCDF4.Dataset(tmp, mode="w", format="NETCDF4") as ds:
        for key, value in {**base, **(attrs or {})}.items():
            ds.setncattr(key, _attr_value(value))
        axes = [("x", x)] if y is None else [("y", y), ("x", x)]
        for name, values in axes:
            ds.createDimension(name, len(values))
            var = ds.createVariable(name, "f8", (name,))
            var.setncatts({"units": "m", "long_name": f"{name} coordinate of cell centre",
                           "standard_name": f"projection_{name}_coordinate",
                           "axis": name.upper()})
            var[:] = np.asarray(values, dtype=np.float64)
        var = ds.createVariable("bed", "f8", dims)
        var.setncatts(FIELD_VARIABLE_ATTRS["bed"])
        var[...] = np.asarray(bed, dtype=np.float64)
        for name in MAXIMA_VARIABLES:
            var = ds.createVariable(name, "f8", dims, fill_value=np.nan, compression="zlib",
                                    complevel=1, shuffle=True)
            var.setncatts(MAXIMA_VARIABLE_ATTRS[name])
            var[...] = np.asarray(fields[name], dtype=np.float64)
        if grid_mapping and y is not None:
            from flotsim.io.netcdf import write_grid_mapping

            write_grid_mapping(ds, grid_mapping, ["bed", *MAXIMA_VARIABLES])
    os.replace(tmp, path)
    return path
