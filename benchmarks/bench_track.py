"""Speed of ``flotsim track`` on a laboratory video (prints figures; not a test).

    python benchmarks/bench_track.py [--frames 250] [--size 1028x720] [--repeats 3]

Needs the ``video`` extra (OpenCV): ``pip install "flotsim[video]"``.

Renders a synthetic flume video (:mod:`flotsim.video.synthetic_lab`) of ten bodies in four
colours (three red logs, two green bodies, two wood logs, three white bodies) at the paper's
camera resolution, 1028 x 720 px, 50 fps, MJPG, and times :func:`flotsim.video.track_video`
on it: decoding, colour masks, blobs on the floor, Kalman prediction and assignment, the
trajectory tables (the video's rendering is not timed).  Prints the frames per second of the
best and the median repeat, and the machine.  Issue 32's target: at least real time, 50 fps,
for 10 bodies on 2 cores.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _extras import require_extra

from flotsim.benchmark import machine_description


def _bodies():
    from flotsim.video import synthetic_lab as lab

    extra = (
        lab.Body("wood-2", "wood", lab.LOG, (5.20, 0.70), (0.35, 0.0), 0.6, 0.2),
        lab.Body("white-3", "white", lab.BOX, (4.80, 0.62), (0.25, 0.02), 0.1, 0.0),
    )
    return lab.BODIES + extra


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=250)
    parser.add_argument("--size", default="1028x720")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    require_extra(__file__, "video", "cv2")
    from flotsim.video import preset_target, track_video
    from flotsim.video import synthetic_lab as lab

    width, height = (int(v) for v in args.size.split("x"))
    scale = width / lab.LAB_CAMERA.size[0]
    camera = lab.Camera(size=(width, height), focal=lab.LAB_CAMERA.focal * scale,
                        centre=lab.LAB_CAMERA.centre, target=lab.LAB_CAMERA.target)
    bodies = _bodies()
    with tempfile.TemporaryDirectory() as tmp:
        video, calib = Path(tmp) / "bench.avi", Path(tmp) / "calib.toml"
        lab.write_video(lab.Renderer(camera, bodies), video, args.frames)
        lab.write_calibration(camera, calib, rng=np.random.default_rng(1))
        targets = [preset_target(c) for c in ("red", "green", "wood", "white")]
        walls = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            result = track_video(video, calib, targets)
            walls.append(time.perf_counter() - t0)
    found = len(result.trajectories)
    best, median = args.frames / min(walls), args.frames / statistics.median(walls)
    print(f"flotsim track: {args.frames} frames of {width} x {height} px, {found} bodies "
          f"found of {len(bodies)}, 4 colours")
    print(f"  speed           {best:.1f} fps best, {median:.1f} fps median of {args.repeats} "
          f"(target: 50 fps, real time)")
    print(f"  machine         {machine_description()}")
    return 0 if found == len(bodies) else 1


if __name__ == "__main__":
    sys.exit(main())
