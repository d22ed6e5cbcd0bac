"""State recognition: one RGB frame of the table at rest -> one of the game's labels (paper §5).

The paper's table has two slots and 16 states, ``(0, 0)`` .. ``(b, b)``; a table of N slots
those of ``Game(slots=N)``, ``(B, c, 0)`` and so on, slots from the left.
:func:`recognise_state` finds the objects by colour, shape and size and places them on
the table with the calibration, then fills every slot:

1. **The table and its colours** (:mod:`lor_sim.perception.pixels`): the frame is
   white-balanced against the playing surface and every pixel around the table named after
   the nearest reference colour.  If too few pixels of the table's projected polygon show
   the surface's colour (the camera sees no table), the reading is unknown.
2. **Blobs.**  Each object colour's pixels, opened to drop thin lines, form connected blobs.
   A blob's centroid is cast onto the plane of that kind's centre (the nearest slot's own
   surface plus the object's half height: a wide table's slot floors differ in height),
   which gives its table position; the area its kind would have there (the sphere's disc,
   the cube's hull, from the calibration) is its expected size.  Blobs below 6 % of an object are noise; one between that and 20 %, in a
   slot, is a fragment that makes the slot unknown (an object half hidden or badly lit is
   never read as nothing); a blob much larger than expected, or one resting on the table
   in no slot, makes the reading unknown.
3. **Slots.**  A slot holds the kind whose blobs lie within ``slot_radius`` of its centre;
   two kinds in one slot make the reading unknown.  A slot with no object is empty only
   if it is seen: when something in front of the table (:func:`occluders`: the arm) covers
   more than a fifth of the disc an object would occupy, the reading is unknown.

Confidence is the product of the slots' confidences (size ratio, distance from the slot
centre, how much of an empty slot is seen); below ``min_confidence`` the reading is
unknown.  An unknown reading has ``label = None`` and a ``reason`` saying why: the
recogniser never guesses silently.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import cv2
import numpy as np

from lor_sim.game.labels import state_label
from lor_sim.perception.geometry import CameraCalibration, ObjectModel, TableDescription
from lor_sim.perception.pixels import TableView, name_colours, occluders, table_view

MIN_CONFIDENCE = 0.5
MIN_SURFACE_FRACTION = 0.25
"""Share of the table's projected polygon that must show the surface colour."""
MIN_AREA_RATIO = 0.2
"""Blobs below this share of their kind's expected area are not taken for objects ..."""
FRAGMENT_RATIO = 0.06
"""... but one above this share, in a slot, makes that slot unknown: a patch of an object's
colour too small to be the object may be one half hidden or wrongly lit -- never nothing."""
MAX_AREA_RATIO = 2.2
OCCLUDED_FRACTION = 0.2
"""Share of an empty slot's disc that may be hidden before the slot counts as unseen."""
NEAR_SLOT = 1.6
"""Objects within this many slot radii of a slot, but outside it, make the state unlabelled."""


@dataclasses.dataclass(frozen=True)
class Detection:
    """One object blob: its kind, where it is seen and placed, and how well its size fits."""

    symbol: str
    pixel: tuple[float, float]
    area: float
    expected_area: float
    position: tuple[float, float, float]
    slot: str | None
    slot_distance: float

    @property
    def area_ratio(self) -> float:
        return self.area / self.expected_area if self.expected_area > 0 else float("inf")

    def to_dict(self) -> dict[str, Any]:
        return {"symbol": self.symbol, "pixel": [round(v, 1) for v in self.pixel], "area": round(self.area, 1),
                "expected_area": round(self.expected_area, 1), "position": [round(v, 4) for v in self.position],
                "slot": self.slot, "slot_distance": round(self.slot_distance, 4)}


@dataclasses.dataclass(frozen=True)
class SlotReading:
    """What one slot holds (``"0"``, ``"B"``, ``"c"``, ``"b"``; ``None``: cannot tell) and why."""

    slot: str
    content: str | None
    confidence: float
    reason: str = ""
    hidden_fraction: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"slot": self.slot, "content": self.content, "confidence": round(self.confidence, 4),
                "reason": self.reason, "hidden_fraction": round(self.hidden_fraction, 4)}


@dataclasses.dataclass(frozen=True)
class StateReading:
    """The recognised state: ``label`` (``None`` when unknown), ``confidence``, ``reason`` and
    the evidence (slot readings, object blobs, white-balance gains, surface share seen)."""

    label: str | None
    confidence: float
    reason: str
    slots: tuple[SlotReading, ...] = ()
    detections: tuple[Detection, ...] = ()
    gains: tuple[float, float, float] | None = None
    surface_fraction: float = 0.0

    @property
    def known(self) -> bool:
        return self.label is not None

    def to_dict(self) -> dict[str, Any]:
        return {"label": self.label, "confidence": round(self.confidence, 4), "reason": self.reason,
                "slots": [s.to_dict() for s in self.slots], "detections": [d.to_dict() for d in self.detections],
                "gains": None if self.gains is None else [round(g, 4) for g in self.gains],
                "surface_fraction": round(self.surface_fraction, 4)}


def expected_area(calibration: CameraCalibration, model: ObjectModel, centre: np.ndarray) -> float:
    """Pixels an unoccluded object of ``model`` centred at ``centre`` covers."""
    if model.shape == "sphere":
        depth = float(calibration.depth(centre)[0])
        if depth <= 0:
            return 0.0
        radius = calibration.K[0, 0] * model.half_height / depth
        return float(np.pi * radius * radius)
    s = model.half_height
    corners = centre + s * np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    hull = cv2.convexHull(calibration.project(corners).astype(np.float32))
    return float(cv2.contourArea(hull))


def _place(calibration: CameraCalibration, table: TableDescription, model: ObjectModel, pixel) -> tuple[np.ndarray, str, float]:
    """World centre of an object of ``model`` seen at ``pixel``, its nearest slot and distance."""
    centre = calibration.on_plane(pixel, 2, table.plane_z + model.half_height)[0]
    for _ in range(2):  # the slots' surfaces may sit at slightly different heights
        slot = min(table.slots, key=lambda s: np.linalg.norm(centre[:2] - table.slots[s][:2]))
        centre = calibration.on_plane(pixel, 2, table.slots[slot][2] + model.half_height)[0]
    distance = float(np.linalg.norm(centre[:2] - table.slots[slot][:2]))
    return centre, slot, distance


def _blobs(named: np.ndarray, index: int, min_area: float, kernel: int) -> list[tuple[float, np.ndarray]]:
    """``(hull area, centroid)`` of the connected blobs of colour ``index``."""
    mask = (named == index).astype(np.uint8)
    if kernel > 1:
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((kernel, kernel), np.uint8))
    count, labels, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
    out = []
    for i in range(1, count):
        if stats[i, cv2.CC_STAT_AREA] < min_area:
            continue
        ys, xs = np.nonzero(labels[stats[i, 1]:stats[i, 1] + stats[i, 3], stats[i, 0]:stats[i, 0] + stats[i, 2]] == i)
        points = np.column_stack([xs + stats[i, 0], ys + stats[i, 1]]).astype(np.float32)
        area = float(cv2.contourArea(cv2.convexHull(points))) if len(points) >= 3 else float(len(points))
        out.append((max(area, float(stats[i, cv2.CC_STAT_AREA])), centroids[i]))
    return out


def _size_confidence(ratio: float) -> float:
    if 0.6 <= ratio <= 1.4:
        return 1.0
    if ratio < 0.6:
        return float(np.clip((ratio - MIN_AREA_RATIO) / (0.6 - MIN_AREA_RATIO), 0.0, 1.0))
    return float(np.clip((MAX_AREA_RATIO - ratio) / (MAX_AREA_RATIO - 1.4), 0.0, 1.0))


def _position_confidence(distance: float, radius: float) -> float:
    inner = 0.6 * radius
    return 1.0 if distance <= inner else float(1.0 - 0.5 * (distance - inner) / (radius - inner))


def state_of(table: TableDescription, contents) -> str:
    """The label of the state whose slots, left to right, hold ``contents`` (``"0"``, ``"B"``,
    ...): the paper's ``(c, b)`` on its table, ``Game(slots=N)``'s ``(c, b, 0)`` on a wider one."""
    if len(contents) == 2:
        return state_label(*contents)
    game = table.game
    return game.states[game.state_of(*contents)]


def _unknown(reason: str, **evidence) -> StateReading:
    return StateReading(None, 0.0, reason, **evidence)


def recognise_state(frame: np.ndarray, calibration: CameraCalibration, table: TableDescription,
                    min_confidence: float = MIN_CONFIDENCE) -> StateReading:
    """The game state seen in one RGB frame of the table at rest (module docstring)."""
    colours = name_colours(frame, calibration, table)
    view = table_view(calibration, table)
    named, hsv, surface = colours.named, colours.hsv, colours.surface
    surface_fraction = colours.surface_fraction
    if surface_fraction < MIN_SURFACE_FRACTION:
        return _unknown(f"no table in view: {100 * surface_fraction:.0f}% of the table's image shows its "
                        f"surface colour (at least {100 * MIN_SURFACE_FRACTION:.0f}% needed)",
                        surface_fraction=surface_fraction)
    evidence = {"gains": colours.gains, "surface_fraction": surface_fraction}
    detections = _detect(named, calibration, table, view)
    evidence["detections"] = tuple(detections)
    problems = []
    for d in detections:
        if d.slot is None and d.slot_distance <= NEAR_SLOT * table.slot_radius and d.area_ratio >= 0.5:
            problems.append(f"a {table.object(d.symbol).name} rests on the table in no slot "
                            f"({1000 * d.slot_distance:.0f} mm from the nearest slot centre)")
        elif d.area_ratio > MAX_AREA_RATIO and d.slot is not None:
            problems.append(f"a {table.object(d.symbol).name}-coloured blob in {table.slot_phrase(d.slot, True)} is "
                            f"{d.area_ratio:.1f} times the size of a {table.object(d.symbol).name}")
    surface_v = float(np.median(hsv[..., 2][surface])) if surface.any() else 255.0
    hiding = occluders(hsv, named, view, surface_v)
    slots = tuple(_read_slot(s, detections, hiding, view, table) for s in table.slots)
    evidence["slots"] = slots
    problems += [f"{table.slot_phrase(s.slot)}: {s.reason}" for s in slots if s.content is None]
    if problems:
        return _unknown("; ".join(problems), **evidence)
    confidence = float(np.prod([s.confidence for s in slots]))
    label = state_of(table, [s.content for s in slots])
    if confidence < min_confidence:
        return _unknown(f"low confidence {confidence:.2f} for {label} (below {min_confidence})", **evidence)
    return StateReading(label, confidence, "", **evidence)


def _detect(named: np.ndarray, calibration: CameraCalibration, table: TableDescription,
            view: TableView) -> list[Detection]:
    x0, y0 = view.roi[:2]
    detections = []
    for k, model in enumerate(table.objects):
        nominal = [expected_area(calibration, model, c + [0, 0, model.half_height]) for c in table.slots.values()]
        diameter = 2 * np.sqrt(min(nominal) / np.pi)
        kernel = int(max(1, round(0.15 * diameter)))
        for area, centroid in _blobs(named, k, FRAGMENT_RATIO * min(nominal) * 0.5, kernel):
            pixel = centroid + (x0, y0)
            centre, slot, distance = _place(calibration, table, model, pixel)
            if not np.all(np.isfinite(centre)):
                continue
            on_table = np.all(centre[:2] >= table.table_xy_min) and np.all(centre[:2] <= table.table_xy_max)
            if not on_table:
                continue
            expected = expected_area(calibration, model, centre)
            if area < FRAGMENT_RATIO * expected:
                continue
            detections.append(Detection(model.symbol, (float(pixel[0]), float(pixel[1])), area, expected,
                                        tuple(float(c) for c in centre),
                                        slot if distance <= table.slot_radius else None, distance))
    return detections


def _read_slot(slot: str, detections: list[Detection], hiding: np.ndarray, view: TableView,
               table: TableDescription) -> SlotReading:
    inside = [d for d in detections if d.slot == slot and d.area_ratio >= MIN_AREA_RATIO]
    fragments = [d for d in detections if d.slot == slot and d.area_ratio < MIN_AREA_RATIO]
    kinds = sorted({d.symbol for d in inside})
    if len(kinds) > 1:
        names = " and ".join(table.object(k).name for k in kinds)
        return SlotReading(slot, None, 0.0, f"{names} both seen in it")
    if kinds:
        best = max(inside, key=lambda d: d.area)
        ratio = sum(d.area for d in inside) / best.expected_area
        confidence = _size_confidence(ratio) * _position_confidence(best.slot_distance, table.slot_radius)
        return SlotReading(slot, kinds[0], confidence)
    if fragments:
        best = max(fragments, key=lambda d: d.area_ratio)
        name = table.object(best.symbol).name
        return SlotReading(slot, None, 0.0, f"only a patch of {name} colour is seen ({best.area_ratio:.0%} of a {name})")
    disc = view.slot_discs[slot]
    if not disc.any():
        return SlotReading(slot, None, 0.0, "its centre is outside the image")
    hidden = float((hiding & disc).sum() / disc.sum())
    if hidden > OCCLUDED_FRACTION:
        return SlotReading(slot, None, 0.0, f"no object seen but {100 * hidden:.0f}% of it is hidden", hidden)
    return SlotReading(slot, "0", 1.0 - 0.5 * hidden / OCCLUDED_FRACTION, hidden_fraction=hidden)


__all__ = ["Detection", "MIN_CONFIDENCE", "SlotReading", "StateReading", "expected_area", "recognise_state",
           "state_of"]
