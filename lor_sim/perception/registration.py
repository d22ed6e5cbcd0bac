"""Registration: the camera's pose corrected from the table it sees.

A camera bumped by a couple of centimetres or degrees after calibration sees the table tens
of pixels away from where its calibration puts it -- as far as an object may stray from a
slot.  :func:`register_table` corrects the pose from one frame of the table at rest, by
model-based silhouette matching (chamfer matching of the table's drawing):

1. the *observed outline*: pixels of the table's own colours (named as in
   :mod:`lor_sim.perception.pixels`, where the robot's paint has names of its own, so an
   orange arm link is not taken for wood), closed over the gaps objects and shadows leave, at
   most ``WORK_WIDTH`` pixels wide; the outer outlines of its blobs, less what lies on the
   border of the region examined, and their distance transform;
2. the *model outline*: points every ``EDGE_SPACING`` metres along the edges of the table's
   solid parts (:attr:`TableDescription.parts`: top, legs, rails, felt panels), kept where
   they project onto the outer outline of the parts' union drawn with the candidate pose
   (a silhouette of boxes is made of their edges);
3. Gauss-Newton over the six pose parameters (a small rotation and translation of the
   camera) minimises the observed distance transform at the model points, with Tukey
   weights narrowing from coarse to fine, so that outline drawn by an occluder (the arm in
   front of the table) or left out by it counts as an outlier and not as table.

The result is a :class:`Registration`: the corrected calibration, how far the table's
corners moved in the image, the share of model points that fit, and the residual.  If the
fit fails, moves the corners implausibly far or fits too few points, the calibration is
kept and the reason given.
"""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from lor_sim.perception.geometry import CameraCalibration, TableDescription
from lor_sim.perception.pixels import named_pixels, table_view

WORK_WIDTH = 320
"""Width (pixels) at which the silhouette is extracted and matched."""
EDGE_SPACING = 0.004
"""Spacing (metres) of the model points along the parts' edges."""
TUKEY_SCHEDULE = (16.0, 10.0, 6.0, 3.0)
"""Tukey thresholds (pixels at ``WORK_WIDTH``), coarse to fine: model points farther from the
observed outline are outliers; starting wide lets a far-off pose be pulled in."""
MAX_CORNER_SHIFT = 0.15
"""Largest corner displacement accepted, as a share of the image diagonal."""
MIN_INLIERS = 0.5
"""Share of the model outline that must fit for the correction to be kept."""
ITERATIONS = 16
BORDER = 3
"""Observed outline within this many pixels of the examined region's border is the border's, not the table's."""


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


def _observed(frame: np.ndarray, calibration: CameraCalibration, table: TableDescription):
    """The observed outline's distance transform, its gradient, and where it is valid (module docstring)."""
    view = table_view(calibration, table)
    named = named_pixels(frame, calibration, table, full_frame=True)
    mask = ((named >= view.n_objects) & (named < view.robot_from)).astype(np.uint8)  # the table's own colours
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8))
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    keep = np.flatnonzero(stats[1:, cv2.CC_STAT_AREA] >= 0.002 * mask.size) + 1
    mask = np.isin(labels, keep).astype(np.uint8)
    edges = np.zeros_like(mask)
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    cv2.drawContours(edges, contours, -1, 1, 1)
    x0, y0, x1, y1 = view.roi
    inner = np.zeros_like(mask, dtype=bool)
    inner[y0 + BORDER:y1 - BORDER, x0 + BORDER:x1 - BORDER] = True
    edges[~inner] = 0
    if edges.sum() < 20:
        return None
    distance = cv2.distanceTransform((1 - edges).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    gy, gx = np.gradient(distance)
    return distance.astype(np.float64), gx, gy, inner


def _sample(image: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """``image`` at sub-pixel ``pixels`` ``(N, 2)``, bilinearly (inside the image)."""
    h, w = image.shape
    x = np.clip(pixels[:, 0], 0, w - 1.001)
    y = np.clip(pixels[:, 1], 0, h - 1.001)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = x - x0, y - y0
    return (image[y0, x0] * (1 - fx) * (1 - fy) + image[y0, x0 + 1] * fx * (1 - fy)
            + image[y0 + 1, x0] * (1 - fx) * fy + image[y0 + 1, x0 + 1] * fx * fy)


def _project(calibration: CameraCalibration, rvec, tvec, points: np.ndarray) -> np.ndarray:
    pixels, _ = cv2.projectPoints(points.reshape(-1, 1, 3), rvec, tvec, calibration.K, calibration.dist)
    return pixels.reshape(-1, 2)


def _on_silhouette(calibration: CameraCalibration, rvec, tvec, parts, points_px: np.ndarray) -> np.ndarray:
    """Which model points lie on the outer outline of the parts' union drawn with this pose."""
    union = np.zeros((calibration.height, calibration.width), np.uint8)
    for part in parts:
        corners = _project(calibration, rvec, tvec, part.corners())
        if not np.all(np.isfinite(corners)):
            continue
        hull = cv2.convexHull(np.round(corners * 4).astype(np.int32))  # a box's image is its corners' hull
        cv2.fillConvexPoly(union, hull, 1, lineType=cv2.LINE_8, shift=2)
    outline = np.zeros_like(union)
    contours, _ = cv2.findContours(union, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    cv2.drawContours(outline, contours, -1, 1, 1)
    outline = cv2.dilate(outline, np.ones((3, 3), np.uint8))
    ij = np.round(points_px).astype(int)
    inside = (ij[:, 0] >= 0) & (ij[:, 0] < calibration.width) & (ij[:, 1] >= 0) & (ij[:, 1] < calibration.height)
    on = np.zeros(len(points_px), bool)
    on[inside] = outline[ij[inside, 1], ij[inside, 0]] > 0
    return on


def _seen(calibration: CameraCalibration, rvec, tvec, parts, points: np.ndarray, inner: np.ndarray):
    """The model points' pixels with this pose, and which of them count: on the parts'
    outline and inside the region examined (outside it nothing is observed)."""
    pixels = _project(calibration, rvec, tvec, points)
    used = _on_silhouette(calibration, rvec, tvec, parts, pixels)
    ij = np.round(pixels[used]).astype(int)
    used[used] = inner[ij[:, 1], ij[:, 0]]
    return pixels, used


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
    size = (max(2, round(calibration.width * scale)), max(2, round(calibration.height * scale)))
    small = frame if size == calibration.size else cv2.resize(frame, size, interpolation=cv2.INTER_AREA)
    work = calibration.scaled(*size)
    observed = _observed(small, work, table)
    if observed is None:
        return Registration(calibration, False, 0.0, 0.0, 0.0, "no table outline to align")
    distance, gx, gy, inner = observed
    parts = table.solid_parts()
    points = np.vstack([p.edge_points(EDGE_SPACING) for p in parts])
    delta = np.zeros(6)
    step = 1e-4
    prior = np.diag([0.0] * 3 + [1.0 / 0.02 ** 2] * 3) * 0.05  # translations beyond ~2 cm are unlikely
    for c in np.repeat(np.array(TUKEY_SCHEDULE), ITERATIONS // len(TUKEY_SCHEDULE)):
        pixels, used = _seen(work, *_pose(work.rvec, work.tvec, delta), parts, points, inner)
        if used.sum() < 20:
            break
        p = pixels[used]
        base = _sample(distance, p)
        weights = _tukey(base, c)
        if weights.sum() < 10:
            break
        grad = np.column_stack([_sample(gx, p), _sample(gy, p)])
        J = np.empty((len(p), 6))
        for k in range(6):
            bumped = delta.copy()
            bumped[k] += step
            moved = _project(work, *_pose(work.rvec, work.tvec, bumped), points[used])
            J[:, k] = np.einsum("nk,nk->n", grad, (moved - p) / step)
        H = (J * weights[:, None]).T @ J + prior * weights.sum()
        g = (J * weights[:, None]).T @ base + prior @ delta * weights.sum()
        delta = delta - np.linalg.solve(H + 1e-9 * np.eye(6), g)
    rvec, tvec = _pose(calibration.rvec, calibration.tvec, delta)
    corrected = dataclasses.replace(calibration, rvec=rvec, tvec=tvec)
    pixels, used = _seen(work, rvec, tvec, parts, points, inner)
    final = _sample(distance, pixels[used]) if used.any() else np.zeros(0)
    c = TUKEY_SCHEDULE[-1]
    inliers = final < c
    inlier_fraction = float(inliers.mean()) if len(final) else 0.0
    residual = float(np.sqrt(np.mean(final[inliers] ** 2)) / scale) if inliers.any() else float("inf")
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
