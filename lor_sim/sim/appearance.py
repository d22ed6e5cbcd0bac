"""Viewing conditions as data: lights, camera pose and object colours, sampled, applied, restored.

:class:`ViewingConditions` is one frozen, JSON-able record of everything visual that may
vary between games: per light a position offset, an intensity factor and a colour (per
channel factors); the headlight's intensity factor; per camera a position offset (metres,
in the camera's parent frame) and a small rotation (degrees, about the camera's own x, y,
z axes); per material a colour factor (object colour variation).  Nothing in it touches
the physics: lights, cameras and material colours only change what is rendered, so the
same seed gives the same motion whatever the conditions (tested).

:func:`sample_conditions` draws conditions from a ``numpy.random.Generator`` within the
ranges of :class:`AppearanceRanges`; :func:`apply_conditions` writes them into an
``MjModel`` in one place and returns the values it replaced, which
:func:`restore_conditions` puts back (or use the :func:`applied` context manager).  The
nominal scene is ``ViewingConditions()`` (no change).
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Iterator, Sequence
from typing import Any

import mujoco
import numpy as np

FORMAT = "lor-viewing-conditions"


def _triple(name: str, value, default: float) -> tuple[float, float, float]:
    if value is None:
        return (default,) * 3
    array = np.asarray(value, dtype=float).reshape(-1)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    return tuple(float(v) for v in array)


@dataclasses.dataclass(frozen=True)
class LightChange:
    """A named light moved by ``offset`` (m), its diffuse and specular light scaled by
    ``intensity`` and tinted by ``colour`` (per-channel factors in [0, 1])."""

    name: str
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    intensity: float = 1.0
    colour: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self):
        object.__setattr__(self, "offset", _triple("offset", self.offset, 0.0))
        object.__setattr__(self, "colour", _triple("colour", self.colour, 1.0))
        if not (0 <= self.intensity < 10) or not all(0 <= c <= 1 for c in self.colour):
            raise ValueError(f"light {self.name!r}: intensity must be in [0, 10) and colour factors in [0, 1]")


@dataclasses.dataclass(frozen=True)
class CameraChange:
    """A named camera moved by ``offset`` (m, parent frame) and turned by ``turn_deg``
    (degrees about the camera's own x, y, z axes, applied in that order)."""

    name: str
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    turn_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "offset", _triple("offset", self.offset, 0.0))
        object.__setattr__(self, "turn_deg", _triple("turn_deg", self.turn_deg, 0.0))


@dataclasses.dataclass(frozen=True)
class MaterialChange:
    """A named material's RGB multiplied by ``factor`` (clipped to [0, 1])."""

    name: str
    factor: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self):
        object.__setattr__(self, "factor", _triple("factor", self.factor, 1.0))
        if not all(0 <= f <= 2 for f in self.factor):
            raise ValueError(f"material {self.name!r}: colour factors must be in [0, 2], got {self.factor}")


@dataclasses.dataclass(frozen=True)
class ViewingConditions:
    """Everything visual that varies (module docstring); the default changes nothing."""

    lights: tuple[LightChange, ...] = ()
    headlight: float = 1.0
    cameras: tuple[CameraChange, ...] = ()
    materials: tuple[MaterialChange, ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "lights", tuple(self.lights))
        object.__setattr__(self, "cameras", tuple(self.cameras))
        object.__setattr__(self, "materials", tuple(self.materials))
        if not 0 <= self.headlight < 10:
            raise ValueError(f"headlight factor must be in [0, 10), got {self.headlight}")

    @property
    def is_nominal(self) -> bool:
        """Whether these conditions change nothing (the scene's own look)."""
        return self == ViewingConditions()

    def camera(self, name: str) -> CameraChange | None:
        return next((c for c in self.cameras if c.name == name), None)

    def to_dict(self) -> dict[str, Any]:
        return {"format": FORMAT, **json_ready(dataclasses.asdict(self))}

    @classmethod
    def from_dict(cls, data: Any, source: str = "<viewing conditions>") -> "ViewingConditions":
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise ValueError(f"{source}: not viewing conditions (expected \"format\": \"{FORMAT}\")")
        try:
            return cls(lights=tuple(LightChange(**d) for d in data.get("lights", ())),
                       headlight=float(data.get("headlight", 1.0)),
                       cameras=tuple(CameraChange(**d) for d in data.get("cameras", ())),
                       materials=tuple(MaterialChange(**d) for d in data.get("materials", ())))
        except (TypeError, ValueError) as err:
            raise ValueError(f"{source}: {err}") from None


def json_ready(value):
    """Tuples as lists, recursively (``dataclasses.asdict`` keeps tuples)."""
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    return value


@dataclasses.dataclass(frozen=True)
class AppearanceRanges:
    """How far :func:`sample_conditions` varies each thing (uniform draws).

    ``light_shift`` m per axis; ``intensity`` a (low, high) factor; ``tint`` the largest
    drop of one colour channel of a light; ``headlight`` a (low, high) factor;
    ``camera_shift`` m and ``camera_turn_deg`` degrees per axis; ``material_jitter`` the
    largest change of a colour channel of each material in ``materials``.  ``lights`` and
    ``cameras`` name what varies (``None``: every named one in the model).
    """

    light_shift: float = 0.3
    intensity: tuple[float, float] = (0.6, 1.3)
    tint: float = 0.25
    headlight: tuple[float, float] = (0.6, 1.3)
    camera_shift: float = 0.02
    camera_turn_deg: float = 2.0
    material_jitter: float = 0.08
    lights: Sequence[str] | None = None
    cameras: Sequence[str] | None = None
    materials: Sequence[str] = ("large_ball", "box", "small_ball")


def _names(model: mujoco.MjModel, kind: mujoco.mjtObj, count: int) -> list[str]:
    return [n for n in (mujoco.mj_id2name(model, kind, i) for i in range(count)) if n]


def sample_conditions(model: mujoco.MjModel, rng: np.random.Generator,
                      ranges: AppearanceRanges = AppearanceRanges()) -> ViewingConditions:
    """Viewing conditions drawn from ``rng`` within ``ranges`` (in a fixed order, so the same
    generator state gives the same conditions)."""
    lights = ranges.lights if ranges.lights is not None else _names(model, mujoco.mjtObj.mjOBJ_LIGHT, model.nlight)
    cameras = ranges.cameras if ranges.cameras is not None else _names(model, mujoco.mjtObj.mjOBJ_CAMERA, model.ncam)
    light_changes = tuple(
        LightChange(name, offset=tuple(rng.uniform(-ranges.light_shift, ranges.light_shift, 3)),
                    intensity=float(rng.uniform(*ranges.intensity)),
                    colour=tuple(1.0 - ranges.tint * rng.random(3)))
        for name in lights)
    headlight = float(rng.uniform(*ranges.headlight))
    camera_changes = tuple(
        CameraChange(name, offset=tuple(rng.uniform(-ranges.camera_shift, ranges.camera_shift, 3)),
                     turn_deg=tuple(rng.uniform(-ranges.camera_turn_deg, ranges.camera_turn_deg, 3)))
        for name in cameras)
    material_changes = tuple(
        MaterialChange(name, factor=tuple(1.0 + rng.uniform(-ranges.material_jitter, ranges.material_jitter, 3)))
        for name in ranges.materials)
    return ViewingConditions(light_changes, headlight, camera_changes, material_changes)


@dataclasses.dataclass(frozen=True)
class Saved:
    """The model values :func:`apply_conditions` replaced (for :func:`restore_conditions`)."""

    light: dict
    headlight: tuple[np.ndarray, np.ndarray, np.ndarray]
    camera: dict
    material: dict


def _id(model, kind: mujoco.mjtObj, name: str, what: str) -> int:
    index = mujoco.mj_name2id(model, kind, name)
    if index < 0:
        raise ValueError(f"the scene has no {what} named {name!r}")
    return index


def _turn_quat(turn_deg) -> np.ndarray:
    quat = np.array([1.0, 0.0, 0.0, 0.0])
    for axis, angle in zip(np.eye(3), turn_deg):
        step = np.empty(4)
        mujoco.mju_axisAngle2Quat(step, axis, np.radians(angle))
        mujoco.mju_mulQuat(quat, quat, step)
    return quat


def apply_conditions(model: mujoco.MjModel, conditions: ViewingConditions, data: mujoco.MjData | None = None) -> Saved:
    """Write ``conditions`` into ``model`` and return what it replaced.

    With ``data`` the world poses of cameras and lights are recomputed at once
    (:func:`camlight`); otherwise they are at the next step or forward (on a table whose
    bodies sleep, at the next data reset).
    """
    saved = Saved({}, (model.vis.headlight.ambient.copy(), model.vis.headlight.diffuse.copy(),
                       model.vis.headlight.specular.copy()), {}, {})
    for change in conditions.lights:
        i = _id(model, mujoco.mjtObj.mjOBJ_LIGHT, change.name, "light")
        saved.light[i] = (model.light_pos[i].copy(), model.light_diffuse[i].copy(), model.light_specular[i].copy())
        model.light_pos[i] += change.offset
        model.light_diffuse[i] *= change.intensity * np.asarray(change.colour)
        model.light_specular[i] *= change.intensity * np.asarray(change.colour)
    for part in (model.vis.headlight.ambient, model.vis.headlight.diffuse, model.vis.headlight.specular):
        part *= conditions.headlight
    for change in conditions.cameras:
        i = _id(model, mujoco.mjtObj.mjOBJ_CAMERA, change.name, "camera")
        saved.camera[i] = (model.cam_pos[i].copy(), model.cam_quat[i].copy())
        model.cam_pos[i] += change.offset
        quat = np.empty(4)
        mujoco.mju_mulQuat(quat, model.cam_quat[i].copy(), _turn_quat(change.turn_deg))
        model.cam_quat[i] = quat / np.linalg.norm(quat)
    for change in conditions.materials:
        i = _id(model, mujoco.mjtObj.mjOBJ_MATERIAL, change.name, "material")
        saved.material[i] = model.mat_rgba[i].copy()
        model.mat_rgba[i, :3] = np.clip(model.mat_rgba[i, :3] * np.asarray(change.factor), 0.0, 1.0)
    if data is not None:
        camlight(model, data)
    return saved


def restore_conditions(model: mujoco.MjModel, saved: Saved, data: mujoco.MjData | None = None) -> None:
    """Put back the values :func:`apply_conditions` replaced."""
    for i, (pos, diffuse, specular) in saved.light.items():
        model.light_pos[i], model.light_diffuse[i], model.light_specular[i] = pos, diffuse, specular
    ambient, diffuse, specular = saved.headlight
    model.vis.headlight.ambient[:], model.vis.headlight.diffuse[:], model.vis.headlight.specular[:] = (
        ambient, diffuse, specular)
    for i, (pos, quat) in saved.camera.items():
        model.cam_pos[i], model.cam_quat[i] = pos, quat
    for i, rgba in saved.material.items():
        model.mat_rgba[i] = rgba
    if data is not None:
        camlight(model, data)


def camlight(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """``mj_camlight`` for every camera and light, those of static bodies (the world's) too.  With
    sleeping enabled MuJoCo computes a static body's frames at a data reset only, and a forward
    pass keeps them: a camera moved in the model would otherwise not move until then."""
    flags = model.opt.enableflags
    model.opt.enableflags = flags & ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    try:
        mujoco.mj_camlight(model, data)
    finally:
        model.opt.enableflags = flags


@contextlib.contextmanager
def applied(model: mujoco.MjModel, conditions: ViewingConditions, data: mujoco.MjData | None = None) -> Iterator[None]:
    """``with applied(model, conditions): ...`` -- the model as it was afterwards."""
    saved = apply_conditions(model, conditions, data)
    try:
        yield
    finally:
        restore_conditions(model, saved, data)


__all__ = ["AppearanceRanges", "CameraChange", "LightChange", "MaterialChange", "Saved", "ViewingConditions",
           "applied", "apply_conditions", "camlight", "restore_conditions", "sample_conditions"]
