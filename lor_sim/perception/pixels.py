"""Pixel classification: every pixel around the table named by colour, and the masks read from the names.

Frames are ``(H, W, 3)`` uint8 RGB.  OpenCV's HSV (hue 0..179, saturation and value
0..255) is computed straight from RGB (``cv2.COLOR_RGB2HSV``), so no BGR copy is made.

1. **The region examined** (:func:`table_view`): the projection of the table top, the slab
   and the space objects fill above it, with a margin (a bumped camera sees the table a
   little elsewhere); inside it, the table top's polygon and the disc the largest object
   covers in each slot.
2. **White balance**: the region is smoothed a little (:func:`denoise`: colours are read
   from regions, not single noisy pixels); within the table's polygon the pixels of the
   playing surface's colour are found (:func:`surface_like`), and the per-channel gains that
   bring their median colour to the surface's known colour balance the frame
   (:func:`white_balance_gains`) -- the colour constancy a camera gets from a grey card, with
   the felt as card.
3. **Colour names** (:func:`name_colours`): every pixel of the region is named after the
   nearest colour, in hue and saturation (:func:`_name_pixels`), among the objects' and the
   table's own colours and the robot's paint (an orange arm link is not the table's brown
   wood); pixels far from all of them stay unnamed, and so do greys (white, grey and black
   are not told apart under changing light).  A pixel that takes an object's colour before
   or after the balance is named after that object (a clipped or mixed light fools one of
   the two).
4. **What covers the table** (:func:`occluders`): the pixels of the table top that
   something in front of it hides.

:mod:`~lor_sim.perception.state` reads the objects and slots from the names,
:mod:`~lor_sim.perception.action` finds the hand against them and
:mod:`~lor_sim.perception.registration` the table's outline.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence

import cv2
import numpy as np

from lor_sim.perception.geometry import CameraCalibration, TableDescription

MIN_VALUE = 40
"""HSV value below which a pixel's chroma is too noisy to name a colour (0..255)."""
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
GREY_SATURATION = 60
"""Saturation (0..255) below which a pixel is grey (white arm links, floor, marks)."""
ROI_MARGIN = 0.06
"""Margin around the table's projection examined, as a share of the image size (a bumped
camera sees the table a little elsewhere)."""


def hsv_of(rgb: Sequence[float]) -> np.ndarray:
    """OpenCV HSV (float, H in 0..180) of one RGB colour given in [0, 1]."""
    pixel = np.clip(np.round(np.asarray(rgb, dtype=float) * 255), 0, 255).astype(np.uint8).reshape(1, 1, 3)
    return cv2.cvtColor(pixel, cv2.COLOR_RGB2HSV).reshape(3).astype(float)


def white_balance_gains(frame: np.ndarray, surface_mask: np.ndarray, surface_rgb: Sequence[float],
                        min_pixels: int = 50) -> np.ndarray | None:
    """Per-channel gains ``(3,)`` that bring the surface's median colour to ``surface_rgb``.

    The gains keep the frame's overall brightness (their mean is 1).  ``None`` when fewer
    than ``min_pixels`` surface pixels are given or the surface is too dark to measure.
    """
    pixels = frame[surface_mask]
    if len(pixels) < min_pixels:
        return None
    observed = np.median(pixels, axis=0).astype(float)
    nominal = np.asarray(surface_rgb, dtype=float) * 255
    if np.any(observed < 8) or np.any(nominal < 8):
        return None
    gains = nominal / observed
    return gains / gains.mean()


def apply_gains(frame: np.ndarray, gains: np.ndarray | None) -> np.ndarray:
    """``frame`` with its channels scaled by ``gains`` (saturating at 255); itself if ``None``."""
    if gains is None:
        return frame
    return np.clip(frame * np.asarray(gains, dtype=np.float32), 0, 255).astype(np.uint8)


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
    """The region examined and its masks for this camera and table (step 1 of the module docstring; cached)."""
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


@dataclasses.dataclass(frozen=True, eq=False)
class NamedPixels:
    """Pixels of the examined region named by colour after white balance (module docstring)."""

    named: np.ndarray  # int16 (ROI): index into TableView.reference_hsv, -1 for none
    hsv: np.ndarray  # uint8 (ROI), white-balanced
    surface: np.ndarray  # bool (ROI): surface-coloured pixels inside the table polygon
    surface_fraction: float
    gains: tuple[float, float, float] | None


def name_colours(frame: np.ndarray, calibration: CameraCalibration, table: TableDescription) -> NamedPixels:
    """Steps 2-3 of the module docstring on the region around the table."""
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


__all__ = ["MIN_VALUE", "NamedPixels", "TableView", "apply_gains", "denoise", "hsv_of", "name_colours",
           "named_pixels", "occluders", "surface_like", "table_view", "white_balance_gains"]
