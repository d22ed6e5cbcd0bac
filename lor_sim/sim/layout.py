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
MIN_SLOTS, MAX_SLOTS = TABLE_SLOTS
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
                or not MIN_SLOTS <= self.slots <= MAX_SLOTS:
            raise ValueError(f"the robot's table has {MIN_SLOTS} to {MAX_SLOTS} slots, got {self.slots!r}")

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
        d, X, e, n = self.design, TABLE_X, OVERLAP, self._name
        ys, names = self.slot_y, self.slot_names
        y_r, z_r, right = ys[-1], TABLE_Z, names[-1]
        parts, lanes, heights = [], [], {f"slot_{right}": z_r}
        floors = {len(ys) - 1: z_r}
        # the rightmost slot: the arm (with the catch strip, steeper), the x walls, the pad
        c0, c1 = y_r - d.catch_far, y_r - d.catch_near
        s_arm, s_catch = _slope(d.right_arm_deg), _slope(d.catch_deg)

        def arm(y):  # the right arm's height at y (y <= y_r)
            z = z_r + s_arm * (y_r - max(y, c1))
            if y < c1:
                z += s_catch * (c1 - max(y, c0))
            if y < c0:
                z += s_arm * (c0 - y)
            return z

        y_table0, y_table1 = self.table_y
        parts.append(_facet(n(f"surface_{right}_rise"), "surface", X, (y_table0, c0), (arm(y_table0), arm(c0)), "y"))
        parts.append(_facet(n(f"surface_{right}_catch"), "catch", X, (c0, c1), (arm(c0), arm(c1)), "y"))
        parts.append(_facet(n(f"surface_{right}_lip"), "surface", X, (c1, y_r), (arm(c1), z_r), "y"))
        sx, hx, hy = _slope(d.right_x_deg), d.right_half_x, d.right_half_y
        parts.append(_facet(n(f"surface_{right}_far"), "surface", (SLOT_X - e, SLOT_X + hx), (y_r - hy, y_r + hy),
                            (z_r - sx * e, z_r + sx * hx), "x"))
        parts.append(_facet(n(f"surface_{right}_near"), "surface", (SLOT_X - hx, SLOT_X + e), (y_r - hy, y_r + hy),
                            (z_r + sx * hx, z_r - sx * e), "x"))
        parts.append(self._pad(n(f"surface_{right}_pad"), y_r, z_r))
        lane_x = d.lane_inner + 0.003
        for side_name, side in (("near", -1), ("far", 1)):
            xs = (SLOT_X + side * lane_x - 0.003, SLOT_X + side * lane_x + 0.003)
            y_start = y_r - d.lane_start
            for part, (ya, yb) in (("right", (y_start, c0)), ("catch", (c0, c1)), ("lip", (c1, y_r))):
                lanes.append((side_name, _facet(n(f"lane_{side_name}_{right}_{part}"), "static", xs, (ya, yb),
                                                (arm(ya) + d.lane_height, arm(yb) + d.lane_height), "y", 0.006,
                                                "lane")))
        # every other slot, right to left: the ramp and its step up to the crest, the basin
        y_s, z_s = y_r, z_r
        for i in range(len(ys) - 2, -1, -1):
            y_l, slot = ys[i], names[i]
            y_c = y_l - d.crest
            y_k = y_c - d.step
            ramp = lambda y, y_s=y_s, z_s=z_s: z_s + _slope(d.ramp_deg) * (y - y_s)  # noqa: E731
            z_c = ramp(y_k) + _slope(d.step_deg) * d.step
            parts.append(_facet(n(f"surface_{slot}_ramp"), "surface", X, (y_s, y_k), (z_s, ramp(y_k)), "y"))
            parts.append(_facet(n(f"surface_{slot}_step"), "surface", X, (y_k, y_c), (ramp(y_k), z_c), "y"))
            s1, a = _slope(d.inner_deg), d.inner
            drop = s1 * d.crest if self.slots == 2 else d.wide_crest_drop
            z_f = z_c - drop
            z_a = z_f + s1 * a
            z_wall = z_a + _slope(d.outer_deg) * (d.left_wall - a)
            z_x = z_a + _slope(d.outer_x_deg) * (d.basin_half_x - a)
            bx, y_w = d.basin_half_x, y_l + d.left_wall
            basin_x = (SLOT_X - bx, SLOT_X + bx)
            b = f"surface_{slot}_basin"
            s_crest = s1 if self.slots == 2 else drop / d.crest  # the crest side's slope down to the centre
            parts.append(_facet(n(f"{b}_right"), "surface", basin_x, (y_c, y_l + e), (z_c, z_f - s_crest * e), "y"))
            parts.append(_facet(n(f"{b}_left"), "surface", basin_x, (y_l - e, y_l + a), (z_f - s1 * e, z_a), "y"))
            parts.append(_facet(n(f"{b}_left_wall"), "surface", basin_x, (y_l + a - e, y_w),
                                (z_a - _slope(d.outer_deg) * e, z_wall), "y"))
            parts.append(_facet(n(f"{b}_far"), "surface", (SLOT_X - e, SLOT_X + a), (y_c, y_w),
                                (z_f - s1 * e, z_a), "x"))
            parts.append(_facet(n(f"{b}_near"), "surface", (SLOT_X - a, SLOT_X + e), (y_c, y_w),
                                (z_a, z_f - s1 * e), "x"))
            parts.append(_facet(n(f"{b}_far_wall"), "surface", (SLOT_X + a - e, SLOT_X + bx), (y_c, y_w),
                                (z_a - _slope(d.outer_x_deg) * e, z_x), "x"))
            parts.append(_facet(n(f"{b}_near_wall"), "surface", (SLOT_X - bx, SLOT_X - a + e), (y_c, y_w),
                                (z_x, z_a - _slope(d.outer_x_deg) * e), "x"))
            parts.append(self._pad(f"surface_{slot}_pad", y_l, z_f))
            z_rim = max(z_wall, z_x)
            parts.append(_facet(n(f"surface_{slot}_rim_near"), "surface", (X[0], SLOT_X - bx), (y_c, y_w),
                                (z_rim, z_rim), "y"))
            parts.append(_facet(n(f"surface_{slot}_rim_far"), "surface", (SLOT_X + bx, X[1]), (y_c, y_w),
                                (z_rim, z_rim), "y"))
            y_end = y_l - d.lane_end
            for side_name, side in (("near", -1), ("far", 1)):
                xs = (SLOT_X + side * lane_x - 0.003, SLOT_X + side * lane_x + 0.003)
                lanes.append((side_name, _facet(n(f"lane_{side_name}_{slot}_ramp"), "static", xs, (y_s, y_end),
                                                (z_s + d.lane_height, ramp(y_end) + d.lane_height), "y", 0.006,
                                                "lane")))
            floors[i] = z_f
            heights.update({f"crest_{slot}": z_c, f"slot_{slot}": z_f, f"wall_{slot}": z_wall})
            y_s, z_s = y_w, z_wall
            if i == 0:
                z_edge = z_wall - _slope(d.shelf_deg) * (y_table1 - y_w)
                parts.append(_facet(n(f"surface_{slot}_shelf"), "surface", X, (y_w, y_table1), (z_wall, z_edge),
                                    "y"))
                heights["left_edge"] = z_edge
        # lanes (near first, then far), the right rail, slot marks and sites
        parts.extend(p for side in ("near", "far") for s, p in lanes if s == side)
        parts.append(Part("rail", "rail_right", "static", (SLOT_X, rounded(y_table0 + 0.005), 0.4125),
                          (0.2, 0.005, 0.0125)))
        for i, y in enumerate(ys):
            parts.append(Part("mark", None, "decor", (SLOT_X, y, rounded(floors[i] + 0.0006)), (0.025, 0.0005)))
        for i, y in enumerate(ys):
            parts.append(Part("site", self.site_name(i), "", (SLOT_X, y, rounded(floors[i])), (0.01,)))
        return tuple(parts), heights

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
