"""Segmentation: a continuous video cut into the demonstrator's primitives by the watcher.

The demonstrator starts every primitive from its home pose and returns to it; between
primitives it rests there while the table settles.  The watcher therefore measures, for
every frame, how much of the scene *outside the table* differs from the scene at rest:
the arm sweeping through the image changes a large share of those pixels, while what
happens on the table (objects rolling, the sweeper clearing it, objects placed for a new
game) changes almost none of them.

:func:`away_score` is that share: the frame and the rest reference are shrunk to
``SMALL_WIDTH`` pixels wide, and a pixel outside the projected hull of the table and the
space its objects fill (:func:`table_volume`) counts as changed when a colour channel
differs by more than ``CHANGE_LEVEL`` -- or, in a noisy video, by more than five times the
noise the watcher measures between its first two frames (:func:`change_level`).
:class:`MotionSegmenter` turns the scores into rest intervals and motions: a motion starts
when the score exceeds ``AWAY_LEVEL`` and ends when it falls back below it; motions shorter
than ``MIN_MOTION_S`` are blips (compression, a falling object) and count as rest.  While
the arm is clearly at home the reference follows the scene, so lasting changes outside the
table (a box dropped in the container) do not accumulate.

On a table worked from a rail (:attr:`~lor_sim.perception.geometry.TableDescription.rail`)
the camera stands back to see the whole row and the arm is small in the image, so the
outside pixels counted are only those over the table, up to ``ARM_HEIGHT`` above it, where
every primitive's arm passes (:func:`outside_table_mask`).  There the controller also starts
the next primitive as soon as the table is still, which may be while the carriage is still
creeping the last millimetres home after a long return (a grasp at the far slot): the frames
between two such primitives show the arm a pixel or so from where the rest reference has it,
and differ from it only along the arm's edges.  On a rail the away score therefore counts a
pixel as changed only where it lies beyond every reference pixel within ``RAIL_SHIFT`` pixels
of it (at the segmentation size; :func:`changed_pixels`), so that those frames count as rest
and the two primitives as two motions.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

import cv2
import numpy as np

from lor_sim.perception.geometry import CameraCalibration, TableDescription

SMALL_WIDTH = 160
CHANGE_LEVEL = 20
"""Largest per-channel difference (0..255) that still counts as the same pixel ..."""
NOISE_FACTOR = 5.0
"""... or this many times the noise of a video that is noisier (:func:`change_level`)."""
AWAY_LEVEL = 0.03
"""Share of the pixels outside the table that must change for the arm to be away from home."""
HOME_LEVEL = 0.006
"""Below this share the arm is clearly at home and the reference is refreshed."""
MIN_MOTION_S = 0.3
VOLUME_MARGIN = 0.05
ARM_HEIGHT = 0.6
"""Metres above the table top up to which a rail arm is looked for (module docstring)."""
RAIL_SHIFT = 1
"""Pixels (at the segmentation size) an arm almost home may lie from the rest reference's on
a rail and still count as at home (module docstring)."""


def small_size(calibration: CameraCalibration) -> tuple[int, int]:
    width = min(SMALL_WIDTH, calibration.width)
    return width, max(2, round(calibration.height * width / calibration.width))


def table_volume(table: TableDescription) -> np.ndarray:
    """Corners ``(12, 3)`` of the table slab and of the space above it that objects standing
    on it fill (their tallest height plus ``VOLUME_MARGIN``)."""
    tallest = 2 * max(o.half_height for o in table.objects)
    return np.vstack([table.slab_corners(), table.table_corners(table.plane_z + tallest + VOLUME_MARGIN)])


def outside_table_mask(calibration: CameraCalibration, table: TableDescription) -> np.ndarray:
    """Pixels (at :func:`small_size`) outside the projected hull of :func:`table_volume` (on a
    rail table, only those inside the hull of the space ``ARM_HEIGHT`` above the table top)."""
    size = small_size(calibration)
    small = calibration.scaled(*size)
    hull = cv2.convexHull(small.project(table_volume(table)).astype(np.float32)).astype(np.int32)
    mask = np.ones((size[1], size[0]), np.uint8)
    if table.rail:
        mask[:] = 0
        above = np.vstack([table.table_corners(), table.table_corners(table.plane_z + ARM_HEIGHT)])
        cv2.fillPoly(mask, [cv2.convexHull(small.project(above).astype(np.float32)).astype(np.int32)], 1)
    cv2.fillPoly(mask, [hull], 0)
    return mask.astype(bool)


def shrink(frame: np.ndarray, calibration: CameraCalibration) -> np.ndarray:
    return cv2.resize(frame, small_size(calibration), interpolation=cv2.INTER_AREA)


def changed_pixels(a: np.ndarray, b: np.ndarray, level: int = CHANGE_LEVEL, shift: int = 0) -> np.ndarray:
    """uint8 mask, 1 where some channel of ``a`` and ``b`` differs by more than ``level``; with
    ``shift`` > 0, where some channel of ``a`` lies more than ``level`` below the smallest or
    above the largest value of ``b`` within ``shift`` pixels (a square neighbourhood), so that
    ``b`` moved by up to ``shift`` pixels is no change."""
    if shift <= 0:
        same = cv2.inRange(cv2.absdiff(a, b), (0, 0, 0), (level, level, level))
        return (same == 0).view(np.uint8)
    kernel = np.ones((2 * shift + 1, 2 * shift + 1), np.uint8)
    low = cv2.subtract(cv2.erode(b, kernel), (level, level, level, 0))
    high = cv2.add(cv2.dilate(b, kernel), (level, level, level, 0))
    below = cv2.compare(a, low, cv2.CMP_LT).max(axis=-1)
    above = cv2.compare(a, high, cv2.CMP_GT).max(axis=-1)
    return ((below | above) > 0).view(np.uint8)


def changed_share(a: np.ndarray, b: np.ndarray, region: np.ndarray, level: int = CHANGE_LEVEL,
                  shift: int = 0) -> float:
    """Share of the pixels of ``region`` (bool or uint8 mask) where ``a`` and ``b`` differ
    (:func:`changed_pixels`)."""
    total = int(np.count_nonzero(region))
    if not total:
        return 0.0
    return float(cv2.countNonZero(changed_pixels(a, b, level, shift) & region.view(np.uint8)) / total)


def away_score(small: np.ndarray, reference: np.ndarray, outside: np.ndarray, level: int = CHANGE_LEVEL,
               shift: int = 0) -> float:
    """Share of the outside-table pixels of ``small`` that differ from ``reference`` by more than
    ``level`` (beyond ``reference`` moved by up to ``shift`` pixels: ``RAIL_SHIFT`` on a rail)."""
    return changed_share(small, reference, outside, level, shift)


def change_level(a: np.ndarray, b: np.ndarray) -> int:
    """The change level for a video whose two frames ``a`` and ``b`` (shrunk) show the same
    scene: ``CHANGE_LEVEL``, or ``NOISE_FACTOR`` times the frames' noise if that is larger
    (the noise's standard deviation from the median absolute difference, robustly)."""
    difference = cv2.absdiff(a, b)
    sigma = 1.4826 * float(np.median(difference)) if difference.size else 0.0
    return int(max(CHANGE_LEVEL, round(NOISE_FACTOR * sigma)))


@dataclasses.dataclass(frozen=True)
class MotionSpan:
    """Frames ``[start, end)`` during which the arm was away from home."""

    start: int
    end: int

    @property
    def frames(self) -> int:
        return self.end - self.start


class MotionSegmenter:
    """Feeds on away scores, frame by frame; says when motions start and end."""

    def __init__(self, fps: float):
        self.min_frames = max(1, int(round(MIN_MOTION_S * fps)))
        self.away = False
        self.start = 0
        self.index = -1

    def step(self, score: float) -> str | None:
        """At the frame where a motion starts ``"start"``; where one ends ``"end"``, or
        ``"blip"`` if it lasted less than ``MIN_MOTION_S`` (a blip counts as rest); else ``None``."""
        self.index += 1
        if not self.away and score > AWAY_LEVEL:
            self.away, self.start = True, self.index
            return "start"
        if self.away and score <= AWAY_LEVEL:
            self.away = False
            return "blip" if self.index - self.start < self.min_frames else "end"
        return None

    def span(self) -> MotionSpan:
        """The motion that just ended (after ``"end"``): from its first frame away to the first back."""
        return MotionSpan(self.start, self.index)

    def unfinished(self) -> MotionSpan | None:
        """At the end of the signal: the motion still under way, up to the last frame, if it
        has lasted ``MIN_MOTION_S`` (a video that ends inside a motion); else ``None``."""
        if self.away and self.index + 1 - self.start >= self.min_frames:
            return MotionSpan(self.start, self.index + 1)
        return None


def motion_spans(scores: Iterable[float], fps: float) -> list[MotionSpan]:
    """The motions of a whole signal of away scores, as the watcher cuts a video into them."""
    segmenter, spans = MotionSegmenter(fps), []
    for score in scores:
        if segmenter.step(score) == "end":
            spans.append(segmenter.span())
    last = segmenter.unfinished()
    return spans + ([last] if last is not None else [])


__all__ = ["AWAY_LEVEL", "HOME_LEVEL", "RAIL_SHIFT", "MotionSegmenter", "MotionSpan", "away_score", "change_level",
           "changed_pixels", "changed_share", "motion_spans", "outside_table_mask", "shrink", "small_size",
           "table_volume"]
