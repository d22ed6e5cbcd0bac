"""The recycling game grounded in the physics scene (paper §5, Fig. 2).

:class:`RecyclingScene` speaks the game's names (``lor_sim.game``): it arranges a
state label on the table, runs an action as the robot's motion primitive, and
reads the resulting state back off the physics with
:func:`lor_sim.sim.abstraction.abstract_state` -- from object positions only,
never from a remembered label.  The game's rules (``lor_sim.game.rules``) are not
consulted: what an action does is what the physics does.

When an action leaves the table empty, the next action (whatever it is) is played
by the robot and then the game restarts: new objects are placed in the slots,
uniformly over the game's non-empty states (15 on the paper's table), with seeded
jitter -- the restart of the paper's game and of its transition model ``P[a, (0, 0), :]``.

With ``randomize=True`` every game (every ``arrange`` and every restart) also draws
a :class:`~lor_sim.sim.randomization.Variation` -- each object's mass, friction and
size, the actuators' gains -- from the same Generator, before the placement jitter,
and applies it to the model; ``variation`` is the one in force.  The visual part of
the randomisation -- :class:`~lor_sim.sim.appearance.ViewingConditions`: lights moved,
dimmed and tinted, every camera moved by up to 2 cm / 2 degrees, object colours varied --
is drawn once per scene, first, from the same Generator (``appearance``: its ranges;
``None`` keeps the nominal look): a camera and its lights stay where they are over a
recording while every game brings its own physics.  ``viewing`` is the one in force; it
changes what is rendered, never the motion.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import mujoco
import numpy as np

from lor_sim.game.spec import PAPER_GAME, Game
from lor_sim.placement import JITTER, MAX_JITTER  # the default and the largest placement jitter (m)
from lor_sim.sim.abstraction import AbstractionError, TableGeometry, abstract_state
from lor_sim.sim.appearance import (AppearanceRanges, ViewingConditions, apply_conditions, restore_conditions,
                                    sample_conditions)
from lor_sim.sim.faults import PhysicsFault, UnreadableState
from lor_sim.sim.primitives import TOUCH_THRESHOLD
from lor_sim.sim.randomization import DEFAULT_RANGES, Variation, VariationRanges, sample_variation
from lor_sim.sim.build import scene_hash
from lor_sim.sim.table_physics import Callback, TablePhysics


def check_jitter(jitter, limit: float = MAX_JITTER) -> float:
    """``jitter`` as a float, or ``ValueError`` if it is not a number in ``[0, limit]``
    (``limit``: the slot radius -- an object placed farther along x or y is not in its slot)."""
    try:
        value = float(jitter)
    except (TypeError, ValueError):
        raise ValueError(f"jitter must be a number of metres, got {jitter!r}") from None
    if not 0.0 <= value <= limit:  # also refuses NaN
        raise ValueError(f"jitter must be between 0 and {limit:g} m (the slot radius: an object placed "
                         f"farther from its slot centre is not in the slot), got {jitter!r}")
    return value


def scene_jitter(jitter) -> float:
    """The placement jitter a physics command runs with: the scene's default :data:`JITTER`
    for ``None``, anything else checked by :func:`check_jitter`."""
    return JITTER if jitter is None else check_jitter(jitter)


BODY_PREFIX = {"B": "large_ball", "c": "box", "b": "small_ball"}
RESTART_SETTLE = 0.3
RESTART_TRIES = 10
"""Fresh states :meth:`RecyclingScene.restart` draws before it gives up: a placement
far off the slot centres (a large jitter) can leave objects in no slot."""


DEFAULT_APPEARANCE = AppearanceRanges()
"""The viewing conditions' ranges of a randomised scene."""


def world_signature(jitter: float = JITTER, randomize: bool = False,
                    ranges: VariationRanges = DEFAULT_RANGES,
                    appearance: AppearanceRanges | None = DEFAULT_APPEARANCE, slots: int = 2) -> dict:
    """What a physics result depends on besides its own settings: the scene's asset
    hash, the placement jitter, the randomisation (its ranges, when on, the physical and
    the visual: the viewing conditions are drawn from the same Generator first), the
    slots' capture radius the states are read with, and the table's size when it is not two.  Part of every cache and checkpoint
    signature, so a randomised or jittered run never reuses a nominal one's results."""
    visual = None
    if randomize and appearance is not None:
        visual = {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(appearance).items()}
    signature = {"model_hash": scene_hash(slots), "jitter_m": float(jitter), "randomize": bool(randomize),
                 "variation_ranges": ranges.describe() if randomize else None, "appearance_ranges": visual,
                 "slot_radius_m": MAX_JITTER}
    if slots != 2:  # the table is built from its size (the paper's table keeps its signature)
        signature["slots"] = int(slots)
    return signature


def _generator(seed) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)


class RecyclingScene:
    """The robot at the recycling table, driven by the game's actions.

    Args:
      seed: an int, ``SeedSequence`` or ``numpy.random.Generator`` for the jitter
        of placed objects and the uniform restart.
      slots: the table's size (:mod:`lor_sim.sim.layout`); it plays the game
        ``Game(slots=slots)`` (``game``), the paper's for two.
      jitter: half-width in metres of each placed object's uniform x/y offset, at
        most the slot radius (:func:`check_jitter`).
      randomize: draw a physical :class:`~lor_sim.sim.randomization.Variation`
        for every game (module docstring), within ``ranges``, and the scene's
        viewing conditions within ``appearance`` (``None``: the nominal look).
      sleep: which bodies may sleep, one of ``SLEEP_MODES`` of
        :mod:`~lor_sim.sim.table_physics` (``None``: the table's design -- every body awake on
        the paper's table, the parked objects and the objects at rest asleep on a rail table).

    Attributes:
      physics: the ``dm_control.mujoco.Physics``.
      control_timestep: seconds per control step (callback period).
      substeps: physics steps per control step.
    """

    def __init__(self, seed=0, jitter: float = JITTER, randomize: bool = False,
                 ranges: VariationRanges = DEFAULT_RANGES,
                 appearance: AppearanceRanges | None = DEFAULT_APPEARANCE, slots: int = 2,
                 sleep: str | None = None):
        self.game = PAPER_GAME if slots == 2 else Game(slots=slots)
        self.world = TablePhysics(slots=slots, sleep=sleep)
        self.physics = self.world.physics
        self.control_timestep = self.world.control_timestep
        self.substeps = self.world.substeps
        self.geometry = TableGeometry.from_physics(self.physics)
        self.jitter = check_jitter(jitter)
        if not isinstance(ranges, VariationRanges):
            raise TypeError(f"ranges must be a VariationRanges, got {type(ranges).__name__}")
        if appearance is not None and not isinstance(appearance, AppearanceRanges):
            raise TypeError(f"appearance must be an AppearanceRanges or None, got {type(appearance).__name__}")
        self.randomize, self.ranges, self.appearance = bool(randomize), ranges, appearance
        self.rng = _generator(seed)
        self.label: str | None = None
        self._viewing, self._viewing_saved = ViewingConditions(), None
        if self.randomize and appearance is not None:
            self.set_viewing(sample_conditions(self.world.model, self.rng, appearance))
        self.restart()

    # -- seeding and state -------------------------------------------------------
    def seed(self, seed):
        self.rng = _generator(seed)

    def random_state_label(self) -> str:
        """A state drawn uniformly from the game's non-empty states (15 on the paper's table)."""
        states = self.game.non_empty_states
        return self.game.states[states[int(self.rng.integers(len(states)))]]

    def get_state(self) -> np.ndarray:
        """MuJoCo's full integration state (``mjSTATE_INTEGRATION``)."""
        return self.world.get_state()

    def set_state(self, state: np.ndarray):
        """Restores :meth:`get_state` output (for replay); re-reads the label."""
        self.world.set_state(state)
        self.label = self._read()

    def model_xml(self) -> str:
        return self.world.model_xml()

    @property
    def variation(self) -> Variation:
        """The physical parameters of the game in progress (nominal unless ``randomize``)."""
        return self.world.variation

    @property
    def viewing(self) -> ViewingConditions:
        """The viewing conditions the scene is rendered in (nominal unless ``randomize``)."""
        return self._viewing

    def set_viewing(self, conditions: ViewingConditions):
        """Renders the scene in ``conditions`` from now on (the previous ones undone first;
        ``ViewingConditions()`` is the nominal look).  The physics is not touched."""
        if not isinstance(conditions, ViewingConditions):
            raise TypeError(f"conditions must be ViewingConditions, got {type(conditions).__name__}")
        model, data = self.world.model, self.world.data
        if self._viewing_saved is not None:
            restore_conditions(model, self._viewing_saved, data)
            self._viewing, self._viewing_saved = ViewingConditions(), None
        self._viewing_saved = apply_conditions(model, conditions, data)
        self._viewing = conditions

    def set_variation(self, variation: Variation):
        """Applies ``variation`` to the model and re-reads the objects' sizes (for replay)."""
        self.world.apply_variation(variation)
        self.geometry = TableGeometry.from_physics(self.physics, self.geometry.slot_radius,
                                                   self.geometry.rest_tolerance)

    @property
    def asset_hash(self) -> str:
        """sha256 of the scene: of the asset XML files for the paper's table, of the built
        scene's XML for another size (:func:`lor_sim.sim.build.scene_hash`)."""
        return scene_hash(self.game.slots)

    # -- the game's interface ----------------------------------------------------
    def arrange(self, label: str, callback: Callback = None) -> str:
        """Resets the robot, places the objects of ``label`` with jitter, settles."""
        contents = self.game.contents(label)
        label = self.game.states[self.game.state_index(label)]
        world = self.world
        world.reset()
        world._running = "arrange"
        self._new_game()
        self._place(*contents)
        try:
            world.settle(callback, min_time=RESTART_SETTLE)
        except PhysicsFault as fault:
            raise PhysicsFault("arrange", label, fault.warning) from fault
        world.check("arrange", label)
        self.label = self._read("arrange", label)
        return self.label

    def abstract_state(self) -> str:
        """The game state read off the current physics (object positions only)."""
        return abstract_state(self.physics, self.geometry)

    def execute(self, action: str | int, callback: Callback = None) -> str:
        """Runs an action's primitive to completion and returns the new state label.

        ``callback(physics)`` is called after every control step, also while the
        table is cleared and new objects are placed.  Raises :class:`PhysicsFault`
        on a divergence and :class:`UnreadableState` when the result has no label.
        """
        actions = self.game.actions
        name = actions[action] if isinstance(action, (int, np.integer)) else str(action)
        if name not in actions:
            raise KeyError(f"unknown action {action!r}; expected one of {actions}")
        world, before = self.world, self.label
        try:
            peak = world.run_motion(world.motions[name], callback)
            if name[0] == "T" and peak > TOUCH_THRESHOLD:
                world.clear_table(callback)
            world.settle(callback)
            world.collect_fallen()
            world.check(name, before)
            if before == self.game.empty_table:
                self._restart(callback)
                world.check("restart", before)
            self.label = self._read(name, before)
        except PhysicsFault as fault:
            self.label = None
            if fault.state is None:  # stopped early, inside the step loop
                raise type(fault)(name, before, fault.warning) from fault
            raise
        return self.label

    def restart(self, callback: Callback = None, faults: list | None = None) -> str:
        """Restarts the game cleanly: a fresh uniform non-empty state, arranged.

        A placement that faults (with a large jitter an object can roll out of its
        slot) is followed by another fresh state, up to ``RESTART_TRIES`` in all; the
        last fault is raised if every one failed.  The faults of the placements drawn
        again are appended to ``faults`` when it is given."""
        for _ in range(RESTART_TRIES - 1):
            try:
                return self.arrange(self.random_state_label(), callback)
            except PhysicsFault as fault:
                if faults is not None:
                    faults.append(fault)
        return self.arrange(self.random_state_label(), callback)

    def step_or_restart(self, action: str | int, callback: Callback = None,
                        before_restart: Callable[[PhysicsFault], None] | None = None
                        ) -> tuple[str, list[PhysicsFault]]:
        """:meth:`execute`, and after a :class:`PhysicsFault` a clean :meth:`restart`.

        Returns the state label -- after a fault, the restarted one -- and the faults met:
        none, or the action's followed by those of the restart's placements drawn again
        (at most ``RESTART_TRIES``; the restart raises if every one faulted).
        ``callback`` sees the action's control steps only, never the restart's;
        ``before_restart(fault)`` runs between the fault and the restart.  The one way a
        run on the robot goes on after a fault."""
        try:
            return self.execute(action, callback), []
        except PhysicsFault as fault:
            faults = [fault]
        if before_restart is not None:
            before_restart(faults[0])
        return self.restart(faults=faults), faults

    def arrange_or_restart(self, label: str) -> tuple[str, list[PhysicsFault]]:
        """:meth:`arrange`, and if its placement faults a clean :meth:`restart` instead:
        the label and the faults met, as :meth:`step_or_restart`."""
        try:
            return self.arrange(label), []
        except PhysicsFault as fault:
            faults = [fault]
        return self.restart(faults=faults), faults

    # -- helpers -----------------------------------------------------------------
    def _restart(self, callback: Callback):
        world = self.world
        for name in world.parked:
            if not world.parked[name]:
                world.park(name)
        label = self.random_state_label()
        self._new_game()
        self._place(*self.game.contents(label))
        world.settle(callback, min_time=RESTART_SETTLE)

    def _new_game(self):
        """A fresh variation for the new game (with ``randomize``), from the scene's Generator."""
        if self.randomize:
            world = self.world
            self.set_variation(sample_variation(self.rng, len(world.nominal.bodies), world.model.nu,
                                                self.ranges))

    def _place(self, *contents: str):
        """Each slot's object, the slot's own copy of its kind (slot i: ``<kind>_i``), with jitter."""
        for copy, (slot, kind) in enumerate(zip(self.world.slots, contents)):
            if kind == "0":
                continue
            offset = self.rng.uniform(-self.jitter, self.jitter, size=2)
            self.world.place(f"{BODY_PREFIX[kind]}_{copy}", slot, offset)
        mujoco.mj_forward(self.world.model, self.world.data)

    def _read(self, primitive: str | None = None, before: str | None = None) -> str:
        try:
            return abstract_state(self.physics, self.geometry)
        except AbstractionError as error:
            raise UnreadableState(primitive, before, str(error)) from error


__all__ = ["JITTER", "MAX_JITTER", "RecyclingScene", "check_jitter", "scene_jitter", "world_signature"]
