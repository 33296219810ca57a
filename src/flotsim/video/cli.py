"""The ``track`` and ``compare`` verbs of the ``flotsim`` command line."""

from __future__ import annotations

import argparse
from pathlib import Path

from flotsim.cli import registrar

_TRACK_HELP = "track coloured debris in a laboratory video into a trajectory CSV"
_COMPARE_HELP = "compare a measured trajectory with a simulated body"
_FRONT_HELP = "find the bore's wet/dry front along the flume in a laboratory video"
_LENS_HELP = "calibrate a camera's lens distortion from photos of a checkerboard"


@registrar
def add_video_verbs(sub: argparse._SubParsersAction) -> None:
    """Add the ``track``, ``compare`` and ``calibrate-lens`` verbs."""
    _add_track(sub)
    _add_compare(sub)
    _add_calibrate_lens(sub)
    _add_track_front(sub)


def _add_track_front(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "track-front", help=_FRONT_HELP,
        description=_FRONT_HELP + ": a floor pixel is wet where its colour differs from the "
        "dry bed (the first frames) by more than --threshold; the front is where the wet "
        "share of the floor falls through one half along the flume. Writes front.csv "
        "(time,x_front), which flotsim compare FRONT.csv RUN_DIR compares with the "
        "simulated front (fields.nc).",
    )
    p.add_argument("video", metavar="VIDEO", help="video file or image-sequence pattern")
    p.add_argument("--calibration", required=True, metavar="CALIB.toml",
                   help="calibration file (with its lens, if any)")
    p.add_argument("--out", required=True, metavar="FRONT.csv", help="front file to write")
    p.add_argument("--start", type=float, default=0.0, metavar="S",
                   help="first time to track (s, default 0)")
    p.add_argument("--end", type=float, default=None, metavar="E",
                   help="last time to track (s, default: end of the video)")
    p.add_argument("--fps", type=float, default=None, metavar="F",
                   help="frame rate (default: the video container's)")
    p.add_argument("--dry-frames", type=int, default=5, metavar="N",
                   help="frames from --start averaged as the dry bed (default 5)")
    p.add_argument("--threshold", type=float, default=40.0, metavar="T",
                   help="colour difference from the dry bed (0-255) that is wet (default 40)")
    p.add_argument("--bin", type=float, default=0.01, metavar="M",
                   help="bin length along the flume, m (default 0.01)")
    p.set_defaults(func=run_track_front)


def run_track_front(args: argparse.Namespace) -> int:
    """``flotsim track-front``: the front in every frame, written to front.csv."""
    from flotsim.video._cv import require_cv2

    require_cv2()
    from flotsim.video.front import track_front, write_front

    result = track_front(args.video, args.calibration, start=args.start, end=args.end,
                         fps=args.fps, dry_frames=args.dry_frames, threshold=args.threshold,
                         bin_size=args.bin)
    table = result.table
    found = table["x_front"].notna()
    print(f"front found in {int(found.sum())} of {len(table)} frames"
          + (f", from x = {table.loc[found, 'x_front'].iloc[0]:.3f} m at t = "
             f"{table.loc[found, 'time'].iloc[0]:.3f} s to x = "
             f"{table.loc[found, 'x_front'].iloc[-1]:.3f} m at t = "
             f"{table.loc[found, 'time'].iloc[-1]:.3f} s" if found.any() else ""))
    print(f"front: {write_front(table, args.out)}")
    return 0


def _add_calibrate_lens(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "calibrate-lens", help=_LENS_HELP,
        description=_LENS_HELP + " (or a video of it): finds the board's inner corners "
        "(OpenCV findChessboardCorners), fits the camera matrix and the distortion "
        "coefficients k1, k2, p1, p2, k3 (calibrateCamera), prints the RMS reprojection error "
        "and writes a lens file that a calibration file names with lens = \"lens.toml\".",
    )
    p.add_argument("images", nargs="+", metavar="IMAGE",
                   help="photos of the board (PNG, JPEG, ...) or videos of it (every n-th "
                   "frame is used)")
    p.add_argument("--board", required=True, metavar="COLSxROWS",
                   help="inner corners of the board per row and per column, e.g. 9x6")
    p.add_argument("--square", required=True, type=float, metavar="M",
                   help="side of one square, m (e.g. 0.025)")
    p.add_argument("--out", required=True, metavar="LENS.toml", help="lens file to write")
    p.set_defaults(func=run_calibrate_lens)


def run_calibrate_lens(args: argparse.Namespace) -> int:
    """``flotsim calibrate-lens``: fit the lens, print the RMS error, write the lens file."""
    from flotsim.errors import UserError
    from flotsim.video._cv import require_cv2

    require_cv2()
    from flotsim.video.lens import calibrate_lens, parse_board

    board = parse_board(args.board)
    lens, used = calibrate_lens(args.images, board, args.square)
    out = Path(args.out)
    extra = {"board": f"{board[0]}x{board[1]}", "square": args.square, "images": len(used)}
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(lens.to_toml(extra))
    except OSError as exc:
        raise UserError(f"cannot write {out}: {exc}") from exc
    k, d = lens.camera_matrix, lens.distortion
    print(f"board found in {len(used)} of {len(args.images)} input(s): {', '.join(used)}")
    print(f"focal {k[0, 0]:.1f} x {k[1, 1]:.1f} px, centre ({k[0, 2]:.1f}, {k[1, 2]:.1f}) px, "
          f"distortion k1 {d[0]:+.4f} k2 {d[1]:+.4f} p1 {d[2]:+.5f} p2 {d[3]:+.5f}"
          + (f" k3 {d[4]:+.4f}" if len(d) > 4 else ""))
    print(f"RMS reprojection error {lens.rms:.3f} px")
    print(f"lens: {out}")
    return 0


def _add_track(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "track", help=_TRACK_HELP,
        description=_TRACK_HELP + ": one row per body and frame, header time,body,x,y,yaw,"
        "detected,camera (time = frame / fps in s, x and y on the flume floor in m, yaw of "
        "the long axis in degrees, detected 0/1, the camera's name).",
    )
    p.add_argument("video", metavar="VIDEO", nargs="+",
                   help="video file, or an image-sequence pattern such as img_%%04d.png; one "
                   "per camera for a calibration of several [[cameras]]")
    p.add_argument("--calibration", required=True, metavar="CALIB.toml",
                   help="perspective calibration file ([[points]] and/or [tape_marks], or "
                   "one [[cameras]] table per camera)")
    p.add_argument("--merge-gate", type=float, default=0.05, metavar="M",
                   help="several cameras: largest median distance between two cameras' "
                   "tracks of one body, m (default 0.05)")
    p.add_argument("--out", required=True, metavar="TRAJ.csv",
                   help="trajectory CSV to write (every body, one row per body and frame); "
                   "the overlay goes to TRAJ_overlay.png")
    p.add_argument("--colour", "--color", action="append", default=[], metavar="NAME",
                   help="colour preset of a debris: red, green, white, wood (alias nude); "
                   "repeat for several debris")
    p.add_argument("--hsv", action="append", default=[], metavar="H1,S1,V1,H2,S2,V2",
                   help="explicit HSV bounds (OpenCV: H 0-179, S,V 0-255; H1 > H2 wraps "
                   "around 0); repeat for several debris")
    p.add_argument("--markers", default=None, metavar="DICT",
                   help="also track ArUco tags of this dictionary (aruco = DICT_4X4_50, or "
                   "an OpenCV name such as DICT_5X5_100): each tag is a body named by its id, "
                   "its yaw from the tag")
    p.add_argument("--count", action="append", default=[], metavar="N|COLOUR=N",
                   help="number of bodies of each colour (N for all, or COLOUR=N, "
                   "repeatable); default: as many as blobs in the first frame with any")
    p.add_argument("--gate", type=float, default=0.1, metavar="M",
                   help="farthest a blob may be from a body's predicted position, m (default "
                   "0.1, widened by 3 sigma of the prediction)")
    p.add_argument("--start", type=float, default=None, metavar="S",
                   help="first time to track (s from the start of the video, default 0; "
                   "several cameras: on the common clock, default: the first frame)")
    p.add_argument("--end", type=float, default=None, metavar="E",
                   help="last time to track (s, default: end of the video)")
    p.add_argument("--fps", type=float, default=None, metavar="F",
                   help="frame rate (default: the video container's)")
    p.add_argument("--background", choices=("none", "median", "mog2"), default="none",
                   help="background subtraction combined with the colour (default none)")
    p.add_argument("--bg-threshold", type=float, default=None, metavar="T",
                   help="foreground threshold: colour difference 0-255 for median (30), "
                   "varThreshold for mog2 (16)")
    p.add_argument("--max-gap", type=int, default=5, metavar="N",
                   help="interpolate gaps of at most N undetected frames (default 5); they "
                   "keep detected=0 but get a position, longer gaps stay empty")
    p.add_argument("--min-area", type=int, default=20, metavar="PX",
                   help="smallest blob accepted as debris, pixels (default 20)")
    p.add_argument("--opening", type=int, default=3, metavar="PX",
                   help="size of the morphological opening against noise, pixels "
                   "(default 3, 0 = none)")
    p.add_argument("--no-roi", dest="roi", action="store_false",
                   help="search the whole frame, not only the floor between the walls")
    p.add_argument("--no-overlay", dest="overlay", action="store_false",
                   help="do not write the overlay image")
    p.set_defaults(func=run_track)


def _add_compare(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compare", help=_COMPARE_HELP, description=_COMPARE_HELP + ".")
    p.add_argument("trajectory", metavar="TRAJ.csv", help="measured trajectory (flotsim track)")
    p.add_argument("run_dir", metavar="RUN_DIR", help="simulation output holding debris.csv")
    p.add_argument("--body", default=None, metavar="NAME",
                   help="simulated body to compare (needed when there are several)")
    p.add_argument("--tracked", default=None, metavar="NAME",
                   help="tracked body of TRAJ.csv to compare (needed when it holds several "
                   "and none is named like --body)")
    p.add_argument("--all", dest="all_bodies", action="store_true",
                   help="compare every tracked body, each with the simulated body of its "
                   "name or else of the nearest start; prints per-body errors and the set's "
                   "longitudinal displacement and spreading angle (median, quartiles)")
    p.add_argument("--time-offset", type=float, default=0.0, metavar="S",
                   help="video time of the gate opening (simulation t = 0), subtracted from "
                   "the measured times (default 0)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="directory for compare_<body>.png or compare_all.png (default "
                   "RUN_DIR)")
    p.add_argument("--include-interpolated", action="store_true",
                   help="also compare the gap-filled (interpolated) measured frames")
    p.set_defaults(func=run_compare)


def _targets(args: argparse.Namespace) -> list:
    from flotsim.video.detection import hsv_target, preset_target

    targets = [preset_target(name) for name in args.colour]
    single = len(args.hsv) == 1
    targets += [
        hsv_target(text, "hsv" if single else f"hsv{i + 1}", i) for i, text in enumerate(args.hsv)
    ]
    return targets


def _counts(texts: list[str]) -> int | dict[str, int] | None:
    """``--count``: one number for every colour, or ``COLOUR=N`` entries."""
    from flotsim.errors import UserError

    if not texts:
        return None
    plain = [t for t in texts if "=" not in t]
    named = [t for t in texts if "=" in t]
    try:
        if plain and (named or len(plain) > 1):
            raise ValueError
        if plain:
            return int(plain[0])
        return {k.strip(): int(v) for k, v in (t.split("=", 1) for t in named)}
    except ValueError:
        raise UserError(f"--count needs N or COLOUR=N (one plain N at most), got "
                        f"{' '.join(texts)}") from None


def run_track(args: argparse.Namespace) -> int:
    """``flotsim track``: track, write the trajectory CSV(s) and the overlay."""
    from flotsim.video._cv import require_cv2

    require_cv2()  # first, so that a missing OpenCV is reported before anything else
    from flotsim.errors import UserError
    from flotsim.video.cameras import read_cameras, track_cameras
    from flotsim.video.overlay import draw_overlay, save_image
    from flotsim.video.tracking import overlay_path, track_video, write_trajectory

    cameras = read_cameras(args.calibration)
    if cameras is None and len(args.video) > 1:
        raise UserError(f"{len(args.video)} videos need a calibration file with one "
                        "[[cameras]] table per camera")
    options = dict(
        start=args.start,
        end=args.end,
        fps=args.fps,
        background=args.background,
        bg_threshold=args.bg_threshold,
        max_gap=args.max_gap,
        min_area=args.min_area,
        opening=args.opening,
        roi=args.roi,
        count=_counts(args.count),
        gate=args.gate,
        markers=args.markers,
    )
    if cameras is not None:
        result = track_cameras(args.video, cameras, _targets(args),
                               merge_gate=args.merge_gate, **options)
    else:
        options["start"] = 0.0 if args.start is None else args.start
        result = track_video(args.video[0], args.calibration, _targets(args), **options)
    print(result.calibration.summary())
    first, last = result.frame_range
    print(f"tracked frames {first} to {last} at {result.fps:g} fps "
          f"({first / result.fps:.3f} to {last / result.fps:.3f} s)")
    for name in result.trajectories:
        detected, interpolated, missing = result.counts(name)
        print(f"{name}: {detected} frames detected, {interpolated} interpolated, "
              f"{missing} missing")
    print(f"trajectory: {write_trajectory(result.trajectories, args.out)}")
    if args.overlay:
        paths = [(result.colours[name], df) for name, df in result.trajectories.items()]
        image = draw_overlay(result.frame, result.calibration, paths)
        print(f"overlay: {save_image(image, overlay_path(args.out))}")
    return 0


def run_compare(args: argparse.Namespace) -> int:
    """``flotsim compare``: print the error table and write the figure."""
    from flotsim.errors import UserError
    from flotsim.video.compare import compare_trajectory
    from flotsim.video.front import is_front_file

    if is_front_file(args.trajectory):
        return _compare_front(args)
    if args.all_bodies:
        from flotsim.video.spreading import compare_all

        if args.body is not None or args.tracked is not None:
            raise UserError("--all compares every body: leave out --body and --tracked")
        result = compare_all(args.trajectory, args.run_dir, time_offset=args.time_offset,
                             out_dir=None if args.out is None else Path(args.out),
                             include_interpolated=args.include_interpolated)
        print(result.table())
        print(f"plot: {result.plot}")
        return 0

    result = compare_trajectory(
        args.trajectory,
        args.run_dir,
        args.body,
        tracked=args.tracked,
        time_offset=args.time_offset,
        out_dir=None if args.out is None else Path(args.out),
        include_interpolated=args.include_interpolated,
    )
    print(result.table())
    print(f"plot: {result.plot}")
    return 0


def _compare_front(args: argparse.Namespace) -> int:
    """``flotsim compare FRONT.csv RUN_DIR``: the bore front against the simulated one."""
    import numpy as np

    from flotsim.video.front import compare_front

    t, meas, sim = compare_front(args.trajectory, args.run_dir, time_offset=args.time_offset)
    err = meas - sim
    print(f"front: {len(t)} measured points, t = {t[0]:.3f} to {t[-1]:.3f} s (time offset "
          f"{args.time_offset:g} s)")
    print(f"RMS error {np.sqrt(np.mean(err**2)):.4f} m, final error {err[-1]:+.4f} m, max "
          f"{np.abs(err).max():.4f} m")
    return 0
