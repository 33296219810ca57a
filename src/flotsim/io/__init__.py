"""Input and output files of flotsim.

* :mod:`flotsim.io.gis` -- georeferenced rasters (any GDAL format) and vector layers, CRS
  (optional extra ``flotsim[gis]``);
* :mod:`flotsim.io.export` -- GeoTIFF maps, ``debris.gpkg`` and the ParaView series of a run
  folder (optional extra ``flotsim[gis]``);
* :mod:`flotsim.io.netcdf` -- incremental CF NetCDF4 output of fields and bodies
  (``fields.nc``);
* :mod:`flotsim.io.tables` -- incremental CSV time series and the JSON run summary;
* :mod:`flotsim.io.outdir` -- creating (and safely overwriting) the output directory;
* :mod:`flotsim.io.checkpoint` -- checkpoints (``checkpoint.npz``), resume, the run lock.
"""

from __future__ import annotations

from flotsim.io.netcdf import FieldWriter
from flotsim.io.outdir import FLOTSIM_OUTPUTS, prepare_output_dir
from flotsim.io.tables import CsvWriter, write_summary

__all__ = [
    "FLOTSIM_OUTPUTS",
    "CsvWriter",
    "FieldWriter",
    "prepare_output_dir",
    "write_summary",
]
