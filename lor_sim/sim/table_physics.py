"""The recycling scene's physics: loading, objects, motions, clearing, settling.

This module knows bodies, sites and motions by name, never the game's labels
(that is :mod:`lor_sim.sim.scene`).  Stepping goes straight to
``mujoco.mj_step`` on the ``dm_control`` Physics' model and data,
``substeps`` physics steps per control step, with the command table of a
:class:`~lor_sim.sim.primitives.Motion` copied into ``data.ctrl`` row by row.

Objects out of play are *parked*: 1 m below the floor, out of reach of every
geom and every camera.  On the two-slot table a parked object is held still by an
applied force equal to its weight (``xfrc_applied``, part of MuJoCo's integration
state), and every body is awake.  A rail table (three or more slots) lets bodies sleep
(``mjENBL_SLEEP``): MuJoCo leaves a sleeping body out of the kinematics, the velocities,
the collisions and the integration until something awake touches it, which wakes it
within the same step.  There (:data:`SLEEP_MODES`, the table's design ``"at_rest"``) a
parked object sleeps, its tree's sleep policy ``init``, and an object in play may sleep
once it is at rest (policy ``allowed``): MuJoCo puts a tree to sleep after ten steps below
the scene's ``sleep_tolerance`` (:mod:`lor_sim.sim.build`).  The robot, actuated, never
sleeps, nor anything while it touches the robot.  After every
direct change of the state (the same moments a recording stores it) the data is reset
and the integration state put back, which puts exactly the parked objects to sleep and
wakes the others; so a run and its replay sleep alike.  ``"parked"`` keeps every object
in play awake, and the objects in play then move bit for bit as with every body awake
(``"awake"``; tested); ``"at_rest"`` changes the motion of an object only while it is
still, and the primitives' outcomes are measured again on it (docs/physics.md).  An
object that falls off the table to the floor is parked at the end of the primitive, so
it cannot roll out of the world; boxes in the container stay there until the game
restarts.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
from dm_control import mujoco as dm_mujoco

from lor_sim.sim.build import asset_dir, asset_hash, scene_path, scene_spec
from lor_sim.sim.faults import PhysicsFault, find_divergence
from lor_sim.sim.layout import TableLayout
from lor_sim.sim.primitives import WAIT_PHASES, Motion, RailStations, kick_settings, plan_primitive, plan_sweep
from lor_sim.sim.randomization import NominalModel, Variation, apply_variation

OBJECT_KINDS = ("large_ball", "box", "small_ball")
OBJECT_BODIES = tuple(f"{kind}_{i}" for kind in OBJECT_KINDS for i in (0, 1))
"""The two-slot table's objects (a table of N slots has N of each kind: ``TablePhysics.object_bodies``)."""

CONTROL_TIMESTEP = 0.02
"""Seconds per control step (one row of a motion's command table)."""
SETTLE_SPEED = 0.004
"""m/s (and rad/s x 0.02 m) below which every object on the table counts as at rest."""
SETTLE_HOLD = 0.3
"""Seconds the objects must stay below ``SETTLE_SPEED`` to count as settled: longer than a
ball rocking on the 1-degree ramp spends below it at a turning point (about 0.15 s)."""
SETTLE_CHECK_STEPS = 2
"""Control steps between two stillness checks while settling."""
SETTLE_MAX_TIME = 5.0
"""Seconds of settling after which the scene is read anyway (a small ball rocking back onto a
pad after a blocked kick takes up to about 4.2 s)."""
PLACE_CLEARANCE = 0.002
"""Metres above its resting height an object is placed, then dropped."""

DIVERGENCE_CHECK_STEPS = 10
MAX_SPEED = 1e3
"""m/s or rad/s: no body of the scene legitimately moves this fast."""
_BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)
SLEEP_MODES = ("awake", "parked", "at_rest")
"""Which bodies may sleep (the module docstring): none; the parked objects; the parked objects and
the objects in play at rest (a rail table's design)."""
_ASLEEP = int(mujoco.mjtSleepPolicy.mjSLEEP_INIT)
"""The sleep policy of a parked object's tree."""
_AWAKE, _AT_REST = int(mujoco.mjtSleepPolicy.mjSLEEP_NEVER), int(mujoco.mjtSleepPolicy.mjSLEEP_ALLOWED)
"""The sleep policy of an object's tree in play: never asleep, or asleep once at rest."""
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
PARKED_BELOW = -0.5
"""m: an object whose centre is below this height is parked (the floor is at 0)."""

Callback = Callable[[dm_mujoco.Physics], None] | None


class TablePhysics:
    """The physics of the recycling table, with its 3N primitives planned once.

    ``physics`` is a ``dm_control.mujoco.Physics``; read and set named bodies with
    ``physics.named.data.xpos['box_0']`` and friends.  ``slots=2`` loads
    ``assets/scene.xml``; any other size is built in memory (:mod:`lor_sim.sim.build`).
    ``slots`` (the slot names, left to right) and ``motions`` (by the primitive's name:
    a verb and a slot's short name, ``TL`` .. ``GR`` or ``T1`` .. ``GN``) follow the table.
    """

    def __init__(self, control_timestep: float = CONTROL_TIMESTEP, slots: int = 2, sleep: str | None = None):
        self.layout = TableLayout(slots)
        if slots == 2:
            self.physics = dm_mujoco.Physics.from_xml_path(str(scene_path()))
        else:
            self._spec = scene_spec(slots)
            self._spec.compile()
            self.physics = dm_mujoco.Physics.from_xml_string(self._spec.to_xml())
        self.model: mujoco.MjModel = self.physics.model.ptr
        self.data: mujoco.MjData = self.physics.data.ptr
        timestep = self.model.opt.timestep
        self.substeps = int(round(control_timestep / timestep))
        if self.substeps < 1 or abs(self.substeps * timestep - control_timestep) > 1e-9:
            raise ValueError(f"Control timestep ({control_timestep}) must be a whole multiple "
                             f"of the physics timestep ({timestep}).")
        self.control_timestep = control_timestep
        self.home_key = self.model.key("home").id
        m, named, layout = self.model, self.physics.named, self.layout
        self.object_bodies = tuple(name for name, _, _ in layout.object_bodies())
        self.slots = layout.slot_names
        self.body_ids = np.array([m.body(n).id for n in self.object_bodies])
        self.qpos_adr = np.array([m.jnt_qposadr[m.body_jntadr[b]] for b in self.body_ids])
        self.dof_adr = np.array([m.jnt_dofadr[m.body_jntadr[b]] for b in self.body_ids])
        self.park_positions = {n: m.body(n).pos.copy() for n in self.object_bodies}
        self.nominal = NominalModel.read(m, self.object_bodies)
        self.variation = Variation.nominal(len(self.object_bodies), m.nu)
        self._read_objects()
        mujoco.mj_forward(m, self.data)
        self.slot_positions = {s: named.data.site_xpos[f"slot_{s}"].copy() for s in self.slots}
        self.container = named.data.site_xpos["container"].copy()
        self.container_half = named.model.site_size["container"].copy()
        self.table_top_z = float(named.data.geom_xpos["table_top"][2]
                                 + named.model.geom_size["table_top"][2])
        self.touch_adr = np.array([m.sensor_adr[m.sensor(f"fingertip_{side}").id]
                                   for side in ("left", "right")])
        self.sweeper_mocap = m.body_mocapid[m.body("sweeper").id]
        self.motions: dict[str, Motion] = {}
        for verb in "TKG":  # the game's action order: verb-major
            for i, slot in enumerate(self.slots):
                name = verb + (slot[0].upper() if slots == 2 else slot)
                rail = None if not layout.rail else RailStations(layout.station(i), layout.container_station,
                                                                 layout.home_station)
                self.motions[name] = plan_primitive(name, self.slot_positions[slot], self.container,
                                                    control_timestep, kick_settings(i, slots), rail)
        self.sweep = plan_sweep(control_timestep, layout.sweeper_y)
        self.home_ctrl = m.key_ctrl[self.home_key].copy()
        self.parked = {n: True for n in self.object_bodies}
        self.pre_step: Callable[[dm_mujoco.Physics, bool], None] | None = None
        """Optional hook called before every control step with ``(physics, jumped)``;
        ``jumped`` is True when the state was set directly (objects placed or parked,
        a reset or a restored state) since the last step -- what a recording must
        store to be replayed from its controls."""
        self._jumped = True
        self._count = 0
        self._running: str | None = None
        self._object_dofs = self.dof_adr[:, None] + np.arange(6)
        self._speed_weights = np.array([1.0, 1.0, 1.0, 0.02, 0.02, 0.02])
        self._parked_mask = np.ones(len(self.object_bodies), dtype=bool)
        design = "at_rest" if m.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP else "awake"
        if sleep is None:
            sleep = design
        elif sleep not in SLEEP_MODES:
            raise ValueError(f"unknown sleep mode {sleep!r}; expected one of {SLEEP_MODES} or None")
        flag = int(mujoco.mjtEnableBit.mjENBL_SLEEP)
        m.opt.enableflags = (m.opt.enableflags | flag) if sleep != "awake" else (m.opt.enableflags & ~flag)
        self._sleep = sleep
        self._in_play_policy = _AT_REST if sleep == "at_rest" else _AWAKE
        self._trees = m.body_treeid[self.body_ids]
        self._state = np.empty(mujoco.mj_stateSize(m, _STATE))
        self.reset()

    @property
    def sleep(self) -> str:
        """Which bodies may sleep (:data:`SLEEP_MODES`): the table's design unless overridden."""
        return self._sleep

    @property
    def sleep_parked(self) -> bool:
        """Parked objects sleep rather than hang on an applied force."""
        return self._sleep != "awake"

    # -- variation ---------------------------------------------------------------
    def apply_variation(self, variation: Variation):
        """Sets the model's object masses, frictions, sizes and actuator gains to
        ``variation`` (factors on the compiled model; :meth:`Variation.nominal`
        restores it).  Parked objects are held by their new weight."""
        apply_variation(self.model, self.data, self.nominal, variation)
        self.variation = variation
        self._read_objects()
        if not self.sleep_parked:
            for name in self.object_bodies:
                if self.parked[name]:
                    self.data.xfrc_applied[self.model.body(name).id, 2] = self.weights[name]
        self._jumped = True

    def _read_objects(self):
        """Sizes (resting half-heights) and weights of the objects, from the model."""
        m = self.model
        self.half_heights = {n: float(m.geom_size[g][0 if n.startswith(("large", "small")) else 2])
                             for n, g in zip(self.object_bodies, self.nominal.geoms)}
        self.weights = {n: float(m.body_mass[b] * -m.opt.gravity[2])
                        for n, b in zip(self.object_bodies, self.nominal.bodies)}

    # -- state -------------------------------------------------------------------
    def reset(self):
        """Robot at its ``home`` keyframe, every object parked, time zero."""
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.home_key)
        self._jumped = True
        for name in self.object_bodies:
            self.park(name)
        mujoco.mj_forward(self.model, self.data)

    def get_state(self) -> np.ndarray:
        """The full integration state (``mjSTATE_INTEGRATION``), for replay."""
        state = np.empty(mujoco.mj_stateSize(self.model, _STATE))
        mujoco.mj_getState(self.model, self.data, state, _STATE)
        return state

    def set_state(self, state: np.ndarray):
        """Restores a state from :meth:`get_state`; parking is re-read from it (an object below
        ``PARKED_BELOW``).  The paper's table's holding forces are part of that state; with
        sleeping the parked objects are put to sleep."""
        mujoco.mj_setState(self.model, self.data, np.asarray(state, dtype=float), _STATE)
        self._jumped = True
        mujoco.mj_forward(self.model, self.data)
        self._parked_mask[:] = self.data.qpos[self.qpos_adr + 2] < PARKED_BELOW
        for name, parked in zip(self.object_bodies, self._parked_mask):
            self.parked[name] = bool(parked)
        if self.sleep_parked:
            self._reset_sleep()

    def _reset_sleep(self):
        """Puts exactly the parked objects to sleep and wakes the others (the module docstring):
        each object's tree policy from its parking, then a data reset with the integration state
        put back."""
        model, data = self.model, self.data
        model.tree_sleep_policy[self._trees] = np.where(self._parked_mask, _ASLEEP, self._in_play_policy)
        data.xfrc_applied[self.body_ids[self._parked_mask]] = 0
        mujoco.mj_getState(model, data, self._state, _STATE)
        mujoco.mj_resetData(model, data)
        mujoco.mj_setState(model, data, self._state, _STATE)
        mujoco.mj_forward(model, data)

    def wake(self):
        """Wakes the objects in play that sleep at rest, at the next step, which then counts as a direct
        change of the state.  Who sleeps is not part of MuJoCo's integration state; a recording
        starts here, so that its replay, restoring that state, sleeps alike.  Nothing on a table
        whose objects in play never sleep."""
        if self.sleep == "at_rest":
            self._jumped = True

    # -- objects -----------------------------------------------------------------
    def park(self, name: str):
        body = self.model.body(name).id
        index = self.object_bodies.index(name)
        adr, dof = self.qpos_adr[index], self.dof_adr[index]
        self.data.qpos[adr:adr + 3] = self.park_positions[name]
        self.data.qpos[adr + 3:adr + 7] = (1, 0, 0, 0)
        self.data.qvel[dof:dof + 6] = 0
        self.data.xfrc_applied[body] = 0 if self.sleep_parked else (0, 0, self.weights[name], 0, 0, 0)
        if self.sleep_parked:  # awake (its frames follow) until the next step puts it to sleep parked
            self.model.tree_sleep_policy[self._trees[index]] = _AWAKE
        self._jumped = True
        self.parked[name] = True
        self._parked_mask[index] = True

    def place(self, name: str, slot: str, offset_xy=(0.0, 0.0)):
        """Puts an object just above its resting height over a slot (plus offset)."""
        body = self.model.body(name).id
        index = self.object_bodies.index(name)
        adr, dof = self.qpos_adr[index], self.dof_adr[index]
        position = self.slot_positions[slot].copy()
        position[:2] += offset_xy
        position[2] += self.half_heights[name] + PLACE_CLEARANCE
        self.data.qpos[adr:adr + 3] = position
        self.data.qpos[adr + 3:adr + 7] = (1, 0, 0, 0)
        self.data.qvel[dof:dof + 6] = 0
        self.data.xfrc_applied[body] = 0
        if self.sleep_parked:  # awake from the next forward pass on
            self.model.tree_sleep_policy[self._trees[index]] = _AWAKE
        self._jumped = True
        self.parked[name] = False
        self._parked_mask[index] = False

    def object_positions(self) -> dict[str, np.ndarray]:
        return {n: self.data.xpos[b].copy() for n, b in zip(self.object_bodies, self.body_ids)}

    def collect_fallen(self):
        """Parks every object that has fallen off the table outside the container."""
        for name, body in zip(self.object_bodies, self.body_ids):
            if self.parked[name]:
                continue
            p = self.data.xpos[body]
            in_container = np.all(np.abs(p - self.container) <= self.container_half + 0.02)
            if p[2] < self.table_top_z - 0.05 and not in_container:
                self.park(name)
        mujoco.mj_forward(self.model, self.data)

    # -- running -----------------------------------------------------------------
    def step(self, callback: Callback = None):
        """One control step: ``substeps`` physics steps, then the callback.

        Every ``DIVERGENCE_CHECK_STEPS`` control steps a cheap test (non-finite or
        absurd velocities, a bad-acceleration warning) stops a diverging run early
        with :class:`PhysicsFault`; :meth:`check` does the full test.
        """
        if self._jumped and self.sleep_parked:
            self._reset_sleep()
        if self.pre_step is not None:
            self.pre_step(self.physics, self._jumped)
        self._jumped = False
        mujoco.mj_step(self.model, self.data, self.substeps)
        self._count += 1
        if self._count % DIVERGENCE_CHECK_STEPS == 0:
            qvel = self.data.qvel
            if not (np.abs(qvel).max() < MAX_SPEED) or self.data.warning.number[_BADQACC]:
                self.check(self._running, None)
                raise PhysicsFault(self._running, None, f"velocity above {MAX_SPEED}")
        if callback is not None:
            callback(self.physics)

    def run_motion(self, motion: Motion, callback: Callback = None) -> float:
        """Plays a motion's commands; returns the peak fingertip touch force (N)."""
        self._running = motion.name
        ctrl = self.data.ctrl
        if motion.name[0] != "T":  # only a touch reads the fingertip sensors
            start = 0
            for phase, first, end in motion.phases:
                if phase in WAIT_PHASES:
                    for row in motion.ctrl[start:first]:
                        ctrl[:] = row
                        self.step(callback)
                    ctrl[:] = motion.ctrl[first]
                    self._hold_until_still(end - first, callback)
                    start = end
            for row in motion.ctrl[start:]:
                ctrl[:] = row
                self.step(callback)
            return 0.0
        sensordata = self.data.sensordata
        left, right = (int(a) for a in self.touch_adr)
        peak = 0.0
        for row in motion.ctrl:
            ctrl[:] = row
            self.step(callback)
            force = sensordata[left] + sensordata[right]
            if force > peak:
                peak = float(force)
        return peak

    def clear_table(self, callback: Callback = None):
        """The sweeper pushes everything on the table off its left edge."""
        self.data.ctrl[:] = self.home_ctrl
        mocap = self.data.mocap_pos
        for row in self.sweep:
            mocap[self.sweeper_mocap] = row
            self.step(callback)

    def settle(self, callback: Callback = None, min_time: float = 0.1,
               max_time: float = SETTLE_MAX_TIME) -> float:
        """Holds the robot at home until objects on or above the table are at rest.

        At rest means every such object below ``SETTLE_SPEED`` at each check, every
        ``SETTLE_CHECK_STEPS`` control steps, for ``SETTLE_HOLD`` seconds running (a
        ball at the turning point of a roll is still for an instant only).  Returns the
        seconds waited.
        """
        self.data.ctrl[:] = self.home_ctrl
        min_steps = int(round(min_time / self.control_timestep))
        max_steps = int(round(max_time / self.control_timestep))
        return self._hold_until_still(max_steps, callback, min_steps) * self.control_timestep

    def _hold_until_still(self, max_steps: int, callback: Callback = None, min_steps: int = 0) -> int:
        """Control steps of the commands in ``data.ctrl`` held until the objects on or above the
        table are at rest (:meth:`settle`), at most ``max_steps``; returns the steps taken."""
        hold_checks = int(round(SETTLE_HOLD / (SETTLE_CHECK_STEPS * self.control_timestep)))
        floor = self.table_top_z - 0.05
        still = 0
        for n in range(1, max_steps + 1):
            self.step(callback)
            if n % SETTLE_CHECK_STEPS:
                continue
            still = still + 1 if self._objects_still(floor) else 0
            if still >= hold_checks and n >= min_steps:
                return n
        return max_steps

    def _objects_still(self, floor: float) -> bool:
        in_play = ~self._parked_mask & (self.data.xpos[self.body_ids, 2] >= floor)
        speeds = np.abs(self.data.qvel[self._object_dofs]) @ self._speed_weights
        return not np.any(speeds[in_play] > SETTLE_SPEED)

    def check(self, primitive: str | None, state: str | None):
        """Raises :class:`PhysicsFault` if the physics diverged since the last check."""
        problem = find_divergence(self.model, self.data, self.body_ids)
        if problem is not None:
            raise PhysicsFault(primitive, state, problem)

    def model_xml(self) -> str:
        """The scene as one XML string, includes resolved (for recordings)."""
        if self.layout.slots != 2:
            return self._spec.to_xml()
        spec = mujoco.MjSpec.from_file(str(scene_path()))
        spec.compile()
        return spec.to_xml()
