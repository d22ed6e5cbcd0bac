"""The six motion primitives as joint-space command trajectories (paper §5).

Each primitive -- Touch, Kick or Grasp at the Left or Right slot -- is planned
once per scene as a table of actuator commands, one row per control step
(:class:`Motion`).  Cartesian waypoints (fingertip positions, hand pointing down)
go through the closed-form IK of :mod:`lor_sim.sim.robot`; straight segments are
solved at every control step, so the hand really moves on a line, and nothing is
solved while the physics runs.

The motions never look at the objects: a primitive is the same motion whatever
lies in the slot, and what it achieves is decided by the physics alone (a wide table's
kick holds its last pose until the table is still, below).

* **Grasp**: open the fingers above the slot, lower them around the object,
  close (the fingers stop 44 mm apart), lift, carry over the container, open.
* **Kick**: lower the closed fingers 80 mm right of the slot centre, 12 mm above
  the surface, and strike leftwards (+y) with a trapezoidal speed profile: the
  hand is at full speed when the leading finger meets a small ball resting at the
  centre (its face 20 mm off) and brakes to rest just short of (left kick) or just
  past (right kick) the centre; then lift and go home.  Because the strike stops
  there, a heavy object that a kick cannot launch is pushed at most until its
  face is at the stopping point, however often it is kicked.  The right kick is
  faster: its ball must climb the ramp to the left slot (and rolls back when
  something there stops it); the left kick only lifts its ball over the left
  slot's wall, and the shelf beyond runs down to the table's edge.
* **Touch**: lower the closed fingers to ``TOUCH_HEIGHT`` above the slot, hold,
  lift.  Only a large ball reaches that high; the fingertip touch sensor then
  reads a force, which triggers the table's clearing (:func:`plan_sweep`).

On a table of three or more slots (:mod:`lor_sim.sim.layout`) every primitive also
drives the arm's rail (a seventh command column): the carriage runs to the slot's
station while the arm reaches, to the container's while it carries a box, and back to
the table's middle on the way home, so every slot is met from where the two-slot
table's left slot is met.  A kick there is struck by the carriage, the arm held still
(the turret's servo, 1.5 N m, cannot swing the hand fast enough for a ball that must
climb several ramps), and planned per slot (:func:`kick_settings`):
its strike is as fast as the ramps on the slot's left ask, and the hand then stays at
the slot, on the surface, as a backstop -- a ball blocked anywhere on its left rolls
back down the ramps faster than the rightmost slot's catch could take it from afar, and
stops against the finger in its own slot; a ball that was not blocked has long left.
The backstop (:data:`WAIT_PHASES`) lasts until nothing on the table moves -- the stillness
the scene waits for between primitives -- and at most as long as the farthest return takes:
the commands are the same whatever lies on the table, and only when the hand leaves depends
on the table's motion (a box that a kick cannot launch is still at once; a blocked ball is
still once it is back against the finger).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from lor_sim.sim.robot import (
    FINGER_OUTER,
    GRIPPER_CLOSED,
    GRIPPER_OPEN,
    solve_ik,
)

PRIMITIVES = ("TL", "TR", "KL", "KR", "GL", "GR")
"""Primitive names: Touch/Kick/Grasp x Left/Right (the game's action order)."""

HOME_FINGERTIP = np.array([0.30, 0.0, 0.70])
GRASP_HEIGHT = 0.012
"""Fingertips above the slot surface when closing on an object."""
CARRY_HEIGHT = 0.17
KICK_HEIGHT = 0.012
KICK_CLEARANCE = 0.080
"""Slot centre to the leading finger face at the start of a kick: a ball 20 mm in
radius resting up to 35 mm right of the centre (on the right slot's felt) is clear."""
KICK_ACCEL, KICK_DECEL = 6.0, 12.0
"""m/s^2 of the strike's speed-up and braking (the arm's servos track both)."""
KICK_FOLLOW_THROUGH = {"L": -0.004, "R": 0.005}
"""Slot centre to the leading finger face where the strike comes to rest (+ is left)."""
KICK_SPEED = {"L": 0.45, "R": 0.60}
"""Full speed of the strike (m/s)."""
KICK_SPEED_FIRST, KICK_SPEED_PER_SLOT = 0.62, 0.1
"""m/s of the carriage's strike on a table of three or more slots at the second slot from the left,
and more per slot farther right (each adds a ramp of about 3.7 mm to climb)."""
BACKSTOP_BASE, BACKSTOP_PER_SLOT = 2.8, 2.0
"""The longest the hand waits at the slot after a kick on a table of three or more slots (s):
the first for the nearest blocker's return, then more per slot farther on the left."""
WAIT_PHASES = ("backstop",)
"""Phases of a motion that are waits: the hand holds its pose until the objects on the table are
at rest (the stillness the scene waits for between primitives), at most the phase's length."""
RAIL_FOLLOW_THROUGH = {"basin": KICK_FOLLOW_THROUGH["R"], "V": -0.002}
"""Slot centre to the leading finger face where a carriage strike stops (+ is left), at a
basin and at the rightmost slot (the V): the carriage pushes a large ball harder than the
turret does, and on the V's ramp a pushed large ball does not roll back (rolling friction
30 mm), so there the strike stops 2 mm short of the centre."""
FAST_KICK = (16.0, 60.0)
"""m/s^2 of the carriage's speed-up and braking in a kick's strike: up to about 1.2 m/s within the
same run-up, braking only over the last 11 mm, so the carriage is still at full speed when the
finger (which trails it by about 10 mm: the arm's joints give) meets a small ball."""
RAIL_SPEED = 0.5
"""m/s, the carriage's mean speed between stations (a belt-driven linear axis)."""
TOUCH_HEIGHT = 0.075
"""Fingertips above the slot surface at the bottom of a touch: below the top of a
large ball (90 mm), above a box (50 mm) or a small ball (40 mm)."""
TOUCH_THRESHOLD = 0.5
"""Newtons on the fingertip touch sensor that count as touching."""

SWEEP_Y = (-0.27, 0.37)
SWEEP_X = 0.40
SWEEP_PARK_Z = 0.20
SWEEP_WORK_Z = 0.467
SWEEP_SPEED = 0.6


@dataclasses.dataclass(frozen=True)
class KickSettings:
    """How a kick at one slot is struck: full speed (m/s), where the strike stops (slot centre
    to the leading finger face, + is left) and how long the hand then waits there (s)."""

    speed: float
    follow_through: float
    backstop: float = 0.0
    accel: float = KICK_ACCEL
    decel: float = KICK_DECEL


def kick_settings(slot: int, slots: int) -> KickSettings:
    """The kick at slot ``slot`` (0 = the leftmost) of a table of ``slots``: the two-slot table's
    own kicks, or (three or more) a strike that clears every ramp on the left and the backstop
    wait (module docstring)."""
    if slots == 2:
        side = "LR"[slot]
        return KickSettings(KICK_SPEED[side], KICK_FOLLOW_THROUGH[side])
    if slot == 0:
        return KickSettings(KICK_SPEED["L"], KICK_FOLLOW_THROUGH["L"])
    return KickSettings(KICK_SPEED_FIRST + KICK_SPEED_PER_SLOT * (slot - 1),
                        RAIL_FOLLOW_THROUGH["V" if slot == slots - 1 else "basin"],
                        BACKSTOP_BASE + BACKSTOP_PER_SLOT * (slot - 1), *FAST_KICK)


@dataclasses.dataclass(frozen=True)
class RailStations:
    """Where the carriage stands (y, metres) for one slot's primitive, over the container, and
    between primitives."""

    slot: float
    container: float
    home: float


@dataclasses.dataclass(frozen=True)
class Motion:
    """A primitive's actuator commands, ``ctrl[t, u]`` for control step ``t``."""

    name: str
    ctrl: np.ndarray  # (steps, 6): joint1..joint5, gripper (and the rail's velocity, a 7th column, on a rail)
    phases: tuple[tuple[str, int, int], ...]  # (phase name, first step, end step)

    @property
    def steps(self) -> int:
        return len(self.ctrl)


def _trapezoid(distance: float, speed: float, accel: float, decel: float, dt: float) -> np.ndarray:
    """Fractions of ``distance`` at the end of each control step of a trapezoidal
    velocity profile: up to ``speed`` at ``accel``, cruise, down to rest at ``decel``."""
    t_a, t_d = speed / accel, speed / decel
    cruise = distance - 0.5 * speed * (t_a + t_d)
    if cruise < 0:
        raise ValueError(f"a kick of {distance} m is too short to reach {speed} m/s")
    total = t_a + cruise / speed + t_d
    t = np.arange(1, int(np.ceil(total / dt)) + 1) * dt

    def position(t):
        if t <= t_a:
            return 0.5 * accel * t * t
        if t <= total - t_d:
            return 0.5 * speed * t_a + speed * (t - t_a)
        r = max(total - t, 0.0)
        return distance - 0.5 * decel * r * r

    return np.array([position(v) / distance for v in t])


def _smooth(n: int) -> np.ndarray:
    s = np.arange(1, n + 1) / n
    return s * s * (3 - 2 * s)


class _Planner:
    """Appends segments of control steps, starting from the home pose."""

    def __init__(self, name: str, control_dt: float, base: float | None = None):
        self.name, self.dt = name, control_dt
        self.rows: list[np.ndarray] = []
        self.phases: list[tuple[str, int, int]] = []
        self.base = self.base0 = base  # the carriage's y on a rail, None on a fixed base
        self.tip = HOME_FINGERTIP.copy() + self._offset()
        self.gripper = GRIPPER_CLOSED
        self.joints = self._ik(self.tip).joints

    def _offset(self, base: float | None = None) -> np.ndarray:
        base = self.base if base is None else base
        return np.zeros(3) if base is None else np.array([0.0, base, 0.0])

    def _ik(self, tip, base: float | None = None):
        return solve_ik(np.asarray(tip, float) - self._offset(base))

    def _row(self, joints, gripper, base=None) -> np.ndarray:
        row = np.append(joints, gripper)
        if self.base is not None:
            row = np.append(row, self.base if base is None else base)
        return row

    def _steps(self, duration: float) -> int:
        return max(1, int(round(duration / self.dt)))

    def _record(self, phase: str, rows: list[np.ndarray]):
        start = len(self.rows)
        self.rows.extend(rows)
        self.phases.append((phase, start, len(self.rows)))

    def joint_move(self, phase: str, tip, duration: float, gripper: float | None = None,
                   base: float | None = None):
        """Smooth joint-space move to the pose reaching ``tip``; on a rail the carriage runs to
        ``base`` meanwhile (the move lasts at least the run at ``RAIL_SPEED``)."""
        b0 = self.base
        b1 = b0 if base is None or b0 is None else float(base)
        if b0 is not None:
            duration = max(duration, abs(b1 - b0) / RAIL_SPEED)
        goal = self._ik(tip, b1).joints
        g0, g1 = self.gripper, self.gripper if gripper is None else gripper
        rows = [self._row(self.joints + s * (goal - self.joints), g0 + s * (g1 - g0),
                          None if b0 is None else b0 + s * (b1 - b0))
                for s in _smooth(self._steps(duration))]
        self._record(phase, rows)
        self.joints, self.tip, self.gripper, self.base = goal, np.asarray(tip, float), g1, b1

    def line(self, phase: str, tip, duration: float | None = None, s_values=None):
        """Straight Cartesian move of the fingertips, IK at every control step: over
        ``duration`` seconds with a smooth profile, or along the given path fractions
        ``s_values`` (one per control step)."""
        if s_values is None:
            s_values = _smooth(self._steps(duration))
        start, goal = self.tip, np.asarray(tip, float)
        rows = [self._row(self._ik(start + s * (goal - start)).joints, self.gripper) for s in s_values]
        self._record(phase, rows)
        self.joints, self.tip = rows[-1][:5].copy(), goal

    def rail_line(self, phase: str, tip, s_values):
        """Straight move of the fingertips along y by the carriage alone, the arm's joints held
        (a strike along the rail), along the path fractions ``s_values``."""
        start, goal = self.tip, np.asarray(tip, float)
        b0 = self.base
        rows = [self._row(self.joints, self.gripper, b0 + s * (goal[1] - start[1])) for s in s_values]
        self._record(phase, rows)
        self.tip, self.base = goal, b0 + goal[1] - start[1]

    def grip(self, phase: str, command: float, duration: float):
        n = self._steps(duration)
        g0 = self.gripper
        rows = [self._row(self.joints, g0 + s * (command - g0)) for s in _smooth(n)]
        self._record(phase, rows)
        self.gripper = command

    def hold(self, phase: str, duration: float):
        self._record(phase, [self._row(self.joints, self.gripper)] * self._steps(duration))

    def motion(self) -> Motion:
        """The commands; on a rail its column becomes the velocity command of the rail's servo,
        which integrates it back into the carriage's set point (:mod:`lor_sim.sim.build`)."""
        ctrl = np.array(self.rows)
        if self.base0 is not None:
            ctrl[:, 6] = np.diff(ctrl[:, 6], prepend=self.base0) / self.dt
        ctrl.flags.writeable = False
        return Motion(self.name, ctrl, tuple(self.phases))


def plan_primitive(name: str, slot, container, control_dt: float, kick: KickSettings | None = None,
                   rail: RailStations | None = None) -> Motion:
    """The command trajectory of primitive ``name`` for a slot centre ``slot``.

    ``slot`` is the slot's centre on the playing surface and ``container`` the
    centre of the container's opening region (world metres).  ``name`` is a verb
    (``T``, ``K``, ``G``) and a slot's short name; the two-slot table's six are
    :data:`PRIMITIVES`, whose kicks are known by name.  ``kick`` sets a kick's strike
    (:func:`kick_settings`) and ``rail`` the carriage's stations on a rail.
    """
    if name not in PRIMITIVES and (kick is None and name[:1] == "K" or name[:1] not in ("T", "K", "G")):
        raise KeyError(f"unknown primitive {name!r}; expected one of {PRIMITIVES}")
    slot = np.asarray(slot, dtype=float)
    verb = name[0]
    if verb == "K" and kick is None:
        side = name[1]
        kick = KickSettings(KICK_SPEED[side], KICK_FOLLOW_THROUGH[side])
    plan = _Planner(name, control_dt, None if rail is None else rail.home)
    at_slot = None if rail is None else rail.slot
    home = None if rail is None else rail.home
    home_tip = HOME_FINGERTIP + plan._offset(home)
    up = np.array([0.0, 0.0, 1.0])
    if verb == "G":
        container = np.asarray(container, dtype=float)
        plan.joint_move("reach", slot + 0.15 * up, 0.45, gripper=GRIPPER_OPEN, base=at_slot)
        plan.line("descend", slot + GRASP_HEIGHT * up, 0.35)
        plan.grip("close", GRIPPER_CLOSED, 0.25)
        plan.hold("squeeze", 0.05)
        plan.line("lift", slot + CARRY_HEIGHT * up, 0.35)
        above_bin = np.array([container[0], container[1], slot[2] + CARRY_HEIGHT])
        plan.joint_move("carry", above_bin, 0.6, base=None if rail is None else rail.container)
        plan.grip("release", GRIPPER_OPEN, 0.15)
        plan.hold("drop", 0.15)
        plan.joint_move("home", home_tip, 0.5, gripper=GRIPPER_CLOSED, base=home)
    elif verb == "K":
        hand_start = slot[1] - KICK_CLEARANCE - FINGER_OUTER
        hand_end = slot[1] + kick.follow_through - FINGER_OUTER
        start = np.array([slot[0], hand_start, slot[2] + KICK_HEIGHT])
        end = np.array([slot[0], hand_end, slot[2] + KICK_HEIGHT])
        plan.joint_move("reach", start + 0.10 * up, 0.4, base=at_slot)
        plan.line("lower", start, 0.25)
        plan.hold("poise", 0.05)
        s_values = _trapezoid(hand_end - hand_start, kick.speed, kick.accel, kick.decel, control_dt)
        if rail is None:
            plan.line("strike", end, s_values=s_values)
        else:  # the carriage strikes: a linear axis, not the turret's 1.5 N m
            plan.rail_line("strike", end, s_values)
        plan.hold("follow", 0.05)
        if kick.backstop > 0:
            plan.hold("backstop", kick.backstop)
        plan.line("withdraw", end + 0.12 * up, 0.25)
        plan.joint_move("home", home_tip, 0.4, base=home)
    else:
        plan.joint_move("reach", slot + 0.16 * up, 0.4, base=at_slot)
        plan.line("press", slot + TOUCH_HEIGHT * up, 0.3)
        plan.hold("touch", 0.15)
        plan.line("withdraw", slot + 0.16 * up, 0.25)
        plan.joint_move("home", home_tip, 0.4, base=home)
    return plan.motion()


def plan_sweep(control_dt: float, sweep_y: tuple[float, float] = SWEEP_Y) -> np.ndarray:
    """Mocap positions ``(steps, 3)`` of the sweeper clearing the table.

    The bar rises through the slit by the right rail (``sweep_y[0]``), sweeps to past
    the left edge (``sweep_y[1]``) at ``SWEEP_SPEED``, drops below the table top and
    returns under the table to where it is parked.
    """
    y0, y1 = sweep_y
    legs = [
        ((SWEEP_X, y0, SWEEP_PARK_Z), (SWEEP_X, y0, SWEEP_WORK_Z), 0.25),
        ((SWEEP_X, y0, SWEEP_WORK_Z), (SWEEP_X, y1, SWEEP_WORK_Z), (y1 - y0) / SWEEP_SPEED),
        ((SWEEP_X, y1, SWEEP_WORK_Z), (SWEEP_X, y1, SWEEP_PARK_Z), 0.2),
        ((SWEEP_X, y1, SWEEP_PARK_Z), (SWEEP_X, y0, SWEEP_PARK_Z), 0.3),
    ]
    rows = []
    for start, goal, duration in legs:
        start, goal = np.array(start), np.array(goal)
        n = max(1, int(round(duration / control_dt)))
        rows.extend(start + s * (goal - start) for s in _smooth(n))
    out = np.array(rows)
    out.flags.writeable = False
    return out
