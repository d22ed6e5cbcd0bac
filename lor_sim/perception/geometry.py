"""What a calibrated camera and a known table give the watcher, as data (OpenCV conventions).

:class:`CameraCalibration` is a pinhole camera as OpenCV speaks of it: the camera matrix
``K`` (3x3, pixels), the distortion coefficients ``dist`` (``k1, k2, p1, p2, k3``), and the
pose of the world in the camera, ``rvec`` (Rodrigues) and ``tvec`` (metres), so that a
world point ``X`` is seen at ``cv2.projectPoints(X, rvec, tvec, K, dist)``.  The camera
looks down its +z axis, +x right and +y down in the image; pixel ``(u, v)`` is column
``u``, row ``v``, with pixel centres at whole numbers.  A calibration holds for one image
size (``width`` x ``height``).

:class:`TableDescription` is what the watcher is told about the table, as a person would
be told it: the height of the playing surface, where the slots are (two on the paper's
table, ``left`` and ``right``; N in a row, ``1`` .. ``N`` from the left, on a wider one)
and how far from its centre an object still counts as in a slot, the table's footprint,
where the container stands, what the objects look like (shape, size, nominal colour) and
the nominal colour of the demonstrator's hand.  ``surface_rgb`` is the playing surface's colour
and ``table_rgbs`` every colour the empty table shows (surface, rails, marks, wood);
``robot_rgbs`` the colours of the robot's paint (never the table's); ``parts`` the table's
drawing, its solid parts as boxes (:class:`TablePart`), which the registration matches to the
table's silhouette.  It holds no pixel position: everything in it is in world metres, so it
stays true when the camera moves.

Both are frozen, JSON-able (``to_dict`` / ``from_dict``) and built from the physics scene
by :mod:`lor_sim.sim.calibration`; nothing here knows the simulator.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping
from typing import Any

import cv2
import numpy as np

from lor_sim.game.spec import PAPER_GAME, Game

SLOT_NAMES = ("left", "right")
"""The two-slot table's slot names, left to right (a wider table's are ``1`` .. ``N``)."""
RAIL_SLOTS = 3
"""From this many slots on, the demonstrator's arm rides a rail along the table (lor_sim's robot
reaches two slots from a fixed base): its motions, and where it is seen, differ."""
SHAPES = ("sphere", "box")


class CalibrationError(ValueError):
    """A calibration or table description is malformed, or does not fit a frame."""


def _array(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    try:
        array = np.array(value, dtype=float).reshape(shape)
    except (TypeError, ValueError):
        raise CalibrationError(f"{name} must be {shape} finite numbers, got {value!r}") from None
    if not np.all(np.isfinite(array)):
        raise CalibrationError(f"{name} must be finite, got {array.tolist()}")
    array.setflags(write=False)
    return array


def _rgb(name: str, value) -> tuple[float, float, float]:
    rgb = _array(name, value, (3,))
    if np.any(rgb < 0) or np.any(rgb > 1):
        raise CalibrationError(f"{name} must be 3 numbers in [0, 1], got {rgb.tolist()}")
    return tuple(float(c) for c in rgb)


@dataclasses.dataclass(frozen=True, eq=False)
class CameraCalibration:
    """A calibrated pinhole camera (module docstring): ``K``, ``dist``, ``rvec``, ``tvec``, size."""

    K: np.ndarray
    dist: np.ndarray
    rvec: np.ndarray
    tvec: np.ndarray
    width: int
    height: int
    camera: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "K", _array("K", self.K, (3, 3)))
        object.__setattr__(self, "dist", _array("dist", self.dist, (5,)))
        object.__setattr__(self, "rvec", _array("rvec", self.rvec, (3,)))
        object.__setattr__(self, "tvec", _array("tvec", self.tvec, (3,)))
        for name in ("width", "height"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 2:
                raise CalibrationError(f"{name} must be an integer of at least 2 pixels, got {value!r}")
            object.__setattr__(self, name, int(value))
        if not (self.K[0, 0] > 0 and self.K[1, 1] > 0 and self.K[2, 2] == 1 and not self.K[1, 0]
                and not self.K[2, 0] and not self.K[2, 1]):
            raise CalibrationError(f"K must be an upper-triangular camera matrix with positive focal "
                                   f"lengths and K[2, 2] = 1, got {self.K.tolist()}")
        rotation = cv2.Rodrigues(self.rvec)[0]
        rotation.setflags(write=False)
        object.__setattr__(self, "_R", rotation)
        centre = -rotation.T @ self.tvec
        centre.setflags(write=False)
        object.__setattr__(self, "_centre", centre)

    # -- pose ---------------------------------------------------------------------
    @property
    def R(self) -> np.ndarray:
        """World-to-camera rotation matrix (3x3)."""
        return self._R

    @property
    def centre(self) -> np.ndarray:
        """The camera's optical centre in world coordinates."""
        return self._centre

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)`` in pixels."""
        return (self.width, self.height)

    def check_frame(self, frame_shape, what: str = "frame") -> None:
        """Raise :class:`CalibrationError` unless a frame of ``frame_shape`` is this camera's size."""
        height, width = int(frame_shape[0]), int(frame_shape[1])
        if (width, height) != self.size:
            raise CalibrationError(
                f"{what} is {width}x{height} but the calibration of camera {self.camera or '?'!r} is for "
                f"{self.width}x{self.height} (width x height)")

    # -- projection ---------------------------------------------------------------
    def project(self, points) -> np.ndarray:
        """Pixels ``(N, 2)`` at which world points ``(N, 3)`` are seen (``cv2.projectPoints``)."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 1, 3)
        pixels, _ = cv2.projectPoints(pts, self.rvec, self.tvec, self.K, self.dist)
        return pixels.reshape(-1, 2)

    def depth(self, points) -> np.ndarray:
        """Distance along the optical axis ``(N,)`` of world points ``(N, 3)``."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        return pts @ self.R[2] + self.tvec[2]

    def rays(self, pixels) -> np.ndarray:
        """Unit world directions ``(N, 3)`` of the rays through pixels ``(N, 2)``."""
        pix = np.asarray(pixels, dtype=np.float64).reshape(-1, 1, 2)
        normal = cv2.undistortPoints(pix, self.K, self.dist).reshape(-1, 2)
        directions = np.column_stack([normal, np.ones(len(normal))]) @ self.R  # R.T @ d per row
        return directions / np.linalg.norm(directions, axis=1, keepdims=True)

    def on_plane(self, pixels, axis: int, value: float) -> np.ndarray:
        """World points ``(N, 3)`` where the rays through ``pixels`` meet the plane
        ``X[axis] = value`` (axis 2: a horizontal plane, 0 or 1: a vertical one); rows of NaN
        where a ray runs parallel to the plane or meets it behind the camera."""
        d = self.rays(pixels)
        c = self.centre
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (value - c[axis]) / d[:, axis]
        t[~np.isfinite(t) | (t <= 0)] = np.nan
        return c + t[:, None] * d

    def scaled(self, width: int, height: int) -> "CameraCalibration":
        """The same camera with its image resampled to ``width`` x ``height`` pixels."""
        sx, sy = width / self.width, height / self.height
        K = np.array(self.K, dtype=float)
        K[0, 0] *= sx
        K[0, 1] *= sx
        K[1, 1] *= sy
        K[0, 2] = (K[0, 2] + 0.5) * sx - 0.5
        K[1, 2] = (K[1, 2] + 0.5) * sy - 0.5
        return dataclasses.replace(self, K=K, width=int(width), height=int(height))

    # -- files --------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {"format": "lor-camera-calibration", "camera": self.camera, "width": self.width,
                "height": self.height, "K": self.K.tolist(), "dist": self.dist.tolist(),
                "rvec": self.rvec.tolist(), "tvec": self.tvec.tolist()}

    @classmethod
    def from_dict(cls, data: Any, source: str = "<calibration>") -> "CameraCalibration":
        if not isinstance(data, dict) or data.get("format") != "lor-camera-calibration":
            raise CalibrationError(f"{source}: not a camera calibration (expected "
                                   f"\"format\": \"lor-camera-calibration\")")
        try:
            return cls(K=data["K"], dist=data["dist"], rvec=data["rvec"], tvec=data["tvec"],
                       width=data["width"], height=data["height"], camera=str(data.get("camera", "")))
        except KeyError as err:
            raise CalibrationError(f"{source}: missing field {err.args[0]!r}") from None
        except CalibrationError as err:
            raise CalibrationError(f"{source}: {err}") from None


def pinhole_calibration(fovy_degrees: float, width: int, height: int, camera_position, camera_axes,
                        camera: str = "") -> CameraCalibration:
    """The calibration of an ideal pinhole camera (no distortion, square pixels).

    ``fovy_degrees`` is the vertical field of view; ``camera_position`` the optical centre
    in world coordinates; ``camera_axes`` a 3x3 matrix whose columns are the camera's
    right, down and viewing directions in world coordinates (OpenCV's x, y, z).
    """
    if not 0 < fovy_degrees < 180:
        raise CalibrationError(f"fovy must be in (0, 180) degrees, got {fovy_degrees}")
    f = 0.5 * height / math.tan(math.radians(fovy_degrees) / 2)
    K = np.array([[f, 0.0, width / 2 - 0.5], [0.0, f, height / 2 - 0.5], [0.0, 0.0, 1.0]])
    axes = np.asarray(camera_axes, dtype=float).reshape(3, 3)
    if not np.allclose(axes.T @ axes, np.eye(3), atol=1e-6) or np.linalg.det(axes) < 0:
        raise CalibrationError(f"camera axes must form a right-handed rotation, got {axes.tolist()}")
    R = axes.T  # world -> camera
    tvec = -R @ np.asarray(camera_position, dtype=float)
    return CameraCalibration(K=K, dist=np.zeros(5), rvec=cv2.Rodrigues(R)[0].ravel(), tvec=tvec,
                             width=width, height=height, camera=camera)


@dataclasses.dataclass(frozen=True)
class ObjectModel:
    """One kind of object: its symbol in the game (``B``, ``c``, ``b``), shape, size, colour.

    ``half_height`` is the sphere's radius or the cube's half side (metres): the object's
    centre rests that far above the surface.  ``rgb`` is its nominal colour in [0, 1].
    """

    symbol: str
    name: str
    shape: str
    half_height: float
    rgb: tuple[float, float, float]

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise CalibrationError(f"object {self.name!r}: shape must be one of {SHAPES}, got {self.shape!r}")
        if not (isinstance(self.half_height, (int, float)) and 0 < self.half_height < 1):
            raise CalibrationError(f"object {self.name!r}: half_height must be in (0, 1) m, "
                                   f"got {self.half_height!r}")
        object.__setattr__(self, "half_height", float(self.half_height))
        object.__setattr__(self, "rgb", _rgb(f"object {self.name!r} rgb", self.rgb))

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self) | {"rgb": list(self.rgb)}


_BOX_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
_BOX_EDGES = tuple((i, j) for i in range(8) for j in range(i + 1, 8) if np.abs(_BOX_SIGNS[i] - _BOX_SIGNS[j]).sum() == 2)


@dataclasses.dataclass(frozen=True, eq=False)
class TablePart:
    """One solid, box-shaped part of the table as built (the top, a leg, a rail, a felt
    panel): its centre, its orientation (``rotation``: columns are the box's axes in the
    world) and its half sizes, in world metres -- the table's drawing, as a workshop has it."""

    centre: np.ndarray
    rotation: np.ndarray
    half_size: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", _array("part centre", self.centre, (3,)))
        rotation = _array("part rotation", self.rotation, (3, 3))
        if not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-6) or np.linalg.det(rotation) < 0:
            raise CalibrationError(f"a part's rotation must be a rotation matrix, got {rotation.tolist()}")
        object.__setattr__(self, "rotation", rotation)
        half = _array("part half_size", self.half_size, (3,))
        if np.any(half <= 0):
            raise CalibrationError(f"a part's half sizes must be positive, got {half.tolist()}")
        object.__setattr__(self, "half_size", half)

    def corners(self) -> np.ndarray:
        """The box's eight corners ``(8, 3)``."""
        return self.centre + (_BOX_SIGNS * self.half_size) @ self.rotation.T

    def edge_points(self, spacing: float) -> np.ndarray:
        """Points ``(N, 3)`` along the box's twelve edges, at most ``spacing`` metres apart."""
        corners = self.corners()
        out = []
        for i, j in _BOX_EDGES:
            n = max(2, int(math.ceil(np.linalg.norm(corners[j] - corners[i]) / spacing)) + 1)
            out.append(corners[i] + np.linspace(0, 1, n)[:, None] * (corners[j] - corners[i]))
        return np.vstack(out)

    @classmethod
    def spanning(cls, corners: np.ndarray) -> "TablePart":
        """The axis-aligned box whose corners' bounds are those of ``corners`` ``(N, 3)``."""
        lo, hi = np.min(corners, axis=0), np.max(corners, axis=0)
        return cls((lo + hi) / 2, np.eye(3), (hi - lo) / 2)

    def to_dict(self) -> dict[str, Any]:
        return {"centre": self.centre.tolist(), "rotation": self.rotation.tolist(), "half_size": self.half_size.tolist()}


@functools.lru_cache(maxsize=None)
def slot_game(slots: int):
    """The recycling game of a table of ``slots`` slots, ``lor_sim.game.Game(slots=N)`` (the
    paper's for two): its state labels and action names are the recognisers'; ``GameError``
    for a size the game does not have."""
    return PAPER_GAME if slots == 2 else Game(slots=slots)


def _slot_row(slots) -> dict[str, np.ndarray]:
    """``slots`` (name -> centre) checked and frozen, left to right: at least two, named by
    distinct non-empty strings, their centres in order along the row (each farther from the
    first than the one before).  ``left`` and ``right`` (the paper's table) come in that order
    whatever order they are given in."""
    if not isinstance(slots, Mapping):
        raise CalibrationError(f"slots must map slot names to centres, got {slots!r}")
    names = list(slots)
    if set(names) == set(SLOT_NAMES):
        names = list(SLOT_NAMES)
    if len(names) < 2:
        raise CalibrationError(f"a table has two slots or more, got {names}")
    if not all(isinstance(n, str) and n for n in names):
        raise CalibrationError(f"slots must be named by non-empty strings, got {names}")
    row = {n: _array(f"slot {n}", slots[n], (3,)) for n in names}
    first = row[names[0]][:2]
    along = [float(np.linalg.norm(c[:2] - first)) for c in row.values()]
    if any(b <= a for a, b in zip(along, along[1:])):
        raise CalibrationError(f"slots must be given left to right along their row, each farther from slot "
                               f"{names[0]!r} than the one before; their distances from it are "
                               f"{dict(zip(names, [round(d, 4) for d in along]))}")
    return row


@dataclasses.dataclass(frozen=True, eq=False)
class TableDescription:
    """The table as data, in world metres (module docstring).

    ``slots`` maps each slot's name to its centre on the playing surface, left to right
    along the row: ``"left"`` and ``"right"`` on the paper's table (given in any order),
    ``"1"`` .. ``"N"`` on a wider one (each slot's floor may sit at its own height).  An
    object belongs to a slot when its centre lies within ``slot_radius`` of it
    horizontally, so the radius stays below half the smallest neighbour spacing.
    ``plane_z`` is the height of the table top.
    """

    slots: Mapping[str, np.ndarray]
    slot_radius: float
    plane_z: float
    table_thickness: float
    table_xy_min: np.ndarray
    table_xy_max: np.ndarray
    surface_rgb: tuple[float, float, float]
    table_rgbs: tuple[tuple[float, float, float], ...]
    container_centre: np.ndarray
    container_half_extents: np.ndarray
    objects: tuple[ObjectModel, ...]
    hand_rgb: tuple[float, float, float]
    parts: tuple[TablePart, ...] = ()
    """The table's solid parts (legs included); empty: the slab of :meth:`slab_corners` alone."""
    robot_rgbs: tuple[tuple[float, float, float], ...] = ()
    """Colours of the demonstrator's body (its paint), which are never the table's."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "slots", _slot_row(self.slots))
        spacing = min(self.neighbour_spacings)
        if not 0 < float(self.slot_radius) < spacing / 2:
            raise CalibrationError(f"slot_radius ({self.slot_radius}) must be positive and below half the "
                                   f"slot spacing ({spacing / 2:.3f})")
        object.__setattr__(self, "slot_radius", float(self.slot_radius))
        object.__setattr__(self, "plane_z", float(self.plane_z))
        if not 0 <= float(self.table_thickness) < 1:
            raise CalibrationError(f"table_thickness must be in [0, 1) m, got {self.table_thickness!r}")
        object.__setattr__(self, "table_thickness", float(self.table_thickness))
        for name in ("table_xy_min", "table_xy_max"):
            object.__setattr__(self, name, _array(name, getattr(self, name), (2,)))
        if np.any(self.table_xy_min >= self.table_xy_max):
            raise CalibrationError(f"table footprint min {self.table_xy_min} must be below max {self.table_xy_max}")
        for name in ("container_centre", "container_half_extents"):
            object.__setattr__(self, name, _array(name, getattr(self, name), (3,)))
        object.__setattr__(self, "surface_rgb", _rgb("surface_rgb", self.surface_rgb))
        rgbs = tuple(_rgb(f"table_rgbs[{i}]", c) for i, c in enumerate(self.table_rgbs))
        object.__setattr__(self, "table_rgbs", rgbs if self.surface_rgb in rgbs else (self.surface_rgb,) + rgbs)
        object.__setattr__(self, "hand_rgb", _rgb("hand_rgb", self.hand_rgb))
        object.__setattr__(self, "robot_rgbs", tuple(_rgb(f"robot_rgbs[{i}]", c) for i, c in enumerate(self.robot_rgbs)))
        parts = tuple(p if isinstance(p, TablePart) else TablePart(**p) for p in self.parts)
        object.__setattr__(self, "parts", parts)
        objects = tuple(o if isinstance(o, ObjectModel) else ObjectModel(**o) for o in self.objects)
        symbols = [o.symbol for o in objects]
        if not objects or len(set(symbols)) != len(symbols):
            raise CalibrationError(f"objects must be a non-empty list with distinct symbols, got {symbols}")
        object.__setattr__(self, "objects", objects)

    @property
    def slot_names(self) -> tuple[str, ...]:
        """The slots' names, left to right."""
        return tuple(self.slots)

    @property
    def neighbour_spacings(self) -> tuple[float, ...]:
        """Horizontal distances between neighbouring slot centres, left to right (N - 1 of them)."""
        centres = list(self.slots.values())
        return tuple(float(np.linalg.norm(a[:2] - b[:2])) for a, b in zip(centres, centres[1:]))

    @property
    def rail(self) -> bool:
        """Whether the demonstrator works this table from a rail (``RAIL_SLOTS`` slots or more)."""
        return len(self.slots) >= RAIL_SLOTS

    @property
    def game(self):
        """The game played on this table: ``Game(slots=N)`` (:func:`slot_game`)."""
        return slot_game(len(self.slots))

    def slot_phrase(self, slot: str, article: bool = False) -> str:
        """How a reason names a slot: ``"left slot"`` (``"the left slot"``) on the paper's
        table, ``"slot 2"`` on a wider one."""
        if len(self.slots) != 2:
            return f"slot {slot}"
        return f"the {slot} slot" if article else f"{slot} slot"

    def object(self, symbol: str) -> ObjectModel:
        for model in self.objects:
            if model.symbol == symbol:
                return model
        raise KeyError(f"no object with symbol {symbol!r}; the table has {[o.symbol for o in self.objects]}")

    def table_corners(self, z: float | None = None) -> np.ndarray:
        """The table top's four corners ``(4, 3)`` at height ``z`` (default: ``plane_z``)."""
        (x0, y0), (x1, y1) = self.table_xy_min, self.table_xy_max
        z = self.plane_z if z is None else z
        return np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]])

    def slab_corners(self) -> np.ndarray:
        """The table top as a slab ``(8, 3)``: from ``table_thickness`` below the top up to the
        highest slot surface."""
        top = max(float(c[2]) for c in self.slots.values())
        return np.vstack([self.table_corners(top), self.table_corners(self.plane_z - self.table_thickness)])

    def solid_parts(self) -> tuple[TablePart, ...]:
        """:attr:`parts`, or the slab alone when the description has none."""
        return self.parts or (TablePart.spanning(self.slab_corners()),)

    def to_dict(self) -> dict[str, Any]:
        return {"format": "lor-table-description",
                "slots": {s: c.tolist() for s, c in self.slots.items()}, "slot_radius": self.slot_radius,
                "plane_z": self.plane_z, "table_thickness": self.table_thickness, "table_xy_min": self.table_xy_min.tolist(),
                "table_xy_max": self.table_xy_max.tolist(), "surface_rgb": list(self.surface_rgb),
                "table_rgbs": [list(c) for c in self.table_rgbs],
                "container_centre": self.container_centre.tolist(),
                "container_half_extents": self.container_half_extents.tolist(),
                "objects": [o.to_dict() for o in self.objects], "hand_rgb": list(self.hand_rgb),
                "parts": [p.to_dict() for p in self.parts], "robot_rgbs": [list(c) for c in self.robot_rgbs]}

    @classmethod
    def from_dict(cls, data: Any, source: str = "<table description>") -> "TableDescription":
        if not isinstance(data, dict) or data.get("format") != "lor-table-description":
            raise CalibrationError(f"{source}: not a table description (expected "
                                   f"\"format\": \"lor-table-description\")")
        fields = {f.name for f in dataclasses.fields(cls)}
        optional = {"parts", "robot_rgbs"}
        try:
            kwargs = {k: data[k] for k in fields if k not in optional or k in data}
            if not isinstance(kwargs.get("parts", []), list) or not all(isinstance(p, dict) for p in kwargs.get("parts", [])):
                raise CalibrationError("parts must be a list of objects")
            if "parts" in kwargs:
                kwargs["parts"] = tuple(TablePart(**p) for p in kwargs["parts"])
            if not isinstance(kwargs["objects"], list) or not all(isinstance(o, dict) for o in kwargs["objects"]):
                raise CalibrationError("objects must be a list of objects")
            kwargs["objects"] = tuple(ObjectModel(**o) for o in kwargs["objects"])
            return cls(**kwargs)
        except KeyError as err:
            raise CalibrationError(f"{source}: missing field {err.args[0]!r}") from None
        except TypeError as err:
            raise CalibrationError(f"{source}: {err}") from None
        except CalibrationError as err:
            raise CalibrationError(f"{source}: {err}") from None
