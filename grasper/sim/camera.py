"""The simulated overhead camera: true outlines -> 8-bit grayscale image (sim side).

The camera renders the pieces' true outlines through the *true* calibration of this
workcell, which differs from the installation sheet's :meth:`CameraCalibration.nominal`
by seeded per-workcell errors, then degrades the picture as a 1990s monochrome TV camera
and frame grabber would: optical blur, pixel noise and uneven lighting.  It hands back
the image and the *nominal* calibration only; the true one stays on this side of the
wall (:attr:`OverheadCamera.true_calibration` is for tests and the scorer's plots).

Appearance: a light table (grey ~185) with *darker* pieces (grey 45-105, one grey per
piece per capture, like coloured plastic seen in monochrome).  Pieces are laminar prisms
of thickness ``PIECE_THICKNESS_MM``: what the camera sees is the union of the bottom
outline, the top outline (projected from its 6 mm height, so slightly enlarged away from
the optical axis: up to ~0.8 mm at the workspace corners) and the walls between them.

Rasterisation is anti-aliased: polygons are filled at ``supersampling`` times the image
resolution with sub-pixel vertex precision (cv2 fixed-point ``shift``) and area-averaged
down, so an edge's grey level encodes its sub-pixel position.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from grasper.calibration import CameraCalibration
from grasper.workcell import PIECE_THICKNESS_MM

__all__ = ["CameraNoise", "CameraErrors", "OverheadCamera"]

logger = logging.getLogger(__name__)

_SHIFT_BITS = 8  # cv2 fixed-point fractional bits for polygon vertices


@dataclass(frozen=True, slots=True)
class CameraNoise:
    """Every magnitude of the simulated camera, with the reasoning for each value.

    Per-workcell values (drawn once per ``OverheadCamera`` seed) are normal with the
    given sigma, truncated at ``truncation_sigma`` sigmas, so each has a hard bound.

    Attributes:
        offset_sigma_mm: 1.0 mm per table axis: camera position error.  A hand
            calibration of the 1990s (a ruler or a few marks on the table located in the
            image, camera on a ceiling bracket) finds the image centre to about one or
            two pixels (0.6-1.2 mm) and the mount drifts as it is bumped.  1 mm is the
            order at which a plan that grasps with the exact sensed span stubs a finger
            (issue 4: offsets of the order of 1 mm), while a few mm of extra opening
            absorb it.  Bound 2.5 mm per axis.
        rotation_sigma_deg: 0.3 deg about the vertical axis: squaring the camera to the
            table by eye against a ruler is good to a few tenths of a degree; 0.3 deg
            moves a point 120 mm from the centre by 0.6 mm.  Bound 0.75 deg.
        scale_sigma: 0.003 (0.3 %): the camera height and the lens's focal length are
            known to a few mm in 1250 mm and a fraction of a mm in 25 mm; 0.3 % is 0.36
            mm at 120 mm from the centre and 0.2 mm on a 60 mm span.  Bound 0.75 %.
        truncation_sigma: 2.5: per-workcell draws are clipped at this many sigmas.
        blur_sigma_px: 0.9 px Gaussian point spread: a CCIR/RS-170 CCD camera through
            a composite-video frame grabber resolves about 400-450 TV lines, i.e. the
            edge response spreads over 2-3 pixels; lens focus adds a little.
        noise_sigma_grey: 3.0 grey levels (of 255): a monochrome CCD camera of the time
            quoted ~48-50 dB S/N (1-1.5 levels), the analogue line and the grabber's
            8-bit ADC roughly double it.
        lighting_gradient: 0.15: a linear brightness gradient from the room's overhead
            lamps, up to +-15 % at the far image corners (amount uniform in [0, 0.15] and
            direction uniform, drawn per workcell).
        vignetting: 0.10: 10 % light fall-off at the image corners (quadratic in the
            radius), a 25 mm lens at a working aperture (cos^4 alone gives ~4 %).
        table_grey: 185.0: the table top's grey level under the mean lighting.
        piece_grey_min: 45.0: darkest piece grey (coloured plastic seen in monochrome).
        piece_grey_max: 105.0: lightest piece grey; still >= 70 levels below the table.
        supersampling: 4: sub-pixels per pixel and axis for anti-aliased rendering.
    """

    offset_sigma_mm: float = 1.0
    rotation_sigma_deg: float = 0.3
    scale_sigma: float = 0.003
    truncation_sigma: float = 2.5
    blur_sigma_px: float = 0.9
    noise_sigma_grey: float = 3.0
    lighting_gradient: float = 0.15
    vignetting: float = 0.10
    table_grey: float = 185.0
    piece_grey_min: float = 45.0
    piece_grey_max: float = 105.0
    supersampling: int = 4

    def __post_init__(self) -> None:
        for name in (
            "offset_sigma_mm", "rotation_sigma_deg", "scale_sigma", "truncation_sigma",
            "blur_sigma_px", "noise_sigma_grey", "lighting_gradient", "vignetting",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
        if not 0.0 <= self.piece_grey_min <= self.piece_grey_max <= 255.0:
            raise ValueError(
                "need 0 <= piece_grey_min <= piece_grey_max <= 255, got "
                f"{self.piece_grey_min!r}, {self.piece_grey_max!r}"
            )
        if not 0.0 <= self.table_grey <= 255.0:
            raise ValueError(f"table_grey must be in [0, 255], got {self.table_grey!r}")
        if self.lighting_gradient + self.vignetting >= 1.0:
            raise ValueError("lighting_gradient + vignetting must be below 1")
        if not isinstance(self.supersampling, int) or not 1 <= self.supersampling <= 8:
            raise ValueError(f"supersampling must be an int in 1..8, got {self.supersampling!r}")

    @property
    def offset_bound_mm(self) -> float:
        """Largest calibration offset per table axis, mm."""
        return self.truncation_sigma * self.offset_sigma_mm

    @property
    def rotation_bound_deg(self) -> float:
        """Largest calibration rotation, degrees."""
        return self.truncation_sigma * self.rotation_sigma_deg

    @property
    def scale_bound(self) -> float:
        """Largest relative calibration scale error."""
        return self.truncation_sigma * self.scale_sigma


@dataclass(frozen=True, slots=True)
class CameraErrors:
    """One workcell's drawn camera errors (true minus nominal).

    Attributes:
        dx_mm: Camera position error along table x, mm.
        dy_mm: Camera position error along table y, mm.
        dyaw_deg: Camera rotation error about the vertical, degrees CCW.
        scale: Focal-length (image scale) factor, dimensionless, near 1.
        gradient: Fractional lighting gradient across the half field.
        gradient_dir_deg: Direction of increasing brightness in the image, degrees.
    """

    dx_mm: float
    dy_mm: float
    dyaw_deg: float
    scale: float
    gradient: float
    gradient_dir_deg: float

    def __post_init__(self) -> None:
        for name in ("dx_mm", "dy_mm", "dyaw_deg", "scale", "gradient", "gradient_dir_deg"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")
        if self.scale <= 0.0:
            raise ValueError(f"scale must be positive, got {self.scale!r}")

    @classmethod
    def draw(cls, rng: np.random.Generator, noise: CameraNoise) -> CameraErrors:
        """Draw one workcell's errors from ``noise``'s truncated normals."""

        def tnorm(sigma: float) -> float:
            z = float(np.clip(rng.standard_normal(), -noise.truncation_sigma, noise.truncation_sigma))
            return sigma * z

        return cls(
            dx_mm=tnorm(noise.offset_sigma_mm),
            dy_mm=tnorm(noise.offset_sigma_mm),
            dyaw_deg=tnorm(noise.rotation_sigma_deg),
            scale=1.0 + tnorm(noise.scale_sigma),
            gradient=float(rng.uniform(0.0, noise.lighting_gradient)),
            gradient_dir_deg=float(rng.uniform(0.0, 360.0)),
        )


_DEFAULT_NOISE = CameraNoise()


class OverheadCamera:
    """Seeded overhead camera of one simulated workcell.

    Args:
        seed: Workcell seed: fixes the calibration errors and the lighting; the n-th
            capture's pixel noise is fixed by ``(seed, n)``.
        noise: The camera's magnitudes.

    >>> cam = OverheadCamera(seed=1)
    >>> square = np.array([[310.0, -20.0], [350.0, -20.0], [350.0, 20.0], [310.0, 20.0]])
    >>> image, cal = cam.capture([square])
    >>> image.shape, image.dtype.name, cal == CameraCalibration.nominal()
    ((400, 400), 'uint8', True)
    >>> int(image[200, 200]) < 120 < int(image[20, 20])
    True
    """

    def __init__(self, seed: int, noise: CameraNoise = _DEFAULT_NOISE) -> None:
        if not isinstance(seed, int) or isinstance(seed, bool):
            raise TypeError(f"seed must be an int, got {seed!r}")
        self._seed = seed
        if not isinstance(noise, CameraNoise):
            raise TypeError(f"noise must be a CameraNoise, got {noise!r}")
        self._noise = noise
        self._nominal = CameraCalibration.nominal()
        self._errors = CameraErrors.draw(np.random.default_rng([seed, 0x0CA3]), self._noise)
        e = self._errors
        self._true = self._nominal.with_errors(
            dx_mm=e.dx_mm, dy_mm=e.dy_mm, dyaw_deg=e.dyaw_deg, scale=e.scale
        )
        self._lighting = _lighting_field(self._nominal, self._noise, e)
        self._captures = 0
        logger.info("camera seed %d: errors %s", seed, e)

    @property
    def noise(self) -> CameraNoise:
        """The magnitudes this camera was built with."""
        return self._noise

    @property
    def errors(self) -> CameraErrors:
        """This workcell's drawn errors (sim side only)."""
        return self._errors

    @property
    def true_calibration(self) -> CameraCalibration:
        """The calibration the picture is really taken with (sim side only)."""
        return self._true

    @property
    def nominal_calibration(self) -> CameraCalibration:
        """The installation-sheet calibration handed to the planner."""
        return self._nominal

    def capture(
        self,
        outlines_mm: Sequence[npt.ArrayLike],
        *,
        thickness_mm: float = PIECE_THICKNESS_MM,
        frame: int | None = None,
        view: int = 0,
    ) -> tuple[npt.NDArray[np.uint8], CameraCalibration]:
        """Take one picture of the pieces.

        Args:
            outlines_mm: True piece outlines, each an (N,2) table-frame polygon, mm
                (N >= 3, either orientation, no holes).
            thickness_mm: Piece thickness, mm: the top face is seen at this height.
            frame: Fixes the picture's pixel noise by ``(seed, frame)`` (the trial index, so
                a scene looks the same whatever was captured before); by default the
                n-th capture's noise is fixed by ``(seed, n)``.
            view: With ``frame``, the scene's n-th look (0: the first, the planning view;
                1: the look after a grasp put the piece back, :mod:`grasper.hand_eye`),
                each with its own pixel noise.

        Returns:
            ``(image, calibration)``: the (H,W) uint8 grayscale picture and the *nominal*
            calibration.

        Raises:
            ValueError: An outline is not an (N>=3, 2) finite array, or the thickness is
                negative.
        """
        if not (math.isfinite(thickness_mm) and thickness_mm >= 0.0):
            raise ValueError(f"thickness_mm must be finite and >= 0, got {thickness_mm!r}")
        polys = [_checked_outline(o, i) for i, o in enumerate(outlines_mm)]
        if frame is not None and (not isinstance(frame, int) or frame < 0):
            raise ValueError(f"frame must be an int >= 0, got {frame!r}")
        if not isinstance(view, int) or view < 0:
            raise ValueError(f"view must be an int >= 0, got {view!r}")
        key = [self._seed, 1, self._captures if frame is None else frame] + ([view] if view else [])
        rng = np.random.default_rng(key)
        self._captures += 1
        n = self._noise
        greys = rng.uniform(n.piece_grey_min, n.piece_grey_max, size=len(polys))
        albedo = _render_albedo(self._true, polys, greys, n, thickness_mm)
        if n.blur_sigma_px > 0.0:
            albedo = cv2.GaussianBlur(albedo, (0, 0), n.blur_sigma_px, borderType=cv2.BORDER_REFLECT)
        img = albedo * self._lighting
        img += rng.normal(0.0, n.noise_sigma_grey, size=img.shape).astype(np.float32)
        image = np.clip(np.rint(img), 0, 255).astype(np.uint8)
        logger.debug("capture %d: %d pieces", self._captures - 1, len(polys))
        return image, self._nominal


def _checked_outline(outline: npt.ArrayLike, index: int) -> npt.NDArray[np.float64]:
    arr = np.asarray(outline, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 3 or not np.all(np.isfinite(arr)):
        raise ValueError(f"outlines_mm[{index}] must be a finite (N>=3, 2) array, got shape {arr.shape}")
    return arr


def _to_fixed(uv_px: npt.NDArray[np.float64], ss: int) -> npt.NDArray[np.int32]:
    """Pixel coordinates -> cv2 fixed-point coordinates of the supersampled image."""
    sub = (uv_px + 0.5) * ss - 0.5
    return np.rint(sub * (1 << _SHIFT_BITS)).astype(np.int32)


def _render_albedo(
    cal: CameraCalibration,
    polys: list[npt.NDArray[np.float64]],
    greys: npt.NDArray[np.float64],
    noise: CameraNoise,
    thickness_mm: float,
) -> npt.NDArray[np.float32]:
    """Anti-aliased reflectance image (H,W) float32, grey levels under even lighting."""
    ss = noise.supersampling
    big = np.full((cal.height_px * ss, cal.width_px * ss), noise.table_grey, dtype=np.float32)
    for poly, grey in zip(polys, greys, strict=True):
        bottom = _to_fixed(cal.table_to_pixel(poly, 0.0), ss)
        top = _to_fixed(cal.table_to_pixel(poly, thickness_mm), ss)
        colour = float(grey)
        cv2.fillPoly(big, [bottom], colour, cv2.LINE_8, _SHIFT_BITS)
        cv2.fillPoly(big, [top], colour, cv2.LINE_8, _SHIFT_BITS)
        nxt = np.roll(np.arange(len(poly)), -1)
        for i, j in zip(range(len(poly)), nxt, strict=True):  # the walls between them
            quad = np.array([bottom[i], bottom[j], top[j], top[i]], dtype=np.int32)
            cv2.fillConvexPoly(big, quad, colour, cv2.LINE_8, _SHIFT_BITS)
    return cv2.resize(big, (cal.width_px, cal.height_px), interpolation=cv2.INTER_AREA)


def _lighting_field(
    cal: CameraCalibration, noise: CameraNoise, errors: CameraErrors
) -> npt.NDArray[np.float32]:
    """Multiplicative (H,W) lighting: a linear gradient times quadratic vignetting."""
    u = (np.arange(cal.width_px, dtype=np.float64) - (cal.width_px - 1) / 2.0) / (cal.width_px / 2.0)
    v = (np.arange(cal.height_px, dtype=np.float64) - (cal.height_px - 1) / 2.0) / (cal.height_px / 2.0)
    uu, vv = np.meshgrid(u, v)
    phi = math.radians(errors.gradient_dir_deg)
    gradient = 1.0 + errors.gradient * (uu * math.cos(phi) + vv * math.sin(phi)) / math.sqrt(2.0)
    vignette = 1.0 - noise.vignetting * (uu**2 + vv**2) / 2.0
    return (gradient * vignette).astype(np.float32)
