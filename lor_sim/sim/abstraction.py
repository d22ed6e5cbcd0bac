"""The symbolic abstraction: physics state -> one of the 16 game states (paper §5).

The recycling game's state is the pair ``(left, right)`` of slot contents
(``lor_sim.game.labels``); on the robot's table of N slots it is the N-tuple of
``lor_sim.game.Game(slots=N)``, read from the slot sites ``slot_1`` .. ``slot_N``.  This module reads that pair off the physics alone --
the world positions of the object bodies, never a remembered symbolic state --
and returns the label, e.g. ``"(c, b)"``.

Objects are the bodies named ``large_ball_<i>`` (``B``), ``box_<i>`` (``c``) and
``small_ball_<i>`` (``b``).  Each object's centre ``p = (x, y, z)`` is judged on
its own, by these rules in this order:

1. **Non-finite** -- any coordinate NaN or inf: no honest label (error).
2. **In the container** -- ``p`` inside the container's box region (site
   ``container``, its size the inner half-extents; boundary included): not on
   the table.  Checked first, so a container standing over the table works.
3. **Off the table** -- ``(x, y)`` outside the table top's footprint (boundary
   counts as over it), which includes objects parked far away: not on the table.
4. **Fallen** -- ``z < table_top_z``, centre below the table surface (on the floor,
   under the table, parked below the floor): not on the table.
5. **Resting** -- ``|z - (surface + half_height)| <= rest_tolerance``
   (default ``REST_TOLERANCE`` = 10 mm, which absorbs contact penetration and
   settling), where ``surface`` is the table top, or the floor of the slot the object
   is over where that lies higher (on a table of N slots the floors rise leftwards,
   about 3.7 mm per slot).  It is in a slot if its horizontal distance to that slot's
   centre is ``<= slot_radius`` (default ``SLOT_RADIUS_FRACTION`` = 1/6 of the distance
   between neighbouring slot centres, 40 mm; it must stay below half of it, so no point
   is in two slots).  Resting on the table in no slot -- between the slots or anywhere
   else on the table -- has no honest label (error).
6. **Above resting height** by more than the tolerance: if another object's centre
   is lower, and closer than the two half-heights added together sideways and
   (plus the tolerance) vertically, it is **on top of** that object (error);
   otherwise it is **lifted or held**, e.g. in the gripper or mid-flight (error).
   It has a label again once it comes to rest in a slot or leaves the table.
7. **Below resting height** by more than the tolerance but above the surface:
   sunk into the table top, a broken contact (error).

Objects not on the table leave no trace; a slot with no object in it is ``0``.
**Two objects in one slot** (both resting within its radius) have no honest label
(error naming both).  Every error is an ``AbstractionError`` whose message lists
each offending object with its position and the rule it breaks.

A box is assumed to rest on a face of half-height ``size[2]`` (use cubes); a box
tipped onto another face or an edge rests at another height and reads as lifted
or sunk when that differs by more than the tolerance.
"""

from __future__ import annotations

import dataclasses
import functools
import types
from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from lor_sim.game.labels import OBJECTS
from lor_sim.game.spec import Game

REST_TOLERANCE = 0.010
"""Metres an object's centre may sit above or below its resting height."""

SLOT_RADIUS_FRACTION = 1 / 6
"""Default slot capture radius as a fraction of the distance between slot centres
(40 mm for the scene's slots 240 mm apart)."""

OBJECT_PREFIXES: Mapping[str, str] = types.MappingProxyType(
    {"large_ball_": "B", "box_": "c", "small_ball_": "b"}
)
"""Body-name prefix -> the object's symbol in ``lor_sim.game.labels.OBJECTS``."""

SLOT_SITES = ("slot_left", "slot_right")
TABLE_TOP_GEOM = "table_top"
CONTAINER_SITE = "container"


class AbstractionError(ValueError):
    """The physics state has no honest label; the message names why.

    ``problems`` holds one line per offending object (or pair of objects); a
    single string is one problem.
    """

    def __init__(self, problems: str | Sequence[str]):
        self.problems = (problems,) if isinstance(problems, str) else tuple(problems)
        super().__init__("no honest game state: " + "; ".join(self.problems))


def _vector(name: str, value, length: int = 3) -> np.ndarray:
    array = np.array(value, dtype=float).reshape(-1)
    if array.shape != (length,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be {length} finite numbers, got {value!r}")
    array.setflags(write=False)
    return array


def _fmt(p) -> str:
    return "(" + ", ".join(f"{v:.3f}" for v in p) + ")"


@dataclasses.dataclass(frozen=True, eq=False, kw_only=True)
class TableGeometry:
    """Where the table, its slots and the container are, and the objects' sizes.

    All positions are world-frame metres.  The slots are ``slot_left`` and ``slot_right``
    (the paper's table) or ``slot_centres``, site name -> centre, left to right (a table of
    N slots; for two, ``slot_left``/``slot_right`` are then its two).  ``slot_radius=None``
    resolves to ``SLOT_RADIUS_FRACTION`` times the distance between neighbouring slot centres.
    """

    slot_left: np.ndarray | None = None  # (3,) slot centre on the table surface
    slot_right: np.ndarray | None = None  # (3,)
    table_top_z: float  # z of the table's top surface
    table_xy_min: np.ndarray  # (2,) footprint corner (x, y) of the table top
    table_xy_max: np.ndarray  # (2,)
    container_centre: np.ndarray  # (3,)
    container_half_extents: np.ndarray  # (3,) inner half-extents along x, y, z
    object_kinds: Mapping[str, str]  # body name -> "B" | "c" | "b"
    object_half_heights: Mapping[str, float]  # body name -> centre height above the surface
    slot_radius: float | None = None
    rest_tolerance: float = REST_TOLERANCE
    slot_centres: Mapping[str, np.ndarray] | None = None  # site name -> (3,), left to right

    def __post_init__(self):
        if self.slot_centres is None:
            centres = {SLOT_SITES[0]: self.slot_left, SLOT_SITES[1]: self.slot_right}
        else:
            centres = dict(self.slot_centres)
            if len(centres) < 2:
                raise ValueError(f"a table has two slots or more, got {list(centres)}")
            if len(centres) == 2 and self.slot_left is None:
                object.__setattr__(self, "slot_left", list(centres.values())[0])
                object.__setattr__(self, "slot_right", list(centres.values())[1])
        centres = {name: _vector(name, centre) for name, centre in centres.items()}
        object.__setattr__(self, "slot_centres", types.MappingProxyType(centres))
        for name in ("container_centre", "container_half_extents") + (
                ("slot_left", "slot_right") if self.slot_left is not None else ()):
            object.__setattr__(self, name, _vector(name, getattr(self, name)))
        for name in ("table_xy_min", "table_xy_max"):
            object.__setattr__(self, name, _vector(name, getattr(self, name), length=2))
        object.__setattr__(self, "table_top_z", float(self.table_top_z))
        if np.any(self.table_xy_min >= self.table_xy_max):
            raise ValueError(
                f"table footprint min {self.table_xy_min} must be below max {self.table_xy_max}"
            )
        if np.any(self.container_half_extents <= 0):
            raise ValueError(
                f"container half-extents must be positive, got {self.container_half_extents}"
            )
        self._freeze_objects()
        points = list(centres.values())
        spacing = min(float(np.linalg.norm((a - b)[:2])) for a, b in zip(points, points[1:]))
        radius = (SLOT_RADIUS_FRACTION * spacing if self.slot_radius is None
                  else float(self.slot_radius))
        if not 0 < radius < spacing / 2:
            raise ValueError(
                f"slot_radius ({radius}) must be positive and below half the slot spacing "
                f"({spacing / 2}), so that no point lies in both slots"
            )
        object.__setattr__(self, "slot_radius", radius)
        if not self.rest_tolerance > 0:
            raise ValueError(f"rest_tolerance must be positive, got {self.rest_tolerance}")

    def _freeze_objects(self):
        kinds = dict(self.object_kinds)
        heights = {name: float(h) for name, h in self.object_half_heights.items()}
        bad = {n: k for n, k in kinds.items() if k not in OBJECTS[1:]}
        if bad or set(kinds) != set(heights) or not all(h > 0 for h in heights.values()):
            raise ValueError(
                f"object kinds {kinds} must each be one of {OBJECTS[1:]} and match the "
                f"positive half-heights {heights}"
            )
        object.__setattr__(self, "object_kinds", types.MappingProxyType(kinds))
        object.__setattr__(self, "object_half_heights", types.MappingProxyType(heights))

    @classmethod
    def from_physics(cls, physics, slot_radius: float | None = None,
                     rest_tolerance: float = REST_TOLERANCE) -> "TableGeometry":
        """Reads the geometry by name from a ``dm_control.mujoco.Physics``.

        Uses geom ``table_top`` (a box), the sites named ``slot_...`` (in the model's
        order, left to right: ``slot_left``, ``slot_right`` on the paper's table) and
        ``container`` (a box site), and every body named with a prefix in
        ``OBJECT_PREFIXES``, sized by its first geom (sphere radius or box
        ``size[2]``).  World poses are those of the last forward or step.
        """
        named = physics.named
        model = physics.model
        if model.geom_type[model.name2id(TABLE_TOP_GEOM, "geom")] != mujoco.mjtGeom.mjGEOM_BOX:
            raise ValueError(f"geom {TABLE_TOP_GEOM!r} must be a box")
        if model.site_type[model.name2id(CONTAINER_SITE, "site")] != mujoco.mjtGeom.mjGEOM_BOX:
            raise ValueError(f"site {CONTAINER_SITE!r} must be a box site")
        top_centre = named.data.geom_xpos[TABLE_TOP_GEOM]
        top_half = _world_half_extents(TABLE_TOP_GEOM, named.data.geom_xmat[TABLE_TOP_GEOM],
                                       named.model.geom_size[TABLE_TOP_GEOM])
        kinds, heights = _object_bodies(model)
        sites = [model.id2name(i, "site") for i in range(model.nsite)]
        return cls(
            slot_centres={name: named.data.site_xpos[name].copy() for name in sites
                          if name and name.startswith("slot_")},
            table_top_z=float(top_centre[2] + top_half[2]),
            table_xy_min=top_centre[:2] - top_half[:2],
            table_xy_max=top_centre[:2] + top_half[:2],
            container_centre=named.data.site_xpos[CONTAINER_SITE].copy(),
            container_half_extents=_world_half_extents(
                CONTAINER_SITE, named.data.site_xmat[CONTAINER_SITE],
                named.model.site_size[CONTAINER_SITE]),
            object_kinds=kinds,
            object_half_heights=heights,
            slot_radius=slot_radius,
            rest_tolerance=rest_tolerance,
        )


def _world_half_extents(name: str, xmat, size) -> np.ndarray:
    """World-axis half-extents of a box whose axes are the world's, in any order."""
    rotation = np.abs(np.asarray(xmat, dtype=float).reshape(3, 3))
    if not np.allclose(rotation, np.round(rotation), atol=1e-6):
        raise ValueError(f"{name!r} must be axis-aligned (up to quarter turns); "
                         f"its rotation is {rotation.round(4).tolist()}")
    return np.round(rotation) @ np.asarray(size, dtype=float)


def _object_bodies(model) -> tuple[dict[str, str], dict[str, float]]:
    kinds, heights = {}, {}
    for body_id in range(model.nbody):
        name = model.id2name(body_id, "body") or ""
        kind = next((k for prefix, k in OBJECT_PREFIXES.items() if name.startswith(prefix)), None)
        if kind is None:
            continue
        if model.body_geomnum[body_id] == 0:
            raise ValueError(f"object body {name!r} has no geom to size it by")
        geom_id = model.body_geomadr[body_id]
        geom_type, size = model.geom_type[geom_id], model.geom_size[geom_id]
        if geom_type == mujoco.mjtGeom.mjGEOM_SPHERE:
            heights[name] = float(size[0])
        elif geom_type == mujoco.mjtGeom.mjGEOM_BOX:
            heights[name] = float(size[2])
        else:
            raise ValueError(f"object body {name!r}: first geom must be a sphere or a box, "
                             f"got geom type {mujoco.mjtGeom(geom_type).name}")
        kinds[name] = kind
    return kinds, heights


def abstract_state(physics, geometry: TableGeometry | None = None) -> str:
    """The game state label of a ``dm_control.mujoco.Physics``, from body positions.

    Reads ``physics.named.data.xpos`` of the object bodies (current after a forward
    or step); ``geometry`` defaults to ``TableGeometry.from_physics(physics)``.
    """
    geometry = TableGeometry.from_physics(physics) if geometry is None else geometry
    xpos = physics.named.data.xpos
    positions = {name: xpos[name].copy() for name in geometry.object_kinds}
    return abstract_state_from_positions(positions, geometry)


def abstract_state_from_positions(
    positions: Mapping[str, np.ndarray], geometry: TableGeometry
) -> str:
    """The game state label, e.g. ``"(c, b)"``, of objects at world positions.

    ``positions`` maps every object body of ``geometry`` to its (3,) centre.
    Follows the rules of the module docstring; raises ``AbstractionError`` listing
    every object without an honest reading, and ``KeyError`` for unknown or
    missing body names.
    """
    known = set(geometry.object_kinds)
    if set(positions) != known:
        unknown, missing = sorted(set(positions) - known), sorted(known - set(positions))
        raise KeyError(f"positions must name exactly the objects {sorted(known)}; "
                       f"unknown {unknown}, missing {missing}")
    centres = {name: np.asarray(p, dtype=float).reshape(-1) for name, p in positions.items()}
    for name, p in centres.items():
        if p.shape != (3,):
            raise ValueError(f"position of {name!r} must have 3 coordinates, "
                             f"got {positions[name]!r}")
    problems: list[str] = []
    occupants: dict[str, list[str]] = {slot: [] for slot in geometry.slot_centres}
    for name in sorted(centres):
        slot, problem = _place(name, centres, geometry)
        if problem is not None:
            problems.append(f"{name} at {_fmt(centres[name])} {problem}")
        elif slot is not None:
            occupants[slot].append(name)
    for slot, names in occupants.items():
        if len(names) > 1:
            where = ", ".join(f"{n} at {_fmt(centres[n])}" for n in names)
            problems.append(f"{len(names)} objects in {slot}: {where}")
    if problems:
        raise AbstractionError(problems)
    game = _game(len(occupants))
    return game.states[game.state_of(*(geometry.object_kinds[n[0]] if n else "0" for n in occupants.values()))]


@functools.lru_cache(maxsize=None)
def _game(slots: int) -> Game:
    return Game(slots=slots)


def _place(
    name: str, centres: Mapping[str, np.ndarray], g: TableGeometry
) -> tuple[str | None, str | None]:
    """``(slot site or None, problem or None)`` for one object; ``(None, None)``: off the table."""
    p = centres[name]
    if not np.all(np.isfinite(p)):
        return None, "has a non-finite position"
    if np.all(np.abs(p - g.container_centre) <= g.container_half_extents):
        return None, None
    if np.any(p[:2] < g.table_xy_min) or np.any(p[:2] > g.table_xy_max) or p[2] < g.table_top_z:
        return None, None
    distances = {slot: float(np.linalg.norm(p[:2] - centre[:2])) for slot, centre in g.slot_centres.items()}
    inside = [slot for slot, d in distances.items() if d <= g.slot_radius]
    surface = g.slot_centres[inside[0]][2] if inside else g.table_top_z  # a slot's floor may lie above the top
    half_height = g.object_half_heights[name]
    rise = p[2] - (max(surface, g.table_top_z) + half_height)
    if rise > g.rest_tolerance:
        below = _object_below(name, centres, g)
        if below is not None:
            return None, f"is on top of {below} at {_fmt(centres[below])}"
        return None, f"is lifted or held {rise * 1000:.0f} mm above its resting height"
    if rise < -g.rest_tolerance:
        return None, f"is sunk {-rise * 1000:.0f} mm into the table top"
    if not inside:
        away = ", ".join(f"{d * 1000:.0f} mm from {slot}" for slot, d in distances.items())
        return None, (f"rests on the table in no slot ({away}; "
                      f"slot radius {g.slot_radius * 1000:.0f} mm)")
    return inside[0], None


def _object_below(name: str, centres: Mapping[str, np.ndarray], g: TableGeometry) -> str | None:
    """The nearest lower object close enough, sideways and vertically, to touch this one."""
    p, candidates = centres[name], []
    for other, q in centres.items():
        if other == name or not np.all(np.isfinite(q)) or q[2] >= p[2]:
            continue
        reach = g.object_half_heights[name] + g.object_half_heights[other]
        sideways = float(np.linalg.norm(p[:2] - q[:2]))
        if sideways < reach and p[2] - q[2] <= reach + g.rest_tolerance:
            candidates.append((sideways, other))
    return min(candidates)[1] if candidates else None
