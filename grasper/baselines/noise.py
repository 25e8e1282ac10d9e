"""Samples of the workcell's true noise model, for the Monte Carlo baseline.

Each sample is one possible world: a camera calibration error (``CameraNoise``:
offset, yaw, scale, truncated normals), per-vertex perception jitter (perception's
bound ``SENSING_ERROR_MM`` plus the object's own Hausdorff distance read as three
sigma), the arm's encoder offsets, link-length errors and per-move errors
(``uncertainty.REALISTIC``, clipped at ``CLIP_SIGMAS``) and a pad friction drawn
from ``FRICTION_RANGE``.  :func:`true_frame` maps sensed vertices into the frame of
the gripper as it really lands: ``u`` along the closing axis, ``v`` along the pads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from grasper import workcell
from grasper.sim.camera import CameraNoise
from grasper.sim.uncertainty import CLIP_SIGMAS, FRICTION_RANGE, REALISTIC, ArmUncertainty

__all__ = ["NoiseSamples", "draw_noise", "true_frame", "band_extent"]

Array = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class NoiseSamples:
    """``n`` drawn worlds; every field is an (n,) array (mm, rad, dimensionless)."""

    cam_dx: Array
    cam_dy: Array
    cam_yaw: Array
    cam_scale: Array
    shoulder: Array  # shoulder angle error, offset + repeat, rad
    elbow: Array
    yaw: Array
    link1: Array  # link length errors, mm
    link2: Array
    gripper: Array  # opening error, mm
    mu: Array  # pad friction
    jitter_unit: Array  # (n, 64, 2) unit-sigma vertex jitter, clipped at CLIP_SIGMAS

    @property
    def n(self) -> int:
        return int(self.mu.shape[0])


def _tnorm(rng: np.random.Generator, sigma: float, clip: float, n: int) -> Array:
    return sigma * np.clip(rng.standard_normal(n), -clip, clip)


def draw_noise(
    rng: np.random.Generator, n: int, camera: CameraNoise | None = None,
    arm: ArmUncertainty = REALISTIC,
) -> NoiseSamples:
    """``n`` worlds drawn from the true noise model with ``rng``."""
    cam = camera if camera is not None else CameraNoise()
    t, k = cam.truncation_sigma, CLIP_SIGMAS

    def joint(name: str, deg: bool) -> Array:
        f = math.radians(1.0) if deg else 1.0
        return f * (_tnorm(rng, arm.offset_sigma[name], k, n) + _tnorm(rng, arm.repeat_sigma[name], k, n))

    return NoiseSamples(
        cam_dx=_tnorm(rng, cam.offset_sigma_mm, t, n),
        cam_dy=_tnorm(rng, cam.offset_sigma_mm, t, n),
        cam_yaw=np.radians(_tnorm(rng, cam.rotation_sigma_deg, t, n)),
        cam_scale=1.0 + _tnorm(rng, cam.scale_sigma, t, n),
        shoulder=joint("shoulder", True),
        elbow=joint("elbow", True),
        yaw=joint("yaw", True),
        link1=_tnorm(rng, arm.link_sigma_mm, k, n),
        link2=_tnorm(rng, arm.link_sigma_mm, k, n),
        gripper=joint("gripper", False),
        mu=rng.uniform(FRICTION_RANGE[0], FRICTION_RANGE[1], n),
        jitter_unit=np.clip(rng.standard_normal((n, 64, 2)), -k, k),
    )


def _tip_error(s: NoiseSamples, x: float, y: float) -> tuple[Array, Array, Array]:
    """Tip displacement (dx, dy) mm and closing-axis turn (rad) of a move to (x, y)."""
    l1, l2 = workcell.LINK1_MM, workcell.LINK2_MM
    r = max(math.hypot(x, y), 1e-6)
    q2 = math.acos(max(-1.0, min(1.0, (r * r - l1 * l1 - l2 * l2) / (2 * l1 * l2))))
    q1 = math.atan2(y, x) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    ex, ey = l1 * math.cos(q1), l1 * math.sin(q1)
    dx = -s.shoulder * y - s.elbow * (y - ey) + s.link1 * math.cos(q1) + s.link2 * math.cos(q1 + q2)
    dy = s.shoulder * x + s.elbow * (x - ex) + s.link1 * math.sin(q1) + s.link2 * math.sin(q1 + q2)
    return dx, dy, s.shoulder + s.elbow + s.yaw


def true_frame(
    s: NoiseSamples, vertices: Array, sigma_mm: float, x: float, y: float, angle_deg: float,
    salt: int = 0,
) -> tuple[Array, Array, Array]:
    """Sensed ``vertices`` (m,2) as they really lie in the landed gripper's frame.

    Returns ``(u, v, turn)``: (n, m) coordinates, mm, and the (n,) relative turn of
    the gripper against the object (rad).  ``sigma_mm`` is the vertex jitter;
    objects with different ``salt`` get independent jitter (for up to 64 vertices).
    """
    m = vertices.shape[0]
    pool = np.roll(s.jitter_unit, -11 * salt, axis=1)
    jit = pool[:, np.arange(m) % pool.shape[1], :] * sigma_mm
    cx, cy = workcell.WORKSPACE_CENTER_MM
    px = vertices[None, :, 0] + jit[:, :, 0] - cx
    py = vertices[None, :, 1] + jit[:, :, 1] - cy
    c, sn, k = np.cos(s.cam_yaw)[:, None], np.sin(s.cam_yaw)[:, None], s.cam_scale[:, None]
    wx = cx + k * (c * px - sn * py) + s.cam_dx[:, None]
    wy = cy + k * (sn * px + c * py) + s.cam_dy[:, None]
    dx, dy, turn = _tip_error(s, x, y)
    a = math.radians(angle_deg) + turn[:, None]
    ox, oy = wx - (x + dx[:, None]), wy - (y + dy[:, None])
    u = np.cos(a) * ox + np.sin(a) * oy
    v = -np.sin(a) * ox + np.cos(a) * oy
    return u, v, turn - s.cam_yaw


def band_extent(u: Array, v: Array, half_band_mm: float) -> tuple[Array, Array, Array]:
    """Per sample, the polygon (n, m) clipped to ``|v| <= half_band_mm``.

    Returns ``(left, right, nearest)``: how far it reaches along ``-u`` and ``+u``
    (>= 0, as ``geometry.min_span``) and its smallest ``|u|`` (as
    ``geometry.closest_distance``; ``inf`` when it misses the band).  A clipped
    polygon reaching both sides of ``u = 0`` counts as 0 even when its parts in
    the band are disjoint (conservative for a neighbour around the grasp point).
    """
    u0, v0 = u, v
    u1, v1 = np.roll(u, -1, axis=1), np.roll(v, -1, axis=1)
    dv = v1 - v0
    flat = np.abs(dv) < 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        ta = np.where(flat, 0.0, (-half_band_mm - v0) / dv)
        tb = np.where(flat, 1.0, (half_band_mm - v0) / dv)
    lo = np.clip(np.minimum(ta, tb), 0.0, 1.0)
    hi = np.clip(np.maximum(ta, tb), 0.0, 1.0)
    ok = (lo <= hi) & (~flat | (np.abs(v0) <= half_band_mm))
    ok &= flat | ((np.maximum(ta, tb) >= 0.0) & (np.minimum(ta, tb) <= 1.0))
    ua, ub = u0 + lo * (u1 - u0), u0 + hi * (u1 - u0)
    umin = np.where(ok, np.minimum(ua, ub), np.inf).min(axis=1)
    umax = np.where(ok, np.maximum(ua, ub), -np.inf).max(axis=1)
    near = np.where(ok, np.minimum(np.abs(ua), np.abs(ub)), np.inf).min(axis=1)
    near = np.where((umin <= 0.0) & (umax >= 0.0), 0.0, near)  # reaches both sides: across the axis
    hit = np.isfinite(umin)
    left = np.where(hit, np.maximum(0.0, -umin), 0.0)
    right = np.where(hit, np.maximum(0.0, umax), 0.0)
    return left, right, near
