"""What the robot's RGB-D camera and its self-knowledge add to a perfect render: a RealSense
D435i-class sensor model, and the camera pose as the robot knows it.

A render is exact: depth to a fraction of a millimetre and the camera's pose from the simulator.
No robot sees like that. `SensorModel` turns a rendered frame into what a stereo depth camera of
the D435i class delivers, and `PoseEstimate` gives the camera pose the robot believes (its base
pose estimate from odometry, which drifts as it drives, times a camera mount whose calibration is
a little off). Both are on by default and set per scene (`[sensor]` in a scene file); the
simulator's truth stays in the world for training labels and for measuring accuracy only.

Depth (per pixel, in this order):

- axial noise: Gaussian, standard deviation `depth_sigma_at_1m_m * z**2` (stereo error grows with
  the square of distance: ~1 % at 1 m), part of it per pixel and part of it a smooth undulation
  over about 4 pixels (block matching correlates neighbours);
- quantisation in disparity: `d = f * b / z` rounded to `subpixel_px` of the native imager
  (`focal_native_px`, `baseline_m`), then to the 1 mm unit of the z16 stream;
- dropouts (depth 0, "no data", as the camera reports it): beyond `min_range_m` / `max_range_m`;
  at depth edges (pixels next to a jump larger than `edge_jump_m`, where one imager cannot see
  what the other sees) with probability `edge_dropout_p`; on dark surfaces (little texture and
  little IR return: RGB luminance under `dark_luminance`) and on shiny ones (specular highlights
  saturate the IR imagers: luminance over `bright_luminance`) with their probabilities; and at
  random with `random_dropout_p`.

RGB: a per-frame exposure gain (log-normal, `exposure_sigma`), then per-pixel Gaussian noise of
`rgb_noise_sigma` levels, rounded and clipped to 8 bits.

Pose: see `PoseEstimate`.
"""

from __future__ import annotations

import math

import msgspec
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

CORRELATION_PX = 4
"""Spacing of the grid the correlated part of the depth noise is interpolated from."""


def smooth_noise(h: int, w: int, rng: np.random.Generator) -> FloatArray:
    """Unit-variance noise correlated over about CORRELATION_PX pixels and continuous (bilinear
    between the nodes of a coarse grid, rescaled to unit variance): block matching makes a
    stereo camera's error a smooth undulation over its matching window, not steps."""
    gh, gw = -(-h // CORRELATION_PX) + 1, -(-w // CORRELATION_PX) + 1
    grid = rng.standard_normal((gh, gw))
    ys = np.arange(h) / CORRELATION_PX
    xs = np.arange(w) / CORRELATION_PX
    y0, x0 = ys.astype(int), xs.astype(int)
    fy, fx = (ys - y0)[:, None], (xs - x0)[None, :]
    top = grid[y0][:, x0] * (1 - fx) + grid[y0][:, x0 + 1] * fx
    bottom = grid[y0 + 1][:, x0] * (1 - fx) + grid[y0 + 1][:, x0 + 1] * fx
    out: FloatArray = top * (1 - fy) + bottom * fy
    # bilinear interpolation of unit noise has a variance between 4/9 and 1: rescale to one
    var = ((1 - fy) ** 2 + fy**2) * ((1 - fx) ** 2 + fx**2)
    out /= np.sqrt(var)
    return out


class SensorModel(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    """A D435i-class RGB-D camera (see the module docstring); `enabled = false` renders exact."""

    enabled: bool = True
    depth_sigma_at_1m_m: float = 0.01
    """Axial depth noise at 1 m (standard deviation); it scales with distance squared."""
    depth_correlated_share: float = 0.6
    """Share of the noise variance that is correlated over neighbouring pixels."""
    baseline_m: float = 0.050
    focal_native_px: float = 385.0
    """Depth imager focal length at its native 640 x 480."""
    subpixel_px: float = 0.08
    """Disparity resolution."""
    depth_unit_m: float = 0.001
    min_range_m: float = 0.28
    max_range_m: float = 6.0
    edge_jump_m: float = 0.04
    edge_dropout_p: float = 0.5
    dark_luminance: float = 0.05
    dark_dropout_p: float = 0.5
    bright_luminance: float = 0.98
    bright_dropout_p: float = 0.5
    random_dropout_p: float = 0.003
    rgb_noise_sigma: float = 2.0
    """Per-pixel RGB noise, 8-bit levels."""
    exposure_sigma: float = 0.08
    """Per-frame exposure gain, standard deviation of its logarithm."""

    def as_json(self) -> dict[str, object]:
        out: dict[str, object] = msgspec.to_builtins(self)
        return out

    def apply_rgb(
        self, rgb: npt.NDArray[np.uint8], rng: np.random.Generator
    ) -> npt.NDArray[np.uint8]:
        """The colour image as the camera delivers it."""
        if not self.enabled:
            return rgb
        gain = math.exp(rng.normal(0.0, self.exposure_sigma)) if self.exposure_sigma > 0 else 1.0
        out = rgb.astype(np.float32) * np.float32(gain)
        if self.rgb_noise_sigma > 0:
            out += rng.standard_normal(out.shape, dtype=np.float32) * np.float32(
                self.rgb_noise_sigma
            )
        noisy: npt.NDArray[np.uint8] = np.clip(np.rint(out), 0, 255).astype(np.uint8)
        return noisy

    def apply_depth(
        self,
        depth_m: npt.NDArray[np.float32],
        rgb: npt.NDArray[np.uint8],
        rng: np.random.Generator,
    ) -> npt.NDArray[np.float32]:
        """The depth image as the camera delivers it (0 where it has no data). `rgb` is the
        exact colour render of the same view (what the surfaces look like to the imagers)."""
        if not self.enabled:
            return depth_m
        h, w = depth_m.shape
        z = depth_m.astype(np.float64)
        # axial noise ~ z^2, part per pixel and part per 4 x 4 block
        sigma = self.depth_sigma_at_1m_m * z * z
        white = rng.standard_normal((h, w))
        share = self.depth_correlated_share
        noisy = z + sigma * (
            math.sqrt(1 - share) * white + math.sqrt(share) * smooth_noise(h, w, rng)
        )
        # disparity quantisation of the native imager, then the z16 stream's unit
        fb = self.focal_native_px * self.baseline_m
        with np.errstate(divide="ignore", invalid="ignore"):
            disparity = fb / np.maximum(noisy, 1e-6)
            disparity = np.maximum(np.rint(disparity / self.subpixel_px), 1.0) * self.subpixel_px
            noisy = fb / disparity
        noisy = np.rint(noisy / self.depth_unit_m) * self.depth_unit_m
        # dropouts
        drop = (z < self.min_range_m) | (z > self.max_range_m)
        drop |= rng.random((h, w)) < self.random_dropout_p
        jump = np.zeros((h, w), dtype=bool)
        dx = np.abs(np.diff(z, axis=1)) > self.edge_jump_m
        dy = np.abs(np.diff(z, axis=0)) > self.edge_jump_m
        jump[:, 1:] |= dx
        jump[:, :-1] |= dx
        jump[1:, :] |= dy
        jump[:-1, :] |= dy
        drop |= jump & (rng.random((h, w)) < self.edge_dropout_p)
        lum = (rgb.astype(np.float32) @ np.array([0.299, 0.587, 0.114], dtype=np.float32)) / 255
        drop |= (lum < self.dark_luminance) & (rng.random((h, w)) < self.dark_dropout_p)
        drop |= (lum > self.bright_luminance) & (rng.random((h, w)) < self.bright_dropout_p)
        noisy[drop] = 0.0
        return noisy.astype(np.float32)


class PoseModel(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    """How well the robot knows where its camera is.

    Odometry: the base pose estimate integrates the base's motion with errors whose variance
    grows with the distance driven and the angle turned (a random walk: after 1 m the position
    is off by `odometry_xy_per_sqrt_m` and the heading by `odometry_yaw_per_sqrt_m_rad`, after
    4 m by twice that). The estimate starts exact at each scene reset (the robot is localised at
    its start), and each localisation fix (`PoseEstimate.localise`, when the base has arrived
    where it drove to) replaces it by the truth plus the fix's residual error.

    Extrinsics: the camera's mount is calibrated to `extrinsic_xyz_m` per axis and
    `extrinsic_rpy_rad` per axis (standard deviations), an error drawn once per robot
    (`calibration_seed`) that stays for every run."""

    enabled: bool = True
    odometry_xy_per_sqrt_m: float = 0.01
    odometry_yaw_per_sqrt_m_rad: float = math.radians(0.5)
    odometry_yaw_per_sqrt_rad_rad: float = math.radians(0.5)
    """Heading error from turning on the spot, per square root of a radian turned."""
    localisation_xy_m: float = 0.002
    localisation_yaw_rad: float = math.radians(0.1)
    """Residual error of a localisation fix (standard deviations): the base localises when it
    has arrived at a stand-off pose, against the furniture it stands at (a scan matched to the
    map 0.3 to 0.6 m away), which bounds the drift; between fixes odometry drifts. The handle
    grasps of lids and drawers, which take the handle from the map, tolerate about 5 mm
    (docs/executor.md, "Sensing")."""
    extrinsic_xyz_m: float = 0.002
    extrinsic_rpy_rad: float = math.radians(0.2)
    calibration_seed: int = 7

    def as_json(self) -> dict[str, object]:
        out: dict[str, object] = msgspec.to_builtins(self)
        return out

    def extrinsic_error(self) -> FloatArray:
        """camera_true_T_camera_believed: the mount calibration's error, 4 x 4 (identity when
        disabled)."""
        if not self.enabled:
            return np.eye(4)
        rng = np.random.default_rng(self.calibration_seed)
        t = rng.normal(0.0, self.extrinsic_xyz_m, 3)
        rpy = rng.normal(0.0, self.extrinsic_rpy_rad, 3)
        out = np.eye(4)
        out[:3, :3] = rotation_rpy(*rpy)
        out[:3, 3] = t
        return out


def rotation_rpy(roll: float, pitch: float, yaw: float) -> FloatArray:
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    out: FloatArray = rz @ ry @ rx
    return out


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class PoseEstimate:
    """The robot's belief about its base pose: odometry integrated from the base's motion with
    the errors of a `PoseModel`. `update(true_pose)` each control tick; `base_pose()` is what the
    robot believes; `believed_T_true()` maps a world point as it truly is to where the robot
    believes it (4 x 4)."""

    def __init__(self, model: PoseModel, seed: int | None) -> None:
        self.model = model
        self._rng = np.random.default_rng(None if seed is None else [seed, 9173])
        self._true: tuple[float, float, float] | None = None
        self._est: tuple[float, float, float] | None = None

    def reset(self, true_pose: tuple[float, float, float], seed: int | None) -> None:
        """Localised exactly at `true_pose` (a scene reset)."""
        self._rng = np.random.default_rng(None if seed is None else [seed, 9173])
        self._true = true_pose
        self._est = true_pose

    def localise(self, true_pose: tuple[float, float, float]) -> None:
        """A localisation fix against the map: the estimate becomes `true_pose` off by the
        fix's residual error (in the base frame); the yaw keeps its turn count."""
        self._true = true_pose
        m = self.model
        if not m.enabled:
            self._est = true_pose
            return
        ex, ey = self._rng.normal(0.0, m.localisation_xy_m, 2)
        eyaw = float(self._rng.normal(0.0, m.localisation_yaw_rad))
        x, y, yaw = true_pose
        c, s = math.cos(yaw), math.sin(yaw)
        self._est = (float(x + c * ex - s * ey), float(y + s * ex + c * ey), float(yaw + eyaw))

    def update(self, true_pose: tuple[float, float, float]) -> None:
        """Integrate the motion since the last update, with odometry's errors."""
        if self._true is None or self._est is None:
            self.reset(true_pose, None)
            return
        tx0, ty0, tyaw0 = self._true
        tx1, ty1, tyaw1 = true_pose
        # the motion in the base frame at the previous pose
        c, s = math.cos(tyaw0), math.sin(tyaw0)
        dx, dy = c * (tx1 - tx0) + s * (ty1 - ty0), -s * (tx1 - tx0) + c * (ty1 - ty0)
        dyaw = _wrap(tyaw1 - tyaw0)
        self._true = true_pose
        dist = math.hypot(dx, dy)
        if dist < 1e-9 and abs(dyaw) < 1e-9:
            return
        m = self.model
        if m.enabled:
            sxy = m.odometry_xy_per_sqrt_m * math.sqrt(dist)
            syaw = math.hypot(
                m.odometry_yaw_per_sqrt_m_rad * math.sqrt(dist),
                m.odometry_yaw_per_sqrt_rad_rad * math.sqrt(abs(dyaw)),
            )
            ex, ey, eyaw = self._rng.normal(0.0, 1.0, 3)
            dx, dy, dyaw = dx + sxy * ex, dy + sxy * ey, dyaw + syaw * eyaw
        ex0, ey0, eyaw0 = self._est
        c, s = math.cos(eyaw0), math.sin(eyaw0)
        # the yaw is not wrapped: like the base's yaw joint, it is continuous
        self._est = (
            float(ex0 + c * dx - s * dy),
            float(ey0 + s * dx + c * dy),
            float(eyaw0 + dyaw),
        )

    def base_pose(self) -> tuple[float, float, float]:
        if self._est is None:
            raise RuntimeError("the pose estimate was never reset")
        return self._est

    def believed_T_true(self) -> FloatArray:  # noqa: N802
        """4 x 4: the believed base pose times the inverse of the true one (planar)."""
        if self._est is None or self._true is None:
            return np.eye(4)
        return se2(*self._est) @ np.linalg.inv(se2(*self._true))

    def yaw_error_rad(self) -> float:
        """Believed minus true heading."""
        if self._est is None or self._true is None:
            return 0.0
        return self._est[2] - self._true[2]

    def to_true(self, pose: tuple[float, float, float]) -> tuple[float, float, float]:
        """A base pose the robot believes in, as it truly is (where a setpoint really drives);
        the yaw stays continuous (never wrapped)."""
        p = np.linalg.inv(self.believed_T_true()) @ np.array([pose[0], pose[1], 0.0, 1.0])
        return float(p[0]), float(p[1]), pose[2] - self.yaw_error_rad()

    def to_believed(self, pose: tuple[float, float, float]) -> tuple[float, float, float]:
        """A true base pose (a setpoint read back) as the robot believes it."""
        p = self.believed_T_true() @ np.array([pose[0], pose[1], 0.0, 1.0])
        return float(p[0]), float(p[1]), pose[2] + self.yaw_error_rad()

    def point_to_believed(self, p: npt.ArrayLike) -> FloatArray:
        v = np.append(np.asarray(p, dtype=np.float64)[:3], 1.0)
        out: FloatArray = (self.believed_T_true() @ v)[:3]
        return out


def se2(x: float, y: float, yaw: float) -> FloatArray:
    out = np.eye(4)
    c, s = math.cos(yaw), math.sin(yaw)
    out[:2, :2] = [[c, -s], [s, c]]
    out[0, 3], out[1, 3] = x, y
    return out
