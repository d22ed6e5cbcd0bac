"""Replay of a recorded physics episode from its controls (``lor-sim replay``).

The recording's first state is restored, then each control step's inputs (actuator
controls and the sweeper's mocap position) are applied and integrated; at the steps
where the episode set the state directly (objects placed or parked, ``jumps``) the
recorded state is restored instead, after the game's recorded physical variation
(randomised masses, frictions, sizes, gains) is applied where one begins.  At the
end of every primitive the abstract state read off the replayed physics must equal
the recorded one; the first mismatch is reported with its primitive, step and both
labels.  A recording of several games (a person's in the studio, an expert's restarts) is
replayed game by game: the result lists each game with its start, its primitives and the
states read at their ends.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lor_sim.recording import TrajectoryError, load_trajectory


@dataclass(frozen=True)
class ReplayResult:
    primitives: int
    steps: int
    max_state_error: float
    diverged_at: str | None
    states: list[str]
    games: list[dict]
    """Per game (the recording's ``primitive_game``), in order: its number, the state it began in, its
    actions and the states the replay read after each."""


def _check_scene(path, trajectory, scene) -> None:
    """Refuse a recording made on another scene, control timestep or state and input size:
    its controls would drive another model."""
    if trajectory.meta["model_sha256"] != scene.asset_hash:
        raise TrajectoryError(
            f"{path}: recorded with another scene (model sha256 {trajectory.meta['model_sha256'][:12]}..., "
            f"this one {scene.asset_hash[:12]}...)"
        )
    if abs(trajectory.meta["control_dt"] - scene.control_timestep) > 1e-12 or (
        trajectory.meta["physics_steps_per_control"] != scene.substeps
    ):
        raise TrajectoryError(f"{path}: recorded with another control timestep or substep count")
    world = scene.world
    nu, nstate = world.model.nu, len(world.get_state())
    if trajectory.observations.shape[1] != nstate or trajectory.actions.shape[1] != nu + 3 * world.model.nmocap:
        raise TrajectoryError(
            f"{path}: state or input size {trajectory.observations.shape[1]}/{trajectory.actions.shape[1]} "
            f"does not match the scene ({nstate}/{nu + 3 * world.model.nmocap})"
        )


def _recorded_variations(path, trajectory, jumps: set[int]) -> dict:
    """``{control step: Variation}`` of the recording, each beginning at a jump (or step 0),
    where the recorded state is restored after it is applied."""
    from lor_sim.sim import Variation

    variations = {}
    for step, factors in trajectory.variations:
        try:
            variations[step] = Variation.from_dict(factors)
        except ValueError as err:
            raise TrajectoryError(f"{path}: variation at step {step}: {err}") from None
    if variations and not set(variations) <= jumps | {0}:
        raise TrajectoryError(f"{path}: field 'variation_start' names steps that are not jumps")
    return variations


def _apply_viewing(path, trajectory, scene) -> None:
    """Set the recording's viewing conditions on ``scene`` (where it has any), so that its
    video is rendered as the recording was seen."""
    if trajectory.viewing is not None:
        from lor_sim.sim.appearance import ViewingConditions

        try:
            scene.set_viewing(ViewingConditions.from_dict(trajectory.viewing, f"{path}: field 'viewing'"))
        except ValueError as err:
            raise TrajectoryError(str(err)) from None


def _read_primitive_end(scene, trajectory, k: int, t: int) -> tuple[str, str | None]:
    """The state read off the replayed physics at the end of primitive ``k`` (step ``t``), and
    the divergence message when it is not the recorded one (else ``None``)."""
    from lor_sim.sim.abstraction import AbstractionError

    labels, actions = scene.game.states, scene.game.actions
    try:
        label = scene.abstract_state()
    except AbstractionError as err:
        label = f"unreadable ({err})"
    want = labels[int(trajectory.primitive_next_state[k])]
    if label == want:
        return label, None
    return label, (f"primitive {k} ({actions[int(trajectory.primitive_action[k])]} from "
                   f"{labels[int(trajectory.primitive_state[k])]}), step {t}: replay reads {label}, "
                   f"the recording {want}")


def replay(path, video: Path | None = None, width: int = 640, height: int = 480, camera: str = "front",
           raw_fps: float | None = None) -> ReplayResult:
    """Replay ``path``; with ``video``, also render it: captioned from the recording, or with
    ``raw_fps`` as the bare camera sees it at about that frame rate (what a watcher reads:
    :mod:`lor_sim.experiments.episodes.camera`, its lead-in at rest first)."""
    from lor_sim.sim import PhysicsFault, RecyclingScene

    trajectory = load_trajectory(path)
    scene = RecyclingScene(seed=0, slots=trajectory.meta["slots"])
    labels, actions = scene.game.states, scene.game.actions
    _check_scene(path, trajectory, scene)
    world = scene.world
    nu = world.model.nu
    jumps = set(int(j) for j in trajectory.jumps)
    variations = _recorded_variations(path, trajectory, jumps)
    _apply_viewing(path, trajectory, scene)
    end_of = {int(e): k for k, e in enumerate(trajectory.primitive_end)}
    film = _film(scene, trajectory, video, width, height, camera, raw_fps)
    max_error, diverged, states = 0.0, None, []
    def vary(step: int) -> None:
        try:
            scene.set_variation(variations[step])
        except ValueError as err:
            raise TrajectoryError(f"{path}: variation at step {step}: {err}") from None

    if 0 in variations:
        vary(0)
    world.set_state(trajectory.observations[0])
    if film is not None:
        film.lead_in(scene.physics)
    completed = False
    try:
        for t in range(len(trajectory.actions)):
            if t in variations and t:
                vary(t)
            if t in jumps:
                world.set_state(trajectory.observations[t])
            world.data.ctrl[:] = trajectory.actions[t, :nu]
            world.data.mocap_pos[:] = trajectory.actions[t, nu:].reshape(-1, 3)
            if t not in jumps:
                max_error = max(max_error, float(np.max(np.abs(world.get_state() - trajectory.observations[t]))))
            if film is not None:
                film.at(t)
            world.step(film.control_step if film is not None else None)
            k = end_of.get(t + 1)
            if k is not None:
                label, mismatch = _read_primitive_end(scene, trajectory, k, t)
                states.append(label)
                if mismatch is not None and diverged is None:
                    diverged = mismatch
                    break
        completed = True
    except PhysicsFault as fault:  # states no honest recording holds (edited or corrupt file)
        k = max(int(np.searchsorted(trajectory.primitive_start, t, side="right")) - 1, 0)
        raise TrajectoryError(f"{path}: primitive {k}, step {t}: the recorded states make the physics "
                              f"diverge ({fault.warning})") from None
    finally:
        if film is not None:
            film.close(ok=completed and diverged is None)  # no partial video on any failure
    return ReplayResult(trajectory.n_primitives, len(trajectory.actions), max_error, diverged, states,
                        _games(trajectory, labels, actions, states))


def _games(trajectory, labels, actions, states: list[str]) -> list[dict]:
    """The replay game by game (a game's primitives share their ``primitive_game``)."""
    games: list[dict] = []
    for k, read in enumerate(states):
        number = int(trajectory.primitive_game[k])
        if not games or games[-1]["game"] != number:
            games.append({"game": number, "start": labels[int(trajectory.primitive_state[k])], "actions": [],
                          "states": []})
        games[-1]["actions"].append(actions[int(trajectory.primitive_action[k])])
        games[-1]["states"].append(read)
    return games


class _ReplayFilm:
    def __init__(self, scene, trajectory, video, width, height, camera):
        from lor_sim.experiments.episodes.film import FilmObserver, video_stride
        from lor_sim.render.camera import OffscreenRenderer
        from lor_sim.render.video import VideoWriter

        self.trajectory, self.game = trajectory, scene.game
        stride, fps = video_stride(scene.control_timestep)
        self.renderer = OffscreenRenderer(scene.physics, width, height, camera=camera, shadow_size=1024)
        self.writer = VideoWriter(video, fps)
        phase = trajectory.meta["phase"] if trajectory.meta["phase"] in ("demonstration", "imitation") else "demonstration"
        self.observer = FilmObserver(self.renderer, self.writer, stride, phase,
                                     {name: m.steps for name, m in scene.world.motions.items()})
        self.starts = {int(s): k for k, s in enumerate(trajectory.primitive_start)}

    def lead_in(self, physics) -> None:
        pass

    def at(self, t: int) -> None:
        k = self.starts.get(t)
        if k is not None:
            tr = self.trajectory
            self.observer.begin(int(tr.primitive_game[k]), 0, self.game.states[int(tr.primitive_state[k])],
                                self.game.actions[int(tr.primitive_action[k])], float(tr.rewards[: t].sum()))

    def control_step(self, physics) -> None:
        self.observer.control_step(physics)

    def close(self, ok: bool) -> None:
        try:
            if ok:
                self.writer.close()
            else:
                self.writer.abort()
        finally:
            self.renderer.close()


class _CameraFilm(_ReplayFilm):
    """The replay as the bare camera records it (no captions), at about ``fps``."""

    def __init__(self, scene, trajectory, video, width, height, camera, fps):
        from lor_sim.experiments.episodes.camera import CAMERA_RENDER, VIDEO_CRF, CameraObserver
        from lor_sim.experiments.episodes.film import video_stride
        from lor_sim.render.camera import OffscreenRenderer
        from lor_sim.render.video import VideoWriter

        stride, self.fps = video_stride(scene.control_timestep, fps)
        self.renderer = OffscreenRenderer(scene.physics, width, height, camera=camera, **CAMERA_RENDER)
        self.writer = VideoWriter(video, self.fps, crf=VIDEO_CRF)
        self.observer = CameraObserver(self.renderer, self.writer.append, stride)

    def lead_in(self, physics) -> None:
        from lor_sim.experiments.episodes.camera import lead_in_frames

        self.observer.lead_in(physics, lead_in_frames(self.fps))

    def at(self, t: int) -> None:
        pass


def _film(scene, trajectory, video, width, height, camera, raw_fps=None):
    if video is None:
        return None
    if raw_fps is not None:
        return _CameraFilm(scene, trajectory, video, width, height, camera, raw_fps)
    return _ReplayFilm(scene, trajectory, video, width, height, camera)
