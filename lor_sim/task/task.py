"""One finite task as data, whatever made it: :class:`Task`.

A task is a continuing finite MDP as the learners of the paper read it (§3.1):

* ``P[a, x, y]`` -- the transitions, a dense array or a :class:`~lor_sim.mdp.sparse.SparseModel`.
  A *terminal* state does not end the stream: every action there restarts the task from the
  start distribution, as the recycling game restarts from the empty table, so that continuing
  Q-learning and the paper's "share of steps at the goal" keep their meaning on any task;
* the reward, a state reward ``r[x]`` (the paper's, §3.1: received in the state acted in) or a
  state-action reward ``R[x, a]`` (what a source that rewards ``(x, a, y)`` has, expected over
  the next state);
* ``gamma``; the ``start`` distribution ``start[x]``; the ``terminal`` states; the ``goal``
  states that the success measure counts (default: the states of highest reward);
* ``states`` and ``actions``: the names a person reads (``"(c, b)"``, ``"GL"`` for the recycling
  game; a Gymnasium task's decoded states; ``s0 ..``, ``a0 ..`` otherwise);
* ``source``: what made it, as a file records it (``{"game": ...}``, ``{"gym": id, "kwargs":
  ...}``, ``{"sha256": ...}`` for a task made of arrays or read from a task file).

Constructors live beside their sources (:func:`lor_sim.task.from_game`,
:func:`lor_sim.task.from_gymnasium`, :func:`lor_sim.task.from_arrays`, :func:`lor_sim.task.load`);
this module validates and holds.  It knows no learner.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Sequence

import numpy as np

from lor_sim.mdp.solvers import check_transitions
from lor_sim.mdp.sparse import ROW_SUM_ATOL, SparseModel

DENSE_LIMIT = 4096
"""The most states a task made of arrays keeps as a dense ``P`` (18 actions: 2.4 GB); a larger
one must come as a sparse model."""


DENSE_MODEL_STATES = 64
"""Up to this many states :meth:`Task.model` is the dense ``P`` (the recycling game's threshold)."""


class TaskError(ValueError):
    """A task that cannot be learnt (the message says what is wrong and where)."""


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float, copy=True)
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class Task:
    """A finite task (module docstring).  Build one with a constructor of :mod:`lor_sim.task`;
    construction checks every array and raises :class:`TaskError` naming the action and state
    of the first bad entry.  Two tasks are equal when their sources are (:attr:`key`).

    The constructors, the task file and the env live beside their sources and are named on the
    class by :mod:`lor_sim.task` (which every import of this module runs first):
    ``Task.from_game``, ``Task.from_gymnasium``, ``Task.from_arrays``, ``Task.load``,
    ``task.save(path)``, ``task.env()``."""

    P: Any
    reward: np.ndarray
    gamma: float
    start: np.ndarray
    terminal: tuple[int, ...]
    goal: tuple[int, ...]
    states: tuple[str, ...]
    actions: tuple[str, ...]
    source: dict[str, Any]
    name: str
    game: Any = None
    """The recycling game (:class:`~lor_sim.game.spec.Game`) when the task is one, else ``None``."""
    notes: tuple[str, ...] = field(default=())
    """What the constructor made of its source (how rewards and terminations were read)."""

    def __post_init__(self) -> None:
        if self.game is not None:  # the game's own read-only model, built and checked once per game
            return
        P = self.P
        if not isinstance(P, SparseModel):
            P = np.asarray(P, dtype=float)
            if P.ndim != 3 or P.shape[1] != P.shape[2] or 0 in P.shape:
                raise TaskError(f"P must have shape (n_actions, n_states, n_states), got {P.shape}")
            _check_dense_rows(P)
            object.__setattr__(self, "P", _frozen(P))
        n_actions, n_states = P.shape[0], P.shape[1]
        reward = np.asarray(self.reward, dtype=float)
        if reward.shape not in ((n_states,), (n_states, n_actions)):
            raise TaskError(f"the reward must have shape ({n_states},) or ({n_states}, {n_actions}), got {reward.shape}")
        bad = np.argwhere(~np.isfinite(reward))
        if bad.size:
            where = (f"state {self._name(self.states, bad[0][0])}" if reward.ndim == 1 else
                     f"action {self._name(self.actions, bad[0][1])} in state {self._name(self.states, bad[0][0])}")
            raise TaskError(f"the reward of {where} is {reward[tuple(bad[0])]}, not a finite number")
        object.__setattr__(self, "reward", _frozen(reward))
        gamma = self.gamma
        if isinstance(gamma, bool) or not isinstance(gamma, (int, float, np.floating)) or not 0.0 <= gamma < 1.0:
            raise TaskError(f"gamma must be a number in [0, 1), got {gamma!r}")
        object.__setattr__(self, "gamma", float(gamma))
        start = np.asarray(self.start, dtype=float)
        if start.shape != (n_states,) or not np.all(np.isfinite(start)) or (start < 0).any() \
                or abs(start.sum() - 1.0) > ROW_SUM_ATOL:
            raise TaskError(f"the start distribution must be {n_states} non-negative probabilities summing to 1, "
                            f"got shape {start.shape}, sum {float(np.nansum(start)):.6g}")
        object.__setattr__(self, "start", _frozen(start))
        for what in ("terminal", "goal"):
            values = tuple(int(v) for v in getattr(self, what))
            out = [v for v in values if not 0 <= v < n_states]
            if out:
                raise TaskError(f"{what} state {out[0]} out of range 0..{n_states - 1}")
            object.__setattr__(self, what, tuple(sorted(set(values))))
        if not self.goal:
            raise TaskError("a task needs at least one goal state (the states its success measure counts)")
        if set(np.flatnonzero(self.start)) <= set(self.terminal):
            raise TaskError("the start distribution puts no weight on a non-terminal state")
        for what, names, n in (("states", self.states, n_states), ("actions", self.actions, n_actions)):
            names = tuple(str(v) for v in names)
            if len(names) != n or len(set(names)) != n:
                raise TaskError(f"{what} must be {n} distinct names, got {len(names)} ({len(set(names))} distinct)")
            object.__setattr__(self, what, names)

    @staticmethod
    def _name(names: Sequence[str], index: int) -> str:
        return f"{names[index]!r} (index {index})" if len(names) > index else f"index {index}"

    # ------------------------------------------------------------------ sizes and names

    @property
    def n_states(self) -> int:
        return int(self.P.shape[1])

    @property
    def n_actions(self) -> int:
        return int(self.P.shape[0])

    @property
    def is_paper(self) -> bool:
        """Whether this is the paper's recycling game (two slots, the three kinds)."""
        return self.game is not None and self.game.is_paper

    @property
    def reward_kind(self) -> str:
        """``"state"`` for ``r[x]``, ``"state-action"`` for ``R[x, a]``."""
        return "state" if self.reward.ndim == 1 else "state-action"

    @cached_property
    def key(self) -> str:
        """The task's identity: its source, as canonical JSON."""
        return json.dumps(self.source, sort_keys=True)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Task) and other.key == self.key

    def __hash__(self) -> int:
        return hash(self.key)

    def __repr__(self) -> str:
        return f"Task({self.describe()})"

    def describe(self) -> str:
        """``"FrozenLake-v1 (16 states, 4 actions)"``; the recycling game says its size."""
        if self.game is not None:
            return f"the game of {self.game.describe()}"
        return f"{self.name} ({self.n_states} states, {self.n_actions} actions)"

    @cached_property
    def _state_index(self) -> dict[str, int]:
        return {label: i for i, label in enumerate(self.states)}

    @cached_property
    def _action_index(self) -> dict[str, int]:
        return {label: i for i, label in enumerate(self.actions)}

    def state_index(self, label: str) -> int:
        """Index of a state name; ``KeyError`` naming it and the task if unknown."""
        if self.game is not None:
            return self.game.state_index(label)
        if isinstance(label, str) and label.strip() in self._state_index:
            return self._state_index[label.strip()]
        shown = ", ".join(self.states) if self.n_states <= 20 else f"{self.states[0]!r} .. {self.states[-1]!r}"
        raise KeyError(f"unknown state {label!r} in {self.describe()}; expected one of {shown}")

    def action_index(self, name: str) -> int:
        """Index of an action name; ``KeyError`` naming it and the task if unknown."""
        if self.game is not None:
            return self.game.action_index(name)
        if isinstance(name, str) and name.strip() in self._action_index:
            return self._action_index[name.strip()]
        raise KeyError(f"unknown action {name!r} in {self.describe()}; expected one of {', '.join(self.actions)}")

    # ------------------------------------------------------------------ the model

    def model(self):
        """``P[a, x, y]`` as the learners sample and plan with it: dense up to
        :data:`DENSE_MODEL_STATES` states, else a ``SparseModel`` (the same moves and the same
        draws, faster to sample from a row of few entries), as the recycling game does."""
        if self.game is not None:
            return self.game.model()
        return self._sparse if self.n_states > DENSE_MODEL_STATES else self.P

    @cached_property
    def _sparse(self) -> SparseModel:
        return self.P if isinstance(self.P, SparseModel) else SparseModel.from_dense(self.P)

    def transition_matrix(self) -> np.ndarray:
        """The dense ``P[a, x, y]`` (for the solvers that need it: Bayesian IRL)."""
        if self.game is not None:
            return self.game.transition_matrix()
        return self._dense

    @cached_property
    def _dense(self) -> np.ndarray:
        if not isinstance(self.P, SparseModel):
            return self.P
        P = self.P.dense()
        P.flags.writeable = False
        return P

    def reward_vector(self) -> np.ndarray:
        """The reward, ``r[x]`` or ``R[x, a]`` (read-only)."""
        return self.reward

    def state_reward(self) -> np.ndarray:
        """``r[x]`` where the reward is one, else ``max_a R[x, a]`` (what a state offers at best)."""
        return self.reward if self.reward.ndim == 1 else self.reward.max(axis=1)

    @cached_property
    def start_states(self) -> tuple[int, ...]:
        """The states the start distribution can draw, in index order."""
        return tuple(int(x) for x in np.flatnonzero(self.start > 0))

    @cached_property
    def non_terminal_states(self) -> tuple[int, ...]:
        terminal = set(self.terminal)
        return tuple(x for x in range(self.n_states) if x not in terminal)

    @cached_property
    def uniform_start(self) -> bool:
        """Whether the start is uniform over :attr:`start_states` (then one integer draws it)."""
        support = self.start[list(self.start_states)]
        return bool(np.all(support == support[0]))

    def demo_starts(self, starts: str = "task") -> tuple[int, ...]:
        """The states a demonstration may start in, drawn uniformly: the start distribution's
        (``"task"``; it must be uniform) or every non-terminal state (``"uniform"``)."""
        if starts == "uniform":
            return self.non_terminal_states
        if starts != "task":
            raise ValueError(f"unknown starts {starts!r}; expected 'task' or 'uniform'")
        return self.start_states

    def draw_start(self, rng: np.random.Generator, starts: str = "task") -> int:
        """One start state drawn from ``rng``: uniform over :meth:`demo_starts` (one integer
        draw, as the recycling game has always drawn it), or from a non-uniform start
        distribution (one ``rng.choice``)."""
        if starts == "task" and not self.uniform_start:
            return int(rng.choice(self.n_states, p=self.start))
        support = self.demo_starts(starts)
        return int(support[rng.integers(len(support))])

    @cached_property
    def goal_mask(self) -> np.ndarray:
        mask = np.zeros(self.n_states, dtype=bool)
        mask[list(self.goal)] = True
        mask.flags.writeable = False
        return mask

    def to_dict(self) -> dict[str, Any]:
        """The task as a demonstration or policy file records it (:attr:`source`)."""
        return dict(self.source)


def _check_dense_rows(P: np.ndarray) -> None:
    """:class:`TaskError` naming the action and state of the first non-finite or negative entry
    or of the first row of ``P[a, x, :]`` that does not sum to one (:func:`check_transitions`)."""
    try:
        check_transitions(P, ROW_SUM_ATOL)
    except ValueError as err:
        raise TaskError(str(err)) from None


def content_hash(P, reward: np.ndarray, gamma: float, start: np.ndarray, terminal, goal,
                 states: Sequence[str], actions: Sequence[str]) -> str:
    """sha256 of a task's content (what a task made of arrays or read from a file is known by)."""
    digest = hashlib.sha256()
    if isinstance(P, SparseModel):
        rows = P.rows
        for part in (rows.indptr, rows.indices, rows.data):
            digest.update(np.ascontiguousarray(part).tobytes())
        digest.update(str(P.n_actions).encode())
    else:
        digest.update(np.ascontiguousarray(P, dtype=float).tobytes())
        digest.update(str(np.shape(P)).encode())
    for array in (reward, start):
        digest.update(np.ascontiguousarray(array, dtype=float).tobytes())
        digest.update(str(np.shape(array)).encode())
    digest.update(json.dumps([float(gamma), [int(t) for t in terminal], [int(g) for g in goal],
                              list(states), list(actions)]).encode())
    return digest.hexdigest()
