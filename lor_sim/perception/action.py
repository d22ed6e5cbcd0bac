"""Action recognition: the frames of one primitive -> ``TL, TR, KL, KR, GL, GR`` (paper §5).

On a table of N slots the actions are ``Game(slots=N)``'s, ``T1 .. TN, K1 .. KN, G1 .. GN``.

Only pixels are read, never the controller: the hand is found in each frame of the motion
and placed on the table with the calibration.

* **The hand** (:func:`observe_hand`): pixels of the frame that are dark and grey (the
  demonstrator's hand) where the rest frame before the motion showed the table top or an
  object on it -- things of known colour, in front of which a dark hand stands out.  Greys
  are left out (the floor, the arm at home and shadows on them look like the hand), and so
  is all outside the table top's image.  The largest such blob is the hand.
* **Where it goes**: the blob's pixels are cast onto the vertical plane through the slot
  centres, which gives a height above the playing surface and a position along the slot
  axis (from the rightmost slot towards the leftmost) for each.  The fingertips are the
  blob's lowest part: their height (``tip_height``, a low percentile), where along the
  slots their middle is (``tip_position``) and how far apart they are (``width``: an open
  gripper is wider than a closed one).
* **The container**: the share of the image over the container that differs from the rest
  frame (the arm carrying a grasp there).

:func:`classify` reads the motion from its features (:func:`motion_features`), in the
task's terms:

* a *grasp* carries what it holds to the container before the arm comes home, so its motion
  lasts long: at least ``LONG_MOTION_S`` (touches and kicks return at once, in about half);
* a *touch* lowers the hand onto an object from above and stops there, above the surface
  (lowest fingertips higher than ``LOW_LEVEL``), over the slot's centre; a *kick* comes down
  to the surface beside the slot (``KICK_OFFSET`` or more to its right) and sweeps leftwards
  through it.  The two cues add into one score, each clipped so that neither alone can
  overrule a clear reading of the other;
* the slot is the one nearest the fingertips at their lowest -- for a kick, nearest the
  point ``KICK_APPROACH`` left of where the hand came down.

On a table of three slots or more the demonstrator works from a rail
(:attr:`~lor_sim.perception.geometry.TableDescription.rail`): kicks wait
there for the ball to leave the table, so a motion's length no longer tells a grasp, and
:func:`classify` reads the hand's path and the container instead (:func:`_rail_reading`):

* a touch stops above the surface, as on two slots, and is never carried: a motion whose
  fingertips never come down to the surface is a touch, and the more clearly it was not carried
  the surer (by up to ``UNCARRIED_WEIGHT`` on the score: the hand at the far slot is seen lower
  than near the camera, and a touch's short stay at its lowest falls between frames, so its
  height alone leaves some touches close to ``LOW_LEVEL``);
* a kick comes down to the surface beside its slot, ``RAIL_KICK_OFFSET`` or more from
  every slot centre where the fingertips first get low (about 80 mm right of it), then
  sweeps leftwards and waits, and the arm goes home; a grasp comes down over the slot's
  centre and carries what it holds to the container: the image over the container changes
  by ``CARRY_LEVEL`` or more, and the motion goes on for ``CARRY_S`` or more after the hand
  leaves the surface.  The cues add into scores, each clipped so that none alone can
  overrule the others; the slot of a kick is the one ``KICK_APPROACH`` left of where it came
  down, a grasp's the one it stayed at;
* heights are measured above the surface under the hand (a wide table's floors rise slot
  by slot leftwards).

The confidence is the smaller of the verb's and the slot's margins (each scaled into 0..1);
below ``min_confidence``, or when the hand was never seen, the action is unknown, with the
reason.  The gripper's opening and the container's change are measured and reported as
evidence, not voted on (on two slots): in the front camera the motion's length and the hand's
path decide.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from typing import Any

import cv2
import numpy as np

from lor_sim.perception.geometry import CameraCalibration, TableDescription
from lor_sim.perception.segment import changed_share
from lor_sim.perception.pixels import denoise, name_colours, table_view

WORK_WIDTH = 320
WORK_HEIGHT = 0.20
"""Metres above the table top within which the hand is looked for."""
MIN_HAND_FRACTION = 0.00025
"""Smallest hand blob, as a share of the frame's pixels (about 25 pixels at 320x240)."""
MIN_CONFIDENCE = 0.5
TIP_PERCENTILE = 10
LONG_MOTION_S = 2.0
"""A motion this long carries something to the container: a grasp (touches and kicks return at once)."""
LOW_LEVEL = 0.055
"""Fingertip height (m above the surface) between a touch, which stops above the objects it
touches, and a kick or grasp, which come down to the surface."""
KICK_OFFSET = -0.04
"""Offset (m, towards the right) between a hand that comes down over the slot (touch, grasp)
and one that comes down beside it to sweep through it leftwards (kick)."""
KICK_APPROACH = 0.08
"""How far right of its slot a kick's hand comes down (m, seen): its slot is found that far left."""
LOW_BAND = 0.02
"""Metres above the lowest fingertip height within which a frame counts as near the bottom."""
FINGER_BAND = 0.025
"""Metres above the fingertips within which the blob counts as fingers (for their span)."""
OPEN_WIDTH_MARGIN = 0.015
RAIL_KICK_OFFSET = 0.065
"""Distance (m, along the slots) from the nearest slot centre where the hand first comes
down to the surface, between a grasp (over the centre) and a kick (beside it) on a rail."""
CARRY_LEVEL = 0.18
"""Share of the image over the container that changes when a grasp carries its box there."""
UNCARRIED_WEIGHT = 1.0
"""On a rail, the most that a motion never down at the surface and clearly not carried adds to
its touch score (a kick or grasp would have come down and stayed there for frames)."""
CARRY_S = 1.2
"""Seconds from the hand's leaving the surface to the motion's end, between a kick (the arm
goes home) and a grasp (it carries the box to the container first) on a rail (measured on
three and four slots: kicks and touches at most 1.0 s, grasps 1.4 s or more)."""


@dataclasses.dataclass(frozen=True)
class HandObservation:
    """The hand in one frame: blob size, fingertip height and position, width, container share."""

    frame: int
    area: int
    tip_height: float
    tip_position: float
    width: float
    pixel: tuple[float, float]
    over_container: float

    def to_dict(self) -> dict[str, Any]:
        return {"frame": self.frame, "area": self.area, "tip_height": round(self.tip_height, 4),
                "tip_position": round(self.tip_position, 4), "width": round(self.width, 4),
                "pixel": [round(v, 1) for v in self.pixel], "over_container": round(self.over_container, 4)}


@dataclasses.dataclass(frozen=True)
class ActionReading:
    """The recognised primitive (``None`` when unknown), its confidence, why, and evidence."""

    label: str | None
    confidence: float
    reason: str
    features: dict = dataclasses.field(default_factory=dict)
    observations: tuple[HandObservation, ...] = ()

    @property
    def known(self) -> bool:
        return self.label is not None

    def to_dict(self, observations: bool = False) -> dict[str, Any]:
        out = {"label": self.label, "confidence": round(self.confidence, 4), "reason": self.reason,
               "features": {k: (round(v, 4) if isinstance(v, float) else v) for k, v in self.features.items()}}
        if observations:
            out["observations"] = [o.to_dict() for o in self.observations]
        return out


@dataclasses.dataclass(frozen=True, eq=False)
class HandView:
    """Pixel-side facts for finding the hand, computed once per camera and table."""

    calibration: CameraCalibration  # at the working size
    size: tuple[int, int]
    volume: np.ndarray  # bool: the table's volume up to WORK_HEIGHT
    container: np.ndarray  # bool: the column above the container
    origin: np.ndarray  # the rightmost slot's centre
    axis: np.ndarray  # unit vector from the rightmost slot towards the leftmost one (horizontal)
    normal: np.ndarray  # of the vertical slot plane
    slot_positions: dict[str, float]  # slot -> position along the axis (m), left to right
    min_area: int
    plane_position: np.ndarray  # (H, W): where each pixel's ray meets the slot plane, along the axis
    plane_height: np.ndarray  # (H, W): ... and how high above the surface there (:func:`_floor_rise`)
    action_names: dict[tuple[str, str], str] = dataclasses.field(default_factory=dict)
    """``(verb, slot) -> action``: the game's names (``TL`` .. ``GR``; ``T1`` .. ``GN``)."""
    rail: bool = False
    """Whether the demonstrator works this table from a rail (:attr:`TableDescription.rail`)."""


def _hull_mask(calibration: CameraCalibration, points: np.ndarray, size) -> np.ndarray:
    mask = np.zeros((size[1], size[0]), np.uint8)
    pixels = calibration.project(points)
    if np.all(np.isfinite(pixels)):
        cv2.fillPoly(mask, [cv2.convexHull(pixels.astype(np.float32)).astype(np.int32)], 1)
    return mask.astype(bool)


def _on_slot_plane(calibration: CameraCalibration, origin, axis, normal, pixels) -> tuple[np.ndarray, np.ndarray]:
    """Position along the slot axis and height above the right slot's surface of each pixel's
    ray where it meets the vertical plane through the slots (NaN where it does not, in front)."""
    rays = calibration.rays(pixels)
    centre = calibration.centre
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (normal @ (origin - centre)) / (rays @ normal)
    t[~np.isfinite(t) | (t <= 0)] = np.nan
    points = centre + t[:, None] * rays
    return (points - origin) @ axis, points[:, 2] - origin[2]


@functools.lru_cache(maxsize=16)
def hand_view(calibration: CameraCalibration, table: TableDescription) -> HandView:
    width = min(WORK_WIDTH, calibration.width)
    size = (width, max(2, round(calibration.height * width / calibration.width)))
    small = calibration.scaled(*size)
    volume = _hull_mask(small, np.vstack([table.table_corners(), table.table_corners(table.plane_z + WORK_HEIGHT)]),
                        size)
    centre, half = table.container_centre, table.container_half_extents
    column = np.array([[centre[0] + i * half[0], centre[1] + j * half[1], centre[2] + k]
                       for i in (-1, 1) for j in (-1, 1) for k in (half[2], half[2] + 0.35)])
    container = _hull_mask(small, column, size)
    centres = list(table.slots.values())
    origin = centres[-1].copy()
    axis = centres[0] - origin
    axis[2] = 0.0
    axis /= np.linalg.norm(axis)
    normal = np.cross(axis, [0.0, 0.0, 1.0])
    positions = {s: float((c - origin) @ axis) for s, c in table.slots.items()}
    min_area = max(6, int(round(MIN_HAND_FRACTION * size[0] * size[1])))
    grid = np.stack(np.meshgrid(np.arange(size[0]), np.arange(size[1])), axis=-1).reshape(-1, 2).astype(float)
    position, height = _on_slot_plane(small, origin, axis, normal, grid)
    position, height = position.reshape(size[1], size[0]), height.reshape(size[1], size[0])
    rise = _floor_rise(table, positions, position)
    if rise is not None:
        height = height - rise
    slots = table.slot_names  # the game's actions are verb-major: T at every slot, then K, then G
    names = {(action[0], slots[j % len(slots)]): action for j, action in enumerate(table.game.actions)}
    return HandView(small, size, volume, container, origin, axis, normal, positions, min_area, position, height,
                    names, table.rail)


def _floor_rise(table: TableDescription, positions: dict[str, float], along: np.ndarray) -> np.ndarray | None:
    """How far the playing surface under each point ``along`` the slot axis lies above the
    rightmost slot's: through the slot centres' heights, straight between neighbours and level
    beyond the ends -- a wide table's floors rise leftwards slot by slot.  ``None`` (heights
    stay above the right slot, as the recogniser was tuned) on the paper's two-slot table."""
    if not table.rail:
        return None
    rises = np.array([c[2] for c in table.slots.values()]) - list(table.slots.values())[-1][2]
    xs = np.array(list(positions.values()))[::-1]  # increasing: right to left
    return np.interp(along, xs, rises[::-1])


@dataclasses.dataclass(frozen=True, eq=False)
class Background:
    """The rest frame before a motion, prepared once: where the hand can be told apart."""

    visible: np.ndarray  # bool: the rest frame shows the table, an object or the container there
    surface_value: float
    frame: np.ndarray  # the rest frame at the working size (RGB)


def background(reference: np.ndarray, view: HandView, table: TableDescription) -> Background:
    """Where, in the rest frame ``reference`` (RGB), a dark hand would stand out: pixels of the
    table's or the objects' colours (not greys: the floor, the arm at home, shadows on them)."""
    small = reference if reference.shape[1] == view.size[0] else cv2.resize(reference, view.size,
                                                                             interpolation=cv2.INTER_AREA)
    colours = name_colours(small, view.calibration, table)
    tv = table_view(view.calibration, table)
    x0, y0, x1, y1 = tv.roi
    visible = np.zeros((view.size[1], view.size[0]), bool)
    visible[y0:y1, x0:x1] = (colours.named >= 0) & (colours.named < tv.robot_from) & tv.table_mask
    surface = colours.hsv[..., 2][colours.surface]
    value = float(np.median(surface)) if surface.size else 128.0
    return Background(visible, value, small)


def prepare(frame: np.ndarray, view: HandView) -> tuple[np.ndarray, np.ndarray]:
    """A frame at the working size, as RGB and as HSV."""
    if frame.shape[1] != view.size[0]:
        frame = cv2.resize(frame, view.size, interpolation=cv2.INTER_AREA)
    smooth = denoise(frame, view.calibration.width)
    return frame, cv2.cvtColor(smooth, cv2.COLOR_RGB2HSV)


def observe_hand(prepared: tuple[np.ndarray, np.ndarray], back: Background, view: HandView,
                 index: int = 0) -> HandObservation | None:
    """The hand in one prepared frame (module docstring), or ``None`` if it is not seen."""
    rgb, frame_hsv = prepared
    over_container = changed_share(rgb, back.frame, view.container)
    v, s = frame_hsv[..., 2], frame_hsv[..., 1]
    dark = (v < 0.5 * back.surface_value) & (s < 90)
    candidates = (dark & back.visible).astype(np.uint8)
    count, labels, stats, centroids = cv2.connectedComponentsWithStats(candidates, connectivity=8)
    if count < 2:
        return None
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    area = int(stats[best, cv2.CC_STAT_AREA])
    if area < view.min_area:
        return None
    x0, y0 = stats[best, cv2.CC_STAT_LEFT], stats[best, cv2.CC_STAT_TOP]
    box = labels[y0:y0 + stats[best, cv2.CC_STAT_HEIGHT], x0:x0 + stats[best, cv2.CC_STAT_WIDTH]] == best
    ys, xs = np.nonzero(box)
    ys, xs = ys + y0, xs + x0
    position, height = view.plane_position[ys, xs], view.plane_height[ys, xs]
    keep = np.isfinite(height)
    if keep.sum() < view.min_area:
        return None
    position, height = position[keep], height[keep]
    tip = float(np.percentile(height, TIP_PERCENTILE))
    near = position[height <= tip + FINGER_BAND]
    lo, hi = np.percentile(near, 5), np.percentile(near, 95)
    return HandObservation(index, area, tip, float((lo + hi) / 2), float(hi - lo),
                           (float(centroids[best][0]), float(centroids[best][1])), over_container)


def _nearest_slot(position: float, view: HandView) -> str:
    """The slot whose centre lies nearest ``position`` along the slot axis (the leftmost of two as near)."""
    return min(view.slot_positions, key=lambda s: abs(position - view.slot_positions[s]))


def _spacing(slot: str, view: HandView) -> float:
    """Distance along the axis from ``slot`` to its nearest neighbour: half of it is where the
    next slot's reach begins."""
    here = view.slot_positions[slot]
    return min(abs(here - p) for s, p in view.slot_positions.items() if s != slot)


def _margin(value: float, threshold: float, scale: float) -> float:
    """How clearly ``value`` lies on its side of ``threshold``, 0 (on it) .. 1 (``scale`` away)."""
    return float(np.clip(abs(value - threshold) / scale, 0.0, 1.0))


def motion_features(observations: Sequence[HandObservation | None], view: HandView, fps: float) -> dict:
    """The motion's features (module docstring) from its per-frame hand observations."""
    seen = [o for o in observations if o is not None]
    largest = max(o.area for o in seen)
    valid = [o for o in seen if o.area >= 0.35 * largest]
    lowest = min(valid, key=lambda o: o.tip_height)
    side = _nearest_slot(lowest.tip_position, view)
    low = [o for o in valid if o.tip_height <= lowest.tip_height + LOW_BAND]
    return {"tip_height": lowest.tip_height, "tip_position": lowest.tip_position, "side": side,
            "offset": min(o.tip_position for o in low) - view.slot_positions[side],
            "width": max(o.width for o in low), "over_container": max(o.over_container for o in seen),
            "duration_s": len(observations) / fps, "frames_seen": len(seen), "frames": len(observations),
            "lowest_frame": lowest.frame}


def container_share(prepared: tuple[np.ndarray, np.ndarray], back: Background, view: HandView) -> float:
    """Share of the image over the container that differs from the rest frame, in one prepared
    frame (whether the hand is seen over the table or not)."""
    return changed_share(prepared[0], back.frame, view.container)


def classify(observations: Sequence[HandObservation | None], table: TableDescription, view: HandView,
             fps: float, min_confidence: float = MIN_CONFIDENCE,
             container: Sequence[float] | None = None) -> ActionReading:
    """The primitive read from a motion's hand observations (module docstring); ``container``
    is every frame's :func:`container_share` (on a rail, where the carry is voted on)."""
    if not any(o is not None for o in observations):
        return ActionReading(None, 0.0, "the hand was never seen over the table")
    f = motion_features(observations, view, fps)
    seen = tuple(o for o in observations if o is not None)
    if view.rail:
        verb, verb_margin, position = _rail_reading(f, observations, view, fps, container)
    elif f["duration_s"] >= LONG_MOTION_S:
        verb, verb_margin = "G", _margin(f["duration_s"], LONG_MOTION_S, 0.4)
        position = f["tip_position"]
    else:
        touch = (float(np.clip((f["tip_height"] - LOW_LEVEL) / 0.01, -3, 3))
                 + float(np.clip((f["offset"] - KICK_OFFSET) / 0.015, -1.5, 1.5)))
        verb, verb_margin = ("T" if touch > 0 else "K"), float(np.clip(abs(touch) / 2, 0, 1))
        f["touch_score"] = touch
        lowest_slot = view.slot_positions[f["side"]]
        position = f["tip_position"] if verb == "T" else lowest_slot + f["offset"] + KICK_APPROACH
    side = _nearest_slot(position, view)
    spacing = _spacing(side, view)
    side_margin = _margin(abs(position - view.slot_positions[side]), spacing / 2, spacing / 4)
    label = view.action_names[verb, side]
    confidence = float(min(verb_margin, side_margin))
    f.update(side=side, side_margin=side_margin, verb_margin=verb_margin)
    if confidence < min_confidence:
        return ActionReading(None, confidence, f"low confidence {confidence:.2f} for {label}", f, seen)
    return ActionReading(label, confidence, "", f, seen)


def classify_unfinished(observations: Sequence[HandObservation | None], table: TableDescription, view: HandView,
                        fps: float, min_confidence: float = MIN_CONFIDENCE,
                        container: Sequence[float] | None = None) -> ActionReading:
    """The primitive of a motion the video ends during, where its later frames cannot change it.

    Only on a rail, and only a grasp whose stay at the surface is over and whose carry is already
    seen (``carry_score`` > 0): later frames can only add to the carry (a larger container share,
    a longer time after the contact), which lowers the touch and kick scores further, and the
    slot is read from the contact, which is complete -- so the grasp reads the same whatever the
    video would have shown next.  Anything else stays unknown: a kick or touch cut short may be a
    grasp whose carry was not filmed."""
    unknown = ActionReading(None, 0.0, "the video ends during this motion")
    if not view.rail or not any(o is not None for o in observations):
        return unknown
    reading = classify(observations, table, view, fps, min_confidence, container)
    contact = _contact(observations)
    seen_after = [i for i, o in enumerate(observations) if o is not None]
    over = bool(contact) and seen_after[-1] > contact[-1][0]
    if reading.known and reading.label == view.action_names["G", reading.features["side"]] and over \
            and reading.features["carry_score"] > 0:
        return dataclasses.replace(reading, reason="the video ends during this motion, after the grasp's carry")
    return dataclasses.replace(unknown, features=reading.features, observations=reading.observations)


def _contact(observations: Sequence[HandObservation | None]) -> list[tuple[int, HandObservation]]:
    """The hand's first stay at the surface, ``(index in the motion, observation)``: from the
    first frame whose fingertips are below ``LOW_LEVEL`` to the next frame that sees them
    above it (frames of too small a blob, and frames that miss the hand, left out) -- before
    the arm leaves for the container."""
    largest = max(o.area for o in observations if o is not None)
    contact = []
    for i, o in enumerate(observations):
        if o is None or o.area < 0.35 * largest:
            continue
        if o.tip_height <= LOW_LEVEL:
            contact.append((i, o))
        elif contact:
            break
    return contact


def _rail_reading(f: dict, observations: Sequence[HandObservation | None], view: HandView, fps: float,
                  container: Sequence[float] | None) -> tuple[str, float, float]:
    """Touch, kick or grasp on a rail (module docstring), the verb's margin and the position
    along the slots that names the slot; adds the cues to the features ``f``."""
    contact = _contact(observations)
    carried = max(container) if container else f["over_container"]
    if contact:
        last_low = contact[-1][0]
    else:
        last_low = max(i for i, o in enumerate(observations) if o is not None and o.frame == f["lowest_frame"])
    after = (len(observations) - 1 - last_low) / fps
    carry = (float(np.clip((carried - CARRY_LEVEL) / 0.04, -1.5, 1.5))
             + float(np.clip((after - CARRY_S) / 0.12, -2, 2)))
    touch = float(np.clip((f["tip_height"] - LOW_LEVEL) / 0.01, -3, 3)) - max(carry, 0.0)
    f.update(over_container=carried, after_contact_s=after, carry_score=carry, touch_score=touch,
             contact_frames=len(contact))
    if touch > 0 or not contact:  # never down at the surface but carried: no margin for a touch
        uncarried = float(np.clip(-carry, 0.0, UNCARRIED_WEIGHT)) if not contact else 0.0
        f.update(uncarried=uncarried)
        return "T", float(np.clip((touch + uncarried) / 2, 0, 1)), f["tip_position"]
    down = contact[0][1].tip_position
    beside = abs(down - view.slot_positions[_nearest_slot(down, view)])
    kick = float(np.clip((beside - RAIL_KICK_OFFSET) / 0.015, -2, 2)) - carry
    f.update(down_position=down, beside=beside, kick_score=kick)
    margin = float(min(np.clip(-touch / 2, 0, 1), np.clip(abs(kick) / 2, 0, 1)))
    if kick > 0:
        return "K", margin, down + KICK_APPROACH
    return "G", margin, float(np.median([o.tip_position for _, o in contact]))


def recognise_action(frames: Sequence[np.ndarray], before: np.ndarray, calibration: CameraCalibration,
                     table: TableDescription, fps: float, min_confidence: float = MIN_CONFIDENCE) -> ActionReading:
    """The primitive seen in ``frames`` (one motion), with ``before`` the rest frame before it."""
    calibration.check_frame(before.shape, "the rest frame")
    view = hand_view(calibration, table)
    back = background(before, view, table)
    observations, container = [], []
    for i, frame in enumerate(frames):
        calibration.check_frame(frame.shape, f"frame {i}")
        prepared = prepare(frame, view)
        observations.append(observe_hand(prepared, back, view, i))
        if view.rail:
            container.append(container_share(prepared, back, view))
    return classify(observations, table, view, fps, min_confidence, container or None)


__all__ = ["ActionReading", "Background", "HandObservation", "HandView", "background", "classify",
           "classify_unfinished", "container_share", "hand_view", "observe_hand", "prepare", "recognise_action"]
