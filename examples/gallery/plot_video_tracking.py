"""
Tracking a log in a generated video
===================================

:mod:`flotsim.video.synthetic` renders a flume experiment with a known truth: a camera
above the flume looks downstream at 45°, the floor edges converge at a vanishing point, tape
marks every 0.5 m lie at the foot of the side walls, and a red log drifts along a known path
(hidden in a few frames, with pixel noise and lossy MJPG compression). We calibrate from the
tape marks, track the log with ``flotsim track`` and compare the track with the truth.
"""

# %%
# Render the video and its calibration
# ------------------------------------
from pathlib import Path

import cv2
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from flotsim.cli import main
from flotsim.video import synthetic as sv

folder = Path("gallery-runs/video")
folder.mkdir(parents=True, exist_ok=True)
h = sv.camera_homography()
rng = np.random.default_rng(42)
base = sv.floor_image(h)
video = folder / "flume.avi"
writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), sv.FPS,
                         (sv.WIDTH, sv.HEIGHT))
for i in range(sv.N_FRAMES):
    frame = sv.render_frame(h, base, i, ("red",), rng)
    writer.write(frame)
    if i == 40:
        still = frame
writer.release()
left, right = sv.tape_mark_pixels(h, rng, sigma=0.3)     # clicked to 0.3 px
calibration = sv.write_tape_calibration(folder / "calib.toml", left, right)
print(calibration.read_text())

# %%
# Track it
# --------
code = main(["track", str(video), "--calibration", str(calibration),
             "--out", str(folder / "traj.csv"), "--colour", "red"])
track = pd.read_csv(folder / "traj.csv")
print(f"exit code {code}; {int(track['detected'].sum())} of {len(track)} frames detected")

# %%
# Against the truth
# -----------------
x_true, y_true, _ = sv.path("red", track["time"].to_numpy())
err = np.hypot(track["x"] - x_true, track["y"] - y_true)
print(f"position error: median {np.nanmedian(err) * 1000:.1f} mm, "
      f"largest {np.nanmax(err) * 1000:.1f} mm")
fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.6), layout="constrained")
a.imshow(still[:, :, ::-1])
a.set(title="frame 40", xticks=[], yticks=[])
b.plot(x_true, y_true, "k-", lw=3, alpha=0.3, label="truth")
b.plot(track["x"], track["y"], "r.", ms=4, label="flotsim track")
b.set(xlabel="x along the flume (m)", ylabel="y across (m)", aspect="equal",
      title="floor coordinates")
b.legend()
plt.show()
