"""
Seaside, Oregon: cars and containers in a town
==============================================

The 1:50 laboratory model of Seaside, Oregon (Park et al. 2013, the NTHMP benchmark) flooded
by its measured incident wave, with cars in the streets and twenty-foot containers along
the shore: ``examples/seaside_debris/``. Its 170 buildings, derived from the elevation grid,
are ``[[structures]]``: walls for the flow and rigid obstacles for the bodies.

The data are read from ``$FLOTSIM_DATA/seaside_oregon_osu`` (the repository's
``../shared/data`` when it is there); without them this page says so and draws nothing.
**Smaller than the full example**: 60 cars and 20 containers instead of 200 and 60, to 30 s
instead of 40 s, so that it runs in well under a minute; the example's own runner gives the
full case (``python examples/seaside_debris/run_seaside_debris.py DATA``).
"""

# %%
# Where the data are
# ------------------
import os
import sys
from pathlib import Path

import matplotlib.pyplot as plt

import flotsim

here = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
examples = next(p for p in [here.parent, here.parent.parent / "examples", Path("examples")]
                if (p / "seaside_debris").is_dir())
sys.path.insert(0, str(examples / "seaside_debris"))
from run_seaside_debris import seaside_case, town_picture  # noqa: E402

data = Path(os.environ.get("FLOTSIM_DATA", "../shared/data")) / "seaside_oregon_osu"
print("data:", data, "(found)" if data.is_dir() else "(not found: nothing to run)")

# %%
# Run the town with debris
# ------------------------
if data.is_dir():
    case, footprints = seaside_case(data.resolve(), cell=0.1, end=30.0, cars=60,
                                    containers=20, output_interval=2.0)
    case = case.replace(output={"plots": False})
    result = flotsim.run(case, out="gallery-runs/seaside", overwrite=True)
    impacts = result.impacts
    print(f"{len(footprints)} buildings, {len(case.spec.debris)} bodies, "
          f"{result.summary['steps']} steps, "
          f"{0 if impacts is None else len(impacts)} impacts on buildings and walls")
    png = town_picture(Path("gallery-runs/seaside"), Path("gallery-runs/seaside/town.png"),
                       [24.0, 27.0, 30.0])
    img = plt.imread(png)
    fig, ax = plt.subplots(figsize=(11, 4.5), layout="constrained")
    ax.imshow(img)
    ax.set_axis_off()
else:
    fig, ax = plt.subplots(figsize=(6, 1.2))
    ax.text(0.5, 0.5, "Seaside data not found: set FLOTSIM_DATA", ha="center", va="center")
    ax.set_axis_off()

# %%
# The largest impacts
# -------------------
# Forces are at model scale (× 50³ = 125,000 at full size).
if data.is_dir() and impacts is not None and len(impacts):
    print(impacts.sort_values("normal_force", ascending=False).head(5).to_string(index=False))
plt.show()
