"""
A dam break on a column
=======================

The built-in ``dam-break-2d`` case: a 0.3 m deep reservoir in a 35.5 m × 1 m flume is
released at t = 0 over a dry bed and strikes a square column 4.5 m downstream. We read the
run's outputs with xarray and pandas: the depth around the column, the gauges and the force
on the column. The case runs at its full size (88,750 cells of 2 cm) to 4 s.
"""

# %%
# Run the case
# ------------
# :func:`flotsim.load_case` takes a built-in name or a path; :meth:`flotsim.Case.replace`
# changes keys with the case file's own names.
import matplotlib.pyplot as plt
import pandas as pd

import flotsim

case = flotsim.load_case("dam-break-2d").replace(output={"plots": False})
result = flotsim.run(case, out="gallery-runs/dam-break", overwrite=True)
s = result.summary
print(f"{s['steps']} steps, relative mass error {s['relative_mass_error']:.1e}")

# %%
# Depth around the column
# -----------------------
# ``fields.nc`` holds depth, level and velocity on ``(time, y, x)``.
near = result.fields.sel(x=slice(7.0, 13.0))
fig, axes = plt.subplots(3, 1, figsize=(9, 5.2), sharex=True, layout="constrained")
for ax, t in zip(axes, [1.0, 2.0, 4.0], strict=True):
    depth = near["depth"].sel(time=t)
    im = depth.plot.pcolormesh(ax=ax, x="x", y="y", vmin=0, vmax=0.2, cmap="Blues",
                               add_colorbar=False)
    ax.set(title=f"t = {t:.0f} s", xlabel="", ylabel="y (m)")
    ax.set_aspect("equal")
axes[-1].set_xlabel("x (m)")
fig.colorbar(im, ax=axes, label="depth (m)", shrink=0.8)

# %%
# Gauges and the force on the column
# ----------------------------------
# ``gauges.csv`` and ``structure_forces.csv`` are long-format tables, one row per gauge
# (structure) and time.
gauges = pd.read_csv("gallery-runs/dam-break/gauges.csv")
forces = pd.read_csv("gallery-runs/dam-break/structure_forces.csv")
fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.4), layout="constrained")
for name, g in gauges.groupby("gauge"):
    a.plot(g["time"], g["depth"], label=name)
a.set(xlabel="time (s)", ylabel="depth (m)", title="gauges")
a.legend()
for name, f in forces.groupby("structure"):
    b.plot(f["time"], f["fx"], label=name)
b.set(xlabel="time (s)", ylabel="$F_x$ (N)", title="force on the column")
plt.show()
