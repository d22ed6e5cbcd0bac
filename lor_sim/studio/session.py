"""What the studio does, without the web: a person demonstrates on the robot, a method learns,
the robot imitates.

A :class:`StudioSession` owns one robot scene (``RecyclingScene`` of a physics
:class:`~lor_sim.experiments.core.world.WorldSpec`) and runs every request on it, one at a
time, on the caller's thread (the server's worker).  It reports what happens through
``emit(type, **fields)`` -- the server's messages -- and returns each result as a dict.

* **Demonstrate**: :meth:`new_game` arranges a start (chosen, or a random non-empty one from
  the session's Generator; the first primitive of a session may also start from the table as
  the session arranged it) and begins a demonstration, recorded from its first control step
  (:class:`~lor_sim.experiments.episodes.play.TrajectoryRecorder`).  :meth:`act` runs one
  primitive physically -- the game's state is read off the physics after it -- and appends
  ``x, a, r(x), y`` to the demonstration; a primitive always runs to its end, so the
  demonstration holds whole primitives only.  A physics fault is recorded as the robot
  records it elsewhere: the step is marked and the game restarts.
* **Save** (:meth:`save`): the demonstration as any of the four kinds (``"expert":
  "person"``), its recording (``.npz``, replayable with ``lor-sim replay``) and, if asked,
  its camera video (the recording replayed through the scene camera); every file atomic.
* **Learn** (:meth:`learn`): any registered method from the person's demonstration or a
  scripted expert's (played on a separate copy of the robot); the policy with, per state,
  the optimal actions and what the person did there.
* **Imitate** (:meth:`imitate`): each learnt policy plays from the same start (the scene
  reseeded, so the placement and the physics are the same for each), paced like the
  demonstration; ``pause``/``play``/``step`` from another thread.  Imitation ends the
  demonstration (the scene is no longer where the person left it): a new game begins
  the next one.
* **Watch** (:meth:`watch`): the recording filmed by the scene camera and read back by the
  camera-based watcher (:mod:`lor_sim.experiments.perception.watching`), beside what was done.
"""

from __future__ import annotations

import copy
import tempfile
import threading
import time
from pathlib import Path
from typing import Callable

import numpy as np

from lor_sim.experiments.core.world import WorldSpec
from lor_sim.studio.protocol import plain
from lor_sim.studio.view import Pacer
from lor_sim.io import prepare_folder

IMITATION_STEPS = 10
"""An imitated game stops after this many primitives if the table is not cleared."""
EXPERT_STEPS = 40
"""Primitives a scripted expert plays on the robot for the Learn panel."""
WATCH_FPS = 5
"""Frame rate the Watch view films the demonstration at (``perception-eval`` reads 4)."""
SOURCES_PERSON = "person"


class StudioError(ValueError):
    """A request the session cannot carry out now; the text says why."""


class StudioSession:
    """The studio's robot, demonstration, learnt policies and imitations (module docstring).

    Args:
      seed: seeds the scene (placement jitter, restarts, randomised games) and the learners.
      jitter, randomize, slots: the robot's world (:class:`WorldSpec`): its table of ``slots``
        plays ``Game(slots=slots)``, the paper's game for two.
      out: folder the saved demonstrations go to.
      speed: physics speed against the wall clock (1: real time; 0: as fast as it goes).
      view: a :class:`~lor_sim.studio.view.LiveView` (or anything with ``push(model, data,
        force)``) shown after each control step; ``None``: no view.
      stream: a :class:`~lor_sim.studio.view.CameraStream` (or anything with ``step(data, dt)``
        and ``now(data)``): the page's camera view; ``None``: none.
      emit: ``emit(type, **fields)``, called for every event.
    """

    def __init__(self, seed: int = 0, jitter: float | None = None, randomize: bool = False, slots: int = 2,
                 out="studio",
                 speed: float = 1.0, view=None, stream=None, emit: Callable | None = None):
        self.seed = int(seed)
        self.world = WorldSpec("physics", jitter=jitter, randomize=randomize, slots=slots)
        self.scene = self.world.scene(np.random.SeedSequence([self.seed, 0]))
        self.game = self.scene.game
        self.rewards = self.game.reward_vector()
        self.out = Path(out)
        self.view, self.stream = view, stream
        self.emit = emit or (lambda message_type, /, **fields: None)
        self.pacer = Pacer(self.scene.control_timestep, float(speed))
        self.steps: list[dict] = []
        self.start: str | None = None
        self.recorder = None
        self._closed = None
        self.demo_open = False
        self.games = 0
        self.learnt: dict[str, dict] = {}
        self.imitations = 0
        self.saved = 0
        self.paused = threading.Event()
        self.step_once = threading.Event()
        self.ending = threading.Event()
        """Set: the imitation running ends after its primitive (cleared when the next one starts)."""
        self.closing = threading.Event()
        """Set: the session shuts down; never cleared, so a shutdown just before an imitation is kept."""
        self._experts: dict[str, object] = {}

    # -- the live view and the clock ----------------------------------------------------
    def _show(self, force: bool = False) -> None:
        world = self.scene.world
        if self.view is not None:
            self.view.push(world.model, world.data, force)
        if force and self.stream is not None:
            self.stream.now(world.data)

    def _control_step(self, on_first: Callable | None):
        first = [on_first]

        def callback(physics):
            if first[0] is not None:
                first[0]()
                first[0] = None
            self._show()
            if self.stream is not None:
                dt = self.scene.control_timestep
                self.stream.step(self.scene.world.data, dt, late=self.pacer.behind() > dt)
            self.pacer()

        return callback

    def refresh(self) -> None:
        """Shows the scene as it is now (a frame to every tab); on the worker's thread."""
        self._show(force=True)

    # -- Demonstrate --------------------------------------------------------------------
    def new_game(self, state: str | None = None) -> dict:
        """Arranges ``state`` (a random non-empty state if ``None``) and begins a demonstration."""
        self._close_recorder()
        label = self.scene.random_state_label() if state is None else state
        self.game.state_index(label)  # KeyError for a label of another game
        label, faults = self.scene.arrange_or_restart(label)
        self._show(force=True)
        return self._begin(label, state, faults)

    def _begin(self, label: str, asked: str | None, faults=()) -> dict:
        from lor_sim.experiments.episodes.play import TrajectoryRecorder

        self.games += 1
        self.steps, self.start, self.demo_open, self._closed = [], label, True, None
        self.recorder = TrajectoryRecorder(self.scene, self.seed, "person").__enter__()
        event = {"state": label, "game": self.games, "asked": asked, "faults": [f.as_dict() for f in faults]}
        self.emit("new_game", **event)
        return event

    def act(self, action: str, received: float | None = None) -> dict:
        """One primitive of the person's demonstration, run to its end; its step.  The first
        primitive of a session begins a demonstration from the table as the studio arranged it."""
        if not self.demo_open and self.games == 0:
            self._begin(self.scene.label, None)
        if not self.demo_open:
            raise StudioError("no demonstration is open: start a new game first" if self._closed is None else
                              "the demonstration ended when the robot imitated: start a new game to demonstrate")
        received = time.perf_counter() if received is None else received
        step = self._primitive(action, received, who="person", observers=(self.recorder,))
        self.steps.append(step)
        self.emit("primitive_done", **step, demonstration_steps=len(self.steps))
        return step

    def _primitive(self, action: str, received: float, who: str, observers=()) -> dict:
        game, scene = self.game, self.scene
        before = scene.label
        x, a = game.state_index(before), game.action_index(action)
        r = float(self.rewards[x])
        for obs in observers:
            obs.begin(self.games, len(self.steps), before, action, 0.0)
        started = {}

        def on_first():
            started["t"] = time.perf_counter()
            self.emit("primitive_started", action=action, state=before, by=who,
                      latency_ms=round(1e3 * (started["t"] - received), 2))

        t0 = time.perf_counter()
        self.pacer.start()
        try:
            label, faults = scene.step_or_restart(a, self._control_step(on_first),
                                                  before_restart=lambda _: [o.end(None) for o in observers])
        finally:
            self.pacer.stop()
        wall = time.perf_counter() - t0
        self._show(force=True)
        if not faults:
            for obs in observers:
                obs.end(label)
        step = {"x": before, "a": action, "r": r, "y": label if not faults else before, "fault": None,
                "wall_s": round(wall, 3), "latency_ms": None if "t" not in started else
                round(1e3 * (started["t"] - received), 2)}
        if faults:
            step["fault"] = str(faults[0].warning)
            step["restarted_to"] = label
        return step

    def _close_recorder(self) -> None:
        if self.recorder is not None:
            self.recorder.__exit__(None, None, None)
            self._closed = self.recorder.recording
        self.recorder, self.demo_open = None, False

    def demonstration(self, kind: str = "transition-rewards"):
        """The person's demonstration so far as a :class:`Demonstration` of ``kind``."""
        from lor_sim.lor.demonstration import from_transitions

        good = [s for s in self.steps if s["fault"] is None]
        if not good:
            raise StudioError("the demonstration has no primitive yet: press an action first")
        game = self.game
        x = [game.state_index(s["x"]) for s in good]
        a = [game.action_index(s["a"]) for s in good]
        y = [game.state_index(s["y"]) for s in good]
        extra = {"jitter_m": self.world.placement_jitter, "randomize": self.world.randomize, "start": self.start,
                 "faults": sum(s["fault"] is not None for s in self.steps)}
        return from_transitions(kind, x, a, [s["r"] for s in good], y, "person", "physics", self.seed, extra,
                                task=game)

    def _recording(self):
        """A copy of the recording so far, closed as the recorder closes it."""
        if self.recorder is None:
            if self._closed is None:
                raise StudioError("there is no recording: start a new game and demonstrate first")
            return self._closed
        recording = copy.deepcopy(self.recorder.recording)
        recording.observations.append(self.scene.world.get_state())
        recording.jumps = list(self.recorder.jumps)
        return recording

    # -- Save ---------------------------------------------------------------------------
    def save(self, kind: str, name: str | None = None, video: bool = False) -> dict:
        """Writes ``NAME.json`` (the demonstration as ``kind``), ``NAME.npz`` and, with ``video``,
        ``NAME.mp4`` into ``out``; a file is written whole or not at all, and none is overwritten
        (without ``name``: ``person-SEED-NNN``, the next number free)."""
        from lor_sim.lor.demonstration import save_demonstration
        from lor_sim.recording import save_recording

        demo = self.demonstration(kind)
        recording = self._recording()

        def files(name: str) -> dict[str, Path]:
            paths = {"demonstration": self.out / f"{name}.json", "recording": self.out / f"{name}.npz"}
            return {**paths, "video": self.out / f"{name}.mp4"} if video else paths

        if name is None:
            number = 1
            while any(p.exists() for p in files(f"person-{self.seed}-{number:03d}").values()):
                number += 1
            name = f"person-{self.seed}-{number:03d}"
        paths = files(name)
        taken = [str(p) for p in paths.values() if p.exists()]
        if taken:
            raise StudioError(f"{', '.join(taken)} exists already: choose another name (nothing is overwritten)")
        prepare_folder(self.out)
        if video:
            self._film(recording, paths["video"], fps=None)
            demo.extra["video"] = {"path": str(paths["video"]), "camera": "front"}
        save_recording(recording, paths["recording"])
        demo.extra["recording"] = str(paths["recording"])
        save_demonstration(demo, paths["demonstration"])
        self.saved += 1
        event = {"kind": kind, "steps": len(demo), "files": {k: str(v) for k, v in paths.items()}}
        self.emit("saved", **event)
        return event

    def _film(self, recording, video: Path, fps: float | None) -> dict:
        """The recording replayed through the scene camera into ``video`` (checked: the replay
        must reproduce every state)."""
        from lor_sim.experiments.episodes.camera import CAMERA_FPS
        from lor_sim.experiments.episodes.replay import replay
        from lor_sim.recording import save_recording

        with tempfile.TemporaryDirectory() as tmp:
            path = save_recording(recording, Path(tmp) / "demonstration.npz")
            result = replay(path, video, camera="front", raw_fps=fps or CAMERA_FPS)
        if result.diverged_at is not None:
            raise StudioError(f"the recording did not replay: {result.diverged_at}")
        return {"primitives": result.primitives}

    # -- Learn --------------------------------------------------------------------------
    def learn(self, method: str, source: str = SOURCES_PERSON, alpha: float | None = None,
              reward: str | None = None) -> dict:
        """``method`` learns from the person's demonstration or a scripted expert's; the policy table."""
        from lor_sim.lor import methods
        from lor_sim.lor.experts import true_optimal_actions
        from lor_sim.lor.registry import method as registered

        entry = registered(method)
        demo = None
        if entry.demo_kind is not None:
            demo = self.demonstration() if source == SOURCES_PERSON else self._expert_demonstration(source)
        t0 = time.perf_counter()
        if entry.base == "4.2.2" and (alpha is not None or reward is not None):
            report = methods.learn(method, demo.as_kind("transitions"), self.seed, alpha=alpha, reward=reward)
            policy, info = report.policy, {k: v for k, v in report.to_json().items() if k != "policy"}
        else:
            policy, info = methods.learn_policy(method, demo, self.seed, task=self.game)
        seconds = time.perf_counter() - t0
        game, optimal = self.game, true_optimal_actions(task=self.game)
        did: dict[str, list[str]] = {}
        for s in self.steps:
            if s["fault"] is None and source == SOURCES_PERSON:
                did.setdefault(s["x"], []).append(s["a"])
        table = [{"state": game.states[x], "action": game.actions[int(policy[x])],
                  "optimal": [game.actions[a] for a in np.flatnonzero(optimal[x])],
                  "is_optimal": bool(optimal[x, int(policy[x])]), "person": sorted(set(did.get(game.states[x], [])))}
                 for x in range(game.n_states)]
        result = {"method": method, "name": entry.name, "behaviour": entry.behaviour, "source": source,
                  "uses_demo_as": entry.uses_demo_as, "knows": list(entry.knows), "why": entry.why,
                  "demonstration_steps": 0 if demo is None else len(demo), "alpha": alpha, "reward": reward or
                  (entry.reward if entry.base == "4.2.2" else None), "policy": table,
                  "optimal_states": sum(row["is_optimal"] for row in table), "states": game.n_states,
                  "seconds": round(seconds, 3), "info": plain(info)}
        self.learnt[method] = {"policy": np.asarray(policy, int), "result": result}
        self.emit("learnt", **result)
        return result

    def _expert_demonstration(self, expert: str):
        from lor_sim.experiments.episodes.record import record_physics_demonstration
        from lor_sim.lor.experts import DEFAULT_SUBOPTIMAL_PROB

        if expert not in self._experts:
            self.emit("progress", job="learn", message=f"the {expert} expert plays {EXPERT_STEPS} primitives "
                                                         "on a copy of the robot")
            demo, _ = record_physics_demonstration(expert, "transition-rewards", self.seed, EXPERT_STEPS,
                                                   DEFAULT_SUBOPTIMAL_PROB, progress=False, world=self.world)
            self._experts[expert] = demo
        return self._experts[expert]

    # -- Imitate ------------------------------------------------------------------------
    def imitate(self, methods: list[str] | None = None, start: str | None = None, mode: str = "play") -> dict:
        """Each learnt policy in ``methods`` plays one game from the same ``start``."""
        methods = list(methods or self.learnt)
        missing = [m for m in methods if m not in self.learnt]
        if not methods or missing:
            raise StudioError(f"learn {', '.join(missing) if missing else 'a method'} first, then imitate")
        if self.closing.is_set():
            raise StudioError("the studio is shutting down")
        self._close_recorder()
        self.imitations += 1
        start = start or self.game.states[self.game.non_empty_states[
            int(np.random.default_rng([self.seed, 2, self.imitations]).integers(len(self.game.non_empty_states)))]]
        self.game.state_index(start)
        if mode == "step":
            self.paused.set()  # a pause that came while the imitation waited its turn is kept either way
        self.ending.clear()
        runs = []
        try:
            for method in methods:
                runs.append(self._imitate_one(method, start))
                if self._halted():
                    break
        finally:
            self.paused.clear()
            self.step_once.clear()
        person = {s["x"]: s["a"] for s in self.steps if s["fault"] is None}
        for run in runs:
            seen = [step for step in run["steps"] if step["x"] in person]
            run["same_as_person"] = sum(person[step["x"]] == step["a"] for step in seen)
            run["person_states_visited"] = len(seen)
        result = {"start": start, "runs": runs}
        self.emit("imitation_done", **result)
        return result

    def _imitate_one(self, method: str, start: str) -> dict:
        policy = self.learnt[method]["policy"]
        self.scene.seed(np.random.SeedSequence([self.seed, 3, self.imitations]))
        label, _ = self.scene.arrange_or_restart(start)
        self._show(force=True)
        self.emit("imitation_started", method=method, start=label)
        steps = []
        while len(steps) < IMITATION_STEPS and label != self.game.empty_table and not self._halted():
            if not self._wait_turn():
                break
            action = self.game.actions[int(policy[self.game.state_index(label)])]
            step = self._primitive(action, time.perf_counter(), who=method)
            steps.append(step)
            label = step.get("restarted_to") or step["y"]
            self.emit("imitation_step", method=method, **step, index=len(steps))
            if step["fault"] is not None:
                break
        return {"method": method, "behaviour": self.learnt[method]["result"]["behaviour"], "steps": steps,
                "cleared": label == self.game.empty_table, "primitives": len(steps)}

    def _halted(self) -> bool:
        return self.ending.is_set() or self.closing.is_set()

    def _wait_turn(self) -> bool:
        """Blocks while paused until ``play`` or ``step``; ``False`` when the imitation ends or the
        session shuts down."""
        while self.paused.is_set() and not self.step_once.is_set():
            if self.closing.wait(0.05) or self.ending.is_set():
                return False
        self.step_once.clear()
        return not self._halted()

    def pause(self) -> None:
        self.paused.set()

    def play(self) -> None:
        self.paused.clear()

    def step(self) -> None:
        self.step_once.set()

    def end_imitation(self) -> None:
        """The imitation running ends after its primitive (the session goes on)."""
        self.ending.set()

    def stop(self) -> None:
        """The session shuts down: any imitation ends, and none starts after."""
        self.closing.set()

    # -- Watch --------------------------------------------------------------------------
    def watch(self) -> dict:
        """The demonstration filmed by the scene camera, read back by the watcher, beside what was done."""
        from lor_sim.experiments.perception.watching import watch_video

        recording = self._recording()
        good = [s for s in self.steps if s["fault"] is None]
        if not good or len(good) != len(self.steps):
            raise StudioError("watch needs a demonstration of at least one primitive and no fault")
        with tempfile.TemporaryDirectory() as tmp:
            video = Path(tmp) / "camera.mp4"
            self.emit("progress", job="watch", message="filming the demonstration with the scene camera")
            self._film(recording, video, fps=WATCH_FPS)
            self.emit("progress", job="watch", message="the watcher reads the video")
            report = watch_video(str(video), kind="transitions", out=None, json_path=None, progress=False,
                                 slots=self.game.slots)
        done_states = [self.steps[0]["x"]] + [s["y"] for s in self.steps]
        done_actions = [s["a"] for s in self.steps]
        seen_states, seen_actions = report["states_seen"], report["actions_seen"]
        rows = []
        for i in range(max(len(done_states), len(seen_states))):
            rows.append({"done_x": _at(done_states, i), "seen_x": _at(seen_states, i),
                         "done_a": _at(done_actions, i), "seen_a": _at(seen_actions, i)})
        result = {"rows": rows, "states_right": sum(r["done_x"] == r["seen_x"] for r in rows),
                  "actions_right": sum(r["done_a"] is not None and r["done_a"] == r["seen_a"] for r in rows),
                  "states": len(done_states), "actions": len(done_actions),
                  "unknown_states": report["unknown_states"], "unknown_actions": report["unknown_actions"],
                  "frames": report["video"]["frames"], "fps": report["video"]["fps"]}
        self.emit("watched", **result)
        return result

    # -- status -------------------------------------------------------------------------
    def status(self) -> dict:
        return {"state": self.scene.label, "start": self.start, "demonstration": list(self.steps),
                "demonstrating": self.demo_open, "learnt": sorted(self.learnt), "games": self.games,
                "paused": self.paused.is_set(), "pace": self.pacer.stats.to_dict()}

    def close(self) -> None:
        """Ends the session; the camera stream's renderer is closed (call on the worker's thread)."""
        self.stop()
        self._close_recorder()
        if self.stream is not None and hasattr(self.stream, "close"):
            self.stream.close()


def _at(items: list, i: int):
    return items[i] if i < len(items) else None


__all__ = ["EXPERT_STEPS", "IMITATION_STEPS", "StudioError", "StudioSession", "WATCH_FPS"]
