"""The scene's cameras and table as the watcher is given them (:mod:`lor_sim.perception.geometry`).

:func:`camera_calibration` turns a named MuJoCo camera into an OpenCV calibration for
one image size: intrinsics from the camera's vertical field of view ``fovy`` and the size
(square pixels, principal point at the image centre, no distortion -- MuJoCo renders an
ideal pinhole), extrinsics from the camera's world pose.  MuJoCo cameras look down their
-z axis with +y up; OpenCV cameras look down +z with +y down, so the OpenCV axes are
MuJoCo's ``x, -y, -z``.

:func:`table_description` reads the table by name: the playing surface height and the
slot centres (every ``slot_...`` site, left to right, named without the prefix: ``left``
and ``right`` on the paper's table, ``1`` .. ``N`` on a wider one) and capture radius of
:class:`~lor_sim.sim.abstraction.TableGeometry`, the container, and each kind of
object's shape, size and material colour (the first body of each kind), the felt's colour,
the fingers' colour, the colours of the robot's paint, and the table's visible boxes as its
drawing (top, legs, rails, felt panels, where the scene puts them).  These are the facts a person would be told about the table and the robot; the
watcher gets nothing else from the simulator.
"""

from __future__ import annotations

import mujoco
import numpy as np

from lor_sim.perception.geometry import CameraCalibration, ObjectModel, TableDescription, TablePart, pinhole_calibration
from lor_sim.sim.abstraction import OBJECT_PREFIXES, TABLE_TOP_GEOM, TableGeometry

SURFACE_MATERIAL = "felt"
"""The playing surface's material (its colour is the table colour the watcher looks for)."""
TABLE_BODY = "table"
"""The body whose visible geoms are the table (their colours are the empty table's)."""
HAND_MATERIAL = "finger"
"""The gripper fingers' material (the demonstrator's hand colour)."""
SLOT_PREFIX = "slot_"
"""Slot sites are named ``slot_<name>``."""
ROBOT_ROOT = "pedestal"
"""The demonstrator's root body: the colours of its visible geoms are the robot's paint."""


def _model_data(physics):
    model = getattr(getattr(physics, "model", None), "ptr", None)
    data = getattr(getattr(physics, "data", None), "ptr", None)
    if not isinstance(model, mujoco.MjModel) or not isinstance(data, mujoco.MjData):
        raise TypeError(f"expected a dm_control Physics, got {type(physics).__name__}")
    return model, data


def camera_names(physics) -> list[str]:
    model, _ = _model_data(physics)
    return [model.camera(i).name for i in range(model.ncam)]


def camera_calibration(physics, camera: str, width: int = 640, height: int = 480) -> CameraCalibration:
    """The OpenCV calibration of the scene camera ``camera`` for ``width`` x ``height`` frames.

    Uses the camera's pose after the last forward or step.  ``ValueError`` names the
    scene's cameras when ``camera`` is not one of them.
    """
    model, data = _model_data(physics)
    cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if cam < 0:
        raise ValueError(f"unknown camera {camera!r}; the scene's cameras are: "
                         f"{', '.join(camera_names(physics)) or 'none'}")
    if np.any(model.cam_sensorsize[cam] > 0):
        raise ValueError(f"camera {camera!r} is given by a sensor size; only fovy cameras are supported")
    axes_mujoco = data.cam_xmat[cam].reshape(3, 3)  # columns: camera x, y, z in the world
    axes_opencv = axes_mujoco * np.array([1.0, -1.0, -1.0])
    return pinhole_calibration(float(model.cam_fovy[cam]), int(width), int(height),
                               data.cam_xpos[cam].copy(), axes_opencv, camera=camera)


def _rgb_of_geom(model, geom_id: int) -> tuple[float, float, float]:
    mat = model.geom_matid[geom_id]
    rgba = model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[geom_id]
    return tuple(round(float(c), 4) for c in rgba[:3])


def _material_rgb(model, name: str) -> tuple[float, float, float]:
    mat = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_MATERIAL, name)
    if mat < 0:
        raise ValueError(f"the scene has no material {name!r}")
    return tuple(round(float(c), 4) for c in model.mat_rgba[mat][:3])


def _object_models(model) -> tuple[ObjectModel, ...]:
    found: dict[str, ObjectModel] = {}
    for body in range(model.nbody):
        name = model.body(body).name
        prefix = next((p for p in OBJECT_PREFIXES if name.startswith(p)), None)
        if prefix is None or OBJECT_PREFIXES[prefix] in found:
            continue
        geom = model.body_geomadr[body]
        sphere = model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_SPHERE
        size = model.geom_size[geom]
        found[OBJECT_PREFIXES[prefix]] = ObjectModel(
            symbol=OBJECT_PREFIXES[prefix], name=prefix.rstrip("_").replace("_", " "),
            shape="sphere" if sphere else "box", half_height=float(size[0] if sphere else size[2]),
            rgb=_rgb_of_geom(model, geom))
    return tuple(found[s] for s in OBJECT_PREFIXES.values() if s in found)


def _body(model, name: str) -> int:
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body < 0:
        raise ValueError(f"the scene has no body {name!r}")
    return body


def _visible_geoms(model, root: int) -> list[int]:
    """Visible geoms of body ``root`` and of every body below it."""
    bodies = {root}
    for body in range(model.nbody):  # parents come before their children
        if model.body_parentid[body] in bodies and body != 0:
            bodies.add(body)
    return [g for g in range(model.ngeom) if model.geom_bodyid[g] in bodies and model.geom_rgba[g][3] > 0
            and model.geom_group[g] < 3]


def _colours(model, geoms: list[int]) -> tuple[tuple[float, float, float], ...]:
    """The distinct colours of ``geoms``, in order."""
    return tuple(dict.fromkeys(_rgb_of_geom(model, g) for g in geoms))


def _table_parts(model, data) -> tuple[TablePart, ...]:
    """The table's visible boxes, in world coordinates (after the last forward)."""
    return tuple(TablePart(data.geom_xpos[g].copy(), data.geom_xmat[g].reshape(3, 3).copy(), model.geom_size[g].copy())
                 for g in _visible_geoms(model, _body(model, TABLE_BODY))
                 if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX)


def _slot_centres(geometry: TableGeometry) -> dict[str, np.ndarray]:
    """The slot centres by name without the site prefix (``slot_left`` -> ``left``), left to
    right: by decreasing y, the robot's left being +y."""
    centres = {name.removeprefix(SLOT_PREFIX): centre for name, centre in geometry.slot_centres.items()}
    return dict(sorted(centres.items(), key=lambda item: -float(item[1][1])))


def table_description(physics) -> TableDescription:
    """The table of the scene as data (module docstring)."""
    model, data = _model_data(physics)
    geometry = TableGeometry.from_physics(physics)
    return TableDescription(
        slots=_slot_centres(geometry),
        slot_radius=geometry.slot_radius,
        plane_z=geometry.table_top_z,
        table_thickness=float(2 * physics.named.model.geom_size[TABLE_TOP_GEOM][2]),
        table_xy_min=geometry.table_xy_min,
        table_xy_max=geometry.table_xy_max,
        surface_rgb=_material_rgb(model, SURFACE_MATERIAL),
        table_rgbs=_colours(model, _visible_geoms(model, _body(model, TABLE_BODY))),
        container_centre=geometry.container_centre,
        container_half_extents=geometry.container_half_extents,
        objects=_object_models(model),
        hand_rgb=_material_rgb(model, HAND_MATERIAL),
        parts=_table_parts(model, data),
        robot_rgbs=_colours(model, _visible_geoms(model, _body(model, ROBOT_ROOT))),
    )


__all__ = ["camera_calibration", "camera_names", "table_description"]
