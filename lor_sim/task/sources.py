"""The constructors of a :class:`~lor_sim.task.task.Task`, one per source.

* :func:`from_game` -- the recycling game (any :class:`~lor_sim.game.spec.Game`): its own model,
  reward and names, so every learner reads exactly what it read before tasks existed;
* :func:`from_gymnasium` -- a registered Gymnasium env with ``Discrete`` spaces whose
  ``unwrapped.P`` follows the toy-text convention ``P[s][a] = [(p, s', r, terminated), ...]``
  (FrozenLake, Taxi, CliffWalking), read once; Gymnasium is imported here and nowhere else of
  this package's symbolic layers;
* :func:`from_arrays` -- ``P[a, x, y]`` (dense, a ``SparseModel``, or one scipy.sparse matrix per
  action), the reward and the rest as arrays.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any, Mapping, Sequence

import numpy as np

from lor_sim.game.rules import GAMMA
from lor_sim.game.spec import PAPER_GAME, Game
from lor_sim.mdp.sparse import SparseModel
from lor_sim.task.task import DENSE_LIMIT, Task, TaskError, content_hash


def from_game(game: Game = PAPER_GAME, gamma: float = GAMMA) -> Task:
    """The recycling game as a task: its model, ``r(x)``, the restart uniform over the non-empty
    states as the start distribution, the empty table terminal and the goal (one task object
    per game and ``gamma``; the paper's game reads the model of :data:`PAPER_GAME` itself, which
    the rest of the package reads, so it is built once)."""
    if not isinstance(game, Game):
        raise TaskError(f"from_game takes a lor_sim.Game, got {game!r}")
    return _from_game(PAPER_GAME if game == PAPER_GAME else game, gamma)


@lru_cache(maxsize=32)
def _from_game(game: Game, gamma: float) -> Task:
    return Task(P=game.model(), reward=game.reward_vector(), gamma=gamma, start=game.restart_distribution(),
                terminal=(game.empty_index,), goal=(game.empty_index,), states=game.states, actions=game.actions,
                source={"game": game.to_dict()}, name="recycling", game=game)


def from_arrays(P, reward, *, gamma: float = GAMMA, start=None, terminal: Sequence[int] = (),
                goal: Sequence[int] | None = None, states: Sequence[str] | None = None,
                actions: Sequence[str] | None = None, name: str = "arrays", restart_terminal: bool = True,
                source: Mapping[str, Any] | None = None, notes: Sequence[str] = ()) -> Task:
    """A task of arrays: ``P[a, x, y]`` (dense, a :class:`SparseModel`, or a list of one
    ``(n_states, n_states)`` scipy.sparse matrix per action), ``reward`` ``r[x]`` or ``R[x, a]``
    (or ``R[x, a, y]``, taken in expectation over ``y``), ``start`` (default uniform over the
    non-terminal states), ``terminal`` states (with ``restart_terminal`` their rows become the
    start distribution: the stream restarts there), ``goal`` states (default: the states of
    highest reward, :func:`highest_reward_states`), names (default ``s0 ..``, ``a0 ..``).  The
    task is known by the sha256 of its content unless ``source`` says otherwise."""
    P = _transitions(P)
    n_actions, n_states = P.shape[0], P.shape[1]
    terminal = tuple(int(t) for t in terminal)
    reward = np.asarray(reward, dtype=float)
    if reward.ndim == 3:
        if isinstance(P, SparseModel) or reward.shape != (n_states, n_actions, n_states):
            raise TaskError(f"a reward r(x, a, y) must have shape ({n_states}, {n_actions}, {n_states}) beside a "
                            f"dense P, got {reward.shape}")
        reward = np.einsum("axy,xay->xa", P, reward)  # a NaN anywhere stays, and the Task names it
    if start is None:
        start = np.zeros(n_states)
        start[[x for x in range(n_states) if x not in set(terminal)]] = 1.0
        if not start.any():
            raise TaskError("every state is terminal: a task needs a state to start in")
        start /= start.sum()
    start = np.asarray(start, dtype=float)
    if restart_terminal and terminal:
        P = _restart(P, terminal, start)
    goal = highest_reward_states(reward) if goal is None else tuple(int(g) for g in goal)
    states = tuple(f"s{x}" for x in range(n_states)) if states is None else tuple(states)
    actions = tuple(f"a{k}" for k in range(n_actions)) if actions is None else tuple(actions)
    if source is None:
        _check_shapes(P, reward, start)
        source = {"sha256": content_hash(P, reward, gamma, start, terminal, goal, states, actions)}
    return Task(P=P, reward=reward, gamma=gamma, start=start, terminal=terminal, goal=goal, states=states,
                actions=actions, source=dict(source), name=name, notes=tuple(notes))


def _check_shapes(P, reward: np.ndarray, start: np.ndarray) -> None:
    n_actions, n_states = P.shape[0], P.shape[1]
    if reward.shape not in ((n_states,), (n_states, n_actions)):
        raise TaskError(f"the reward must have shape ({n_states},) or ({n_states}, {n_actions}), got {reward.shape}")
    if start.shape != (n_states,):
        raise TaskError(f"the start distribution must have shape ({n_states},), got {start.shape}")


def highest_reward_states(reward: np.ndarray) -> tuple[int, ...]:
    """The states of highest reward (``max_a R[x, a]`` for a state-action reward)."""
    best = reward if reward.ndim == 1 else reward.max(axis=1)
    if not np.all(np.isfinite(best)):
        return ()  # the Task's own check names the bad entry
    return tuple(int(x) for x in np.flatnonzero(best >= best.max() - 1e-12))


def _transitions(P):
    """A dense ``P[a, x, y]`` or a :class:`SparseModel` from what the caller gave."""
    from scipy import sparse

    if isinstance(P, SparseModel):
        return P
    if isinstance(P, (list, tuple)) and P and all(sparse.issparse(m) for m in P):
        try:
            model = SparseModel(sparse.vstack([sparse.csr_array(m) for m in P], format="csr"), len(P))
        except ValueError as err:
            raise TaskError(str(err)) from None
        return model.dense() if model.n_states <= 64 else model
    P = np.asarray(P, dtype=float)
    if P.ndim != 3 or P.shape[1] != P.shape[2] or 0 in P.shape:
        raise TaskError(f"P must have shape (n_actions, n_states, n_states), got {P.shape}")
    if P.shape[1] > DENSE_LIMIT:
        raise TaskError(f"a dense P of {P.shape[1]} states is above {DENSE_LIMIT}; give one scipy.sparse "
                        f"matrix per action instead")
    return P


def _restart(P, terminal: tuple[int, ...], start: np.ndarray):
    """``P`` with every action of every terminal state moving to the start distribution."""
    if isinstance(P, SparseModel):
        from scipy import sparse

        rows = sparse.lil_array(P.rows)
        for a in range(P.n_actions):
            for t in terminal:
                rows[a * P.n_states + t, :] = start
        return SparseModel(sparse.csr_array(rows), P.n_actions)
    P = np.array(P, dtype=float)
    P[:, list(terminal), :] = start
    return P


# --------------------------------------------------------------------------- Gymnasium

GYM_NAMES: dict[str, tuple[str, ...]] = {
    "FrozenLakeEnv": ("LEFT", "DOWN", "RIGHT", "UP"),
    "CliffWalkingEnv": ("UP", "RIGHT", "DOWN", "LEFT"),
    "TaxiEnv": ("SOUTH", "NORTH", "EAST", "WEST", "PICKUP", "DROPOFF"),
}
"""The action names of the toy-text envs, as their documentation gives them."""
TAXI_PLACES = ("R", "G", "Y", "B")


def from_gymnasium(env_id: str, gamma: float = GAMMA, **kwargs: Any) -> Task:
    """A task read once from a registered Gymnasium env with ``Discrete`` spaces and a toy-text
    ``unwrapped.P`` (``P[s][a] = [(p, s', r, terminated), ...]``); ``kwargs`` go to
    ``gymnasium.make`` (``map_name="8x8"``, ``is_slippery=False``).

    * Stochastic moves stay in the model (FrozenLake's slip).
    * A state entered by a terminating transition is terminal; the stream restarts from the
      env's start distribution there (what its ``reset`` draws).
    * The reward: where every transition into a state pays the same (FrozenLake: 1 on
      reaching the goal), it is the state reward ``r(x)`` of the paper, paid in that state
      (the same optimal policies, a step later); otherwise (Taxi's illegal pick-ups) the
      state-action reward ``R(x, a)``, expected over the next state.  :attr:`Task.notes` says which.
    * The goal states: the terminal states entered with the highest reward (FrozenLake's goal,
      Taxi's drop-offs), else the states of highest reward.
    """
    items = tuple(sorted(kwargs.items()))
    try:
        hash(items)
    except TypeError:  # an argument that cannot be a cache key (a list): read it afresh
        return _read_gymnasium(env_id, gamma, kwargs)
    return _cached_gymnasium(env_id, gamma, items)


@lru_cache(maxsize=16)
def _cached_gymnasium(env_id: str, gamma: float, items: tuple) -> Task:
    return _read_gymnasium(env_id, gamma, dict(items))


def _read_gymnasium(env_id: str, gamma: float, kwargs: dict[str, Any]) -> Task:
    import gymnasium as gym
    from gymnasium import spaces

    if not isinstance(env_id, str) or env_id not in gym.registry:
        near = [k for k in gym.registry if isinstance(env_id, str) and env_id.split("-")[0].lower() in k.lower()]
        hint = f"; did you mean {', '.join(near[:4])}?" if near else ""
        raise TaskError(f"unknown Gymnasium env id {env_id!r}{hint}")
    try:
        env = gym.make(env_id, **kwargs)
    except Exception as err:  # an env's own refusal of its arguments, whatever its type
        raise TaskError(f"gymnasium.make({env_id!r}, {', '.join(f'{k}={v!r}' for k, v in kwargs.items())}) "
                        f"failed: {type(err).__name__}: {err}") from None
    try:
        if not isinstance(env.observation_space, spaces.Discrete) or not isinstance(env.action_space, spaces.Discrete):
            raise TaskError(f"{env_id} has a {type(env.observation_space).__name__} observation space and a "
                            f"{type(env.action_space).__name__} action space; a finite task needs Discrete ones")
        table = getattr(env.unwrapped, "P", None)
        if not isinstance(table, Mapping) or not table:
            raise TaskError(f"{env_id} has no transition model: its unwrapped env has no toy-text P[s][a] table")
        n_states, n_actions = int(env.observation_space.n), int(env.action_space.n)
        start = getattr(env.unwrapped, "initial_state_distrib", None)
        if start is None:
            raise TaskError(f"{env_id} gives no start distribution (unwrapped.initial_state_distrib)")
        P, R3, done = _read_table(table, n_states, n_actions, env_id)
        states, actions = _gym_names(env, n_states, n_actions)
    finally:
        env.close()
    start = np.asarray(start, dtype=float)
    terminal = tuple(int(y) for y in np.flatnonzero(done.any(axis=(0, 1))))
    live = np.ones(n_states, dtype=bool)
    live[list(terminal)] = False  # moves out of a terminal state are replaced by the restart
    reward, notes = _reward_of(P, R3, live)
    if terminal:
        entering = np.where(P[:, live][:, :, list(terminal)] > 0, R3[:, live][:, :, list(terminal)], -np.inf)
        best_in = entering.max(axis=(0, 1))
        goal = tuple(t for t, v in zip(terminal, best_in) if v >= best_in.max() - 1e-12)
        notes.append(f"terminal: the {len(terminal)} states entered by a terminating move; "
                     f"goal: the {len(goal)} of them entered with the highest reward ({best_in.max():g})")
    else:
        goal = None
    kwargs_recorded = {k: kwargs[k] for k in sorted(kwargs)}
    return from_arrays(P, reward, gamma=gamma, start=start, terminal=terminal, goal=goal, states=states,
                       actions=actions, name=env_id + "".join(f":{k}={v}" for k, v in kwargs_recorded.items()),
                       source={"gym": env_id, "kwargs": kwargs_recorded, "gamma": gamma} if gamma != GAMMA
                       else {"gym": env_id, "kwargs": kwargs_recorded}, notes=notes)


def _read_table(table: Mapping, n_states: int, n_actions: int, env_id: str):
    """Dense ``P[a, x, y]``, the reward ``R3[a, x, y]`` of each move and ``done[a, x, y]``."""
    P = np.zeros((n_actions, n_states, n_states))
    R3 = np.zeros((n_actions, n_states, n_states))
    done = np.zeros((n_actions, n_states, n_states), dtype=bool)
    for x in range(n_states):
        row = table.get(x)
        if not isinstance(row, Mapping) or len(row) != n_actions:
            raise TaskError(f"{env_id}: P[{x}] must map each of the {n_actions} actions to its outcomes")
        for a in range(n_actions):
            for entry in row[a]:
                if len(entry) != 4:
                    raise TaskError(f"{env_id}: P[{x}][{a}] holds {entry!r}, not (prob, next, reward, terminated)")
                p, y, rew, term = entry
                y = int(y)
                if not 0 <= y < n_states:
                    raise TaskError(f"{env_id}: P[{x}][{a}] moves to state {y}, outside 0..{n_states - 1}")
                if p > 0 and (R3[a, x, y] != 0 or P[a, x, y] > 0) and R3[a, x, y] != rew:
                    raise TaskError(f"{env_id}: P[{x}][{a}] reaches state {y} with two rewards")
                P[a, x, y] += float(p)
                if p > 0:
                    R3[a, x, y] = float(rew)
                    done[a, x, y] |= bool(term)
    return P, R3, done


def _reward_of(P: np.ndarray, R3: np.ndarray, live: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """The state reward ``r(y)`` paid on entering ``y`` where every live move into ``y`` pays the
    same, else the expected ``R[x, a]``; with a note saying which."""
    reached = (P > 0) & live[None, :, None]
    n_states = P.shape[1]
    arrival = np.zeros(n_states)
    for y in range(n_states):
        paid = np.unique(R3[:, :, y][reached[:, :, y]])
        if len(paid) > 1:
            R = np.einsum("axy,axy->xa", P, R3)
            return R, [f"reward: R(x, a), the expected reward of the move (state {y} is entered with "
                       f"{len(paid)} different rewards)"]
        arrival[y] = paid[0] if len(paid) else 0.0
    return arrival, ["reward: r(x), what the env pays on entering x, paid in x (the same optimal policies)"]


def _gym_names(env, n_states: int, n_actions: int) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """States and actions as the env documents them (FrozenLake's tile and row/column, Taxi's
    decoded state), else indices."""
    unwrapped = env.unwrapped
    kind = type(unwrapped).__name__
    actions = GYM_NAMES.get(kind, tuple(f"a{k}" for k in range(n_actions)))
    if len(actions) != n_actions:
        actions = tuple(f"a{k}" for k in range(n_actions))
    desc = getattr(unwrapped, "desc", None)
    if kind == "FrozenLakeEnv" and desc is not None:
        ncol = desc.shape[1]
        states = tuple(f"{desc[s // ncol, s % ncol].decode()}({s // ncol},{s % ncol})" for s in range(n_states))
    elif kind == "TaxiEnv":
        def label(s: int) -> str:
            row, col, passenger, dest = unwrapped.decode(s)
            where = "taxi" if passenger == 4 else TAXI_PLACES[passenger]
            return f"({row},{col}) p:{where} d:{TAXI_PLACES[dest]}"
        states = tuple(label(s) for s in range(n_states))
    elif kind == "CliffWalkingEnv":
        ncol = 12
        states = tuple(f"({s // ncol},{s % ncol})" for s in range(n_states))
    else:
        states = tuple(f"s{s}" for s in range(n_states))
    if len(set(states)) != n_states:
        states = tuple(f"s{s}" for s in range(n_states))
    return states, actions


def as_task(task_or_game=None) -> Task:
    """The task a learner reads: a :class:`Task` as given, a recycling
    :class:`~lor_sim.game.spec.Game` as :func:`from_game` makes it, ``None`` the paper's game."""
    if isinstance(task_or_game, Task):
        return task_or_game
    if task_or_game is None:
        return from_game(PAPER_GAME)
    if isinstance(task_or_game, Game):
        return from_game(task_or_game)
    raise TaskError(f"expected a lor_sim.Task or a lor_sim.Game, got {task_or_game!r}")
