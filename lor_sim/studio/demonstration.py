"""The person's demonstration in the studio: many games, one continuous recording, undo, open.

A :class:`PersonDemonstration` holds the games a person has played on the robot since the
demonstration began (or was cleared, or opened from a file), each with the state it started
in and its primitives, and one :class:`~lor_sim.experiments.episodes.play.TrajectoryRecorder`
for all of them: it records while a game is open and is paused whenever something else moves
the robot (a new game's placement, an imitation, a replay), so that the saved ``.npz`` replays
every game in turn (``lor-sim replay`` lists them game by game).

A game ends at New game, or when a primitive from the empty table restarts the game (that
step closes the game that cleared the table, as on the symbolic table, and the next game
begins where the robot placed the objects), or at a physics fault (the step is marked; the
next game begins where the restart placed them).  Undo takes the last primitive of the open
game out of the demonstration and of the recording, and sets the robot back to the state it
began from.

A demonstration opened from a file of transitions (``transitions`` or ``transition-rewards``;
a scripted expert's, a watched film's, a person's) becomes the person's own: its games are
listed, a new game adds to it, and its recording, if it has one, goes on with the new games.
One of states or state-actions only (no actions, or no next states) is held as it is: learnt
from and imitated, not added to.
"""

from __future__ import annotations

import copy
from pathlib import Path



class StudioError(ValueError):
    """A request the studio cannot carry out now; the text says why."""


class PersonDemonstration:
    """The games, their steps and the recording (module docstring), on ``scene``."""

    def __init__(self, scene, seed: int):
        self.scene, self.seed, self.game = scene, int(seed), scene.game
        self.games: list[dict] = []
        """Each game: ``{"game": number, "start": label, "steps": [step, ...]}``, in play order."""
        self.open = False
        """Whether the last game takes more primitives."""
        self.recorder = None
        self.numbers = 0
        """Games begun in the studio (each game's number)."""
        self.opened: dict | None = None
        """The file the demonstration was opened from: its path, kind, expert and recording."""
        self.fixed = None
        """An opened demonstration of states or state-actions only, learnt from as it is."""
        self.unrecorded = False
        """Some game has no recording (opened from a file without one): none is saved."""
        self.trajectory = None
        """The opened file's recording (replayed on the table), if it has one."""

    # -- what it holds --------------------------------------------------------------------
    @property
    def steps(self) -> list[dict]:
        return [step for game in self.games for step in game["steps"]]

    @property
    def start(self) -> str | None:
        return self.games[-1]["start"] if self.games else None

    def starts(self) -> list[str]:
        """The different non-empty states its games started in, in order (the starts to imitate from)."""
        if self.fixed is not None:
            return list(dict.fromkeys(self.game.states[start] for _, start in self.fixed.game_spans()
                                      if start != self.game.empty_index))
        return list(dict.fromkeys(g["start"] for g in self.games if g["start"] != self.game.empty_table
                                  and any(s["fault"] is None for s in g["steps"])))

    def listed(self) -> list[dict]:
        """Every step, game after game, as the page lists them (an opened states or state-actions
        demonstration with what it has)."""
        if self.fixed is None:
            return self.steps
        game, demo, rows = self.game, self.fixed, []
        for number, (part, _) in enumerate(demo.game_spans(), 1):
            for i in range(len(demo.x))[part]:
                rows.append({"x": game.states[demo.x[i]], "a": None if demo.a[i] < 0 else game.actions[demo.a[i]],
                             "r": None, "y": None, "fault": None, "game": number})
        return rows

    def summary(self) -> list[dict]:
        """Per game: its number, start and primitives (for the page's table)."""
        if self.fixed is not None:
            return [{"game": number, "start": self.game.states[start], "steps": len(range(len(self.fixed.x))[part]),
                     "open": False} for number, (part, start) in enumerate(self.fixed.game_spans(), 1)]
        return [{"game": g["game"], "start": g["start"], "steps": len(g["steps"]),
                 "open": self.open and i == len(self.games) - 1} for i, g in enumerate(self.games)]

    def person_actions(self) -> dict[str, dict[str, int]]:
        """Per state the person acted in, how often they took each action there."""
        counts: dict[str, dict[str, int]] = {}
        for step in self.steps:
            if step["fault"] is None and step.get("a") is not None:
                per = counts.setdefault(step["x"], {})
                per[step["a"]] = per.get(step["a"], 0) + 1
        if self.fixed is not None and "a" in self.fixed.fields:
            for x, a in zip(self.fixed.x, self.fixed.a):
                per = counts.setdefault(self.game.states[x], {})
                per[self.game.actions[a]] = per.get(self.game.actions[a], 0) + 1
        return counts

    # -- games ----------------------------------------------------------------------------
    def check_open_to_play(self) -> None:
        if self.fixed is not None:
            raise StudioError(f"the demonstration opened is of {self.fixed.kind} only (no actions or no "
                                       "next states to add to): Clear to demonstrate a new one")

    def begin(self, label: str) -> dict:
        """A new game from ``label`` (the robot is there now); the recording goes on from here."""
        from lor_sim.experiments.episodes.play import TrajectoryRecorder

        self.check_open_to_play()
        if self.games and not self.games[-1]["steps"]:
            self.games.pop()  # a game begun and left without a primitive (New game after a restart)
        self.numbers += 1
        self.games.append({"game": self.numbers, "start": label, "steps": []})
        self.open = True
        if self.recorder is None:
            self.recorder = TrajectoryRecorder(self.scene, self.seed, "person").__enter__()
        else:
            self.recorder.resume()
        return self.games[-1]

    def pause(self) -> None:
        """Something else moves the robot: the open game ends and the recording waits."""
        self.open = False
        if self.recorder is not None and not self.recorder.paused:
            self.recorder.pause()

    def add(self, step: dict) -> None:
        """A primitive of the open game; one from the empty table, or a fault, ends the game (the
        caller begins the next where the robot is)."""
        self.games[-1]["steps"].append({**step, "game": self.games[-1]["game"]})

    def undo(self) -> dict:
        """Takes the open game's last primitive away, the robot set back to where it began; that step."""
        if not self.open or not self.games or not self.games[-1]["steps"]:
            where = f" (game {self.games[-1]['game']}, from {self.games[-1]['start']})" if self.games else ""
            raise StudioError(f"the open game{where} has no primitive to undo; the games before it are kept")
        scene = self.scene
        step = self.games[-1]["steps"].pop()

        def variation_at(factors: dict) -> None:
            if scene.randomize:
                scene.set_variation(scene.variation.from_dict(factors))

        state = self.recorder.undo(variation_at)
        scene.set_state(state)
        return step

    def clear(self) -> int:
        """An empty demonstration; the number of primitives thrown away."""
        thrown = len(self.steps) + (0 if self.fixed is None else len(self.fixed))
        if self.recorder is not None and not self.recorder.paused:
            self.recorder.pause()
        self.games, self.open, self.recorder = [], False, None
        self.opened, self.fixed, self.unrecorded, self.trajectory = None, None, False, None
        return thrown

    # -- as a demonstration ---------------------------------------------------------------
    def demonstration(self, kind: str, world, start_extra: dict | None = None):
        """The games so far as a :class:`~lor_sim.lor.demonstration.Demonstration` of ``kind``: the
        fault-free steps, each game where its first one lies."""
        from lor_sim.lor.demonstration import GameSpan, from_transitions

        if self.fixed is not None:
            return self.fixed.as_kind(kind)
        game = self.game
        x, a, r, y, spans = [], [], [], [], []
        for played in self.games:
            good = [s for s in played["steps"] if s["fault"] is None]
            if not good:
                continue
            spans.append(GameSpan(len(x), game.state_index(played["start"])))
            x += [game.state_index(s["x"]) for s in good]
            a += [game.action_index(s["a"]) for s in good]
            r += [s["r"] for s in good]
            y += [game.state_index(s["y"]) for s in good]
        if not x:
            raise StudioError("the demonstration has no primitive yet: press an action first")
        extra = {"jitter_m": world.placement_jitter, "randomize": world.randomize,
                 "faults": sum(s["fault"] is not None for s in self.steps), **(start_extra or {})}
        if self.opened is not None:
            extra["opened_from"] = {k: self.opened[k] for k in ("path", "expert", "kind")}
        return from_transitions(kind, x, a, r, y, "person", "physics", self.seed, extra, task=game,
                                games=tuple(spans) if len(spans) > 1 or spans[0].start != x[0] else ())

    def recording(self):
        """A copy of the recording so far, closed as a recorder closes one; ``None`` if some game has none."""
        if self.unrecorded or self.fixed is not None:
            return None
        if self.recorder is None:
            raise StudioError("there is no recording: start a new game and demonstrate first")
        if self.recorder.paused:
            return copy.deepcopy(self.recorder.recording)
        recording = copy.deepcopy(self.recorder.recording)
        recording.observations.append(self.scene.world.get_state())
        recording.jumps = list(self.recorder.jumps)
        return recording

    # -- open ------------------------------------------------------------------------------
    def load(self, path) -> dict:
        """Opens the demonstration file ``path`` in place of this one (module docstring); what it holds."""
        from lor_sim.lor.demonstration import load_demonstration

        demo = load_demonstration(path, task=self.game)
        if demo.task.game is None or demo.game.slots != self.game.slots:
            raise StudioError(f"{path} is a demonstration of {demo.task.describe()}; the studio's robot "
                                       f"plays {self.game.describe()}")
        recording_path = demo.extra.get("recording")
        trajectory = self._trajectory(recording_path, path) if recording_path else None
        self.clear()
        self.trajectory = trajectory
        self.opened = {"path": str(path), "kind": demo.kind, "expert": demo.expert,
                       "recording": None if trajectory is None else str(recording_path)}
        if "y" not in demo.fields or "a" not in demo.fields:
            self.fixed = demo
            return self._opened(demo, trajectory)
        rewards = self.game.reward_vector()
        for part, start in demo.game_spans():
            self.numbers += 1
            steps = [{"x": self.game.states[demo.x[i]], "a": self.game.actions[demo.a[i]],
                      "r": float(demo.r[i]) if "r" in demo.fields else float(rewards[demo.x[i]]),
                      "y": self.game.states[demo.y[i]], "fault": None, "wall_s": None, "latency_ms": None,
                      "game": self.numbers} for i in range(len(demo.x))[part]]
            self.games.append({"game": self.numbers, "start": self.game.states[start], "steps": steps})
        if trajectory is not None:
            self._continue_recording(trajectory)
        else:
            self.unrecorded = True
        return self._opened(demo, trajectory)

    def _opened(self, demo, trajectory) -> dict:
        return {**self.opened, "steps": len(demo), "games": len(demo.game_spans()),
                "replayable": trajectory is not None}

    def _trajectory(self, recording_path, path):
        from lor_sim.recording import TrajectoryError, load_trajectory

        try:
            trajectory = load_trajectory(recording_path)
        except TrajectoryError as err:
            raise StudioError(f"{path}: its recording cannot be read: {err}") from None
        if trajectory.meta["model_sha256"] != self.scene.asset_hash:
            raise StudioError(f"{path}: its recording {recording_path} was made with another scene")
        return trajectory

    def _continue_recording(self, trajectory) -> None:
        """The opened recording becomes this demonstration's, paused at its end."""
        from lor_sim.experiments.episodes.play import TrajectoryRecorder
        from lor_sim.sim.randomization import Variation

        recorder = TrajectoryRecorder(self.scene, self.seed, "person")
        rec = recorder.recording
        rec.observations = list(trajectory.observations)
        rec.actions = list(trajectory.actions)
        rec.rewards = [float(v) for v in trajectory.rewards]
        for name in ("primitive_start", "primitive_end", "primitive_state", "primitive_next_state",
                     "primitive_action", "primitive_game"):
            setattr(rec, name, [int(v) for v in getattr(trajectory, name)])
        rec.variations = [(int(t), v) for t, v in trajectory.variations]
        recorder.jumps = [int(j) for j in trajectory.jumps]
        rec.jumps = list(recorder.jumps)
        recorder._variation = Variation.from_dict(rec.variations[-1][1]) if rec.variations else None
        recorder.paused = True
        self.recorder = recorder
        if len(rec.primitive_game):
            self.numbers = max(self.numbers, max(rec.primitive_game) + 1)

    def recording_path(self) -> Path | None:
        return None if self.opened is None or self.opened["recording"] is None else Path(self.opened["recording"])


def persons_choices(person: dict[str, dict[str, int]], state: str) -> list[str]:
    """The person's action in ``state``: the one they took most often there (several if as often)."""
    counts = person.get(state, {})
    return sorted(a for a, n in counts.items() if n == max(counts.values()))


__all__ = ["StudioError", "PersonDemonstration", "persons_choices"]
