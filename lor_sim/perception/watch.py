"""The watcher: a continuous video of the demonstrator -> states and actions (the paper's Fig. 1).

:class:`Watcher` takes the frames one at a time (so a long video is never held in memory):

1. the first frame must show the table at rest with the demonstrator at home; the camera's
   pose is registered on the table (:mod:`lor_sim.perception.registration`) and the frame
   becomes the rest reference;
2. every frame gets its away score (:mod:`lor_sim.perception.segment`; on a rail, with the
   arm a pixel from home counted as home); the frames between
   two motions are a *rest*, the frames of a motion a *primitive*; the rest reference is
   renewed whenever nothing outside the table moved since the last frame;
3. at the end of each rest its last frame is read (:func:`recognise_state`); when the
   slots' surroundings changed between its last two frames (if they are at most
   ``STILL_WINDOW_S`` apart: sparser frames cannot tell settling from a new game), the one
   before is read too, and the state is unknown unless both readings agree;
4. each frame of a motion is searched for the hand against the rest frame before the
   motion (:func:`observe_hand`), and on a rail table its container share is taken
   (:func:`container_share`); when the motion ends they are read (:func:`classify`).

:meth:`Watcher.finish` returns a :class:`WatchResult`: the states ``S_0 .. S_n`` seen at
the rests and the actions ``A_1 .. A_n`` of the motions between them, each a reading with
its label (or ``None``), confidence and reason, and the frame spans of the motions.  A
video that ends during a motion leaves no final state, and that motion's action unknown unless
later frames could not have changed it (:func:`~lor_sim.perception.action.classify_unfinished`).
:class:`NoTableError` and :class:`NoRobotError` say the video shows no table, or no
demonstrator that ever moves.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Iterable
from typing import Any

import cv2
import numpy as np

from lor_sim.perception import action as A
from lor_sim.perception import segment as S
from lor_sim.perception.geometry import CameraCalibration, TableDescription
from lor_sim.perception.registration import Registration, register_table
from lor_sim.perception.state import StateReading, recognise_state

STILL_WINDOW_S = 0.12
"""Two rest frames at most this far apart tell whether the table is still; sparser frames cannot."""
STILL_LEVEL = 0.01
"""Share of the slots' surroundings that may differ between a rest's last two frames."""


def slot_regions(calibration: CameraCalibration, table: TableDescription) -> np.ndarray:
    """Pixels (at the segmentation size) within reach of an object in a slot: discs of the
    capture radius plus the largest object's radius around each slot centre."""
    size = S.small_size(calibration)
    small = calibration.scaled(*size)
    mask = np.zeros((size[1], size[0]), np.uint8)
    radius = table.slot_radius + max(o.half_height for o in table.objects)
    angles = np.linspace(0, 2 * np.pi, 32, endpoint=False)
    for centre in table.slots.values():
        ring = centre + radius * np.column_stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)])
        cv2.fillPoly(mask, [np.round(small.project(ring)).astype(np.int32)], 1)
    return mask.astype(bool)


class NoTableError(ValueError):
    """The video shows no table where the calibration says it is."""


class NoRobotError(ValueError):
    """The video shows no demonstrator moving."""


@dataclasses.dataclass(frozen=True)
class WatchResult:
    """What the watcher saw: ``states[k]`` before ``actions[k]``, ``states[k + 1]`` after it."""

    states: tuple[StateReading, ...]
    actions: tuple[A.ActionReading, ...]
    motions: tuple[S.MotionSpan, ...]
    rests: tuple[tuple[int, int], ...]
    state_frames: tuple[int | None, ...]
    registration: Registration
    frames: int
    fps: float
    seconds: dict[str, float]

    def to_dict(self, observations: bool = False) -> dict[str, Any]:
        return {"frames": self.frames, "fps": self.fps, "registration": self.registration.to_dict(),
                "states": [s.to_dict() for s in self.states],
                "actions": [a.to_dict(observations) for a in self.actions],
                "motions": [[m.start, m.end] for m in self.motions], "rests": [list(r) for r in self.rests],
                "state_frames": list(self.state_frames),
                "seconds": {k: round(v, 4) for k, v in self.seconds.items()}}


class Watcher:
    """Feeds on frames (:meth:`feed`), then reports (:meth:`finish`); see the module docstring."""

    def __init__(self, calibration: CameraCalibration, table: TableDescription, fps: float,
                 min_state_confidence: float = 0.5, min_action_confidence: float = A.MIN_CONFIDENCE,
                 register: bool = True):
        if not fps > 0:
            raise ValueError(f"fps must be positive, got {fps}")
        self.nominal, self.table, self.fps = calibration, table, float(fps)
        self.min_state, self.min_action, self.register = min_state_confidence, min_action_confidence, register
        self.segmenter = S.MotionSegmenter(fps)
        self.level = S.CHANGE_LEVEL
        self.shift = S.RAIL_SHIFT if table.rail else 0  # an arm almost home is home (segment's docstring)
        self.index = -1
        self.states: list[StateReading] = []
        self.actions: list[A.ActionReading] = []
        self.motions: list[S.MotionSpan] = []
        self.rests: list[tuple[int, int]] = []
        self.state_frames: list[int | None] = []
        self.seconds = {"register": 0.0, "segment": 0.0, "states": 0.0, "actions": 0.0}
        self._rest_start = 0
        self._last_rest: np.ndarray | None = None
        self._previous_rest: np.ndarray | None = None
        self._previous_small: np.ndarray | None = None
        self._last_index = self._previous_index = 0
        self._observations: list = []
        self._container: list[float] = []
        self._background = None

    # -- setup -------------------------------------------------------------------
    def _first(self, frame: np.ndarray) -> None:
        self.nominal.check_frame(frame.shape, "the video's frames")
        t0 = time.perf_counter()
        self.registration = (register_table(frame, self.nominal, self.table) if self.register
                             else Registration(self.nominal, False, 0.0, 0.0, 0.0, "not asked for"))
        self.calibration = self.registration.calibration
        self.seconds["register"] += time.perf_counter() - t0
        first = recognise_state(frame, self.calibration, self.table, self.min_state)
        if first.reason.startswith("no table in view"):
            raise NoTableError(f"the first frame shows no table: {first.reason}")
        self.outside = S.outside_table_mask(self.calibration, self.table)
        self.slots_small = slot_regions(self.calibration, self.table)
        self.reference = S.shrink(frame, self.calibration)
        self.hand_view = A.hand_view(self.calibration, self.table)

    # -- frames ------------------------------------------------------------------
    def feed(self, frame: np.ndarray) -> None:
        """One frame, ``(H, W, 3)`` uint8 RGB, of the calibration's size."""
        self.index += 1
        if self.index == 0:
            self._first(frame)
        elif frame.shape[:2] != (self.nominal.height, self.nominal.width):
            self.nominal.check_frame(frame.shape, f"frame {self.index}")
        t0 = time.perf_counter()
        small = S.shrink(frame, self.calibration)
        if self.index == 1:  # the first two frames show the scene at rest: their difference is noise
            self.level = S.change_level(small, self.reference)
        score = S.away_score(small, self.reference, self.outside, self.level, self.shift)
        event = self.segmenter.step(score)
        self.seconds["segment"] += time.perf_counter() - t0
        if event == "start":
            self._start_motion(frame)
        elif event == "end":
            self._end_motion()
        elif event == "blip":  # too short: part of the rest
            self._observations, self._container = [], []
        if self.segmenter.away:
            t0 = time.perf_counter()
            prepared = A.prepare(frame, self.hand_view)
            self._observations.append(A.observe_hand(prepared, self._background, self.hand_view, self.index))
            if self.hand_view.rail:
                self._container.append(A.container_share(prepared, self._background, self.hand_view))
            self.seconds["actions"] += time.perf_counter() - t0
        else:  # at rest: the frame to read the state from, and perhaps the new reference
            self._previous_rest, self._last_rest = self._last_rest, frame
            self._previous_index, self._last_index = self._last_index, self.index
            if (self._previous_small is not None
                    and S.away_score(small, self._previous_small, self.outside, self.level) < S.HOME_LEVEL):
                self.reference = small  # nothing outside the table moves: the scene at rest
        self._previous_small = small

    def _start_motion(self, frame: np.ndarray) -> None:
        rest = self._last_rest if self._last_rest is not None else frame
        self._pending_rest = (self._rest_start, self.index, self._last_rest, self._previous_rest, self._last_index)
        self._background = A.background(rest, self.hand_view, self.table)
        self._observations, self._container = [], []

    def _end_motion(self) -> None:
        self._close_rest(*self._pending_rest)
        t0 = time.perf_counter()
        self.actions.append(A.classify(self._observations, self.table, self.hand_view, self.fps, self.min_action,
                                       self._container or None))
        self.seconds["actions"] += time.perf_counter() - t0
        self.motions.append(self.segmenter.span())
        self._rest_start = self.index
        self._last_rest = self._previous_rest = None
        self._observations, self._container = [], []

    def _close_rest(self, start: int, end: int, last, previous, last_index) -> None:
        t0 = time.perf_counter()
        self.rests.append((start, end))
        self.state_frames.append(last_index if last is not None else None)
        if last is None:
            reading = StateReading(None, 0.0, "no frame at rest before the motion")
        else:
            reading = recognise_state(last, self.calibration, self.table, self.min_state)
            close = previous is not None and (last_index - self._previous_index) / self.fps <= STILL_WINDOW_S
            if reading.known and close and self._changed_on_table(previous, last):
                before = recognise_state(previous, self.calibration, self.table, self.min_state)
                if before.label != reading.label:
                    reading = StateReading(None, 0.0, f"the table was still changing at the end of the rest "
                                                      f"({before.label or 'unknown'}, then {reading.label})")
        self.states.append(reading)
        self.seconds["states"] += time.perf_counter() - t0

    def _changed_on_table(self, a: np.ndarray, b: np.ndarray) -> bool:
        small_a, small_b = S.shrink(a, self.calibration), S.shrink(b, self.calibration)
        return S.changed_share(small_a, small_b, self.slots_small, self.level) > STILL_LEVEL

    # -- the end -----------------------------------------------------------------
    def finish(self) -> WatchResult:
        if self.index < 0:
            raise NoRobotError("the video has no frames")
        if self.segmenter.away:
            start, end, last, previous, last_index = self._pending_rest
            unfinished = self.segmenter.unfinished()
            if unfinished is not None:
                self._close_rest(start, end, last, previous, last_index)
                self.actions.append(A.classify_unfinished(self._observations, self.table, self.hand_view, self.fps,
                                                          self.min_action, self._container or None))
                self.motions.append(unfinished)
            else:
                self._close_rest(start, self.index + 1, last, previous, last_index)
        else:
            self._close_rest(self._rest_start, self.index + 1, self._last_rest, self._previous_rest, self._last_index)
        if not self.motions:
            raise NoRobotError(f"no demonstrator motion seen in {self.index + 1} frames: the video shows no robot "
                               f"moving (or the first frame is not at rest with the robot at home)")
        return WatchResult(tuple(self.states), tuple(self.actions), tuple(self.motions), tuple(self.rests),
                           tuple(self.state_frames), self.registration, self.index + 1, self.fps, dict(self.seconds))


def watch_frames(frames: Iterable[np.ndarray], calibration: CameraCalibration, table: TableDescription, fps: float,
                 **options) -> WatchResult:
    """All of ``frames`` through one :class:`Watcher`."""
    watcher = Watcher(calibration, table, fps, **options)
    for frame in frames:
        watcher.feed(frame)
    return watcher.finish()


__all__ = ["NoRobotError", "NoTableError", "WatchResult", "Watcher", "watch_frames"]
