"""
An ensemble's probability map
=============================

``examples/ensemble-flume.toml``: a dam-break bore carries one log past a pier in a
4 m × 1 m flume. Where the log is released across the flume, its density and the bed's
roughness are uncertain; the ``[ensemble]`` table draws them for each member. The members
run on a local Dask cluster and are aggregated as they finish into ``ensemble.nc``: per
cell the probability that a body passed, exceedance probabilities of the maximum depth, and
per structure the exceedance curve of the peak force.

**Smaller than the example**: 16 members instead of 48, on 2 workers.
"""

# %%
# Run the ensemble
# ----------------
import shutil
import tomllib
from pathlib import Path

import matplotlib.pyplot as plt
import tomli_w

from flotsim.ensemble import run_ensemble

here = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
source = next(p for p in [here.parent / "ensemble-flume.toml", Path("examples/ensemble-flume.toml")]
              if p.is_file())
spec = tomllib.loads(source.read_text())
spec["ensemble"]["members"] = 16
folder = Path("gallery-runs/ensemble")
shutil.rmtree(folder, ignore_errors=True)   # a fresh ensemble each time the page is built
folder.mkdir(parents=True)
(folder / "case.toml").write_text(tomli_w.dumps(spec))
result = run_ensemble(folder / "case.toml", folder / "out", workers=2, progress=False,
                      echo=lambda *a: None)
agg = result.aggregates
print(f"{int(agg['member_used'].sum())} members used")

# %%
# Where the log may go, and how deep the water may get
# ----------------------------------------------------
fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.2), layout="constrained")
agg["debris_presence_probability"].plot(ax=a, x="x", y="y", cmap="Reds", vmin=0, vmax=1,
                                        cbar_kwargs={"label": "probability"})
a.set(title="P(the log passed over the cell)")
p = agg["max_depth_exceedance_probability"].sel(threshold=0.2, method="nearest")
p.plot(ax=b, x="x", y="y", cmap="Blues", vmin=0, vmax=1, cbar_kwargs={"label": "probability"})
b.set(title="P(max depth > 0.2 m)")
for ax in (a, b):
    ax.add_patch(plt.Rectangle((3.0, 0.7), 0.1, 0.1, color="k"))
    ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal")
plt.show()
