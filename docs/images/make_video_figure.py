"""The video guide's picture: eight bodies tracked in a generated laboratory video.

Run from the repository root: ``python docs/images/make_video_figure.py [OUT_DIR]``.  It
renders the scene of :mod:`flotsim.video.synthetic_lab` (three red logs that cross, two
green bodies, a wood log, two white bodies, a grey column), runs ``flotsim track`` on it and
keeps the overlay it writes: the calibration grid, each body's path and,
every 20 frames, its yaw (a bar along its long axis; thick at its last position).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import cv2
import numpy as np

from flotsim.cli import main
from flotsim.video import synthetic_lab as lab

HERE = Path(__file__).resolve().parent


def figure(out_dir: Path) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    video = lab.write_video(lab.Renderer(lab.LAB_CAMERA), out_dir / "lab.avi", 100)
    calib = lab.write_calibration(lab.LAB_CAMERA, out_dir / "lab.toml",
                                  rng=np.random.default_rng(5))
    traj = out_dir / "traj.csv"
    code = main(["track", str(video), "--calibration", str(calib), "--out", str(traj),
                 "--colour", "red", "--colour", "green", "--colour", "wood", "--colour",
                 "white"])
    assert code == 0
    overlay = cv2.imread(str(out_dir / "traj_overlay.png"))
    target = HERE / "video-many-bodies.png"
    cv2.imwrite(str(target), overlay)
    return target


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
    print(figure(out))
