"""Episodes of the recycling game on the physics robot: demonstrations, imitation, recordings.

This module composes the physics scene (:mod:`lor_sim.sim`), the game's names and the
demonstration format (:mod:`lor_sim.lor`): a *policy* (``pi[x, a]`` action
probabilities, or a deterministic ``policy[x]``) chooses from the abstract state
read off the physics; every action is a real primitive.  Observers see each
primitive start and end and every control step, which is how recordings
(:class:`TrajectoryRecorder`) and videos (:mod:`lor_sim.experiments.episodes.film`) are made.

A *game* starts in a non-empty state and ends when the table is empty; the action
taken at the empty table (which restarts the game) opens the next game, as in the
symbolic game.  A physics fault ends the game in progress: it is recorded, the
scene restarts cleanly (:meth:`~lor_sim.sim.scene.RecyclingScene.step_or_restart`) and play
goes on.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from lor_sim.game.spec import PAPER_GAME, Game
from lor_sim.lor.demonstration import Demonstration, DemonstrationError, from_transitions
from lor_sim.recording import Recording


class Observer(Protocol):
    def begin(self, game: int, step: int, state: str, action: str, reward_so_far: float) -> None: ...
    def control_step(self, physics) -> None: ...
    def end(self, state: str | None) -> None: ...


@dataclass(frozen=True)
class PhysicsStep:
    """One primitive: the game it belongs to, ``x --a--> y`` and the reward ``r(x)``."""

    game: int
    x: int
    a: int
    r: float
    y: int
    fault: str | None = None


@dataclass
class PhysicsEpisode:
    """What happened when a policy played on the robot."""

    steps: list[PhysicsStep] = field(default_factory=list)
    faults: list[dict] = field(default_factory=list)
    game: Game = PAPER_GAME
    """The game the robot played (the scene's, ``RecyclingScene.game``)."""

    @property
    def games(self) -> list[dict]:
        """Per completed game: its start state, steps to clear the table, and whether it did."""
        out: dict[int, dict] = {}
        for s in self.steps:
            if s.x == self.game.empty_index:
                continue  # the restart action belongs to no game's count
            g = out.setdefault(s.game, {"game": s.game, "start": self.game.states[s.x], "steps": 0, "cleared": False})
            g["steps"] += 1
            if s.y == self.game.empty_index and s.fault is None:
                g["cleared"] = True
            if s.fault is not None:
                g["fault"] = s.fault
        return list(out.values())

    def transitions(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``x, a, r, y`` of the fault-free steps."""
        good = [s for s in self.steps if s.fault is None]
        return (
            np.array([s.x for s in good], dtype=int),
            np.array([s.a for s in good], dtype=int),
            np.array([s.r for s in good], dtype=float),
            np.array([s.y for s in good], dtype=int),
        )


def _as_probabilities(policy: np.ndarray, n_actions: int) -> np.ndarray:
    policy = np.asarray(policy)
    if policy.ndim == 1:
        pi = np.zeros((len(policy), n_actions))
        pi[np.arange(len(policy)), policy.astype(int)] = 1.0
        return pi
    return policy


def play(
    scene,
    policy: np.ndarray,
    rng: np.random.Generator,
    *,
    games: int | None = None,
    steps: int | None = None,
    observers: tuple = (),
    max_steps_per_game: int = 10,
) -> PhysicsEpisode:
    """Let ``policy`` act on the robot until ``games`` games are played or ``steps`` are taken.

    ``policy`` is ``pi[x, a]`` (sampled with ``rng``) or a deterministic ``policy[x]``.
    A game ends when the table is cleared, on a physics fault, or when it has taken
    ``max_steps_per_game`` primitives without clearing (a policy may loop forever in
    some state); it then counts as played but not cleared, the scene restarts and play
    goes on.
    """
    if (games is None) == (steps is None):
        raise ValueError("give exactly one of games= or steps=")
    spec = scene.game
    actions, empty = spec.actions, spec.empty_index
    pi_cdf = np.cumsum(_as_probabilities(policy, len(actions)), axis=-1)
    if pi_cdf.shape != (spec.n_states, len(actions)):
        raise ValueError(f"the policy has shape {pi_cdf.shape}; the robot plays the game of {spec.describe()} "
                         f"({spec.n_states} states x {len(actions)} actions)")
    rewards = spec.reward_vector()
    episode = PhysicsEpisode(game=spec)
    game, in_game, total_reward, played = 0, 0, 0.0, 0
    label = scene.label if scene.label is not None else scene.restart()
    callback = _fan_out(observers)
    while (games is None or played < games) and (steps is None or len(episode.steps) < steps):
        x = spec.state_index(label)
        a = int(min((pi_cdf[x] <= rng.random()).sum(), len(actions) - 1))
        r = float(rewards[x])
        for obs in observers:
            obs.begin(game, in_game, label, actions[a], total_reward)
        total_reward += r
        label, faults = scene.step_or_restart(a, callback, before_restart=lambda _: [o.end(None) for o in observers])
        if faults:
            episode.steps.append(PhysicsStep(game, x, a, r, x, str(faults[0].warning)))
            episode.faults.append({"game": game, **faults[0].as_dict()})
            game, in_game, played = game + 1, 0, played + 1
            continue
        y = spec.state_index(label)
        episode.steps.append(PhysicsStep(game, x, a, r, y))
        for obs in observers:
            obs.end(label)
        in_game += x != empty
        if y == empty and x != empty:
            played += 1
        if x == empty:  # the restart action closes the cleared game
            game, in_game = game + 1, 0
        elif y != empty and in_game >= max_steps_per_game:
            episode.faults.append({"game": game, "primitive": actions[a], "state": label,
                                   "warning": f"not cleared in {max_steps_per_game} steps; restarted"})
            label = scene.restart()
            game, in_game, played = game + 1, 0, played + 1
    return episode


def _fan_out(observers):
    if not observers:
        return None

    def callback(physics):
        for obs in observers:
            obs.control_step(physics)

    return callback


def episode_demonstration(
    episode: PhysicsEpisode, kind: str, expert: str, seed: int | None, extra: dict | None = None
) -> Demonstration:
    """The episode as a demonstration of ``kind`` (``world: physics``), cut after its last
    visit to the empty table like the symbolic ones."""
    x, a, r, y = episode.transitions()
    hits = np.flatnonzero(y == episode.game.empty_index)
    if len(hits) == 0:
        raise DemonstrationError(
            "the expert never cleared the table on the robot in the steps allowed; give it more steps"
        )
    n = int(hits[-1]) + 1
    return from_transitions(kind, x[:n], a[:n], r[:n], y[:n], expert, "physics", seed, extra, task=episode.game)


class TrajectoryRecorder:
    """Observer that records the continuous episode (:class:`lor_sim.recording.Recording`).

    Before each control step it stores the integration state (via the world's
    ``pre_step`` hook) and the inputs the step will use -- the actuator controls and
    the sweeper's mocap position -- and marks steps that follow a direct state change
    (objects placed or parked), which replay must restore rather than integrate.  At
    the first step, and at every jump where the game's physical variation changed (a
    randomised game began), it stores the variation, which replay applies first; the
    scene's viewing conditions, when not nominal, go with the recording for replay's video.
    """

    def __init__(self, scene, seed: int, expert: str = "", phase: str = "demonstration"):
        import mujoco

        self.scene = scene
        self.world = scene.world
        self.recording = Recording(
            model_sha256=scene.asset_hash,
            mujoco_version=mujoco.__version__,
            control_dt=float(scene.control_timestep),
            physics_steps_per_control=int(scene.substeps),
            seed=int(seed),
            expert=expert,
            phase=phase,
            viewing=None if scene.viewing.is_nominal else scene.viewing.to_dict(),
            slots=scene.game.slots,
        )
        self.jumps: list[int] = []
        self._variation = None
        self._rewards = scene.game.reward_vector()
        self.paused = False
        self._force_jump = False

    def __enter__(self):
        self.world.pre_step = self._pre_step
        self.world.wake()  # the replay starts from the first state stored: nothing asleep in play there
        return self

    def __exit__(self, *exc):
        if not self.paused:
            self.pause()

    def pause(self) -> None:
        """Stops recording while something else moves the robot: the state now closes the recording
        so far (as at the end); :meth:`resume` goes on from wherever the robot is then."""
        self.world.pre_step = None
        self.recording.observations.append(self.world.get_state())
        self.recording.jumps = list(self.jumps)
        self.paused = True

    def resume(self) -> None:
        """Records again from the robot's state now, which the next step stores as a jump (replay
        restores it there: what happened in between is not part of the recording)."""
        if self.paused:
            self.recording.observations.pop()
            self._force_jump = True
            self.paused = False
            self.world.wake()
            self.world.pre_step = self._pre_step

    def undo(self, variation_at) -> np.ndarray:
        """Takes the last primitive out of the recording (the recorder attached); the state it began
        from, which the robot must be set back to (then the next step stores it as a jump).
        ``variation_at(variation_dict)`` sets the physical variation in force at that step back."""
        rec = self.recording
        start = rec.primitive_start.pop()
        for name in ("primitive_end", "primitive_state", "primitive_next_state", "primitive_action",
                     "primitive_game"):
            getattr(rec, name).pop()
        state = rec.observations[start]
        in_force = [v for t, v in rec.variations if t <= start]
        del rec.observations[start:], rec.actions[start:], rec.rewards[start:]
        self.jumps = [j for j in self.jumps if j < start]
        rec.variations = [(t, v) for t, v in rec.variations if t < start]
        if in_force:
            variation_at(in_force[-1])
        self._variation = None if not rec.variations else self.world.variation.from_dict(rec.variations[-1][1])
        self._force_jump = True
        return state

    def _pre_step(self, physics, jumped: bool) -> None:
        data = self.world.data
        jumped, self._force_jump = jumped or self._force_jump, False
        step = len(self.recording.actions)
        self.recording.observations.append(self.world.get_state())
        self.recording.actions.append(np.concatenate([data.ctrl, data.mocap_pos.ravel()]))
        self.recording.rewards.append(0.0)
        if jumped:
            self.jumps.append(step)
        if (step == 0 or jumped) and self.world.variation != self._variation:
            self._variation = self.world.variation
            self.recording.variations.append((step, self._variation.to_dict()))

    def begin(self, game, step, state, action, reward_so_far):
        spec = self.scene.game
        x = spec.state_index(state)
        self.recording.begin_primitive(x, spec.action_index(action), game, float(self._rewards[x]))

    def control_step(self, physics) -> None:
        pass

    def end(self, state):
        self.recording.end_primitive(self.scene.game.state_index(state) if state is not None
                                     else self.recording.primitive_state[-1])
