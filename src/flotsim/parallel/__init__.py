"""One run over many processes (MPI): the decomposition of the grid into blocks.

``decomposition``  the process grid, the blocks with their halo, the load balance
"""

from flotsim.parallel.decomposition import (
    HALO_COLUMNS,
    HALO_ROWS,
    Block,
    Decomposition,
    choose_process_grid,
    decompose,
    split_axis,
    work_weight,
)

__all__ = ["HALO_COLUMNS", "HALO_ROWS", "Block", "Decomposition",
           "choose_process_grid", "decompose", "split_axis", "work_weight"]
