"""Input and output files of flotsim.

* :mod:`flotsim.io.raster` -- ESRI ASCII grids (bed elevation and other gridded inputs);
* :mod:`flotsim.io.netcdf` -- incremental CF NetCDF4 output of fields and bodies
  (``fields.nc``);
* :mod:`flotsim.io.tables` -- incremental CSV time series and the JSON run summary;
* :mod:`flotsim.io.outdir` -- creating (and safely overwriting) the output directory;
* :mod:`flotsim.io.checkpoint` -- checkpoints (``checkpoint.npz``), resume, the run lock.
"""

from __future__ import annotations

from flotsim.io.netcdf import FieldWriter
from flotsim.io.outdir import FLOTSIM_OUTPUTS, prepare_output_dir
from flotsim.io.raster import Raster, read_esri_ascii, write_esri_ascii
from flotsim.io.tables import CsvWriter, write_summary

__all__ = [
    "FLOTSIM_OUTPUTS",
    "CsvWriter",
    "FieldWriter",
    "Raster",
    "prepare_output_dir",
    "read_esri_ascii",
    "write_esri_ascii",
    "write_summary",
]
