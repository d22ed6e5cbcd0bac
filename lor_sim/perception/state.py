"""State recognition: one RGB frame of the table at rest -> one of the 16 labels (paper §5).

:func:`recognise_state` finds the objects by colour, shape and size and places them on
the table with the calibration, then fills the two slots:

1. **The table.**  The frame is smoothed a little (:func:`denoise`: colours are read from
   regions, not single noisy pixels).  The table top's corners are projected with the
   calibration; within that polygon the pixels of the playing surface's colour are found.  If too few are (the
   camera sees no table), the reading is unknown.  Their median colour white-balances the
   frame (:mod:`lor_sim.perception.colour`); a pixel that takes an object's colour before or
   after the balance is named after that object (a clipped or mixed light fools one of the two).
2. **Colours.**  Every pixel around the table is named after the nearest colour, in hue and
   saturation (:func:`_name_pixels`), among the objects' and the table's own colours and
   the robot's paint (an orange arm link is not the table's brown wood); pixels far from all
   of them stay unnamed, and so do greys (white, grey and black are not
   told apart under changing light).
3. **Blobs.**  Each object colour's pixels, opened to drop thin lines, form connected blobs.
   A blob's centroid is cast onto the plane of that kind's centre (the slot's surface plus
   the object's half height), which gives its table position; the area its kind would
   have there (the sphere's disc, the cube's hull, from the calibration) is its expected
   size.  Blobs below 6 % of an object are noise; one between that and 20 %, in a
   slot, is a fragment that makes the slot unknown (an object half hidden or badly lit is
   never read as nothing); a blob much larger than expected, or one resting on the table
   in no slot, makes the reading unknown.
4. **Slots.**  A slot holds the kind whose blobs lie within ``slot_radius`` of its centre;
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
import functools
from typing import Any

import cv2
import numpy as np

from lor_sim.game.labels import state_label
from lor_sim.perception.colour import MIN_VALUE, apply_gains, hsv_of, white_balance_gains
from lor_sim.perception.geometry import SLOT_NAMES, CameraCalibration, ObjectModel, TableDescription

MIN_CONFIDENCE = 0.5
DENOISE_SIGMA = 1.0
"""Pixels (at 640 wide) of the Gaussian every frame is smoothed with before colours are named."""
HUE_SCALE = 10.0
"""Hue difference (OpenCV units of 2 degrees) that counts as distance 1 when naming colours."""
MIN_SATURATION = 0.22
PALER, CLIPPED, RICHER = 0.2, 0.45, 0.15
"""How much paler (more, when near full brightness) or more saturated than its reference a
pixel may be, in saturation (0..1), before it counts against the match."""
NEUTRAL_CHROMA = 0.2
"""Reference colours with less saturation (white, grey, black) are not told apart by colour:
under changing light a white mark, a grey floor and a white arm look alike."""
MIN_SURFACE_FRACTION = 0.25
"""Share of the table's projected polygon that must show the surface colour."""
MIN_AREA_RATIO = 0.2
"""Blobs below this share of their kind's expected area are not taken for objects ..."""
FRAGMENT_RATIO = 0.06
"""... but one above this share, in a slot, makes that slot unknown: a patch of an object's
colour too small to be the object may be one half hidden or wrongly lit -- never nothing."""
MAX_AREA_RATIO = 2.2
GREY_SATURATION = 60
"""Saturation (0..255) below which a pixel is grey (white arm links, floor, marks)."""
OCCLUDED_FRACTION = 0.2
"""Share of an empty slot's disc that may be hidden before the slot counts as unseen."""
ROI_MARGIN = 0.06
"""Margin around the table's projection examined, as a share of the image size (a bumped
camera sees the table a little elsewhere)."""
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


@dataclasses.dataclass(frozen=True, eq=False)
class TableView:
    """What a calibration and a table description give in pixels, computed once per pair."""

    roi: tuple[int, int, int, int]  # x0, y0, x1, y1 of the region examined
    table_mask: np.ndarray  # bool, ROI-sized: inside the table top's polygon
    slot_pixels: dict[str, np.ndarray]  # slot -> (2,) pixel of its centre
    slot_discs: dict[str, np.ndarray]  # slot -> bool ROI mask of the disc the largest object covers
    reference_hsv: np.ndarray  # (K, 3) OpenCV HSV of the objects' colours, the table's, then the robot's
    n_objects: int
    neutral: np.ndarray  # indices of references too grey to tell apart (never named)
    n_table: int

    @property
    def robot_from(self) -> int:
        """Names from this index on are the robot's paint."""
        return self.n_objects + self.n_table


def _polygon_mask(shape, polygon: np.ndarray, offset) -> np.ndarray:
    mask = np.zeros(shape, dtype=np.uint8)
    if np.all(np.isfinite(polygon)):
        pts = np.round(polygon - np.asarray(offset, float)).astype(np.int32)
        cv2.fillPoly(mask, [pts], 1)
    return mask.astype(bool)


def _disc(centre: np.ndarray, radius: float, n: int = 24) -> np.ndarray:
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return centre + radius * np.column_stack([np.cos(angles), np.sin(angles), np.zeros(n)])


@functools.lru_cache(maxsize=16)
def table_view(calibration: CameraCalibration, table: TableDescription) -> TableView:
    """The pixel-side facts of :func:`recognise_state` for this camera and table (cached)."""
    tallest = max(o.half_height for o in table.objects) * 2
    corners = table.table_corners()
    above = table.table_corners(table.plane_z + tallest + 0.01)
    pixels = calibration.project(np.vstack([corners, above, table.slab_corners()]))
    margin = int(round(ROI_MARGIN * max(calibration.width, calibration.height)))
    x0, y0 = np.floor(pixels.min(axis=0)).astype(int) - margin
    x1, y1 = np.ceil(pixels.max(axis=0)).astype(int) + margin
    x0, y0 = max(0, x0), max(0, y0)
    x1, y1 = min(calibration.width, x1), min(calibration.height, y1)
    if x1 - x0 < 2 or y1 - y0 < 2:
        x0, y0, x1, y1 = 0, 0, calibration.width, calibration.height
    shape = (y1 - y0, x1 - x0)
    table_mask = _polygon_mask(shape, calibration.project(corners), (x0, y0))
    radius = max(o.half_height for o in table.objects)
    slot_pixels = {s: calibration.project(c)[0] for s, c in table.slots.items()}
    discs = {s: _polygon_mask(shape, calibration.project(_disc(c, radius)), (x0, y0)) for s, c in table.slots.items()}
    references = np.array([hsv_of(o.rgb) for o in table.objects] + [hsv_of(c) for c in table.table_rgbs]
                          + [hsv_of(c) for c in table.robot_rgbs])
    neutral = np.flatnonzero(references[:, 1] < NEUTRAL_CHROMA * 255)
    return TableView((x0, y0, x1, y1), table_mask, slot_pixels, discs, references, len(table.objects), neutral,
                     len(table.table_rgbs))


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
        slot = min(SLOT_NAMES, key=lambda s: np.linalg.norm(centre[:2] - table.slots[s][:2]))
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


def _name_pixels(hsv: np.ndarray, view: TableView) -> np.ndarray:
    """Index of the nearest reference colour per pixel (``-1``: none near, grey, or too dark).

    Distance in hue (``HUE_SCALE`` OpenCV units count 1) and in saturation: a pixel may be
    paler than its reference by ``PALER`` -- and by up to ``PALER + CLIPPED`` more as it
    nears full brightness, where the camera clips the strongest channel and the colour
    washes out -- or more saturated by ``RICHER``; beyond that each 0.2 counts 1.  A pixel is
    named after the nearest reference within distance 1, if it has at least
    ``MIN_SATURATION`` (the hue of a near-grey pixel means nothing).
    """
    h = hsv[..., 0].astype(np.float32)
    sat = hsv[..., 1].astype(np.float32) / np.float32(255.0)
    value = hsv[..., 2]
    bright = np.clip((value.astype(np.float32) - 200.0) / 55.0, 0.0, 1.0)
    paler = np.float32(PALER) + np.float32(CLIPPED) * bright
    best = np.full(hsv.shape[:2], np.inf, dtype=np.float32)
    named = np.full(hsv.shape[:2], -1, dtype=np.int16)
    for k, (rh, rs, _) in enumerate(view.reference_hsv):
        if k in view.neutral:
            continue
        dh = np.abs(h - np.float32(rh))
        dh = np.minimum(dh, 180.0 - dh) / np.float32(HUE_SCALE)
        ds = sat - np.float32(rs / 255.0)
        excess = (np.maximum(0.0, -ds - paler) + np.maximum(0.0, ds - np.float32(RICHER))) / np.float32(0.2)
        d = dh * dh + excess * excess
        closer = d < best
        best[closer] = d[closer]
        named[closer] = k
    named[(best > 1.0) | (value < MIN_VALUE) | (sat < np.float32(MIN_SATURATION))] = -1
    return named


def surface_like(hsv: np.ndarray, surface_rgb, hue_tolerance: float = 20.0) -> np.ndarray:
    """Pixels that may be the playing surface before white balance: its hue within
    ``hue_tolerance`` (OpenCV units), at least 40% of its saturation, not too dark."""
    h, s, _ = hsv_of(surface_rgb)
    dh = np.abs(hsv[..., 0].astype(np.int16) - int(round(h)))
    dh = np.minimum(dh, 180 - dh)
    return (dh <= hue_tolerance) & (hsv[..., 1] >= 0.4 * s) & (hsv[..., 2] >= MIN_VALUE)


def _size_confidence(ratio: float) -> float:
    if 0.6 <= ratio <= 1.4:
        return 1.0
    if ratio < 0.6:
        return float(np.clip((ratio - MIN_AREA_RATIO) / (0.6 - MIN_AREA_RATIO), 0.0, 1.0))
    return float(np.clip((MAX_AREA_RATIO - ratio) / (MAX_AREA_RATIO - 1.4), 0.0, 1.0))


def _position_confidence(distance: float, radius: float) -> float:
    inner = 0.6 * radius
    return 1.0 if distance <= inner else float(1.0 - 0.5 * (distance - inner) / (radius - inner))


def _unknown(reason: str, **evidence) -> StateReading:
    return StateReading(None, 0.0, reason, **evidence)


@dataclasses.dataclass(frozen=True, eq=False)
class NamedPixels:
    """Pixels of the examined region named by colour after white balance (module docstring)."""

    named: np.ndarray  # int16 (ROI): index into TableView.reference_hsv, -1 for none
    hsv: np.ndarray  # uint8 (ROI), white-balanced
    surface: np.ndarray  # bool (ROI): surface-coloured pixels inside the table polygon
    surface_fraction: float
    gains: tuple[float, float, float] | None


def name_colours(frame: np.ndarray, calibration: CameraCalibration, table: TableDescription) -> NamedPixels:
    """Steps 1-2 of the module docstring on the region around the table."""
    calibration.check_frame(frame.shape)
    view = table_view(calibration, table)
    x0, y0, x1, y1 = view.roi
    crop = denoise(frame[y0:y1, x0:x1], calibration.width)
    hsv = cv2.cvtColor(crop, cv2.COLOR_RGB2HSV)
    surface = view.table_mask & surface_like(hsv, table.surface_rgb)
    polygon = int(view.table_mask.sum())
    fraction = float(surface.sum() / polygon) if polygon else 0.0
    gains = white_balance_gains(crop, surface, table.surface_rgb)
    if gains is None:
        return NamedPixels(_name_pixels(hsv, view), hsv, surface, fraction, None)
    raw = _name_pixels(hsv, view)
    hsv = cv2.cvtColor(apply_gains(crop, gains), cv2.COLOR_RGB2HSV)
    named = _name_pixels(hsv, view)
    # A bright saturated colour can clip before the gains are applied, and a light of mixed
    # tints is not undone by one set of gains: an object colour seen either way counts.
    recovered = (raw >= 0) & (raw < view.n_objects) & ((named < 0) | (named >= view.n_objects))
    named[recovered] = raw[recovered]
    return NamedPixels(named, hsv, surface, fraction, tuple(float(g) for g in gains))


def denoise(image: np.ndarray, frame_width: int) -> np.ndarray:
    """``image`` smoothed by a Gaussian of ``DENOISE_SIGMA`` pixels (at 640 wide, in
    proportion otherwise): colours are named from a region's pixels, not from single noisy
    ones.  Objects are tens of pixels across, so this takes nothing from them."""
    sigma = DENOISE_SIGMA * frame_width / 640
    return cv2.GaussianBlur(image, (0, 0), sigma) if sigma >= 0.4 else image


def named_pixels(frame: np.ndarray, calibration: CameraCalibration, table: TableDescription,
                 full_frame: bool = False) -> np.ndarray:
    """The colour index of every pixel of the examined region (or of the whole frame, ``-1``
    outside the region)."""
    names = name_colours(frame, calibration, table).named
    if not full_frame:
        return names
    x0, y0, x1, y1 = table_view(calibration, table).roi
    out = np.full(frame.shape[:2], -1, dtype=np.int16)
    out[y0:y1, x0:x1] = names
    return out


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
            problems.append(f"a {table.object(d.symbol).name}-coloured blob in the {d.slot} slot is "
                            f"{d.area_ratio:.1f} times the size of a {table.object(d.symbol).name}")
    surface_v = float(np.median(hsv[..., 2][surface])) if surface.any() else 255.0
    hiding = occluders(hsv, named, view, surface_v)
    slots = tuple(_read_slot(s, detections, hiding, view, table) for s in SLOT_NAMES)
    evidence["slots"] = slots
    problems += [f"{s.slot} slot: {s.reason}" for s in slots if s.content is None]
    if problems:
        return _unknown("; ".join(problems), **evidence)
    confidence = float(np.prod([s.confidence for s in slots]))
    label = state_label(*(s.content for s in slots))
    if confidence < min_confidence:
        return _unknown(f"low confidence {confidence:.2f} for {label} (below {min_confidence})", **evidence)
    return StateReading(label, confidence, "", **evidence)


def _detect(named: np.ndarray, calibration: CameraCalibration, table: TableDescription,
            view: TableView) -> list[Detection]:
    x0, y0 = view.roi[:2]
    detections = []
    for k, model in enumerate(table.objects):
        nominal = [expected_area(calibration, model, table.slots[s] + [0, 0, model.half_height]) for s in SLOT_NAMES]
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


def occluders(hsv: np.ndarray, named: np.ndarray, view: TableView, surface_v: float) -> np.ndarray:
    """Pixels of the table top that something in front of it covers (bool, ROI-sized).

    Three kinds: dark greys (a hand; shadows on the felt stay saturated), saturated colours
    that are none of the table's or the objects' (the arm's known paint, or any other), and greys belonging to a
    grey region that reaches beyond the table top's outline -- an arm link lying across the
    table; the slot marks and highlights, grey too, lie wholly inside it.
    """
    value, sat = hsv[..., 2], hsv[..., 1]
    dark = (value < 0.5 * surface_v) & (sat < 100)
    unnamed = ((named == -1) & (value >= MIN_VALUE) & (sat >= 100)) | (named >= view.robot_from)
    grey = ((sat < GREY_SATURATION) & (value >= MIN_VALUE)).astype(np.uint8)
    _, labels = cv2.connectedComponents(grey, connectivity=8)
    outside = np.unique(labels[(grey > 0) & ~view.table_mask])
    reaching = np.isin(labels, outside[outside > 0]) & view.table_mask
    return dark | unnamed | reaching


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


__all__ = ["Detection", "MIN_CONFIDENCE", "denoise", "NamedPixels", "SlotReading", "StateReading", "TableView", "expected_area",
           "name_colours", "named_pixels", "occluders", "recognise_state", "table_view"]
