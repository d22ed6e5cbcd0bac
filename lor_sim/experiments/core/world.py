"""The world an experiment runs in, checked once: the symbolic game, or the physics robot.

A :class:`WorldSpec` is made where a command's options are read (``--world``, ``--jitter``,
``--randomize``) and passed down whole: the settings of the physics tables, the model cache,
the checkpoints' signatures and every unit that builds a scene take it, instead of a
``(jitter, randomize)`` pair threaded by hand.
"""

from __future__ import annotations

from dataclasses import dataclass

from lor_sim.lor.demonstration import WORLDS


@dataclass(frozen=True)
class WorldSpec:
    """``kind`` (``"symbolic"`` or ``"physics"``), and for the robot ``jitter`` (half-width in
    metres of each placed object's uniform x/y offset; ``None``: the scene's default) and
    ``randomize`` (every game draws its own masses, frictions, sizes and actuator gains, and
    the scene its viewing conditions).

    Checked when made: an unknown kind, ``jitter`` or ``randomize`` given to the symbolic
    game, or a jitter that is not a number in ``[0, MAX_JITTER]``
    (:func:`lor_sim.sim.scene.check_jitter`) raise ``ValueError``.  The symbolic world
    imports no physics.
    """

    kind: str
    jitter: float | None = None
    randomize: bool = False
    slots: int = 2
    """The robot's table's size (:mod:`lor_sim.sim.layout`); the symbolic game's size is its ``Game``."""

    def __post_init__(self) -> None:
        if self.kind not in WORLDS:
            raise ValueError(f"world must be one of {', '.join(WORLDS)}, got {self.kind!r}")
        if self.kind == "symbolic" and (self.jitter is not None or self.randomize):
            raise ValueError("`jitter` and `randomize` set up the robot's world; they do not apply to the "
                             "symbolic game")
        if self.jitter is not None:
            from lor_sim.sim.scene import check_jitter

            object.__setattr__(self, "jitter", check_jitter(self.jitter))
        object.__setattr__(self, "randomize", bool(self.randomize))
        if self.slots != 2:
            from lor_sim.placement import TABLE_SLOTS

            if self.kind == "physics" and not (isinstance(self.slots, int) and TABLE_SLOTS[0] <= self.slots
                                                 <= TABLE_SLOTS[1]):
                raise ValueError(f"the robot's table has {TABLE_SLOTS[0]} to {TABLE_SLOTS[1]} slots, got {self.slots!r}")

    @property
    def placement_jitter(self) -> float:
        """The jitter the robot's scenes are built with: ``jitter``, or the scene's default
        :data:`lor_sim.sim.scene.JITTER` when it is ``None``."""
        self._need_physics("placement jitter")
        from lor_sim.sim.scene import scene_jitter

        return scene_jitter(self.jitter)

    def signature(self) -> dict:
        """What a physics result depends on besides its own settings
        (:func:`lor_sim.sim.scene.world_signature`: the scene's asset hash under the key
        ``model_hash``, ``jitter_m``, ``randomize``, the randomisation's ranges and the slot
        radius, and the table's size when it is not two); part of every cache and checkpoint
        signature.  ``{}`` for the symbolic game, whose results depend on no scene."""
        if self.kind != "physics":
            return {}
        from lor_sim.sim.scene import world_signature

        return world_signature(self.placement_jitter, self.randomize, slots=self.slots)

    def scene(self, seed=0):
        """A :class:`~lor_sim.sim.scene.RecyclingScene` of this world, seeded with ``seed`` (an
        int, ``SeedSequence`` or Generator)."""
        self._need_physics("scene")
        from lor_sim.sim.scene import RecyclingScene

        return RecyclingScene(seed=seed, jitter=self.placement_jitter, randomize=self.randomize, slots=self.slots)

    @property
    def table_game(self):
        """The game the robot's table of ``slots`` plays: ``Game(slots=slots)``, the paper's for two."""
        from lor_sim.game.spec import PAPER_GAME, Game

        return PAPER_GAME if self.slots == 2 else Game(slots=self.slots)

    def _need_physics(self, what: str) -> None:
        if self.kind != "physics":
            raise ValueError(f"the symbolic game has no {what}: it is played by the game's rules, not on the robot")


__all__ = ["WORLDS", "WorldSpec"]
