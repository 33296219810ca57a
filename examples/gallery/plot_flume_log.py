"""
A log in the paper's flume
==========================

The built-in ``xiong2018-case1-D2``, the default case of ``flotsim run``: test 1 of Xiong,
Mahaffey & Liang (2018), a 0.2 m deep reservoir released over the dry bed of a 35.5 m flume,
with log D2 (0.10 m long, 2 cm radius) lying across the flume 0.75 m below the gate. It runs
in 1D at its full resolution (1 cm cells) for the paper's 8 s.

The paper publishes its measurements only as plotted curves (its Fig. 4: the depth at
gauge WG5 and the log's x position for this test), not as numbers, and no digitised copy
is part of flotsim's data; so this page compares the run with the exact solution that
governs it instead: Ritter's dry-bed dam break (frictionless; the case has Manning's
n = 0.01, which slows the thin front). The log is picked up by the front and rides on it;
it can never move faster than the water around it (the exchange bound).
"""

# %%
# Run the paper's test 1 with log D2
# ----------------------------------
import matplotlib.pyplot as plt
import numpy as np

import flotsim
from flotsim.analytic.dambreak import ritter

case = flotsim.load_case("xiong2018-case1-D2").replace(output={"plots": False})
result = flotsim.run(case, out="gallery-runs/flume-log", overwrite=True)
log = result.debris[result.debris["body"] == "D2"]
print(f"{result.summary['steps']} steps; the log ends at x = {log['x'].iloc[-1]:.2f} m")

# %%
# The flow against Ritter's solution, and the log on the front
# ------------------------------------------------------------
h0, gate, g = 0.2, 5.5, 9.81
fields = result.fields
fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.8), layout="constrained")
x = fields["x"].values
for t in (0.5, 1.0, 2.0):
    a.plot(x, fields["depth"].sel(time=t, method="nearest"), label=f"flotsim, t = {t} s")
    h_exact, _ = ritter(x, t, h0=h0, x0=gate, g=g)
    a.plot(x, h_exact, "k:", lw=1)
a.plot([], [], "k:", label="Ritter (exact, frictionless)")
a.set(xlim=(3, 16), xlabel="x (m)", ylabel="depth (m)", title="depth along the flume")
a.legend()

b.plot(log["time"], log["x"], label="log D2 (flotsim)")
t = np.linspace(0.0, 8.0, 200)
b.plot(t, gate + 2.0 * np.sqrt(g * h0) * t, "k:", label="Ritter's front (dry bed)")
b.set(ylim=(5, 36), xlabel="time (s)", ylabel="x (m)", title="position of the log")
b.legend()
plt.show()
