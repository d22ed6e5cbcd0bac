"""The recycling scene of N slots, built in memory with ``mujoco.MjSpec``.

:func:`scene_spec` starts from ``assets/scene.xml`` -- the robot it includes, the
options, the materials and the default classes (the scene's look and contact design,
written once there) -- takes out everything that depends on the number of slots, and
adds it back from :class:`~lor_sim.sim.layout.TableLayout`: the table and its playing
surface, the container, the sweeper, one object of each kind per slot, the contact pairs
between them and the fingers, and the cameras framing the table.  With two slots the
result compiles to the model of ``assets/scene.xml`` itself, array for array (tested).

From three slots on the arm cannot reach the outer slots and the container from a fixed
base, so its pedestal rides a linear rail along y (a slide joint ``rail``, actuator ``rail``
after the arm's six).  The rail's servo takes a velocity command and integrates it into its
set point within every physics step (MuJoCo's ``intvelocity``: the set point is the
actuator's activation), as a linear axis' drive interpolates its set points, so a fast
strike is smooth between the 20 ms control steps; the carriage weighs ``CARRIAGE_MASS``.
Such a table also lets bodies sleep (``mjENBL_SLEEP``), and its objects start asleep where
they are parked: :class:`~lor_sim.sim.table_physics.TablePhysics` keeps every parked object
asleep and lets an object in play sleep while it is at rest (``SLEEP_TOLERANCE``).  With most
bodies asleep a step moves a dozen or so of the 62 or more degrees of freedom such a model has,
so it uses MuJoCo's dense Jacobian (``jacobian="dense"``; ``auto`` would pick the sparse one from 60 on, whose
per-step symbolic factorisation cost more here: docs/physics.md).
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import pathlib

import mujoco
import numpy as np

from lor_sim.sim.layout import TableLayout

CARRIAGE_MASS = 8.0
"""kg of the pedestal and its carriage on the rail."""
RAIL_KP, RAIL_KV = 100000.0, 2000.0
"""The rail servo's stiffness (N/m) and damping (N s/m): about critically damped with the
carriage and the arm's links (10 kg), so it tracks a kick's strike within millimetres."""
RAIL_FORCE = 1000.0
"""N, the rail servo's force limit."""
RAIL_MAX_SPEED = 2.0
"""m/s, the largest velocity command the rail takes."""
SLEEP_TOLERANCE = 2e-4
"""m/s (MuJoCo's ``sleep_tolerance``, on velocities weighted by ``dof_length``): a rail table's
object in play sleeps after ten steps (20 ms) slower than this.  MuJoCo's default, 1e-3, froze a
small ball at the top of its roll up a basin's wall, outside its slot (docs/physics.md)."""

_OBJECT_GEOMS = {  # kind -> add_geom arguments of one object (assets/scene.xml's objects)
    "large_ball": dict(cls="ball", size=(0.045, 0, 0), mass=1.5, friction=(0.8, 0.005, 0.03), material="large_ball"),
    "box": dict(cls="box", size=(0.025, 0.025, 0.025), mass=0.5, material="box"),
    "small_ball": dict(cls="ball", priority=2, size=(0.02, 0, 0), mass=0.03, friction=(0.8, 0.002, 0.0002),
                       material="small_ball"),
}
_FINGER_BALL = dict(condim=3, friction=(0.05, 0.05, 0.001, 0.0001, 0.0001))
_SMALL_LARGE = dict(condim=3, friction=(0.1, 0.1, 0.001, 0.0001, 0.0001))
_SMALL_BOX = dict(condim=6, friction=(0.8, 0.8, 0.002, 0.0002, 0.0002), solref=(0.01, 0.2))
_SMALL_SMALL = dict(condim=6, friction=(0.8, 0.8, 0.002, 0.0002, 0.0002), solref=(0.02, 1))
"""Small ball x small ball on a table of three or more slots: the balls' own contact (their
friction, critically damped) but five times softer, a 20 ms impact instead of 4 ms.  A ball
kicked from a far slot into a small ball in the next basin is still fast; with the stiff contact
it could push the struck one up its basin's wall and roll in after it (docs/physics.md)."""


def asset_dir() -> pathlib.Path:
    """The folder holding ``scene.xml`` and ``robot.xml``."""
    try:
        import importlib.resources

        folder = pathlib.Path(str(importlib.resources.files("lor_sim.assets")))
        if (folder / "scene.xml").exists():
            return folder
    except (ModuleNotFoundError, TypeError):
        pass
    folder = pathlib.Path(__file__).resolve().parents[2] / "assets"
    if not (folder / "scene.xml").exists():
        raise FileNotFoundError(f"scene.xml not found in {folder}; reinstall lor_sim")
    return folder


def scene_path() -> pathlib.Path:
    return asset_dir() / "scene.xml"


def asset_hash() -> str:
    """sha256 over the asset XML files (name and bytes, sorted by name)."""
    digest = hashlib.sha256()
    for path in sorted(asset_dir().glob("*.xml")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def scene_spec(slots: int = 2, base_xml: str | None = None) -> mujoco.MjSpec:
    """The recycling scene of ``slots`` slots as an uncompiled ``MjSpec`` (module
    docstring); ``base_xml`` is the path of ``scene.xml`` (the installed one by default)."""
    layout = TableLayout(slots)
    if base_xml is None:
        base_xml = str(scene_path())
    spec = mujoco.MjSpec.from_file(base_xml)
    home = spec.key("home")
    home_qpos, home_ctrl = list(home.qpos), list(home.ctrl)  # the robot's; taking bodies out clears them
    _strip(spec)
    world = spec.worldbody
    for name, (pos, xyaxes, fovy) in layout.cameras().items():
        world.add_camera(name=name, pos=pos, xyaxes=xyaxes, fovy=fovy)
    _add_table(spec, layout)
    _add_container(spec, layout)
    sweeper = world.add_body(name="sweeper", mocap=True, pos=(0.40, layout.sweeper_y[0], 0.20))
    sweeper.add_geom(name="sweeper", type=mujoco.mjtGeom.mjGEOM_BOX, size=(0.205, 0.015, 0.055),
                     material="sweeper", contype=1, conaffinity=1, friction=(0.3, 0.005, 0.0001))
    for name, kind, park in layout.object_bodies():
        body = world.add_body(name=name, pos=park)
        if layout.rail:  # bodies sleep (lor_sim.sim.table_physics); every object starts parked
            body.sleep = mujoco.mjtSleepPolicy.mjSLEEP_INIT
        body.add_freejoint(name=name)
        geom = dict(_OBJECT_GEOMS[kind])
        body.add_geom(default=spec.find_default(geom.pop("cls")), name=name, **geom)
    _add_pairs(spec, layout)
    if layout.rail:
        spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP
        spec.option.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
        spec.option.sleep_tolerance = SLEEP_TOLERANCE
        _add_rail(spec, layout)
        home_qpos, home_ctrl = [layout.home_station] + home_qpos, home_ctrl + [0.0]  # the carriage at rest
        home.act = [layout.home_station]  # the rail servo's set point
    home.qpos, home.ctrl = home_qpos, home_ctrl
    return spec


def build_model(slots: int = 2) -> mujoco.MjModel:
    """:func:`scene_spec` compiled."""
    return scene_spec(slots).compile()


def scene_hash(slots: int = 2) -> str:
    """What a physics result of the table of ``slots`` depends on in the scene: for two slots
    :func:`asset_hash` (the asset files), else the sha256 of the built scene's XML -- which
    changes with the assets and with the layout's design alike."""
    if slots == 2:
        return asset_hash()
    return _built_hash(slots, asset_hash())


@functools.lru_cache(maxsize=None)
def _built_hash(slots: int, assets: str) -> str:
    spec = scene_spec(slots)
    spec.compile()
    return hashlib.sha256(spec.to_xml().encode()).hexdigest()


def scene_summary(slots: int = 2) -> tuple[str, dict]:
    """The scene of ``slots`` slots as XML and what it holds: its size, its named cameras, the
    slot centres (world metres) and whether the arm rides a rail."""
    layout = TableLayout(slots)
    spec = scene_spec(slots)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    summary = {"slots": slots, "slot_names": list(layout.slot_names), "rail": layout.rail,
               **{key: int(getattr(model, key)) for key in ("nbody", "ngeom", "njnt", "nu", "ncam", "npair")},
               "cameras": [model.camera(i).name for i in range(model.ncam)],
               "slot_centres": {name: data.site(layout.site_name(i)).xpos.round(6).tolist()
                                for i, name in enumerate(layout.slot_names)}}
    return spec.to_xml(), summary


def _strip(spec: mujoco.MjSpec):
    """Takes out of the two-slot scene what depends on the number of slots."""
    table = spec.body("table")
    for element in list(table.geoms) + list(table.sites):
        spec.delete(element)
    for camera in list(spec.worldbody.cameras):
        spec.delete(camera)
    for body in list(spec.worldbody.bodies):
        if body.name in ("container", "sweeper") or body.name.startswith(("large_ball_", "box_", "small_ball_")):
            spec.delete(body)
    for element in list(spec.pairs) + list(spec.excludes):
        spec.delete(element)


def _add_table(spec: mujoco.MjSpec, layout: TableLayout):
    table, box = spec.body("table"), mujoco.mjtGeom.mjGEOM_BOX
    for part in layout.table_parts():
        if part.style == "site":
            table.add_site(name=part.name, pos=part.pos, size=(part.size[0], 0.005, 0.005), rgba=(1, 1, 1, 0))
            continue
        args = dict(pos=part.pos, size=part.size + (0,) * (3 - len(part.size)))
        if part.name:
            args["name"] = part.name
        if part.euler is not None:
            args["euler"] = part.euler
        if part.style in ("top", "leg"):
            args.update(type=box, material="wood")
        elif part.style in ("lane", "rail"):
            args.update(type=box, material="rail")
        elif part.style == "mark":
            args.update(type=mujoco.mjtGeom.mjGEOM_CYLINDER, material="slot_mark")
        table.add_geom(default=spec.find_default(part.cls), **args)


def _add_container(spec: mujoco.MjSpec, layout: TableLayout):
    body = spec.worldbody.add_body(name="container", pos=layout.container_pos)
    box, static = mujoco.mjtGeom.mjGEOM_BOX, spec.find_default("static")
    body.add_geom(default=spec.find_default("decor"), type=box, pos=(0, 0, 0.105), size=(0.08, 0.07, 0.105),
                  material="wood")
    body.add_geom(default=static, name="container_floor", type=box, pos=(0, 0, 0.22), size=(0.11, 0.09, 0.01),
                  material="container")
    for pos, size in (((0.105, 0, 0.30), (0.005, 0.09, 0.07)), ((-0.105, 0, 0.30), (0.005, 0.09, 0.07)),
                      ((0, 0.085, 0.30), (0.11, 0.005, 0.07)), ((0, -0.085, 0.30), (0.11, 0.005, 0.07))):
        body.add_geom(default=static, type=box, pos=pos, size=size, material="container")
    body.add_site(name="container", type=box, pos=(0, 0, 0.30), size=(0.10, 0.08, 0.07), rgba=(0, 0, 1, 0))


def _add_pairs(spec: mujoco.MjSpec, layout: TableLayout):
    """Fingers x balls slippery; small x large ball slippery without rolling friction; small
    ball x box a bouncing rubber contact (the comments of ``assets/scene.xml``); on a rail
    table small x small ball the softer ``_SMALL_SMALL``."""
    n = layout.slots
    large = [f"large_ball_{i}" for i in range(n)]
    small = [f"small_ball_{i}" for i in range(n)]
    boxes = [f"box_{i}" for i in range(n)]
    for finger in ("finger_left", "finger_right"):
        for ball in large + small:
            spec.add_pair(geomname1=finger, geomname2=ball, **_FINGER_BALL)
    for others, contact in ((large, _SMALL_LARGE), (boxes, _SMALL_BOX)):
        for ball in small:
            for other in others:
                spec.add_pair(geomname1=ball, geomname2=other, **contact)
        for ball in small:
            for other in others:
                spec.add_exclude(bodyname1=ball, bodyname2=other)
    if layout.rail:
        for ball, other in itertools.combinations(small, 2):
            spec.add_pair(geomname1=ball, geomname2=other, **_SMALL_SMALL)
            spec.add_exclude(bodyname1=ball, bodyname2=other)


def _add_rail(spec: mujoco.MjSpec, layout: TableLayout):
    """The pedestal on a slide joint along y, its servo and its rail on the floor (the
    ``home`` keyframe puts the carriage at the table's middle, :func:`scene_spec`)."""
    pedestal = spec.body("pedestal")
    pedestal.explicitinertial = True
    pedestal.mass = CARRIAGE_MASS
    pedestal.ipos = (0, 0, 0.15)
    pedestal.inertia = (0.2, 0.2, 0.05)
    low, high = layout.rail_range
    pedestal.add_joint(name="rail", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=(0, 1, 0), range=(low, high),
                       damping=20.0, armature=0.0)
    actuator = spec.add_actuator(name="rail", target="rail", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    actuator.set_to_intvelocity(kp=RAIL_KP, kv=RAIL_KV)
    actuator.actrange = (low, high)
    actuator.ctrlrange = (-RAIL_MAX_SPEED, RAIL_MAX_SPEED)
    actuator.forcerange = (-RAIL_FORCE, RAIL_FORCE)
    spec.worldbody.add_geom(default=spec.find_default("decor"), name="rail_track", type=mujoco.mjtGeom.mjGEOM_BOX,
                            pos=(0, (low + high) / 2, 0.01), size=(0.06, (high - low) / 2 + 0.1, 0.01),
                            material="rail")
