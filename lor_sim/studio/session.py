"""What the studio does, without the web: a person demonstrates on the robot, a method learns,
the robot imitates.

A :class:`StudioSession` owns one robot scene (``RecyclingScene`` of a physics
:class:`~lor_sim.experiments.core.world.WorldSpec`) and runs every request on it, one at a
time, on the caller's thread (the server's worker).  It reports what happens through
``emit(type, **fields)`` -- the server's messages -- and returns each result as a dict.

* **Demonstrate**: the demonstration is many games (:mod:`lor_sim.studio.demonstration`).
  :meth:`new_game` arranges a start (chosen, or a random non-empty one from the session's
  Generator) and adds a game; :meth:`act` runs one primitive physically -- the game's state is
  read off the physics after it -- and appends ``x, a, r(x), y`` to the open game (with no game
  open, the first primitive begins one from the table as it stands); a primitive always runs
  to its end, so the demonstration holds whole primitives only.  A primitive from the empty
  table restarts the game and a physics fault is marked and restarts it: the next game begins
  where the robot placed the objects.  :meth:`undo` takes the open game's last primitive away
  (the robot set back), :meth:`clear` begins an empty demonstration.
* **Save** (:meth:`save`): the demonstration as any of the four kinds (``"expert":
  "person"``, version 2 with its games when it has several), its recording (``.npz``, every
  game, replayable with ``lor-sim replay``) and, if asked, its camera video; every file atomic,
  the paths inside relative to the file.
* **Open** (:meth:`open`): any demonstration file becomes the demonstration; with its recording,
  :meth:`replay` plays it again on the table, primitive by primitive (``step``/``play``).
* **Learn** (:meth:`learn`): any registered method from the person's demonstration or a
  scripted expert's (played on a separate copy of the robot); the policy with, per state,
  the optimal actions and what the person did there.
* **Imitate** (:meth:`imitate`): each learnt policy plays from every start the demonstration has
  (or one given), the scene reseeded per start so that the placement and the physics are the
  same for every method, paced like the demonstration; ``pause``/``play``/``step`` from another
  thread.  It ends with one table (:func:`~lor_sim.studio.comparison.compare_runs`): per start,
  each method's actions, whether it cleared, and whether it chose the person's action where the
  person acted; the words say which method copied the person's way and where they differ.
* **Watch** (:meth:`watch`): the recording filmed by the scene camera and read back by the
  camera-based watcher (:mod:`lor_sim.experiments.perception.watching`), frame by frame beside
  what was done; the film's frames are kept for the page to step through.
"""

from __future__ import annotations

import tempfile
import threading
import time
from pathlib import Path
from typing import Callable

import numpy as np

from lor_sim.experiments.core.world import WorldSpec
from lor_sim.io import prepare_folder
from lor_sim.studio.demonstration import PersonDemonstration, StudioError
from lor_sim.studio.protocol import plain
from lor_sim.studio.view import Pacer

IMITATION_STEPS = 10
"""An imitated game stops after this many primitives if the table is not cleared."""
EXPERT_STEPS = 40
"""Primitives a scripted expert plays on the robot for the Learn panel."""
WATCH_FPS = 5
"""Frame rate the Watch view films the demonstration at (``perception-eval`` reads 4)."""
SOURCES_PERSON = "person"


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
        self.demo = PersonDemonstration(self.scene, self.seed)
        self.learnt: dict[str, dict] = {}
        self.imitations = 0
        self.saved = 0
        self.watched = 0
        self.watch_frames: list[bytes] = []
        """The last film the watcher read, frame by frame (JPEG), for the page."""
        self.paused = threading.Event()
        self.step_once = threading.Event()
        self.ending = threading.Event()
        """Set: the imitation or replay running ends after its primitive (cleared when the next starts)."""
        self.closing = threading.Event()
        """Set: the session shuts down; never cleared, so a shutdown just before an imitation is kept."""
        self._experts: dict[str, object] = {}

    @property
    def steps(self) -> list[dict]:
        """Every primitive of the demonstration, game after game."""
        return self.demo.steps

    @property
    def start(self) -> str | None:
        return self.demo.start

    @property
    def games(self) -> int:
        """Games begun in the session."""
        return self.demo.numbers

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

    def camera(self, name: str) -> dict:
        """The page's view from the scene camera ``name`` from now on."""
        from lor_sim.render.camera import camera_names

        cameras = [c for c in camera_names(self.scene.world.model) if not c.startswith("#")]
        if name not in cameras:
            raise StudioError(f"unknown camera {name!r}; the scene's cameras are {', '.join(cameras)}")
        if self.stream is not None and hasattr(self.stream, "set_camera"):
            self.stream.set_camera(name)
        self._show(force=True)
        self.emit("camera", camera=name, cameras=cameras)
        return {"camera": name}

    # -- Demonstrate --------------------------------------------------------------------
    def new_game(self, state: str | None = None) -> dict:
        """Arranges ``state`` (a random non-empty state if ``None``) and adds a game to the demonstration."""
        self.demo.check_open_to_play()
        label = self.scene.random_state_label() if state is None else state
        self.game.state_index(label)  # KeyError for a label of another game
        self.demo.pause()
        label, faults = self.scene.arrange_or_restart(label)
        self._show(force=True)
        return self._begin(label, state, faults)

    def _begin(self, label: str, asked: str | None, faults=()) -> dict:
        game = self.demo.begin(label)
        event = {"state": label, "game": game["game"], "asked": asked, "faults": [f.as_dict() for f in faults],
                 "games": self.demo.summary()}
        self.emit("new_game", **event)
        return event

    def act(self, action: str, received: float | None = None) -> dict:
        """One primitive of the person's demonstration, run to its end; its step.  With no game
        open, the primitive begins one from the table as it stands."""
        self.demo.check_open_to_play()
        if not self.demo.open:
            if self.scene.label is None:
                raise StudioError("the table's state is not known: start a new game")
            self._begin(self.scene.label, None)
        received = time.perf_counter() if received is None else received
        step = self._primitive(action, received, who="person", observers=(self.demo.recorder,))
        self.demo.add(step)
        self.emit("primitive_done", **step, game=self.demo.games[-1]["game"], demonstration_steps=len(self.steps))
        if step["fault"] is not None or step["x"] == self.game.empty_table:
            self._begin(step.get("restarted_to") or step["y"], None)  # the game restarted: the next begins there
        return step

    def undo(self) -> dict:
        """The open game's last primitive taken out of the demonstration and its recording; the robot
        set back to where it began."""
        step = self.demo.undo()
        self._show(force=True)
        event = {"undone": step, "state": self.scene.label, "games": self.demo.summary()}
        self.emit("undone", **event)
        return event

    def clear(self) -> dict:
        """An empty demonstration (the page asks before it throws steps away)."""
        thrown = self.demo.clear()
        self.emit("cleared", thrown=thrown)
        return {"thrown": thrown}

    def _primitive(self, action: str, received: float, who: str, observers=()) -> dict:
        game, scene = self.game, self.scene
        before = scene.label
        x, a = game.state_index(before), game.action_index(action)
        r = float(self.rewards[x])
        number = self.demo.games[-1]["game"] if self.demo.games else 0
        for obs in observers:
            obs.begin(number, len(self.steps), before, action, 0.0)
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

    def demonstration(self, kind: str = "transition-rewards"):
        """The person's demonstration so far as a :class:`Demonstration` of ``kind``."""
        return self.demo.demonstration(kind, self.world, {"start": self.demo.games[0]["start"]}
                                       if self.demo.games else None)

    # -- Save and open ------------------------------------------------------------------
    def save(self, kind: str, name: str | None = None, video: bool = False) -> dict:
        """Writes ``NAME.json`` (the demonstration as ``kind``), ``NAME.npz`` and, with ``video``,
        ``NAME.mp4`` into ``out``; a file is written whole or not at all, and none is overwritten
        (without ``name``: ``person-SEED-NNN``, the next number free).  A demonstration opened from
        a file without a recording is saved without one."""
        from lor_sim.lor.demonstration import save_demonstration
        from lor_sim.recording import save_recording

        demo = self.demonstration(kind)
        recording = self.demo.recording()
        if video and recording is None:
            raise StudioError("the demonstration has no recording of every game (it was opened from a file "
                              "without one): save it without the camera video")

        def files(name: str) -> dict[str, Path]:
            paths = {"demonstration": self.out / f"{name}.json"}
            if recording is not None:
                paths["recording"] = self.out / f"{name}.npz"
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
        if recording is not None:
            save_recording(recording, paths["recording"])
            demo.extra["recording"] = str(paths["recording"])
        save_demonstration(demo, paths["demonstration"])
        self.saved += 1
        event = {"kind": kind, "steps": len(demo), "games": len(demo.game_spans()),
                 "files": {k: str(v) for k, v in paths.items()}}
        self.emit("saved", **event)
        return event

    def files(self) -> list[dict]:
        """The demonstration files in the output folder (what Open lists), newest first."""
        from lor_sim.lor.demonstration import DemonstrationError, load_demonstration

        found = []
        for path in sorted(self.out.glob("*.json"), key=lambda p: (-p.stat().st_mtime, p.name)) \
                if self.out.is_dir() else []:
            try:
                demo = load_demonstration(path, task=self.game)
            except (DemonstrationError, ValueError):
                continue  # a results file or another table's
            if demo.task.game is None or demo.game.slots != self.game.slots:
                continue
            found.append({"name": path.name, "kind": demo.kind, "expert": demo.expert, "world": demo.world,
                          "steps": len(demo), "games": len(demo.game_spans()),
                          "recording": bool(demo.extra.get("recording"))})
        return found

    def open(self, path) -> dict:
        """The demonstration file ``path`` becomes the demonstration: listed, learnt from, imitated;
        with its recording, :meth:`replay` plays it.  A bare file name is the output folder's file of
        that name when there is one."""
        from lor_sim.lor.demonstration import DemonstrationError

        target = Path(path)
        if len(target.parts) == 1 and (self.out / target).is_file():
            target = self.out / target
        try:
            opened = self.demo.load(target)
        except DemonstrationError as err:
            raise StudioError(str(err)) from None
        self.learnt.clear()
        event = {**opened, "games_list": self.demo.summary(),
                 "demonstration": self.demo.listed()}
        self.emit("opened", **event)
        return event

    def replay(self, mode: str = "play") -> dict:
        """The opened demonstration's recording played again on the table from its controls, primitive
        by primitive (``mode="step"``: paused before each; :func:`~lor_sim.studio.replaying.replay_on_table`)."""
        from lor_sim.studio.replaying import replay_on_table

        if self.demo.trajectory is None:
            raise StudioError("open a demonstration with a recording first (Open lists them)")
        if self.closing.is_set():
            raise StudioError("the studio is shutting down")
        self.demo.pause()
        self._hold(mode)
        try:
            result = replay_on_table(self, self.demo.trajectory)
        finally:
            self.paused.clear()
            self.step_once.clear()
        self.emit("replay_done", **result)
        return result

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
            demo = self._persons() if source == SOURCES_PERSON else self._expert_demonstration(source)
        t0 = time.perf_counter()
        if entry.base == "4.2.2" and (alpha is not None or reward is not None):
            report = methods.learn(method, demo if demo.kind == "state-actions" else demo.as_kind("transitions"),
                                   self.seed, alpha=alpha, reward=reward)
            policy, info = report.policy, {k: v for k, v in report.to_json().items() if k != "policy"}
        else:
            policy, info = methods.learn_policy(method, demo, self.seed, task=self.game)
        seconds = time.perf_counter() - t0
        game, optimal = self.game, true_optimal_actions(task=self.game)
        did = self.demo.person_actions() if source == SOURCES_PERSON else {}
        table = [{"state": game.states[x], "action": game.actions[int(policy[x])],
                  "optimal": [game.actions[a] for a in np.flatnonzero(optimal[x])],
                  "is_optimal": bool(optimal[x, int(policy[x])]), "person": sorted(did.get(game.states[x], {}))}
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

    def _persons(self):
        """The person's demonstration in the richest kind it has (an opened one as it is)."""
        return self.demo.fixed if self.demo.fixed is not None else self.demonstration()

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
        """Each learnt policy in ``methods`` plays one game from ``start``, or from every start the
        demonstration has (a random one when it has none), one start after the other; the table
        per start and the words comparing the methods with the person."""
        from lor_sim.studio.comparison import compare_runs

        methods = list(methods or self.learnt)
        missing = [m for m in methods if m not in self.learnt]
        if not methods or missing:
            raise StudioError(f"learn {', '.join(missing) if missing else 'a method'} first, then imitate")
        if self.closing.is_set():
            raise StudioError("the studio is shutting down")
        self.demo.pause()
        self.imitations += 1
        starts = [start] if start else self.demo.starts() or [self.game.states[self.game.non_empty_states[
            int(np.random.default_rng([self.seed, 2, self.imitations]).integers(len(self.game.non_empty_states)))]]]
        for label in starts:
            self.game.state_index(label)
        self._hold(mode)
        runs = []
        try:
            for number, label in enumerate(starts):
                for method in methods:
                    runs.append(self._imitate_one(method, label, number))
                    if self._halted():
                        break
                if self._halted():
                    break
        finally:
            self.paused.clear()
            self.step_once.clear()
        person = self.demo.person_actions()
        optimal = _optimal(self.game)
        result = {"start": starts[0], "starts": starts, "runs": runs,
                  **compare_runs(runs, person, optimal, self.learnt, self.game)}
        self.emit("imitation_done", **result)
        return result

    def _hold(self, mode: str) -> None:
        """A run of primitives begins: ``step`` pauses it before the first; a pause that came while it
        waited its turn is kept either way."""
        if mode == "step":
            self.paused.set()
        self.ending.clear()

    def _imitate_one(self, method: str, start: str, number: int) -> dict:
        policy = self.learnt[method]["policy"]
        self.scene.seed(np.random.SeedSequence([self.seed, 3, self.imitations, number]))
        label, _ = self.scene.arrange_or_restart(start)
        self._show(force=True)
        self.emit("imitation_started", method=method, start=start, arranged=label)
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
        return {"method": method, "start": start, "behaviour": self.learnt[method]["result"]["behaviour"],
                "steps": steps, "cleared": label == self.game.empty_table, "primitives": len(steps)}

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
        """The demonstration filmed by the scene camera, read back by the watcher, beside what was
        done; the film's frames kept for the page (:attr:`watch_frames`), each with what the watcher
        read there."""
        from lor_sim.experiments.perception.watching import watch_video
        from lor_sim.studio.replaying import frame_reading, jpeg_frames, rest_states

        recording = self.demo.recording()
        good = [s for s in self.steps if s["fault"] is None]
        if recording is None or not good or len(good) != len(self.steps):
            raise StudioError("watch needs a recorded demonstration of at least one primitive and no fault")
        with tempfile.TemporaryDirectory() as tmp:
            video = Path(tmp) / "camera.mp4"
            self.emit("progress", job="watch", message="filming the demonstration with the scene camera")
            self._film(recording, video, fps=WATCH_FPS)
            self.emit("progress", job="watch", message="the watcher reads the video")
            report = watch_video(str(video), kind="transitions", out=None, json_path=None, progress=False,
                                 slots=self.game.slots)
            self.watch_frames = jpeg_frames(video)
        self.watched += 1
        done_states, done_actions = rest_states(self.steps), [s["a"] for s in self.steps]
        seen_states, seen_actions = report["states_seen"], report["actions_seen"]
        rows = []
        for i in range(max(len(done_states), len(seen_states))):
            rows.append({"done_x": _at(done_states, i), "seen_x": _at(seen_states, i),
                         "done_a": _at(done_actions, i), "seen_a": _at(seen_actions, i)})
        result = {"rows": rows, "states_right": sum(r["done_x"] == r["seen_x"] for r in rows),
                  "actions_right": sum(r["done_a"] is not None and r["done_a"] == r["seen_a"] for r in rows),
                  "states": len(done_states), "actions": len(done_actions),
                  "unknown_states": report["unknown_states"], "unknown_actions": report["unknown_actions"],
                  "frames": report["video"]["frames"], "fps": report["video"]["fps"],
                  "film": self.watched, "frames_kept": len(self.watch_frames),
                  "frame_reading": frame_reading(len(self.watch_frames), report["watch"]["motions"])}
        self.emit("watched", **result)
        return result

    # -- status -------------------------------------------------------------------------
    def status(self) -> dict:
        demo = self.demo
        return {"state": self.scene.label, "start": self.start,
                "demonstration": demo.listed(),
                "demonstration_games": demo.summary(), "demonstrating": demo.open,
                "opened": demo.opened, "replayable": demo.trajectory is not None,
                "learnt": sorted(self.learnt), "games": self.games,
                "camera": getattr(self.stream, "camera", None), "paused": self.paused.is_set(),
                "pace": self.pacer.stats.to_dict()}

    def close(self) -> None:
        """Ends the session; the camera stream's renderer is closed (call on the worker's thread)."""
        self.stop()
        self.demo.pause()
        if self.stream is not None and hasattr(self.stream, "close"):
            self.stream.close()


def _at(items: list, i: int):
    return items[i] if i < len(items) else None


def _optimal(game) -> np.ndarray:
    from lor_sim.lor.experts import true_optimal_actions

    return true_optimal_actions(task=game)


__all__ = ["EXPERT_STEPS", "IMITATION_STEPS", "StudioError", "StudioSession", "WATCH_FPS"]
