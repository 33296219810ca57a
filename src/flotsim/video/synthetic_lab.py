"""Synthetic laboratory scenes with a known truth: many bodies, a lens, a column, a board.

Built on the camera of :mod:`flotsim.video.synthetic` (a pinhole above the flume looking
downstream at 45°), rendered at any resolution, optionally through a lens with known radial
and tangential distortion (OpenCV's model).  Eight bodies (logs and boxes; three red logs,
a green log and a green box) move along straight paths at constant speeds and turn at
constant rates; two red logs cross, and a grey column standing on the floor hides the bodies
behind it.  :func:`board_views` renders photos of a checkerboard through the same lens.

Truth names are those ``flotsim track`` gives: ``red-1, red-2, red-3`` by initial x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flotsim.video import synthetic as sv

#: BGR of the bodies' paints (the colour presets of :mod:`flotsim.video.detection`).
PAINT_BGR = {"red": (30, 30, 200), "green": (40, 170, 40), "wood": (60, 120, 190),
             "white": (235, 235, 235)}
COLUMN_BGR = (120, 120, 125)
WATER_BGR = (170, 110, 40)
#: a lens with strong barrel distortion (k1, k2, p1, p2, k3), for a 512-px-wide image.
BARREL = (-0.28, 0.09, 0.0015, -0.001, 0.0)


@dataclass(frozen=True)
class Camera:
    """A pinhole camera over the flume, optionally with lens distortion.

    Attributes
    ----------
    size : tuple of int
        ``(columns, rows)`` (px).
    focal : float
        Focal length (px).
    centre, target : tuple of float
        Camera centre and the floor point it looks at (m).
    distortion : tuple of float or None
        ``k1, k2, p1, p2, k3`` of OpenCV's model; None: no distortion.
    """

    size: tuple[int, int] = (sv.WIDTH, sv.HEIGHT)
    focal: float = sv.FOCAL
    centre: tuple[float, float, float] = tuple(sv.CAMERA_CENTRE)
    target: tuple[float, float, float] = tuple(sv.CAMERA_TARGET)
    distortion: tuple[float, ...] | None = None

    @property
    def k(self) -> np.ndarray:
        """Intrinsics, shape (3, 3)."""
        w, h = self.size
        return np.array([[self.focal, 0.0, w / 2], [0.0, self.focal, h / 2], [0.0, 0.0, 1.0]])

    @property
    def rotation(self) -> np.ndarray:
        """Rotation world → camera, shape (3, 3)."""
        forward = np.subtract(self.target, self.centre)
        forward /= np.linalg.norm(forward)
        right = np.array([0.0, -1.0, 0.0])
        return np.stack([right, np.cross(forward, right), forward])

    def projection(self, k: np.ndarray | None = None) -> np.ndarray:
        """P (3, 4): world (x, y, z, 1) → ideal pixel, up to scale."""
        k = self.k if k is None else k
        rot = self.rotation
        return k @ np.column_stack([rot, -rot @ np.asarray(self.centre)])

    def homography(self, k: np.ndarray | None = None) -> np.ndarray:
        """Floor (x, y) → ideal pixel, shape (3, 3)."""
        h = self.projection(k)[:, [0, 1, 3]]
        return h / h[2, 2]

    def lens(self):
        """The true :class:`~flotsim.video.lens.Lens`, or None without distortion."""
        from flotsim.video.lens import Lens

        if self.distortion is None:
            return None
        return Lens(self.k, np.array(self.distortion, float), self.size)

    def to_pixel(self, xyz: np.ndarray) -> np.ndarray:
        """World points (..., 3) or floor points (..., 2) → pixels of the (distorted) image."""
        xyz = np.asarray(xyz, float)
        if xyz.shape[-1] == 2:
            xyz = np.concatenate([xyz, np.zeros(xyz.shape[:-1] + (1,))], axis=-1)
        p = xyz @ self.projection()[:, :3].T + self.projection()[:, 3]
        ideal = p[..., :2] / p[..., 2:3]
        lens = self.lens()
        return ideal if lens is None else lens.distort(ideal)


@dataclass(frozen=True)
class Body:
    """A flat rectangular body on the floor moving at constant velocity and yaw rate.

    Attributes
    ----------
    name : str
        The name tracking gives it (``red-2``).
    paint : str
        Key of :data:`PAINT_BGR`.
    half : tuple of float
        Half length and half width (m).
    start : tuple of float
        Centre at t = 0 (m).
    velocity : tuple of float
        (m/s).
    heading : float
        Direction of the long axis at t = 0 (rad, in (-π/2, π/2]).
    omega : float
        Yaw rate (rad/s).
    """

    name: str
    paint: str
    half: tuple[float, float]
    start: tuple[float, float]
    velocity: tuple[float, float]
    heading: float
    omega: float = 0.0

    @property
    def elongated(self) -> bool:
        """Whether the body is elongated (a log: long/short ratio of at least 2)."""
        return self.half[0] >= 2.0 * self.half[1]

    def pose(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Centre x, y (m) and heading (rad) at times t (s)."""
        t = np.asarray(t, float)
        return (self.start[0] + self.velocity[0] * t, self.start[1] + self.velocity[1] * t,
                self.heading + self.omega * t)

    def corners(self, t: float) -> np.ndarray:
        """Floor corners (4, 2) at time t (s)."""
        x, y, a = (float(v) for v in self.pose(t))
        a0, b0 = self.half
        local = np.array([[a0, b0], [-a0, b0], [-a0, -b0], [a0, -b0]])
        c, s = math.cos(a), math.sin(a)
        return local @ np.array([[c, s], [-s, c]]) + [x, y]


LOG, BOX = (0.10, 0.025), (0.07, 0.045)
#: eight bodies, three red logs: red-1 and red-2 cross near t = 1.5 s; green-1 passes
#: behind the column.
BODIES = (
    Body("red-1", "red", LOG, (4.66, 0.42), (0.70, 0.16), 0.22, 0.05),
    Body("red-2", "red", LOG, (4.90, 0.76), (0.50, -0.16), -0.31, -0.05),
    Body("red-3", "red", LOG, (5.00, 0.12), (0.40, 0.0), 0.0, 0.5),
    Body("green-1", "green", LOG, (4.64, 0.90), (0.90, 0.0), 0.05, 0.0),
    Body("green-2", "green", BOX, (4.68, 0.26), (0.40, 0.0), 0.3, 0.4),
    Body("wood", "wood", LOG, (6.60, 0.55), (-0.20, 0.03), 1.2, -0.3),
    Body("white-1", "white", BOX, (5.75, 0.38), (0.30, -0.02), -0.2, 0.0),
    Body("white-2", "white", LOG, (6.05, 0.16), (0.30, 0.0), -1.0, 0.35),
)
#: the camera of the many-body scene: closer to the bodies than the tests' first camera.
LAB_CAMERA = Camera(size=(768, 540), focal=560.0, centre=(3.9, 0.5, 1.4),
                    target=(5.4, 0.5, 0.0))
#: a camera steeply over the flume for tagged bodies, and four tagged boxes (names = ids).
TAG_CAMERA = Camera(size=(640, 480), focal=520.0, centre=(5.0, 0.5, 1.5),
                    target=(5.6, 0.5, 0.0))
TAGGED = (
    Body("3", "white", (0.075, 0.06), (5.15, 0.30), (0.35, 0.05), 0.2, 1.6),
    Body("7", "white", (0.075, 0.06), (5.30, 0.70), (0.25, -0.05), 2.8, -1.0),
    Body("12", "white", (0.075, 0.06), (5.65, 0.45), (0.20, 0.10), -1.4, 0.5),
    Body("21", "white", (0.075, 0.06), (5.95, 0.75), (-0.10, -0.05), -2.9, 0.0),
)
#: a second camera 1.4 m downstream of LAB_CAMERA (their views overlap from x = 5.9 m), and
#: three bodies that drift from the first view into the second.
DOWNSTREAM_CAMERA = Camera(size=(768, 540), focal=560.0, centre=(5.3, 0.5, 1.4),
                           target=(6.8, 0.5, 0.0))
TRAVELLERS = (
    Body("red-1", "red", LOG, (4.75, 0.30), (1.00, 0.05), 0.05, 0.1),
    Body("red-2", "red", LOG, (5.00, 0.68), (0.85, -0.05), -0.06, -0.1),
    Body("green", "green", BOX, (4.85, 0.50), (1.10, 0.0), 0.3, 0.3),
)
#: the grey column standing on the floor: centre (m), half width across (m), height (m).
COLUMN = ((5.75, 0.90), 0.08, 0.45)


def _column_polygon(camera: Camera, k: np.ndarray) -> np.ndarray:
    """Ideal-image quad (4, 2) of the column's front face."""
    (x, y), r, top = COLUMN
    pts = np.array([[x, y - r, 0.0], [x, y + r, 0.0], [x, y + r, top], [x, y - r, top]])
    p = pts @ camera.projection(k)[:, :3].T + camera.projection(k)[:, 3]
    return p[:, :2] / p[:, 2:3]


class Renderer:
    """Renders frames of a scene through a camera (and its lens).

    The ideal image is drawn on a canvas larger than the frame by ``margin`` pixels on each
    side, then warped through the lens with :func:`cv2.remap`.

    Parameters
    ----------
    camera : Camera
    bodies : sequence of Body
    column : bool, default True
        Draw the occluding column.
    margin : int, default 120
        Canvas margin (px) when there is a lens.
    tags : str, optional
        An ArUco dictionary (``DICT_4X4_50``): each body then carries the tag whose id is
        its name, ``tag_side`` m wide, centred, its +x along the body's heading.
    tag_side : float, default 0.09
        Side of the tags (m), their black border included.
    front : callable, optional
        ``x_front(t)`` (m): the floor upstream of it is under water (a bluish tint, drawn
        under the bodies).
    """

    def __init__(self, camera: Camera, bodies=BODIES, column: bool = True,
                 margin: int = 120, tags: str | None = None, tag_side: float = 0.09,
                 front=None) -> None:
        self.camera, self.bodies, self.column = camera, tuple(bodies), column
        self.tags, self.tag_side, self.front = tags, tag_side, front
        self.margin = margin if camera.distortion is not None else 0
        m = self.margin
        self.k = camera.k + np.array([[0, 0, m], [0, 0, m], [0, 0, 0]])
        w, h = camera.size
        self.base = sv.ray_cast_flume(self.k, camera.rotation, np.asarray(camera.centre),
                                      (w + 2 * m, h + 2 * m))
        self.h = camera.homography(self.k)
        ww, hh = w + 2 * m, h + 2 * m
        vv, uu = np.mgrid[0:hh, 0:ww].astype(float)
        with np.errstate(divide="ignore", invalid="ignore"):
            floor = sv.project(np.linalg.inv(self.h), np.stack([uu, vv], -1))
            # the floor the camera sees lies downstream of it (beyond the horizon: upstream)
            seen = ((floor[..., 0] > camera.centre[0]) & (floor[..., 1] >= 0)
                    & (floor[..., 1] <= sv.FLUME_WIDTH))
        self.floor_x = np.where(seen, floor[..., 0], np.inf)
        self.maps = None
        lens = camera.lens()
        if lens is not None:
            vv, uu = np.mgrid[0:h, 0:w].astype(float)
            ideal = lens.undistort(np.stack([uu, vv], -1)) + m
            self.maps = (ideal[..., 0].astype(np.float32), ideal[..., 1].astype(np.float32))

    def frame(self, t: float, rng: np.random.Generator, noise: float = 3.0) -> np.ndarray:
        """The frame at time t (s), BGR, shape (rows, cols, 3), with pixel noise."""
        import cv2

        img = self.base.copy()
        if self.front is not None:
            water = self.floor_x < self.front(t)
            tint = (0.55 * img[water] + 0.45 * np.array(WATER_BGR)).astype(np.uint8)
            img[water] = tint
        column_x = COLUMN[0][0]
        behind = [b for b in self.bodies if b.pose(t)[0] > column_x]
        front = [b for b in self.bodies if b.pose(t)[0] <= column_x]
        for body in behind:
            self._draw(img, body, t)
        if self.column:
            sv._fill(img, _column_polygon(self.camera, self.k), COLUMN_BGR)
        for body in front:
            self._draw(img, body, t)
        if self.maps is not None:
            img = cv2.remap(img, *self.maps, cv2.INTER_LINEAR)
        noisy = img.astype(np.int16) + rng.normal(0.0, noise, img.shape).round().astype(np.int16)
        return np.clip(noisy, 0, 255).astype(np.uint8)

    def _draw(self, img: np.ndarray, body: Body, t: float) -> None:
        """Paint a body (and its tag) on the canvas, in place."""
        import cv2

        sv._fill(img, sv.project(self.h, body.corners(t)), PAINT_BGR[body.paint])
        if self.tags is None:
            return
        side = 120
        dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, self.tags))
        marker = cv2.aruco.generateImageMarker(dictionary, int(body.name), side)
        x, y, a = (float(v) for v in body.pose(t))
        e_u = np.array([math.cos(a), math.sin(a)])  # the tag's +x (its image columns)
        e_v = np.array([math.sin(a), -math.cos(a)])  # its image rows, seen from above
        h = 0.5 * self.tag_side
        floor = np.array([[x, y]]) + h * np.array(
            [-e_u - e_v, e_u - e_v, e_u + e_v, -e_u + e_v])
        src = np.array([[0, 0], [side, 0], [side, side], [0, side]], np.float32) - 0.5
        warp = cv2.getPerspectiveTransform(src, sv.project(self.h, floor).astype(np.float32))
        size = (img.shape[1], img.shape[0])
        ink = cv2.warpPerspective(np.full((side, side), 255, np.uint8), warp, size)
        tag = cv2.warpPerspective(cv2.cvtColor(marker, cv2.COLOR_GRAY2BGR), warp, size)
        alpha = ink.astype(np.float32)[..., None] / 255.0
        img[:] = (img * (1 - alpha) + tag * alpha).astype(np.uint8)

    def visible(self, body: Body, t: float) -> float:
        """Fraction of the body's image area that the column does not hide at time t (s)."""
        import cv2

        poly = sv.project(self.h, body.corners(t))
        w, h = self.base.shape[1], self.base.shape[0]
        mask = np.zeros((h, w), np.uint8)
        sv._fill(mask, poly, 255)
        total = int(np.count_nonzero(mask))
        if not self.column or body.pose(t)[0] <= COLUMN[0][0] or total == 0:
            return 1.0
        cover = np.zeros_like(mask)
        sv._fill(cover, _column_polygon(self.camera, self.k), 255)
        return 1.0 - np.count_nonzero(cv2.bitwise_and(mask, cover)) / total


def write_video(renderer: Renderer, path: Path, n_frames: int, fps: float = sv.FPS,
                seed: int = 7, t0: float = 0.0) -> Path:
    """Render ``n_frames`` frames into an MJPG video, frame k at scene time ``t0 + k / fps``
    (s)."""
    import cv2

    rng = np.random.default_rng(seed)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps,
                             renderer.camera.size)
    for i in range(n_frames):
        writer.write(renderer.frame(t0 + i / fps, rng))
    writer.release()
    return path


def tape_marks(camera: Camera, rng: np.random.Generator, sigma: float = 0.3):
    """The tape marks every 0.5 m that the camera sees: x (m), and their left and right
    pixels in its (distorted) image, clicked with ``sigma`` px of noise."""
    w, h = camera.size
    x = np.arange(3.0, 12.01, 0.5)
    left = camera.to_pixel(np.column_stack([x, 0 * x]))
    right = camera.to_pixel(np.column_stack([x, 0 * x + sv.FLUME_WIDTH]))
    seen = np.all((left >= 5) & (left <= [w - 5, h - 5]) & (right >= 5)
                  & (right <= [w - 5, h - 5]), axis=1)
    x, left, right = x[seen], left[seen], right[seen]
    return (x, left + rng.normal(0, sigma, left.shape), right + rng.normal(0, sigma, right.shape))


def _tape_table(x, left, right, table: str) -> str:
    def rows(a):
        return ", ".join(f"[{u:.2f}, {v:.2f}]" for u, v in a)

    return (f"[{table}]\nx = [{', '.join(f'{v:g}' for v in x)}]\n"
            f"left = [{rows(left)}]\nright = [{rows(right)}]\nwidth = {sv.FLUME_WIDTH}\n")


def write_calibration(camera: Camera, path: Path, *, rng: np.random.Generator,
                      sigma: float = 0.3, extra: str = "", max_error: float = 5.0) -> Path:
    """A tape-mark calibration file of the camera: the marks every 0.5 m that it sees,
    clicked in its (distorted) image with ``sigma`` px of noise."""
    marks = tape_marks(camera, rng, sigma)
    path.write_text(f"{extra}max_reprojection_error = {max_error:g}\n\n"
                    + _tape_table(*marks, "tape_marks"))
    return path


def write_cameras(path: Path, cameras: list[tuple[str, Camera, float]], *,
                  rng: np.random.Generator, sigma: float = 0.3) -> Path:
    """A calibration file of several cameras: ``(name, camera, time_offset)`` each, one
    ``[[cameras]]`` table with its tape marks."""
    text = ""
    for name, camera, offset in cameras:
        marks = tape_marks(camera, rng, sigma)
        text += (f'[[cameras]]\nname = "{name}"\ntime_offset = {offset:g}\n'
                 + _tape_table(*marks, "cameras.tape_marks") + "\n")
    path.write_text(text)
    return path


def board_views(camera: Camera, board: tuple[int, int] = (9, 6), square: float = 0.025,
                n_views: int = 10, seed: int = 3) -> list[np.ndarray]:
    """Grey photos of a checkerboard held at different poses in front of the camera.

    Parameters
    ----------
    camera : Camera
        Its intrinsics and distortion are used (not its pose over the flume).
    board : tuple of int
        Inner corners per row and per column.
    square : float
        Side of a square (m).
    n_views : int
        Number of photos.

    Returns
    -------
    list of ndarray, shape (rows, cols), uint8
        Rendered with 2 × 2 supersampling and a little noise.
    """
    import cv2

    w, h = camera.size
    rng = np.random.default_rng(seed)
    vv, uu = np.mgrid[0:2 * h, 0:2 * w].astype(float)
    lens = camera.lens()
    pix = np.stack([(uu - 0.5) / 2, (vv - 0.5) / 2], -1)
    ideal = pix if lens is None else lens.undistort(pix)
    rays = np.concatenate([(ideal - camera.k[:2, 2]) / camera.focal,
                           np.ones(ideal.shape[:-1] + (1,))], -1)
    cols, rows = board[0] + 1, board[1] + 1
    size = np.array([cols * square, rows * square])
    views = []
    for i in range(n_views):
        # spread the board over the image: its centre on a 3 x 3 grid of directions, tilted
        gx, gy = (i % 3) - 1, ((i // 3) % 3) - 1
        depth = 0.38 + 0.08 * rng.random()
        rvec = np.array([0.35 * rng.uniform(-1, 1), 0.35 * rng.uniform(-1, 1),
                         0.3 * rng.uniform(-1, 1)])
        rot, _ = cv2.Rodrigues(rvec)
        centre = np.array([gx * 0.3 * depth * w / camera.focal,
                           gy * 0.3 * depth * h / camera.focal, depth])
        t = centre - rot[:, :2] @ (size / 2)
        hb = np.column_stack([rot[:, 0], rot[:, 1], t])  # board (bx, by, 1) → ray
        b = rays @ np.linalg.inv(hb).T
        bx, by = b[..., 0] / b[..., 2], b[..., 1] / b[..., 2]
        qi, qj = np.floor(bx / square), np.floor(by / square)
        on_board = (qi >= 0) & (qi < cols) & (qj >= 0) & (qj < rows) & (b[..., 2] > 0)
        border = (bx >= -square) & (bx < (cols + 1) * square) & (by >= -square) \
            & (by < (rows + 1) * square) & (b[..., 2] > 0)
        img = np.full(bx.shape, 90.0)
        img[border] = 235.0
        img[on_board & ((qi + qj) % 2 == 0)] = 25.0
        small = cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA)
        small += rng.normal(0, 2.0, small.shape)
        views.append(np.clip(small, 0, 255).astype(np.uint8))
    return views
