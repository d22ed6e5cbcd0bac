"""Evidence drawn on frames: what the recognisers saw, for worst-case images and tests.

Pure drawing: each function returns a new ``(H, W, 3)`` uint8 RGB image (OpenCV draws in
place on a copy).
"""

from __future__ import annotations

import cv2
import numpy as np

from lor_sim.perception.action import ActionReading, HandObservation
from lor_sim.perception.geometry import CameraCalibration, TableDescription
from lor_sim.perception.state import StateReading

KIND_COLOURS = {"B": (255, 60, 60), "c": (255, 210, 40), "b": (60, 140, 255)}
FONT = cv2.FONT_HERSHEY_SIMPLEX


def _ring(calibration: CameraCalibration, centre, radius: float, n: int = 32) -> np.ndarray:
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    points = np.asarray(centre, float) + radius * np.column_stack([np.cos(angles), np.sin(angles), np.zeros(n)])
    return np.round(calibration.project(points)).astype(np.int32)


def _text(image: np.ndarray, text: str, origin, colour=(255, 255, 255), scale: float = 0.5) -> None:
    text = text.encode("ascii", "replace").decode("ascii")
    cv2.putText(image, text, origin, FONT, scale, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(image, text, origin, FONT, scale, colour, 1, cv2.LINE_AA)


def draw_state(frame: np.ndarray, reading: StateReading, calibration: CameraCalibration, table: TableDescription,
               caption: str = "") -> np.ndarray:
    """Slot capture circles, the table outline, each object blob with its kind and size ratio,
    and the reading (or its reason) along the bottom."""
    out = frame.copy()
    corners = np.round(calibration.project(table.table_corners())).astype(np.int32)
    cv2.polylines(out, [corners], True, (255, 255, 255), 1, cv2.LINE_AA)
    for slot, centre in table.slots.items():
        cv2.polylines(out, [_ring(calibration, centre, table.slot_radius)], True, (230, 230, 230), 1, cv2.LINE_AA)
    for d in reading.detections:
        centre = tuple(int(round(v)) for v in d.pixel)
        radius = max(3, int(round(np.sqrt(d.expected_area / np.pi))))
        cv2.circle(out, centre, radius, KIND_COLOURS.get(d.symbol, (255, 255, 255)), 2, cv2.LINE_AA)
        _text(out, f"{d.symbol} {d.area_ratio:.2f}", (centre[0] + radius + 2, centre[1]))
    line = reading.label if reading.known else f"unknown: {reading.reason}"
    _text(out, f"{caption}{line} ({reading.confidence:.2f})", (6, out.shape[0] - 8), scale=0.45)
    return out


def draw_action(frame: np.ndarray, reading: ActionReading, observations: tuple[HandObservation, ...] = (),
                scale: float = 1.0, caption: str = "") -> np.ndarray:
    """The hand's track (blob centres, working-size pixels times ``scale``) and the reading."""
    out = frame.copy()
    track = observations or reading.observations
    points = [tuple(int(round(v * scale)) for v in o.pixel) for o in track]
    for a, b in zip(points, points[1:]):
        cv2.line(out, a, b, (255, 0, 255), 1, cv2.LINE_AA)
    for p in points:
        cv2.circle(out, p, 2, (255, 0, 255), -1)
    line = reading.label if reading.known else f"unknown: {reading.reason}"
    f = reading.features
    detail = (f" tip {f['tip_height'] * 1000:.0f} mm, offset {f['offset'] * 1000:+.0f} mm, width "
              f"{f['width'] * 1000:.0f} mm, container {f['over_container']:.2f}") if "tip_height" in f else ""
    _text(out, f"{caption}{line} ({reading.confidence:.2f})", (6, out.shape[0] - 24), scale=0.45)
    _text(out, detail, (6, out.shape[0] - 8), scale=0.4)
    return out


__all__ = ["draw_action", "draw_state"]
