"""A demonstration played on the robot (physics ``record-demo``), and the progress observer."""

from __future__ import annotations

import numpy as np

from lor_sim.experiments.core.world import WorldSpec


class ProgressObserver:
    """Advances a tqdm bar at the end of every primitive."""

    def __init__(self, bar):
        self.bar = bar

    def begin(self, *args) -> None:
        pass

    def control_step(self, physics) -> None:
        pass

    def end(self, state) -> None:
        self.bar.update()


def record_physics_demonstration(expert, kind, seed, steps, suboptimal_prob, trajectory_path=None,
                                 progress: bool = True, world=None):
    """A demonstration by the expert on the robot (``steps`` primitives, cut at the last
    clear) and, with ``trajectory_path``, its continuous recording saved there.  The
    demonstration records the world it was played in (``world``, a physics
    :class:`~lor_sim.experiments.core.world.WorldSpec`, default the nominal robot:
    ``jitter_m``, ``randomize``).

    Returns ``(demonstration, recording or None)``."""
    from tqdm import tqdm

    from lor_sim.experiments.episodes.play import TrajectoryRecorder, episode_demonstration, play
    from lor_sim.lor.experts import expert_policy
    from lor_sim.recording import save_recording
    world = WorldSpec("physics") if world is None else world
    scene = world.scene(np.random.SeedSequence([seed, 0]))
    policy = expert_policy(expert, suboptimal_prob=suboptimal_prob, task=scene.game)
    rng = np.random.default_rng([seed, 1])
    recorder = None if trajectory_path is None else TrajectoryRecorder(scene, seed, expert)
    with tqdm(total=steps, desc="record-demo", unit="primitive", disable=not progress) as bar:
        observers = (ProgressObserver(bar),) if recorder is None else (recorder, ProgressObserver(bar))
        if recorder is None:
            episode = play(scene, policy, rng, steps=steps, observers=observers)
        else:
            with recorder:
                episode = play(scene, policy, rng, steps=steps, observers=observers)
    extra = {"suboptimal_prob": suboptimal_prob} if expert == "suboptimal" else {}
    extra.update({"jitter_m": world.placement_jitter, "randomize": world.randomize})
    if episode.faults:
        extra["faults"] = episode.faults
    demo = episode_demonstration(episode, kind, expert, seed, extra)
    if recorder is not None:
        save_recording(recorder.recording, trajectory_path)
    return demo, None if recorder is None else recorder.recording
