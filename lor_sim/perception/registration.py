"""Registration: the camera's pose corrected from the table it sees.

A camera bumped by a couple of centimetres or degrees after calibration sees the table tens
of pixels away from where its calibration puts it -- as far as an object may stray from a
slot.  :func:`register_table` corrects the pose from one frame of the table:

1. the *observed silhouette*: pixels of the table's own colours (named as in
   :mod:`lor_sim.perception.state`), closed over the gaps objects and shadows leave, at most
   ``WORK_WIDTH`` pixels wide; its largest blob's outline, subsampled, is the evidence;
2. the *predicted silhouette*: the convex hull of the table slab's eight corners
   (:meth:`TableDescription.slab_corners`) projected with a candidate pose;
3. Gauss-Newton over the six pose parameters (a small rotation and translation of the
   camera) minimises the outline points' distances to the predicted hull's edges, with
   Tukey weights narrowing from coarse to fine, so that outline drawn by an occluder (the
   arm in front of the table, a table leg) counts as an outlier and not as table.

The result is a :class:`Registration`: the corrected calibration, how far the table's
corners moved in the image, the share of outline points that fit, and the residual.  If
the fit fails, moves the corners implausibly far or fits too few points, the calibration is
kept and the reason given.
"""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from lor_sim.perception.geometry import CameraCalibration, TableDescription
from lor_sim.perception.state import named_pixels

WORK_WIDTH = 320
"""Width (pixels) at which the silhouette is extracted."""
OUTLINE_POINTS = 600
TUKEY_SCHEDULE = (32.0, 20.0, 12.0, 6.0)
"""Tukey thresholds (pixels at ``WORK_WIDTH``), coarse to fine: outline points farther from
the hull are outliers; starting wide lets a far-off pose be pulled in."""
MAX_CORNER_SHIFT = 0.15
"""Largest corner displacement accepted, as a share of the image diagonal."""
MIN_INLIERS = 0.4
ITERATIONS = 16


@dataclasses.dataclass(frozen=True)
class Registration:
    """The calibration to use (corrected, or the given one), and the evidence."""

    calibration: CameraCalibration
    corrected: bool
    corner_shift_px: float
    inlier_fraction: float
    residual_px: float
    reason: str = ""

    def to_dict(self) -> dict:
        return {"corrected": self.corrected, "corner_shift_px": round(self.corner_shift_px, 2),
                "inlier_fraction": round(self.inlier_fraction, 4), "residual_px": round(self.residual_px, 3),
                "reason": self.reason}


def _outline(frame: np.ndarray, calibration: CameraCalibration, table: TableDescription, scale: float) -> np.ndarray:
    """Outline points (pixels of the full frame) of the table-and-objects silhouette."""
    size = (max(2, round(calibration.width * scale)), max(2, round(calibration.height * scale)))
    small = frame if size == calibration.size else cv2.resize(frame, size, interpolation=cv2.INTER_AREA)
    named = named_pixels(small, calibration.scaled(*size), table, full_frame=True)
    mask = (named >= len(table.objects)).astype(np.uint8)  # the table's own colours
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((7, 7), np.uint8))
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if count < 2:
        return np.zeros((0, 2))
    largest = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    contours, _ = cv2.findContours((labels == largest).astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    points = max(contours, key=len).reshape(-1, 2).astype(float)
    points = points[np.linspace(0, len(points) - 1, min(OUTLINE_POINTS, len(points))).astype(int)]
    return (points + 0.5) / scale - 0.5


def _hull_edges(calibration: CameraCalibration, rvec, tvec, corners: np.ndarray) -> np.ndarray:
    pixels, _ = cv2.projectPoints(corners.reshape(-1, 1, 3), rvec, tvec, calibration.K, calibration.dist)
    hull = cv2.convexHull(pixels.reshape(-1, 2).astype(np.float32)).reshape(-1, 2).astype(float)
    return np.stack([hull, np.roll(hull, -1, axis=0)], axis=1)  # (M, 2, 2) segments


def _distances(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    a, b = segments[:, 0], segments[:, 1]
    ab = b - a
    t = np.clip(np.einsum("nmk,mk->nm", points[:, None, :] - a[None], ab) / np.maximum((ab * ab).sum(1), 1e-12), 0, 1)
    nearest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1)


def _pose(rvec0, tvec0, delta: np.ndarray):
    """The pose turned by ``delta[:3]`` (camera frame) and shifted by ``delta[3:]``."""
    turn = cv2.Rodrigues(delta[:3])[0]
    rotation = turn @ cv2.Rodrigues(rvec0)[0]
    return cv2.Rodrigues(rotation)[0].ravel(), turn @ tvec0 + delta[3:]


def _tukey(residuals: np.ndarray, c: float) -> np.ndarray:
    u = residuals / c
    return np.where(np.abs(u) < 1, (1 - u * u) ** 2, 0.0)


def register_table(frame: np.ndarray, calibration: CameraCalibration, table: TableDescription) -> Registration:
    """The camera's pose corrected from the table seen in ``frame`` (module docstring)."""
    calibration.check_frame(frame.shape)
    scale = min(1.0, WORK_WIDTH / calibration.width)
    points = _outline(frame, calibration, table, scale)
    if len(points) < 20:
        return Registration(calibration, False, 0.0, 0.0, 0.0, "no table outline to align")
    corners = table.slab_corners()
    delta = np.zeros(6)
    steps = np.array([1e-4] * 3 + [1e-4] * 3)
    prior = np.diag([0.0] * 3 + [1.0 / 0.02 ** 2] * 3) * 0.05  # translations beyond ~2 cm are unlikely
    for c in np.repeat(np.array(TUKEY_SCHEDULE) / scale, ITERATIONS // len(TUKEY_SCHEDULE)):
        base = _distances(points, _hull_edges(calibration, *_pose(calibration.rvec, calibration.tvec, delta), corners))
        weights = _tukey(base, c)
        if weights.sum() < 10:
            break
        J = np.empty((len(points), 6))
        for k in range(6):
            bumped = delta.copy()
            bumped[k] += steps[k]
            J[:, k] = (_distances(points, _hull_edges(calibration, *_pose(calibration.rvec, calibration.tvec, bumped),
                                                      corners)) - base) / steps[k]
        H = (J * weights[:, None]).T @ J + prior * weights.sum()
        g = (J * weights[:, None]).T @ base + prior @ delta * weights.sum()
        update = -np.linalg.solve(H + 1e-9 * np.eye(6), g)
        delta = delta + update
    c = TUKEY_SCHEDULE[-1] / scale
    rvec, tvec = _pose(calibration.rvec, calibration.tvec, delta)
    corrected = dataclasses.replace(calibration, rvec=rvec, tvec=tvec)
    final = _distances(points, _hull_edges(corrected, rvec, tvec, corners))
    inliers = final < c
    inlier_fraction = float(inliers.mean())
    residual = float(np.sqrt(np.mean(final[inliers] ** 2))) if inliers.any() else float("inf")
    top = table.table_corners()
    shift = float(np.max(np.linalg.norm(corrected.project(top) - calibration.project(top), axis=1)))
    if inlier_fraction < MIN_INLIERS:
        return Registration(calibration, False, shift, inlier_fraction, residual,
                            f"only {inlier_fraction:.0%} of the table outline fits (at least {MIN_INLIERS:.0%} needed)")
    if shift > MAX_CORNER_SHIFT * np.hypot(calibration.width, calibration.height):
        return Registration(calibration, False, shift, inlier_fraction, residual,
                            f"the fit moved a table corner {shift:.0f} px, too far for a bumped camera")
    return Registration(corrected, True, shift, inlier_fraction, residual)


__all__ = ["Registration", "register_table"]
