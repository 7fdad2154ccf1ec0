"""A simulated RGB-D camera modelled on the Intel RealSense D435.

Rendering uses pybullet's CPU rasteriser (``p.ER_TINY_RENDERER``), so it runs in
DIRECT mode with no GPU. One call gives an aligned colour, depth and segmentation
image; depth then goes through a stereo-noise model of the D435 (``DepthNoiseModel``).

Frames and conventions (shared with ``unimanip.embodiment``):

- Camera poses are 4x4 SE(3) matrices ``world_T_camera`` of the camera *optical* frame:
  z forward along the optical axis, x right in the image, y down in the image.
- Pixel ``(u, v)`` is column ``u`` (0 at the left) and row ``v`` (0 at the top); the
  centre of pixel ``(u, v)`` sits at those integer coordinates, so a point ``(x, y, z)``
  in the optical frame images at ``u = fx*x/z + cx``, ``v = fy*y/z + cy``.
- Depth is metric z along the optical axis (not the length of the ray), metres, float32;
  0 means "no value" (nothing hit, out of range, or a stereo hole).
- Segmentation holds pybullet body unique ids, -1 where nothing was hit. It is simulator
  ground truth: only judges and the ``oracle`` perception backend may use it.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np
import pybullet as p

from unimanip.embodiment import CameraIntrinsics
from unimanip.errors import ConfigError
from unimanip.perception.colour import SRGB_TO_XYZ, XYZ_TO_SRGB, srgb_decode, srgb_encode

__all__ = [
    "D435_WIDTH",
    "D435_HEIGHT",
    "d435_intrinsics",
    "intrinsics_from_vertical_fov",
    "DepthNoiseModel",
    "Lighting",
    "ColourResponse",
    "white_balance_gains",
    "daylight_xy",
    "RGBDFrame",
    "RGBDCamera",
    "projection_matrix",
    "view_matrix",
    "linearize_depth",
    "backproject",
    "look_at",
    "hand_eye_error",
]

log = logging.getLogger(__name__)

D435_WIDTH = 640
"""Width of the simulated D435's aligned RGB-D stream at full resolution, pixels."""
D435_HEIGHT = 480
"""Height of the simulated D435's aligned RGB-D stream at full resolution, pixels."""

# Optical frame (x right, y down, z forward) -> OpenGL eye frame (x right, y up, z back).
_OPTICAL_TO_GL = np.diag([1.0, -1.0, -1.0, 1.0])


# --------------------------------------------------------------------------- intrinsics


def d435_intrinsics(width: int = D435_WIDTH, height: int = D435_HEIGHT) -> CameraIntrinsics:
    """Pinhole intrinsics of the simulated D435's one aligned RGB-D stream, pixels.

    At 640x480: fx = fy = 615, cx = 320, cy = 240 (a simple default close to the real
    colour stream, which the depth is aligned to). Other sizes scale the same optics
    uniformly (``CameraIntrinsics.scaled``); keep the 4:3 aspect so pixels stay square.
    """
    if width <= 0 or height <= 0:
        raise ConfigError(f"camera size must be positive, got {width}x{height}")
    full = CameraIntrinsics(D435_WIDTH, D435_HEIGHT, 615.0, 615.0, 320.0, 240.0)
    if (width, height) == (D435_WIDTH, D435_HEIGHT):
        return full
    return full.scaled(width, height)


def intrinsics_from_vertical_fov(width: int, height: int,
                                 vertical_fov_deg: float) -> CameraIntrinsics:
    """Centred pinhole intrinsics with square pixels and the given vertical field of view.

    Meant for third-person (video) cameras that model no particular sensor.
    """
    if width <= 0 or height <= 0:
        raise ConfigError(f"camera size must be positive, got {width}x{height}")
    if not 0.0 < vertical_fov_deg < 180.0:
        raise ConfigError(
            f"vertical field of view must be in (0, 180) degrees, got {vertical_fov_deg}")
    f = (height / 2.0) / np.tan(np.radians(vertical_fov_deg) / 2.0)
    return CameraIntrinsics(width, height, float(f), float(f),
                            (width - 1) / 2.0, (height - 1) / 2.0)


def _check_intrinsics(intrinsics: CameraIntrinsics) -> None:
    k = intrinsics
    if k.width <= 0 or k.height <= 0:
        raise ConfigError(f"camera size must be positive, got {k.width}x{k.height}")
    if not (np.isfinite([k.fx, k.fy, k.cx, k.cy]).all() and k.fx > 0 and k.fy > 0):
        raise ConfigError(f"focal lengths must be positive and finite, got fx={k.fx}, fy={k.fy}")


# --------------------------------------------------------------------------- noise model


@dataclass(frozen=True)
class DepthNoiseModel:
    """Depth errors of an active-stereo camera such as the RealSense D435.

    ``apply`` turns an ideal z-depth image into what the sensor would report: axial
    Gaussian noise that grows with z squared (the disparity error is constant in
    pixels), holes and flying pixels at depth discontinuities, a working range, and
    1 mm quantisation. The defaults reproduce the D435 figures in FACTS.md:
    sigma_z ~ 0.95 mm at 0.5 m and 3.8 mm at 1 m.
    """

    baseline_m: float = 0.050
    """Stereo baseline B between the two infrared imagers, metres."""
    subpixel_px: float = 0.08
    """RMS disparity (sub-pixel matching) error s, pixels of the stereo imagers."""
    stereo_focal_px: float = 421.0
    """Focal length f of the stereo imagers in their own pixels.

    The noise is made where disparity is measured, on the depth imagers, so it does not
    depend on the size of the rendered (aligned) image. 421 px is the D435 depth imager
    at its native 848x480 mode and gives sigma_z = z^2 * s / (f * B) = 3.8 mm at 1 m.
    """
    min_depth_m: float = 0.11
    """Closest measurable depth, metres; anything nearer reads 0 (invalid)."""
    max_depth_m: float = 3.0
    """Farthest reported depth, metres; anything farther reads 0 (invalid)."""
    edge_hole_fraction: float = 0.02
    """Probability, per depth-discontinuity pixel, of an artefact there (dimensionless).

    An affected pixel becomes a hole (0) or, with probability ``flying_pixel_share``, a
    flying pixel whose depth is a random mix of the nearer and farther surface.
    """
    flying_pixel_share: float = 0.5
    """Share of edge artefacts that are flying pixels rather than holes (dimensionless)."""
    edge_jump_ratio: float = 0.05
    """A pixel is on a depth discontinuity when a 4-neighbour's depth differs by more than
    this fraction of the nearer depth (dimensionless; 0.05 = 5 cm at 1 m), or when a
    4-neighbour has no depth. Relative, so steeply tilted planes are not edges."""
    depth_unit_m: float = 0.001
    """Quantisation step of reported depth, metres (the D435's 1 mm depth unit); 0 = none."""
    enabled: bool = True
    """When False, ``apply`` returns the depth unchanged (an ideal sensor)."""

    def __post_init__(self) -> None:
        positive = {"baseline_m": self.baseline_m, "stereo_focal_px": self.stereo_focal_px}
        for name, value in positive.items():
            if not (np.isfinite(value) and value > 0):
                raise ConfigError(f"DepthNoiseModel.{name} must be positive, got {value}")
        if not (self.subpixel_px >= 0 and self.depth_unit_m >= 0):
            raise ConfigError("DepthNoiseModel.subpixel_px and depth_unit_m must be >= 0")
        if not 0 <= self.min_depth_m < self.max_depth_m:
            raise ConfigError(
                f"DepthNoiseModel needs 0 <= min_depth_m < max_depth_m, got "
                f"{self.min_depth_m} and {self.max_depth_m}")
        for name in ("edge_hole_fraction", "flying_pixel_share"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ConfigError(f"DepthNoiseModel.{name} must be in [0, 1], got {value}")
        if not self.edge_jump_ratio > 0:
            raise ConfigError(
                f"DepthNoiseModel.edge_jump_ratio must be positive, got {self.edge_jump_ratio}")

    def sigma_m(self, z_m: np.ndarray | float) -> np.ndarray | float:
        """Standard deviation of the axial depth noise at depth ``z_m``, metres."""
        return np.square(z_m) * self.subpixel_px / (self.stereo_focal_px * self.baseline_m)

    def discontinuities(self, depth: np.ndarray) -> np.ndarray:
        """(H, W) bool: valid pixels on a depth edge (see ``edge_jump_ratio``)."""
        z = np.asarray(depth, dtype=np.float32)
        valid = np.isfinite(z) & (z > 0)
        edge = np.zeros(z.shape, dtype=bool)
        for axis in (0, 1):
            a = [slice(None)] * 2
            b = [slice(None)] * 2
            a[axis], b[axis] = slice(None, -1), slice(1, None)
            za, zb, va, vb = z[tuple(a)], z[tuple(b)], valid[tuple(a)], valid[tuple(b)]
            with np.errstate(invalid="ignore"):
                jump = va & vb & (np.abs(za - zb) > self.edge_jump_ratio * np.minimum(za, zb))
            jump |= va ^ vb  # a valid pixel next to a hole or the void is an edge too
            edge[tuple(a)] |= jump & va
            edge[tuple(b)] |= jump & vb
        return edge

    def apply(self, depth: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """What the sensor reports for the ideal z-depth image ``depth``.

        ``depth`` is (H, W), metres along the optical axis, 0 (or non-finite) where there
        is no surface. Returns a new (H, W) float32 array in metres, 0 = invalid; the input
        is not modified. The result depends only on ``depth`` and the state of ``rng``, so
        a seeded generator gives the same image every time.
        """
        depth = np.asarray(depth)
        if depth.ndim != 2:
            raise ValueError(f"depth must be an (H, W) array, got shape {depth.shape}")
        if not self.enabled:
            return depth.astype(np.float32, copy=True)
        # float32 throughout: ample for millimetre depth, and twice as fast as float64.
        z = depth.astype(np.float32, copy=True)
        valid = np.isfinite(z) & (z > 0)
        z[~valid] = 0.0

        # Edge artefacts first, from the clean image: real holes and flying pixels come
        # from the matcher's window straddling two surfaces, not from the noise.
        if self.edge_hole_fraction > 0:
            edge_idx = np.flatnonzero(self.discontinuities(z))
            hit = edge_idx[rng.random(edge_idx.size) < self.edge_hole_fraction]
            if hit.size:
                fg, bg = _neighbourhood_min_max(z, hit)
                flying = (rng.random(hit.size) < self.flying_pixel_share) & (
                    bg > fg * (1.0 + self.edge_jump_ratio))
                mix = rng.random(hit.size, dtype=np.float32)
                flat = z.reshape(-1)  # a view: writes go into z
                flat[hit] = np.where(flying, fg + mix * (bg - fg), 0.0)
                valid = z > 0

        if self.subpixel_px > 0:
            zv = z[valid]
            z[valid] = zv + self.sigma_m(zv) * rng.standard_normal(zv.size, dtype=np.float32)
        if self.depth_unit_m > 0:
            # Rounded in float64 so each value is the float32 nearest to a whole number of
            # units (1.5 m reads exactly 1.5, as a 16-bit millimetre image would decode).
            steps = np.round(z.astype(np.float64) / self.depth_unit_m)
            z = (steps * self.depth_unit_m).astype(np.float32)
        in_range = valid & (z >= self.min_depth_m) & (z <= self.max_depth_m)
        return np.where(in_range, z, np.float32(0.0)).astype(np.float32, copy=False)


def _neighbourhood_min_max(z: np.ndarray, flat_idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest and farthest valid (> 0) depth in the 3x3 window around each given pixel.

    Gathers only at the given pixels (a few per cent of the edge pixels), which is far
    cheaper than min/max-filtering the whole image.
    """
    h, w = z.shape
    r, c = np.divmod(flat_idx, w)
    near = np.full(flat_idx.size, np.inf, dtype=z.dtype)
    far = np.zeros(flat_idx.size, dtype=z.dtype)
    for dr in (-1, 0, 1):
        rr = np.clip(r + dr, 0, h - 1)
        for dc in (-1, 0, 1):
            zz = z[rr, np.clip(c + dc, 0, w - 1)]
            near = np.where(zz > 0, np.minimum(near, zz), near)
            far = np.maximum(far, zz)
    return near, far


# --------------------------------------------------------------------------- frames


@dataclass(frozen=True)
class Lighting:
    """Directional light for TinyRenderer; the defaults suit a table-top scene.

    The light comes from above, a little to one side, so object tops are bright, sides
    are shaded differently and objects cast short shadows on the table.
    """

    direction_world: tuple[float, float, float] = (0.4, 0.3, 1.0)
    """Direction from the scene *towards* the light, world frame (need not be unit)."""
    color_rgb: tuple[float, float, float] = (1.0, 1.0, 1.0)
    """Light colour, each channel in [0, 1]."""
    distance_m: float = 3.0
    """Distance of the light from the origin, metres; places the shadow-map camera."""
    ambient: float = 0.6
    """Ambient coefficient (brightness of surfaces facing away from the light)."""
    diffuse: float = 0.35
    """Lambertian diffuse coefficient."""
    specular: float = 0.05
    """Specular coefficient."""
    shadows: bool = True
    """Cast shadows (about 1.5-2x the render time of TinyRenderer without them)."""

    def __post_init__(self) -> None:
        d = np.asarray(self.direction_world, dtype=float)
        if d.shape != (3,) or not np.isfinite(d).all() or np.linalg.norm(d) < 1e-9:
            raise ConfigError(
                f"Lighting.direction_world must be a non-zero 3-vector, got {self.direction_world}")
        if not self.distance_m > 0:
            raise ConfigError(f"Lighting.distance_m must be positive, got {self.distance_m}")

    def kwargs(self) -> dict:
        """Keyword arguments for ``pybullet.getCameraImage``."""
        return dict(
            lightDirection=[float(v) for v in self.direction_world],
            lightColor=[float(v) for v in self.color_rgb],
            lightDistance=float(self.distance_m),
            shadow=int(self.shadows),
            lightAmbientCoeff=float(self.ambient),
            lightDiffuseCoeff=float(self.diffuse),
            lightSpecularCoeff=float(self.specular),
        )


# --------------------------------------------------------------------------- colour response

D65_CCT_K = 6504.0
"""Correlated colour temperature of CIE illuminant D65, kelvin (CIE 15:2004: the nominal
6500 K times 1.4388/1.4380, the revised second radiation constant)."""

# The sRGB <-> CIE XYZ (D65) matrices and transfer function are perception.colour's
# (IEC 61966-2-1:1999); XYZ -> sRGB takes an illuminant's white point into the camera's
# linear RGB.
_LUMA = SRGB_TO_XYZ[1]
"""Relative luminance Y of linear sRGB (the middle row of the sRGB -> XYZ matrix)."""


def _srgb_encode(linear: np.ndarray) -> np.ndarray:
    """Linear light, clipped to [0, 1] -> sRGB-encoded values (an image's codes)."""
    return srgb_encode(np.clip(linear, 0.0, 1.0))


_DECODE_LUT = srgb_decode(np.arange(256) / 255.0)
"""Linear value of every 8-bit sRGB code (exact for uint8 images)."""


def daylight_xy(cct_k: float) -> tuple[float, float]:
    """CIE 1931 chromaticity (x, y) of the CIE daylight illuminant at ``cct_k`` kelvin.

    The daylight locus of CIE 15:2004 (Colorimetry, 3rd ed., section 3.1, eqs. 3.3-3.4),
    defined for 4000 K to 25000 K; at 6504 K it gives D65 (0.3127, 0.3291).
    """
    t = float(cct_k)
    if not 4000.0 <= t <= 25000.0:
        raise ConfigError(f"the CIE daylight locus is defined for 4000-25000 K, got {t:.0f} K")
    if t <= 7000.0:
        x = -4.6070e9 / t ** 3 + 2.9678e6 / t ** 2 + 0.09911e3 / t + 0.244063
    else:
        x = -2.0064e9 / t ** 3 + 1.9018e6 / t ** 2 + 0.24748e3 / t + 0.237040
    y = -3.000 * x * x + 2.870 * x - 0.275
    return x, y


def _white_linear_rgb(cct_k: float) -> np.ndarray:
    x, y = daylight_xy(cct_k)
    xyz = np.array([x / y, 1.0, (1.0 - x - y) / y])  # Y = 1
    return XYZ_TO_SRGB @ xyz


def white_balance_gains(illuminant_k: float,
                        balanced_for_k: float = D65_CCT_K) -> tuple[float, float, float]:
    """Per-channel linear-RGB gains of a camera balanced for ``balanced_for_k`` under
    daylight of ``illuminant_k`` (both CCTs in kelvin, on the CIE daylight locus).

    A white surface lit by the illuminant images at the illuminant's white point in
    linear sRGB divided by the white point the camera's balance assumes, channel by
    channel (a von Kries-style diagonal model in the camera's RGB, an approximation:
    real sensors balance in their own primaries). The gains are scaled to keep the
    luminance of white at 1, so white balance does not also change exposure. A
    higher ``illuminant_k`` than the balance gives a bluer image, a lower one a warmer.
    """
    gains = _white_linear_rgb(illuminant_k) / _white_linear_rgb(balanced_for_k)
    # Relative to white's luminance (the row sums to 1 only to 1e-7): exactly 1s at D65.
    gains = gains * (float(_LUMA.sum()) / float(_LUMA @ gains))
    return (float(gains[0]), float(gains[1]), float(gains[2]))


@dataclass(frozen=True)
class ColourResponse:
    """What the colour camera's exposure and white balance do to a rendered image.

    Applied to the rendered sRGB image in linear light: decode sRGB, multiply every
    channel by ``2 ** exposure_ev`` and its white-balance gain, encode, clip to 8 bits.
    The identity (0 EV, unit gains) leaves the image bit for bit as rendered.
    """

    exposure_ev: float = 0.0
    """Exposure error, stops: +1 doubles the light reaching each pixel (before clipping)."""
    white_balance_gains: tuple[float, float, float] = (1.0, 1.0, 1.0)
    """Linear-light gains of R, G, B (see :func:`white_balance_gains`)."""

    def __post_init__(self) -> None:
        g = np.asarray(self.white_balance_gains, dtype=float)
        if g.shape != (3,) or not np.isfinite(g).all() or (g <= 0).any():
            raise ConfigError("ColourResponse.white_balance_gains must be three positive "
                              f"numbers, got {self.white_balance_gains}")
        if not np.isfinite(self.exposure_ev):
            raise ConfigError(f"ColourResponse.exposure_ev must be finite, got {self.exposure_ev}")

    @property
    def is_identity(self) -> bool:
        return self.exposure_ev == 0.0 and tuple(self.white_balance_gains) == (1.0, 1.0, 1.0)

    @property
    def channel_gains(self) -> np.ndarray:
        """(3,) total linear-light gain of R, G, B: exposure times white balance."""
        return (2.0 ** self.exposure_ev) * np.asarray(self.white_balance_gains, dtype=float)

    def apply(self, rgb: np.ndarray) -> np.ndarray:
        """(H, W, 3) uint8 sRGB -> the same image through this exposure and white balance
        (a new uint8 array; the identity returns the input unchanged)."""
        if self.is_identity:
            return rgb
        rgb = np.asarray(rgb)
        if rgb.dtype != np.uint8 or rgb.shape[-1:] != (3,):
            raise ValueError(f"expected an (H, W, 3) uint8 image, got {rgb.dtype} {rgb.shape}")
        linear = _DECODE_LUT[rgb] * self.channel_gains
        return np.round(_srgb_encode(linear) * 255.0).astype(np.uint8)


@dataclass
class RGBDFrame:
    """One aligned RGB-D(-segmentation) image from the simulated camera."""

    rgb: np.ndarray
    """(H, W, 3) uint8 colour."""
    depth: np.ndarray
    """(H, W) float32, metres along the optical axis (z-depth, not ray length); 0 = invalid."""
    segmentation: np.ndarray
    """(H, W) int32 pybullet body unique ids, -1 where nothing was hit. Simulator ground
    truth: for judges and the oracle perception backend only, never the agent."""
    intrinsics: CameraIntrinsics
    """Pinhole intrinsics of all three images, pixels."""
    world_T_camera: np.ndarray = field(default_factory=lambda: np.eye(4))
    """(4, 4) pose of the optical frame (z forward, x right, y down) the frame was taken from."""


# --------------------------------------------------------------------------- geometry


def projection_matrix(intrinsics: CameraIntrinsics, near_m: float, far_m: float) -> np.ndarray:
    """The 4x4 OpenGL projection matrix (row-major) that images like ``intrinsics`` in TinyRenderer.

    It maps OpenGL eye coordinates (x right, y up, looking down -z) to clip coordinates so
    that a point with optical coordinates (x, y, z) lands on pixel column
    ``u = fx*x/z + cx`` and row ``v = fy*y/z + cy`` of pybullet's image (row 0 at the top),
    including off-centre principal points and fx != fy.

    TinyRenderer samples each pixel once, at integer window coordinates, and flips the
    image vertically, so (measured with pybullet 3.2.7) column ``u`` samples
    ``x_ndc = 2u/W - 1`` and row ``v`` samples ``y_ndc = 1 - 2(v + 1)/H``. The entries
    below invert exactly those maps. The depth rows are the standard OpenGL ones
    (``z_ndc`` in [-1, 1] between ``near_m`` and ``far_m``).
    """
    _check_intrinsics(intrinsics)
    if not 0 < near_m < far_m:
        raise ConfigError(f"need 0 < near_m < far_m, got near_m={near_m}, far_m={far_m}")
    w, h = float(intrinsics.width), float(intrinsics.height)
    n, f = float(near_m), float(far_m)
    P = np.zeros((4, 4))
    P[0, 0] = 2.0 * intrinsics.fx / w
    P[0, 2] = (w - 2.0 * intrinsics.cx) / w
    P[1, 1] = 2.0 * intrinsics.fy / h
    P[1, 2] = (2.0 * intrinsics.cy + 2.0 - h) / h
    P[2, 2] = -(f + n) / (f - n)
    P[2, 3] = -2.0 * f * n / (f - n)
    P[3, 2] = -1.0
    return P


def _check_pose(T: np.ndarray, name: str) -> np.ndarray:
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4) or not np.isfinite(T).all():
        raise ValueError(f"{name} must be a finite 4x4 pose, got shape {T.shape}")
    R = T[:3, :3]
    if (np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0
            or np.abs(T[3] - [0, 0, 0, 1]).max() > 1e-9):
        raise ValueError(
            f"{name} is not a rigid transform (rotation not orthonormal or last row not 0 0 0 1)")
    return T


def view_matrix(world_T_camera: np.ndarray) -> np.ndarray:
    """The 4x4 OpenGL view matrix (row-major, world -> GL eye) for an optical-frame pose."""
    T = _check_pose(world_T_camera, "world_T_camera")
    R, t = T[:3, :3], T[:3, 3]
    camera_T_world = np.eye(4)
    camera_T_world[:3, :3] = R.T
    camera_T_world[:3, 3] = -R.T @ t
    return _OPTICAL_TO_GL @ camera_T_world


def _gl_list(M: np.ndarray) -> list[float]:
    # pybullet, like OpenGL, takes 16 floats in column-major order.
    return [float(v) for v in np.asarray(M).T.reshape(-1)]


def linearize_depth(buffer: np.ndarray, near_m: float, far_m: float) -> np.ndarray:
    """Metric z-depth (metres, float64) from an OpenGL depth buffer in [0, 1].

    Inverts ``d = (z_ndc + 1) / 2`` with the standard perspective ``z_ndc``:
    ``z = f*n / (f - d*(f - n))``. A buffer value of 1 (the far plane) gives ``far_m``.
    """
    d = np.asarray(buffer, dtype=np.float64)
    return far_m * near_m / (far_m - d * (far_m - near_m))


def backproject(depth: np.ndarray, intrinsics: CameraIntrinsics) -> np.ndarray:
    """(H, W, 3) float32 points in the camera optical frame, metres, from z-depth.

    Pixel (u, v) with depth z maps to ``((u - cx) z / fx, (v - cy) z / fy, z)``; pixels
    with depth 0 (invalid) give the origin, so mask with ``depth > 0``.
    """
    z = np.asarray(depth, dtype=np.float64)
    if z.shape != (intrinsics.height, intrinsics.width):
        raise ValueError(
            f"depth has shape {z.shape}; intrinsics say ({intrinsics.height}, {intrinsics.width})")
    u = np.arange(intrinsics.width, dtype=np.float64)[None, :]
    v = np.arange(intrinsics.height, dtype=np.float64)[:, None]
    x = (u - intrinsics.cx) * z / intrinsics.fx
    y = (v - intrinsics.cy) * z / intrinsics.fy
    return np.stack([x, y, z], axis=-1).astype(np.float32)


def look_at(eye: Sequence[float], target: Sequence[float],
            up: Sequence[float] = (0.0, 0.0, 1.0)) -> np.ndarray:
    """The 4x4 optical-frame pose (z forward, x right, y down) at ``eye`` looking at ``target``.

    ``eye`` and ``target`` are world points, metres; ``up`` is the world direction that
    should point up in the image. When the view is (nearly) parallel to ``up`` (e.g. a
    camera looking straight down), the world axis least aligned with the view is used as
    ``up`` instead, so the pose is still well defined.
    """
    eye_v = np.asarray(eye, dtype=float).reshape(3)
    forward = np.asarray(target, dtype=float).reshape(3) - eye_v
    norm = np.linalg.norm(forward)
    if not norm > 1e-9:
        raise ConfigError(f"look_at needs eye and target apart; both are {eye_v.tolist()}")
    z = forward / norm
    up_v = np.asarray(up, dtype=float).reshape(3)
    if not np.linalg.norm(up_v) > 1e-9:
        raise ConfigError(f"look_at needs a non-zero up vector, got {up_v.tolist()}")
    x = np.cross(z, up_v / np.linalg.norm(up_v))
    if np.linalg.norm(x) < 1e-6:
        x = np.cross(z, np.eye(3)[np.argmin(np.abs(z))])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)  # completes a right-handed frame; points "down" w.r.t. up
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, eye_v
    return T


def hand_eye_error(rng: np.random.Generator, translation_m: float = 0.0,
                   rotation_rad: float = 0.0) -> np.ndarray:
    """A random hand-eye calibration error ``nominal_T_true`` (4x4, optical frame).

    The translation is ``translation_m`` long in a direction uniform on the sphere; the
    rotation turns ``rotation_rad`` about an axis uniform on the sphere. The true camera
    pose is ``world_T_nominal @ nominal_T_true``. Both directions are always drawn (two
    3-vectors from ``rng``), so one seed gives the same directions at any size; with
    both sizes 0 the result is exactly the identity.
    """
    if not (np.isfinite(translation_m) and translation_m >= 0
            and np.isfinite(rotation_rad) and rotation_rad >= 0):
        raise ConfigError(f"calibration error sizes must be finite and >= 0, got "
                          f"{translation_m} m and {rotation_rad} rad")
    direction = rng.standard_normal(3)
    axis = rng.standard_normal(3)
    T = np.eye(4)
    if translation_m == 0 and rotation_rad == 0:
        return T
    T[:3, 3] = translation_m * direction / np.linalg.norm(direction)
    k = axis / np.linalg.norm(axis)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    # Rodrigues: R = I + sin(a) K + (1 - cos(a)) K^2.
    T[:3, :3] = np.eye(3) + np.sin(rotation_rad) * K + (1.0 - np.cos(rotation_rad)) * (K @ K)
    return T


# --------------------------------------------------------------------------- camera


class RGBDCamera:
    """A D435-like RGB-D camera rendering a pybullet world with TinyRenderer (CPU).

    ``render`` gives colour, noisy depth and ground-truth segmentation from a pose;
    ``render_rgb`` gives colour only (third-person video). The camera holds no pose:
    the caller passes ``world_T_camera`` each time (e.g. from the wrist link).
    """

    def __init__(self, client: int, intrinsics: CameraIntrinsics,
                 noise: Optional[DepthNoiseModel] = DepthNoiseModel(),
                 near_m: float = 0.01, far_m: float = 10.0,
                 lighting: Lighting = Lighting(), seed: Optional[int] = None,
                 response: ColourResponse = ColourResponse()) -> None:
        """
        Args:
            client: pybullet physics client id (DIRECT or GUI).
            intrinsics: pinhole intrinsics of the aligned RGB-D stream, pixels.
            noise: depth noise model, or None for ideal depth (no range limits but the
                clipping planes).
            near_m, far_m: OpenGL clipping planes, metres. Geometry outside them is not
                drawn; the ratio far/near sets depth-buffer resolution (fine at 1000).
            lighting: light direction, coefficients and shadows.
            seed: seeds the camera's own generator, used when ``render`` gets no rng.
            response: exposure and white balance applied to the colour image after
                rendering (``SimConfig.variation``); the default leaves it as rendered.
                Depth and segmentation never see it.
        """
        _check_intrinsics(intrinsics)
        if not p.getConnectionInfo(physicsClientId=client).get("isConnected", 0):
            raise ConfigError(
                f"pybullet client {client} is not connected; connect before making a camera")
        self.client = client
        self.intrinsics = intrinsics
        self.noise = noise
        self.near_m = float(near_m)
        self.far_m = float(far_m)
        self.lighting = lighting
        self.response = response
        self._projection = _gl_list(projection_matrix(intrinsics, near_m, far_m))
        self._rng = np.random.default_rng(seed)

    def _image(self, world_T_camera: np.ndarray, flags: int):
        k = self.intrinsics
        t0 = time.perf_counter()
        _, _, rgba, depth_buffer, seg = p.getCameraImage(
            k.width, k.height,
            viewMatrix=_gl_list(view_matrix(world_T_camera)),
            projectionMatrix=self._projection,
            renderer=p.ER_TINY_RENDERER,
            flags=flags,
            physicsClientId=self.client,
            **self.lighting.kwargs(),
        )
        log.debug("TinyRenderer %dx%d took %.1f ms",
                  k.width, k.height, 1e3 * (time.perf_counter() - t0))
        # pybullet returns numpy arrays when built with numpy; reshape also covers lists.
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(k.height, k.width, 4)[..., :3].copy()
        return self.response.apply(rgb), depth_buffer, seg

    def render(self, world_T_camera: np.ndarray,
               rng: Optional[np.random.Generator] = None) -> RGBDFrame:
        """Render one frame from the optical-frame pose ``world_T_camera`` (4x4, world frame).

        ``rng`` draws the depth noise; None uses the camera's own generator (see ``seed``).
        """
        T = _check_pose(world_T_camera, "world_T_camera")
        k = self.intrinsics
        rgb, depth_buffer, seg = self._image(T, flags=0)
        seg = np.asarray(seg, dtype=np.int32).reshape(k.height, k.width)
        buffer = np.asarray(depth_buffer, dtype=np.float64).reshape(k.height, k.width)
        z = linearize_depth(buffer, self.near_m, self.far_m)
        # Where nothing was drawn the buffer holds the far plane: no surface, no depth.
        z[(seg < 0) | (buffer >= 1.0)] = 0.0
        depth = z.astype(np.float32)
        if self.noise is not None:
            depth = self.noise.apply(depth, self._rng if rng is None else rng)
        return RGBDFrame(rgb=rgb, depth=depth, segmentation=seg, intrinsics=k,
                         world_T_camera=T.copy())

    def render_rgb(self, world_T_camera: np.ndarray) -> np.ndarray:
        """(H, W, 3) uint8 colour only, from the optical-frame pose ``world_T_camera``.

        For third-person video: no depth noise, and pybullet is told to skip the
        segmentation mask.
        """
        T = _check_pose(world_T_camera, "world_T_camera")
        rgb, _, _ = self._image(T, flags=p.ER_NO_SEGMENTATION_MASK)
        return rgb
