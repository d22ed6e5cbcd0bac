"""Where everything on the recycling table goes, for a table of N slots (numbers only).

The paper's table has two slots; the game of ``lor_sim.game.Game(slots=N)`` has N in a
row.  :class:`TableLayout` lays that row out with the two-slot table's design, cell by
cell, and says where each part goes -- the playing surface's facets, the slot sites, the
table top and its legs, the container, the sweeper, the objects' parking places, the
cameras and the robot's rail stations -- as plain numbers.  It imports no MuJoCo:
:mod:`lor_sim.sim.build` turns it into an ``MjSpec``, and ``scripts/table_surface.py``
writes the two-slot surface into ``assets/scene.xml`` from the same numbers, so the
design is written once.

Frame: the robot faces +x, its left is +y; slots sit at x = ``SLOT_X``, ``PITCH`` apart,
the first (the game's leftmost) at the largest y.  The table top's surface is at
``TABLE_Z``.  Along y, from the robot's right:

* **The rightmost slot** is the bottom of a V across y (its right arm rises to the rail,
  steepening over a strip of felt, the *catch*, that takes the speed of a ball rolling
  back) and across x, with a pad of thick felt at the centre.
* **Every other slot** is a shallow inverted pyramid (a *basin*) reached by a ramp that
  rises leftwards from the slot on its right -- at ``ramp_deg``, then at ``step_deg`` over
  the last ``step`` before a crest ``crest`` right of the basin's centre -- with walls that
  keep a struck ball, flat rims beside it and a pad at its centre.  A ball kicked
  leftwards must climb every ramp on its left; an object sitting in a basin on the way
  stops it below that basin's crest and it rolls back down.
* **Left of the leftmost basin** a shelf runs down to the table's edge, where kicked
  balls fall off.
* **Lanes**: two rails along each ramp and the right arm keep a deflected ball in line.

With two slots this is exactly the table of ``assets/scene.xml`` (a test compiles both
and compares the models), and its slots are called ``left`` and ``right``; with N they
are ``1`` .. ``N``, left to right, as the game names them.
"""

from __future__ import annotations

import dataclasses
import math

from lor_sim.placement import TABLE_SLOTS

TABLE_Z = 0.400
"""Height of the table top's surface (m)."""
TABLE_X = (0.20, 0.60)
SLOT_X = 0.40
PITCH = 0.24
"""Slot centre to slot centre (m)."""
TABLE_MARGIN = 0.18
"""Outer slot centre to the table's edge along y (m)."""
THICKNESS = 0.005
"""Half-thickness of a facet box."""
OVERLAP = 0.002
"""Facets that meet at a slot centre reach this far past it."""
FIXED_BASE_SLOTS = 2
"""Up to this many slots the arm reaches every slot and the container from a fixed base;
a larger table puts the arm's pedestal on a linear rail along y."""
TWO_SLOT_CAMERAS = {  # name -> (pos, xyaxes, fovy): the cameras of assets/scene.xml
    "front": ((-0.30, -0.40, 1.30), (0.5039, -0.8638, 0, 0.6337, 0.3697, 0.6795), 45.0),
    "behind": ((-0.25, 0.0, 1.55), (0, -1, 0, 0.8638, 0, 0.5038), 45.0),
    "top": ((0.40, 0.0, 1.45), (0, -1, 0, 1, 0, 0), 45.0),
    "side": ((1.35, 0.95, 1.05), (-0.6625, 0.7484, -0.0328, -0.3006, -0.2254, 0.9267), 45.0),
}
CAMERA_TARGET = (0.40, 0.0, 0.40)
"""The point the two-slot cameras frame; a wider table's cameras stand farther from it."""
LANE_HALF_WIDTH = 0.003
"""Half-width (across x) of a lane rail's box; its inner face lies ``lane_inner`` from the slots' line."""
LANE_HALF_THICKNESS = 0.006
"""Half-thickness of a lane rail's box (its top face is the lane's top)."""
RIGHT_RAIL_HALF_SIZE = (0.2, 0.005, 0.0125)
"""Half-sizes of the right rail's box; it stands on the table top with its outer face at the right edge."""
RIGHT_RAIL_Z = 0.4125
"""Height of the right rail's centre: ``TABLE_Z`` plus its half-height (as the scene file writes it)."""
MARK_RISE = 0.0006
"""Height of a slot's painted disc's centre above the slot's floor (a decoration: it has no contacts)."""
MARK_SIZE = (0.025, 0.0005)
"""Radius and half-height of a slot's painted disc."""
SITE_SIZE = (0.01,)
"""Radius of a slot-centre site."""


@dataclasses.dataclass(frozen=True)
class SurfaceDesign:
    """Slopes in degrees, lengths in metres (see the module docstring)."""

    right_arm_deg: float = 1.9
    right_x_deg: float = 1.2
    right_half_x: float = 0.045
    right_half_y: float = 0.045
    catch_near: float = 0.015
    catch_far: float = 0.045
    catch_deg: float = 6.0
    ramp_deg: float = 1.0
    step: float = 0.012
    step_deg: float = 4.0
    crest: float = 0.023
    inner_deg: float = 1.2
    inner: float = 0.030
    outer_deg: float = 3.5
    outer_x_deg: float = 6.0
    left_wall: float = 0.045
    basin_half_x: float = 0.045
    shelf_deg: float = 1.0
    pad_half: float = 0.005
    pad_rise: float = 0.00015
    lane_inner: float = 0.047
    lane_height: float = 0.006
    lane_start: float = 0.08
    """The lanes start this far right of the rightmost slot centre ..."""
    lane_end: float = 0.05
    """... and end this far right of each basin's centre."""
    wide_crest_drop: float = 0.0015
    """On a table of three or more slots, how far a basin's floor lies below its crest (the
    two-slot basin: ``inner_deg`` over ``crest``, 0.48 mm): a small ball struck by a kick and
    rolling back cannot leave rightwards, and a ball kicked over an empty basin climbs no more
    out of it than it fell in."""


def rounded(value: float) -> float:
    """``value`` to the micrometre, as the scene file writes it (no negative zero)."""
    out = float(f"{value:.6f}")
    return 0.0 if out == 0 else out


@dataclasses.dataclass(frozen=True)
class Part:
    """One geom or site of the table body, in the table's frame (the world's).

    ``style`` says which element it is: ``top`` (the wooden table top the abstraction reads),
    ``leg``, ``facet`` (a tilted box of ``cls``), ``pad``, ``lane`` (a rail box along a ramp),
    ``rail`` (the right rail), ``mark`` (a slot's painted disc, decoration) or ``site`` (a
    slot centre)."""

    style: str
    name: str | None
    cls: str
    pos: tuple[float, float, float]
    size: tuple[float, ...]
    euler: tuple[float, float, float] | None = None


@dataclasses.dataclass(frozen=True)
class _BasinParts:
    """What :meth:`TableLayout._basin_parts` lays out for one basin slot: its parts, its
    lanes as ``(side, part)`` (the surface lists all near lanes before all far ones), its
    key heights, its floor's height and the top of its left wall, where the next ramp starts."""

    parts: tuple[Part, ...]
    lanes: tuple[tuple[str, Part], ...]
    heights: dict[str, float]
    floor_z: float
    wall_y: float
    wall_z: float


def _facet(name, cls, x, y, z, axis, half_thickness=THICKNESS, style="facet") -> Part:
    """A box whose top face is the plane over ``x`` x ``y`` with height ``z[0]`` at the
    low end of ``axis`` ("x" or "y") and ``z[1]`` at its high end."""
    (x0, x1), (y0, y1), (z0, z1) = x, y, z
    cx, cy, cz = (x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2
    if axis == "y":
        angle = math.atan2(z1 - z0, y1 - y0)
        pos = (cx, cy + half_thickness * math.sin(angle), cz - half_thickness * math.cos(angle))
        size = ((x1 - x0) / 2, (y1 - y0) / 2 / math.cos(angle), half_thickness)
        euler = (angle, 0.0, 0.0)
    else:
        angle = math.atan2(z1 - z0, x1 - x0)
        pos = (cx + half_thickness * math.sin(angle), cy, cz - half_thickness * math.cos(angle))
        size = ((x1 - x0) / 2 / math.cos(angle), (y1 - y0) / 2, half_thickness)
        euler = (0.0, -angle, 0.0)
    r = lambda v: tuple(rounded(c) for c in v)  # noqa: E731
    return Part(style, name, cls, r(pos), r(size), r(euler))


def _slope(degrees: float) -> float:
    return math.tan(math.radians(degrees))


_TWO_SLOT_NAMES = {  # the part names of assets/scene.xml where they are not the generic ones
    "surface_right_catch": "surface_catch", "surface_left_ramp": "surface_ramp",
    "surface_left_step": "surface_step", "surface_left_basin_right": "surface_basin_right",
    "surface_left_basin_left": "surface_basin_left", "surface_left_basin_left_wall": "surface_basin_left_wall",
    "surface_left_basin_far": "surface_basin_far", "surface_left_basin_near": "surface_basin_near",
    "surface_left_basin_far_wall": "surface_basin_far_wall",
    "surface_left_basin_near_wall": "surface_basin_near_wall", "surface_left_rim_near": "surface_rim_near",
    "surface_left_rim_far": "surface_rim_far", "surface_left_shelf": "surface_shelf",
    "lane_near_left_ramp": "lane_near", "lane_far_left_ramp": "lane_far",
    "lane_near_right_right": "lane_near_right", "lane_near_right_catch": "lane_near_catch",
    "lane_near_right_lip": "lane_near_lip", "lane_far_right_right": "lane_far_right",
    "lane_far_right_catch": "lane_far_catch", "lane_far_right_lip": "lane_far_lip",
}


@dataclasses.dataclass(frozen=True)
class TableLayout:
    """The recycling table of ``slots`` slots (module docstring).

    Attributes (derived): ``slot_names`` (``left``/``right`` for two, else ``1`` .. ``N``),
    ``slot_y`` (left to right), ``table_y`` (the top's extent along y)."""

    slots: int = 2
    design: SurfaceDesign = SurfaceDesign()

    def __post_init__(self):
        if isinstance(self.slots, bool) or not isinstance(self.slots, int) \
                or not TABLE_SLOTS[0] <= self.slots <= TABLE_SLOTS[1]:
            raise ValueError(f"the robot's table has {TABLE_SLOTS[0]} to {TABLE_SLOTS[1]} slots, got {self.slots!r}")

    # -- where the slots and the table are ---------------------------------------
    @property
    def slot_names(self) -> tuple[str, ...]:
        return ("left", "right") if self.slots == 2 else tuple(str(i + 1) for i in range(self.slots))

    @property
    def slot_y(self) -> tuple[float, ...]:
        half = (self.slots - 1) / 2
        return tuple(rounded(PITCH * (half - i)) for i in range(self.slots))

    @property
    def table_y(self) -> tuple[float, float]:
        return rounded(self.slot_y[-1] - TABLE_MARGIN), rounded(self.slot_y[0] + TABLE_MARGIN)

    @property
    def rail(self) -> bool:
        """Whether the arm's pedestal rides a rail along y (module constant ``FIXED_BASE_SLOTS``)."""
        return self.slots > FIXED_BASE_SLOTS

    def site_name(self, slot: int) -> str:
        return f"slot_{self.slot_names[slot]}"

    def _name(self, name: str) -> str:
        return _TWO_SLOT_NAMES.get(name, name) if self.slots == 2 else name

    # -- the table body ------------------------------------------------------------
    def table_parts(self) -> tuple[Part, ...]:
        """The table top, its legs, then the playing surface (:meth:`surface`)."""
        (y0, y1), (x0, x1) = self.table_y, TABLE_X
        cy, half_y = rounded((y0 + y1) / 2), rounded((y1 - y0) / 2)
        top = Part("top", "table_top", "decor", (rounded((x0 + x1) / 2), cy, 0.38), (0.20, half_y, 0.02))
        legs = tuple(Part("leg", None, "decor", (x, y, 0.18), (0.02, 0.02, 0.18))
                     for y in (rounded(y1 - 0.03), rounded(y0 + 0.03)) for x in (0.23, 0.57))
        return (top,) + legs + self.surface()[0]

    def surface(self) -> tuple[tuple[Part, ...], dict[str, float]]:
        """The playing surface's parts (facets, pads, lanes, the right rail, slot marks and
        slot sites, in the scene file's order) and the heights of its key points."""
        right = self.slot_names[-1]
        parts, lanes = self._right_slot_parts()
        heights = {f"slot_{right}": TABLE_Z}
        floors = {self.slots - 1: TABLE_Z}
        # every other slot, right to left: each ramp starts where the basin on its right ends
        ramp_start_y, ramp_start_z = self.slot_y[-1], TABLE_Z
        for index in range(self.slots - 2, -1, -1):
            basin = self._basin_parts(index, ramp_start_y, ramp_start_z)
            parts.extend(basin.parts)
            lanes.extend(basin.lanes)
            floors[index] = basin.floor_z
            heights.update(basin.heights)
            ramp_start_y, ramp_start_z = basin.wall_y, basin.wall_z
        # lanes (near first, then far), the right rail, slot marks and sites
        parts.extend(lane for side in ("near", "far") for lane_side, lane in lanes if lane_side == side)
        table_right_y = self.table_y[0]
        parts.append(Part("rail", "rail_right", "static",
                          (SLOT_X, rounded(table_right_y + RIGHT_RAIL_HALF_SIZE[1]), RIGHT_RAIL_Z),
                          RIGHT_RAIL_HALF_SIZE))
        for index, y in enumerate(self.slot_y):
            parts.append(Part("mark", None, "decor", (SLOT_X, y, rounded(floors[index] + MARK_RISE)), MARK_SIZE))
        for index, y in enumerate(self.slot_y):
            parts.append(Part("site", self.site_name(index), "", (SLOT_X, y, rounded(floors[index])), SITE_SIZE))
        return tuple(parts), heights

    def _lane(self, name: str, side: int, y_span: tuple[float, float], floor_z: tuple[float, float]) -> Part:
        """One lane rail along y on the ``side`` (-1 near, +1 far) of the slots' line, standing
        ``lane_height`` above the surface heights ``floor_z`` at the ends of ``y_span``."""
        design = self.design
        lane_offset = design.lane_inner + LANE_HALF_WIDTH
        lane_x = (SLOT_X + side * lane_offset - LANE_HALF_WIDTH, SLOT_X + side * lane_offset + LANE_HALF_WIDTH)
        return _facet(self._name(name), "static", lane_x, y_span,
                      (floor_z[0] + design.lane_height, floor_z[1] + design.lane_height), "y",
                      LANE_HALF_THICKNESS, "lane")

    def _right_slot_parts(self) -> tuple[list[Part], list[tuple[str, Part]]]:
        """The rightmost slot's facets and pad, and its lanes as ``(side, part)``: the V's
        right arm across y (rising to the rail, steeper over the catch strip), its two walls
        across x and the pad at its centre, all around a centre at ``TABLE_Z``."""
        design, named, right = self.design, self._name, self.slot_names[-1]
        centre_y = self.slot_y[-1]
        catch_outer_y, catch_inner_y = centre_y - design.catch_far, centre_y - design.catch_near
        arm_slope, catch_slope = _slope(design.right_arm_deg), _slope(design.catch_deg)

        def arm_z(y):  # the right arm's height at y (y <= centre_y)
            z = TABLE_Z + arm_slope * (centre_y - max(y, catch_inner_y))
            if y < catch_inner_y:
                z += catch_slope * (catch_inner_y - max(y, catch_outer_y))
            if y < catch_outer_y:
                z += arm_slope * (catch_outer_y - y)
            return z

        table_right_y = self.table_y[0]
        parts = [
            _facet(named(f"surface_{right}_rise"), "surface", TABLE_X, (table_right_y, catch_outer_y),
                   (arm_z(table_right_y), arm_z(catch_outer_y)), "y"),
            _facet(named(f"surface_{right}_catch"), "catch", TABLE_X, (catch_outer_y, catch_inner_y),
                   (arm_z(catch_outer_y), arm_z(catch_inner_y)), "y"),
            _facet(named(f"surface_{right}_lip"), "surface", TABLE_X, (catch_inner_y, centre_y),
                   (arm_z(catch_inner_y), TABLE_Z), "y"),
        ]
        cross_slope, half_x, half_y = _slope(design.right_x_deg), design.right_half_x, design.right_half_y
        parts.append(_facet(named(f"surface_{right}_far"), "surface", (SLOT_X - OVERLAP, SLOT_X + half_x),
                            (centre_y - half_y, centre_y + half_y),
                            (TABLE_Z - cross_slope * OVERLAP, TABLE_Z + cross_slope * half_x), "x"))
        parts.append(_facet(named(f"surface_{right}_near"), "surface", (SLOT_X - half_x, SLOT_X + OVERLAP),
                            (centre_y - half_y, centre_y + half_y),
                            (TABLE_Z + cross_slope * half_x, TABLE_Z - cross_slope * OVERLAP), "x"))
        parts.append(self._pad(named(f"surface_{right}_pad"), centre_y, TABLE_Z))
        lanes = []
        for side_name, side in (("near", -1), ("far", 1)):
            lane_start_y = centre_y - design.lane_start
            for piece, (y0, y1) in (("right", (lane_start_y, catch_outer_y)), ("catch", (catch_outer_y, catch_inner_y)),
                                    ("lip", (catch_inner_y, centre_y))):
                lanes.append((side_name, self._lane(f"lane_{side_name}_{right}_{piece}", side, (y0, y1),
                                                    (arm_z(y0), arm_z(y1)))))
        return parts, lanes

    def _basin_parts(self, index: int, ramp_start_y: float, ramp_start_z: float) -> _BasinParts:
        """Slot ``index`` (not the rightmost): the ramp from ``(ramp_start_y, ramp_start_z)``
        (the top of the wall on its right) and its step up to the crest, the basin's facets,
        walls, pad and rims, the ramp's lanes and, for the leftmost slot, the shelf."""
        design, named = self.design, self._name
        centre_y, slot = self.slot_y[index], self.slot_names[index]
        crest_y = centre_y - design.crest
        step_y = crest_y - design.step

        def ramp_z(y):  # the ramp's height at y
            return ramp_start_z + _slope(design.ramp_deg) * (y - ramp_start_y)

        crest_z = ramp_z(step_y) + _slope(design.step_deg) * design.step
        parts = [
            _facet(named(f"surface_{slot}_ramp"), "surface", TABLE_X, (ramp_start_y, step_y),
                   (ramp_start_z, ramp_z(step_y)), "y"),
            _facet(named(f"surface_{slot}_step"), "surface", TABLE_X, (step_y, crest_y),
                   (ramp_z(step_y), crest_z), "y"),
        ]
        inner_slope, inner = _slope(design.inner_deg), design.inner
        drop = inner_slope * design.crest if self.slots == 2 else design.wide_crest_drop
        floor_z = crest_z - drop
        inner_z = floor_z + inner_slope * inner
        left_wall_z = inner_z + _slope(design.outer_deg) * (design.left_wall - inner)
        side_wall_z = inner_z + _slope(design.outer_x_deg) * (design.basin_half_x - inner)
        half_x, wall_y = design.basin_half_x, centre_y + design.left_wall
        basin_x = (SLOT_X - half_x, SLOT_X + half_x)
        basin = f"surface_{slot}_basin"
        crest_side_slope = inner_slope if self.slots == 2 else drop / design.crest  # the crest side down to the centre
        inner_edge_z = floor_z - inner_slope * OVERLAP
        side_wall_foot_z = inner_z - _slope(design.outer_x_deg) * OVERLAP
        parts += [
            _facet(named(f"{basin}_right"), "surface", basin_x, (crest_y, centre_y + OVERLAP),
                   (crest_z, floor_z - crest_side_slope * OVERLAP), "y"),
            _facet(named(f"{basin}_left"), "surface", basin_x, (centre_y - OVERLAP, centre_y + inner),
                   (inner_edge_z, inner_z), "y"),
            _facet(named(f"{basin}_left_wall"), "surface", basin_x, (centre_y + inner - OVERLAP, wall_y),
                   (inner_z - _slope(design.outer_deg) * OVERLAP, left_wall_z), "y"),
            _facet(named(f"{basin}_far"), "surface", (SLOT_X - OVERLAP, SLOT_X + inner), (crest_y, wall_y),
                   (inner_edge_z, inner_z), "x"),
            _facet(named(f"{basin}_near"), "surface", (SLOT_X - inner, SLOT_X + OVERLAP), (crest_y, wall_y),
                   (inner_z, inner_edge_z), "x"),
            _facet(named(f"{basin}_far_wall"), "surface", (SLOT_X + inner - OVERLAP, SLOT_X + half_x),
                   (crest_y, wall_y), (side_wall_foot_z, side_wall_z), "x"),
            _facet(named(f"{basin}_near_wall"), "surface", (SLOT_X - half_x, SLOT_X - inner + OVERLAP),
                   (crest_y, wall_y), (side_wall_z, side_wall_foot_z), "x"),
            self._pad(f"surface_{slot}_pad", centre_y, floor_z),
        ]
        rim_z = max(left_wall_z, side_wall_z)
        parts.append(_facet(named(f"surface_{slot}_rim_near"), "surface", (TABLE_X[0], SLOT_X - half_x),
                            (crest_y, wall_y), (rim_z, rim_z), "y"))
        parts.append(_facet(named(f"surface_{slot}_rim_far"), "surface", (SLOT_X + half_x, TABLE_X[1]),
                            (crest_y, wall_y), (rim_z, rim_z), "y"))
        lane_end_y = centre_y - design.lane_end
        lanes = [(side_name, self._lane(f"lane_{side_name}_{slot}_ramp", side, (ramp_start_y, lane_end_y),
                                        (ramp_start_z, ramp_z(lane_end_y))))
                 for side_name, side in (("near", -1), ("far", 1))]
        heights = {f"crest_{slot}": crest_z, f"slot_{slot}": floor_z, f"wall_{slot}": left_wall_z}
        if index == 0:  # left of the leftmost basin, the shelf down to the table's edge
            table_left_y = self.table_y[1]
            edge_z = left_wall_z - _slope(design.shelf_deg) * (table_left_y - wall_y)
            parts.append(_facet(named(f"surface_{slot}_shelf"), "surface", TABLE_X, (wall_y, table_left_y),
                                (left_wall_z, edge_z), "y"))
            heights["left_edge"] = edge_z
        return _BasinParts(tuple(parts), tuple(lanes), heights, floor_z, wall_y, left_wall_z)

    def _pad(self, name: str, y: float, floor: float) -> Part:
        half = self.design.pad_half
        return Part("pad", name, "pad", (SLOT_X, y, rounded(floor + self.design.pad_rise - 0.002)), (half, half, 0.002))

    # -- the rest of the scene -------------------------------------------------------
    @property
    def container_pos(self) -> tuple[float, float, float]:
        """The container body's position: beside the table, on the robot's right."""
        return (0.30, rounded(self.table_y[0] - 0.13), 0.0)

    @property
    def sweeper_y(self) -> tuple[float, float]:
        """Where the sweeper is parked (by the right rail) and where its sweep ends (past the
        left edge)."""
        y0, y1 = self.table_y
        return rounded(y0 + 0.03), rounded(y1 + 0.07)

    def object_bodies(self) -> tuple[tuple[str, str, tuple[float, float, float]], ...]:
        """``(body name, kind prefix, parking position)`` of enough objects for the fullest
        state: one of each kind per slot, parked 1 m below the floor in rows of six."""
        kinds = ("large_ball", "box", "small_ball")
        names = [(f"{kind}_{i}", kind) for kind in kinds for i in range(self.slots)]
        return tuple((name, kind, (rounded(-0.5 - 0.3 * (j % 6)), rounded(1.5 + 0.3 * (j // 6)), -1.0))
                     for j, (name, kind) in enumerate(names))

    def cameras(self) -> dict[str, tuple[tuple[float, ...], tuple[float, ...], float]]:
        """``name -> (pos, xyaxes, fovy)``: the two-slot cameras, each moved back along its
        line to the table's centre by the ratio of the table's widths, so that it frames
        the whole table as the two-slot camera frames the two-slot table.

        On a wider table ``front`` is also reflected across the row of slots (x about the
        slots' line; y and height kept), to the far side of the table looking back at the
        robot: there the arm at home, which stands in the middle of the table on its rail,
        lies beyond the table in the image instead of in front of the slots (from the robot's
        side it hides the leftmost slot of four wholly, and on the rail the arm's column
        stands between the camera and the rightmost slot), and the hand at every slot is seen
        against the felt, from a side where the slot plane's heights stay well conditioned."""
        if self.slots == 2:
            return dict(TWO_SLOT_CAMERAS)
        y0, y1 = self.table_y
        scale = (y1 - y0) / (2 * (PITCH / 2 + TABLE_MARGIN))
        target = (CAMERA_TARGET[0], rounded((y0 + y1) / 2), CAMERA_TARGET[2])
        out = {}
        for name, (pos, axes, fovy) in TWO_SLOT_CAMERAS.items():
            if name == "front":  # reflected in x = SLOT_X: right axis -M x, up axis M y (M flips x)
                pos = (2 * CAMERA_TARGET[0] - pos[0], pos[1], pos[2])
                axes = (axes[0], -axes[1], -axes[2], -axes[3], axes[4], axes[5])
            out[name] = (tuple(rounded(t + scale * (p - c)) for p, c, t in zip(pos, CAMERA_TARGET, target)), axes,
                         fovy)
        return out

    # -- the robot -------------------------------------------------------------------
    def station(self, slot: int) -> float:
        """Where the rail puts the pedestal (y) to work at ``slot``: the slot then lies
        where the two-slot table's left slot lies from the fixed base."""
        return rounded(self.slot_y[slot] - PITCH / 2)

    @property
    def container_station(self) -> float:
        """The pedestal's y over the rail when it drops a box in the container: the
        container then lies where it lies from the two-slot table's fixed base."""
        return rounded(self.container_pos[1] + 0.43)

    @property
    def home_station(self) -> float:
        """The pedestal's y between primitives: the middle of the table."""
        return rounded(sum(self.table_y) / 2)

    @property
    def rail_range(self) -> tuple[float, float]:
        stations = [self.station(i) for i in range(self.slots)] + [self.container_station, self.home_station]
        return rounded(min(stations) - 0.05), rounded(max(stations) + 0.15)  # a kick's strike runs left
