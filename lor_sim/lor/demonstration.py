"""Demonstrations of the four kinds of §4.1 and their JSON file format.

The kinds, with the paper's notation:

* ``"states"`` -- (i) a sequence of states ``H = {x_0, ..., x_N}`` (a path);
* ``"state-actions"`` -- (ii) pairs ``(x_i, a_i)``;
* ``"transitions"`` -- (iii) triplets ``(x_i, a_i, y_i)`` (need not chain);
* ``"transition-rewards"`` -- (iv) tuples ``(x_i, a_i, r_i, y_i)``.

File format (version 1, one game)::

    {"format": "lor-demonstration", "version": 1, "kind": "transitions",
     "expert": "optimal", "world": "symbolic", "seed": 0,
     "steps": [{"x": "(c, b)", "a": "GL", "y": "(0, b)"}, ...]}

A demonstration of several games (a person's in the studio: each New game, or the table
cleared, begins one) is version 2: ``games`` in place of ``steps``, each game with the
state it started in and its steps::

    {"format": "lor-demonstration", "version": 2, "kind": "transitions", ...,
     "games": [{"start": "(c, c)", "steps": [{"x": "(c, c)", "a": "GR", "y": "(c, 0)"}, ...]},
               {"start": "(B, B)", "steps": [...]}]}

Every loader reads both; a version 1 file is one game, and a demonstration of one game that
began in its first step's state is written as version 1.  A ``states`` demonstration keeps
one path per game (a path never runs from one game into the next).  In memory the games'
steps follow one another in the arrays and :attr:`Demonstration.games` marks where each
begins.  Paths a file records (``recording``, ``video.path``) are relative to the file's
folder (``recording``, ``video`` or ``video.path``); loading turns them into paths that resolve
from anywhere.

A demonstration of another game than the paper's records it,
``"game": {"slots": 3, "kinds": ["B", "c", "b"]}`` (:mod:`lor_sim.game.spec`), and its labels
are that game's (``"(B, c, 0)"``, ``"K3"``); a file without ``game`` is of the paper's game
(so the paper's game's files are unchanged).  A demonstration of any other task records
``"task"`` (:func:`lor_sim.task.task_record`: a Gymnasium id and its arguments, or a task
file's sha256) and that task's names (``"F(1,2)"``, ``"DOWN"``).

A ``states`` demonstration has steps ``{"x": label}``; the other kinds carry
exactly the fields ``x, a`` / ``x, a, y`` / ``x, a, r, y``.  Loading validates
everything and raises :class:`DemonstrationError` naming the file, the step index
and the field.

In memory a demonstration is held as index arrays (``x[i]``, ``a[i]``, ``r[i]``,
``y[i]``, ``-1`` / ``nan`` where the kind lacks the field); for a ``states``
demonstration ``x`` holds the path itself.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from lor_sim.task import Task, TaskError, as_task, task_from_record, task_record

FORMAT = "lor-demonstration"
VERSION = 1
"""The version a demonstration of one game is written as."""
GAMES_VERSION = 2
"""The version a demonstration of several games is written as (``games`` in place of ``steps``)."""
VERSIONS = (VERSION, GAMES_VERSION)
KINDS = ("states", "state-actions", "transitions", "transition-rewards")
KIND_FIELDS: dict[str, tuple[str, ...]] = {
    "states": ("x",),
    "state-actions": ("x", "a"),
    "transitions": ("x", "a", "y"),
    "transition-rewards": ("x", "a", "r", "y"),
}
WORLDS = ("symbolic", "physics")


class DemonstrationError(ValueError):
    """A demonstration (file or object) is malformed; the message says where."""


class GameSpan(NamedTuple):
    """Where one game of a demonstration lies in its arrays."""

    first: int
    """Index of the game's first step (for ``states``: of its path's first state)."""
    start: int
    """The state the game started in (its first step's ``x`` unless a fault restarted it)."""


@dataclass(frozen=True)
class Demonstration:
    """One demonstration of a given kind (§4.1), as index arrays.

    ``x[i]`` state indices (for ``states``: the path ``x_0..x_N``), ``a[i]`` action
    indices (``-1`` if the kind has none), ``r[i]`` rewards (``nan`` if none),
    ``y[i]`` next-state indices (``-1`` if none).  ``expert``, ``world`` and
    ``seed`` describe where it came from; ``task`` is the task it was played in (a recycling
    :class:`~lor_sim.game.spec.Game` given here stands for its task; the paper's by default).
    ``games`` marks where each game begins (:class:`GameSpan`, the first at index 0); empty: the
    demonstration is one game.
    """

    kind: str
    x: np.ndarray
    a: np.ndarray
    r: np.ndarray
    y: np.ndarray
    expert: str = "unknown"
    world: str = "symbolic"
    seed: int | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    task: Task | None = None
    games: tuple[GameSpan, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise DemonstrationError(f"unknown demonstration kind {self.kind!r}; expected one of {KINDS}")
        n = len(self.x)
        for name in ("a", "r", "y"):
            if len(getattr(self, name)) != n:
                raise DemonstrationError(f"field {name!r} has {len(getattr(self, name))} entries, x has {n}")
        if n == 0:
            raise DemonstrationError("a demonstration needs at least one step")
        try:
            object.__setattr__(self, "task", as_task(self.task))
        except TaskError as err:
            raise DemonstrationError(str(err)) from None
        spans = tuple(GameSpan(int(g[0]), int(g[1])) for g in self.games)
        firsts = [g.first for g in spans]
        if spans and (firsts[0] != 0 or any(b <= a for a, b in zip(firsts, firsts[1:])) or firsts[-1] >= n):
            raise DemonstrationError(f"games begin at steps {firsts}: the first at 0, each after the one before, "
                                     f"all before {n}")
        if any(not 0 <= g.start < self.task.n_states for g in spans):
            raise DemonstrationError(f"a game's start is not a state of {self.task.describe()}")
        object.__setattr__(self, "games", spans)

    @property
    def game(self):
        """The recycling game the demonstration was played in (``DemonstrationError`` for a task
        that is not one: the robot and the camera play only the recycling game)."""
        if self.task.game is None:
            raise DemonstrationError(f"the demonstration is of {self.task.describe()}, not of a recycling game")
        return self.task.game

    def __len__(self) -> int:
        return len(self.x)

    @property
    def fields(self) -> tuple[str, ...]:
        return KIND_FIELDS[self.kind]

    def game_spans(self) -> list[tuple[slice, int]]:
        """Each game's steps (a slice of the arrays) and the state it started in."""
        spans = self.games or (GameSpan(0, int(self.x[0])),)
        ends = [g.first for g in spans[1:]] + [len(self.x)]
        return [(slice(g.first, end), g.start) for g, end in zip(spans, ends)]

    def path_transitions(self) -> tuple[np.ndarray, np.ndarray]:
        """``(x_i, x_{i+1})`` pairs: consecutive states of each game's path, or each triplet's ``(x, y)``."""
        if self.kind == "states":
            pairs = [(self.x[part][:-1], self.x[part][1:]) for part, _ in self.game_spans()]
            return np.concatenate([p[0] for p in pairs]), np.concatenate([p[1] for p in pairs])
        if self.kind == "state-actions":
            raise DemonstrationError("a state-actions demonstration has no transitions")
        return self.x, self.y

    def as_kind(self, kind: str) -> "Demonstration":
        """The same demonstration reduced to a poorer kind (e.g. transitions -> states)."""
        if kind == self.kind:
            return self
        have = set(self.fields)
        if kind == "states":
            if self.kind == "state-actions":
                return Demonstration("states", self.x, *_blank(len(self.x)), self.expert, self.world, self.seed,
                                     task=self.task, games=self.games)
            paths, spans = [], []
            for part, start in self.game_spans():  # one path per game: its states, then where it ended
                spans.append(GameSpan(sum(len(p) for p in paths), start))
                paths.append(np.append(self.x[part], self.y[part][-1]))
            path = np.concatenate(paths)
            return Demonstration("states", path, *_blank(len(path)), self.expert, self.world, self.seed,
                                 task=self.task, games=tuple(spans) if self.games else ())
        if not set(KIND_FIELDS[kind]) <= have:
            raise DemonstrationError(f"a {self.kind} demonstration cannot provide a {kind} one")
        blank_a, blank_r, blank_y = _blank(len(self.x))
        return Demonstration(
            kind,
            self.x,
            self.a if "a" in KIND_FIELDS[kind] else blank_a,
            self.r if "r" in KIND_FIELDS[kind] else blank_r,
            self.y if "y" in KIND_FIELDS[kind] else blank_y,
            self.expert,
            self.world,
            self.seed,
            task=self.task,
            games=self.games,
        )

    @property
    def several_games(self) -> bool:
        """Whether the file needs version 2: more than one game, or one that began elsewhere than its
        first step (a fault at once restarted it)."""
        spans = self.game_spans()
        return len(spans) > 1 or spans[0][1] != int(self.x[0])

    def _steps(self, part: slice) -> list[dict[str, Any]]:
        states, actions = self.task.states, self.task.actions
        steps = []
        for i in range(len(self.x))[part]:
            step: dict[str, Any] = {"x": states[self.x[i]]}
            if "a" in self.fields:
                step["a"] = actions[self.a[i]]
            if "r" in self.fields:
                step["r"] = float(self.r[i])
            if "y" in self.fields:
                step["y"] = states[self.y[i]]
            steps.append(step)
        return steps

    def to_dict(self) -> dict[str, Any]:
        many = self.several_games
        out = {
            "format": FORMAT,
            "version": GAMES_VERSION if many else VERSION,
            "kind": self.kind,
            "expert": self.expert,
            "world": self.world,
            "seed": self.seed,
        }
        out.update(task_record(self.task))
        out.update(self.extra)
        if many:
            out["games"] = [{"start": self.task.states[start], "steps": self._steps(part)}
                            for part, start in self.game_spans()]
        else:
            out["steps"] = self._steps(slice(None))
        return out


def _blank(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.full(n, -1), np.full(n, np.nan), np.full(n, -1)


def from_transitions(
    kind: str,
    x: np.ndarray,
    a: np.ndarray,
    r: np.ndarray,
    y: np.ndarray,
    expert: str,
    world: str = "symbolic",
    seed: int | None = None,
    extra: dict[str, Any] | None = None,
    task: Task | None = None,
    games: tuple[GameSpan, ...] = (),
) -> Demonstration:
    """A demonstration of ``kind`` from a recorded path of transitions ``(x, a, r, y)`` in ``task``
    (a recycling ``Game`` stands for its task); ``games``: where each game begins in them."""
    full = Demonstration(
        "transition-rewards",
        np.asarray(x, int),
        np.asarray(a, int),
        np.asarray(r, float),
        np.asarray(y, int),
        expert,
        world,
        seed,
        dict(extra or {}),
        task,
        games,
    )
    reduced = full.as_kind(kind)
    if reduced is not full:
        reduced = Demonstration(
            reduced.kind, reduced.x, reduced.a, reduced.r, reduced.y, expert, world, seed, dict(extra or {}),
            full.task, reduced.games
        )
    return reduced


# --------------------------------------------------------------------------- files


def demonstration_from_dict(data: Any, source: str = "<demonstration>", task: Task | None = None) -> Demonstration:
    """Validate a parsed JSON document; errors name ``source``, the game, the step and the field.
    A file of a task given as arrays or a task file resolves only with that ``task`` given (its
    hash is checked); a file of a Gymnasium task is checked against ``task`` when one is given."""

    def fail(message: str) -> DemonstrationError:
        return DemonstrationError(f"{source}: {message}")

    if not isinstance(data, dict):
        raise fail(f"expected a JSON object at the top level, got {type(data).__name__}")
    for key in ("format", "version", "kind"):
        if key not in data:
            raise fail(f"missing field {key!r}")
    if data["format"] != FORMAT:
        raise fail(f"field 'format' is {data['format']!r}, expected {FORMAT!r}")
    version = data["version"]
    if type(version) is not int or version not in VERSIONS:
        raise fail(f"field 'version' is {version!r}; this program reads versions {', '.join(map(str, VERSIONS))}")
    body = "steps" if version == VERSION else "games"
    if body not in data:
        raise fail(f"missing field {body!r} (a version {version} file holds its steps in {body!r})")
    other = "games" if body == "steps" else "steps"
    if other in data:
        raise fail(f"field {other!r} is not part of a version {version} file (its steps are in {body!r})")
    kind = data["kind"]
    if kind not in KINDS:
        raise fail(f"field 'kind' is {kind!r}; expected one of {', '.join(KINDS)}")
    world = data.get("world", "symbolic")
    if world not in WORLDS:
        raise fail(f"field 'world' is {world!r}; expected one of {', '.join(WORLDS)}")
    expert = data.get("expert", "unknown")
    if not isinstance(expert, str):
        raise fail(f"field 'expert' must be a string, got {type(expert).__name__}")
    seed = data.get("seed")
    if seed is not None and (type(seed) is not int or seed < 0):
        raise fail(f"field 'seed' must be a non-negative integer or null, got {seed!r}")
    try:
        task = task_from_record(data, source, given=task if "task" in data else None)
    except TaskError as err:
        raise fail(str(err).removeprefix(f"{source}: ")) from None
    if body == "steps":
        x, a, r, y = _read_steps(data["steps"], kind, task, fail, "")
        spans: tuple[GameSpan, ...] = ()
    else:
        x, a, r, y, spans = _read_games(data["games"], kind, task, fail)
    extra = {k: v for k, v in data.items()
             if k not in ("format", "version", "kind", "expert", "world", "seed", "steps", "games", "game", "task")}
    return Demonstration(kind, x, a, r, y, expert, world, seed, extra, task, spans)


def _read_games(games: Any, kind: str, task: Task, fail):
    """A version 2 file's games: their steps one after the other, and where each begins."""
    if not isinstance(games, list):
        raise fail(f"field 'games' must be a list, got {type(games).__name__}")
    if not games:
        raise fail("field 'games' is empty: a demonstration needs at least one game")
    parts, spans, first = [], [], 0
    for g, game in enumerate(games):
        where = f"game {g}"
        if not isinstance(game, dict):
            raise fail(f"{where}: expected an object, got {type(game).__name__}")
        unexpected = sorted(set(game) - {"start", "steps"})
        if unexpected or "steps" not in game or "start" not in game:
            what = f"unexpected field {unexpected[0]!r}" if unexpected else \
                f"missing field {'steps' if 'steps' not in game else 'start'!r}"
            raise fail(f"{where}: {what} (a game has 'start' and 'steps')")
        start = _label(game["start"], task.state_index, fail, where, "start", "state label")
        part = _read_steps(game["steps"], kind, task, fail, f"{where}, ")
        spans.append(GameSpan(first, start))
        parts.append(part)
        first += len(part[0])
    x, a, r, y = (np.concatenate([p[i] for p in parts]) for i in range(4))
    return x, a, r, y, tuple(spans)


def _read_steps(steps: Any, kind: str, task: Task, fail, where_game: str):
    """One list of steps as index arrays ``x, a, r, y``, every field checked."""
    named = f"{where_game}field 'steps'"
    if not isinstance(steps, list):
        raise fail(f"{named} must be a list, got {type(steps).__name__}")
    if not steps:
        raise fail(f"{named} is empty: a demonstration needs at least one step")
    if kind == "states" and len(steps) < 2:
        raise fail(f"{where_game}a states demonstration needs at least two states (one transition)")
    wanted = KIND_FIELDS[kind]
    n = len(steps)
    x, a, r, y = np.full(n, -1), np.full(n, -1), np.full(n, np.nan), np.full(n, -1)
    for i, step in enumerate(steps):
        where = f"{where_game}step {i}"
        if not isinstance(step, dict):
            raise fail(f"{where}: expected an object, got {type(step).__name__}")
        missing = [f for f in wanted if f not in step]
        if missing:
            raise fail(f"{where}: missing field {missing[0]!r} (a {kind} step has {', '.join(wanted)})")
        unexpected = sorted(set(step) - set(wanted))
        if unexpected:
            raise fail(f"{where}: unexpected field {unexpected[0]!r} for a {kind} demonstration")
        x[i] = _label(step["x"], task.state_index, fail, where, "x", "state label")
        if "y" in wanted:
            y[i] = _label(step["y"], task.state_index, fail, where, "y", "state label")
        if "a" in wanted:
            a[i] = _label(step["a"], task.action_index, fail, where, "a", "action")
        if "r" in wanted:
            value = step["r"]
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise fail(f"{where}: field 'r' must be a number, got {value!r}")
            if not math.isfinite(value):
                raise fail(f"{where}: field 'r' is {value!r}, not a finite number")
            r[i] = float(value)
    return x, a, r, y


def _label(value: Any, lookup, fail, where: str, name: str, what: str) -> int:
    if not isinstance(value, str):
        raise fail(f"{where}: field {name!r} must be a {what} string, got {value!r}")
    try:
        return lookup(value)
    except KeyError as err:
        raise fail(f"{where}: field {name!r}: {err.args[0]}") from None


PATH_FIELDS = (("recording",), ("video",), ("video", "path"))
"""Where a demonstration's extra fields hold a path to another file (written relative to the file): a
recording, and a video (a watched film's, as a string; a filmed demonstration's, as ``{"path": ...}``)."""


def _moved_paths(data: dict, move) -> dict:
    """``data`` with each path of :data:`PATH_FIELDS` passed through ``move`` (a copy where one is)."""
    out = dict(data)
    for keys in PATH_FIELDS:
        holder = out
        for key in keys[:-1]:
            if not isinstance(holder.get(key), dict):
                break
            holder[key] = holder = dict(holder[key])
        else:
            if isinstance(holder.get(keys[-1]), str):
                holder[keys[-1]] = move(holder[keys[-1]])
    return out


def load_demonstration(path: str | os.PathLike, task: Task | None = None) -> Demonstration:
    """Read and validate a demonstration file (see the module docstring; ``task`` as
    :func:`demonstration_from_dict` takes it); the paths it records resolve against its folder."""
    from lor_sim.io import read_json_file

    data = read_json_file(path, DemonstrationError)
    if isinstance(data, dict):
        folder = Path(path).resolve().parent
        data = _moved_paths(data, lambda p: str(folder / p))
    return demonstration_from_dict(data, str(Path(path)), task)


def save_demonstration(demo: Demonstration, path: str | os.PathLike) -> None:
    """Write ``demo`` as JSON atomically (temp file in the same folder, then rename); the paths it
    records are written relative to that folder, so the folder can move."""
    from lor_sim.io import atomic_write_text

    folder = Path(path).resolve().parent
    data = _moved_paths(demo.to_dict(), lambda p: os.path.relpath(Path(p).resolve(), folder))
    atomic_write_text(path, json.dumps(data, indent=1) + "\n")
