"""Q-learning with epsilon-greedy exploration (paper §3.2, eq. (2)).

``Q_{t+1}(x_t, a_t) = (1 - alpha_t) Q_t(x_t, a_t) + alpha_t [r_t + gamma max_b Q_t(x_{t+1}, b)]``

with ``r_t = r(x_t)`` (the paper's reward depends on the state, §3.1), or ``r_t = R(x_t, a_t)``
for a task whose reward depends on the action too (``R[x, a]``, one axis more).  The paper
states neither the exploration schedule nor the step sizes; ours
(:class:`QLearningConfig`) are:

* learning rate ``alpha_t(x, a) = n_t(x, a) ** -lr_exponent`` where ``n_t(x, a)``
  counts the updates of ``(x, a)`` so far, this one included.  With the default
  exponent 0.8 it satisfies the Robbins-Monro conditions the paper quotes below
  eq. (2) (``sum alpha = inf``, ``sum alpha^2 < inf``), and the first update of a
  pair takes ``alpha = 1``, which suits the game's deterministic moves;
* ``epsilon_t`` decays geometrically from ``epsilon_start`` at ``t = 0`` to
  ``epsilon_end`` at the last step;
* greedy ties (actions within ``tie_atol`` of the best) are broken uniformly at
  random, so an uninformed ``Q0 = 0`` does not always pick action 0.

Randomness comes from pre-drawn uniforms, four per step (explore?, random
action, greedy tie, transition), drawn for each run from that run's own
``numpy.random.Generator`` (:func:`draw_uniforms`).  A run therefore gives the
same result whether it is simulated alone or in a vectorised batch of many runs,
and :func:`q_learning_reference` (a plain per-run loop) reproduces
:func:`q_learning` exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from lor_sim.mdp.sparse import SparseModel, require_dense

N_UNIFORMS = 4
"""Uniform draws per step: exploration coin, random action, greedy tie, transition."""


@dataclass(frozen=True)
class QLearningConfig:
    """Exploration and step-size schedule of eq. (2) (see the module docstring)."""

    steps: int = 200
    gamma: float = 0.9
    epsilon_start: float = 0.3
    epsilon_end: float = 0.01
    lr_exponent: float = 0.8
    tie_atol: float = 1e-9

    def __post_init__(self) -> None:
        if int(self.steps) != self.steps or self.steps < 1:
            raise ValueError(f"steps must be a positive integer, got {self.steps!r}")
        if not 0.0 <= self.gamma < 1.0:
            raise ValueError(f"gamma must lie in [0, 1), got {self.gamma!r}")
        for name in ("epsilon_start", "epsilon_end"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name} must lie in [0, 1], got {value!r}")
        if self.epsilon_end > 0 and self.epsilon_start == 0:
            raise ValueError("epsilon_start must be positive when epsilon_end is")
        if not 0.5 < self.lr_exponent <= 1.0:
            raise ValueError(
                f"lr_exponent must lie in (0.5, 1] for the Robbins-Monro conditions, "
                f"got {self.lr_exponent!r}"
            )

    def epsilon(self, t: np.ndarray | int) -> np.ndarray:
        """``epsilon_t``: geometric decay from ``epsilon_start`` to ``epsilon_end``."""
        t = np.asarray(t, dtype=float)
        if self.epsilon_start == 0:
            return np.zeros_like(t)
        if self.steps == 1 or self.epsilon_end == 0:
            ratio = 0.0 if self.epsilon_end == 0 else 1.0
            return self.epsilon_start * np.where(t == 0, 1.0, ratio)
        return self.epsilon_start * (self.epsilon_end / self.epsilon_start) ** (t / (self.steps - 1))

    def learning_rate(self, n: np.ndarray | int) -> np.ndarray:
        """``alpha = n ** -lr_exponent`` for the ``n``-th update of a pair (``n >= 1``)."""
        return np.asarray(n, dtype=float) ** -self.lr_exponent


@dataclass(frozen=True)
class QLearningRun:
    """Result of one or many (leading axis) Q-learning runs.

    ``states[t]``, ``actions[t]``, ``rewards[t]`` are ``x_t``, ``a_t``, ``r_t`` for
    ``t = 0..steps-1``; ``Q`` is the final estimate; ``goal_visits`` counts the
    steps spent in ``goal_state`` (one state or a sequence of them; ``None`` if no goal was given).
    """

    Q: np.ndarray
    states: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    goal_visits: np.ndarray | None

    @property
    def total_reward(self) -> np.ndarray:
        """Cumulative reward after each step (the curves of the paper's Figs. 3-6)."""
        return np.cumsum(self.rewards, axis=-1)


def draw_uniforms(rngs: list[np.random.Generator], steps: int) -> np.ndarray:
    """``U[run, t, k]``: the :data:`N_UNIFORMS` uniforms per step of each run."""
    return np.stack([rng.random((steps, N_UNIFORMS)) for rng in rngs])


def choose_actions(
    Q: np.ndarray, x: np.ndarray, u: np.ndarray, epsilon: float, tie_atol: float
) -> np.ndarray:
    """Epsilon-greedy actions for a batch: ``Q[run, x, a]``, ``x[run]``, ``u[run, 0:3]``."""
    runs = np.arange(Q.shape[0])
    q = Q[runs, x]  # [run, a]
    n_actions = q.shape[-1]
    tied = q >= q.max(axis=-1, keepdims=True) - tie_atol
    k = np.floor(u[:, 2] * tied.sum(axis=-1)).astype(int)
    greedy = np.argmax(np.cumsum(tied, axis=-1) > k[:, None], axis=-1)
    random_action = np.minimum((u[:, 1] * n_actions).astype(int), n_actions - 1)
    return np.where(u[:, 0] < epsilon, random_action, greedy)


def sample_next_states(cdf: np.ndarray, a: np.ndarray, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Inverse-CDF sampling ``y ~ P[a, x, :]`` with ``cdf = cumsum(P, axis=-1)``."""
    rows = cdf[a, x]  # [run, y]
    y = (rows <= u[:, None]).sum(axis=-1)
    return np.minimum(y, cdf.shape[-1] - 1)


def next_state_sampler(P: np.ndarray | SparseModel) -> Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """``sample(a, x, u)``: inverse-CDF draws ``y ~ P[a, x, :]`` for a batch, from a dense ``P``
    (:func:`sample_next_states` on its cumulative sums) or a
    :class:`~lor_sim.mdp.sparse.SparseModel` (its sampler: the very same draws)."""
    if isinstance(P, SparseModel):
        return P.sample_next_states
    cdf = np.cumsum(np.asarray(P, dtype=float), axis=-1)
    return lambda a, x, u: sample_next_states(cdf, a, x, u)


def td_update(
    Q: np.ndarray,
    counts: np.ndarray,
    x: np.ndarray,
    a: np.ndarray,
    reward: np.ndarray,
    y: np.ndarray,
    config: QLearningConfig,
    active: np.ndarray | None = None,
) -> None:
    """Eq. (2) in place on a batch ``Q[run, x, a]``; rows with ``active`` False are skipped."""
    runs = np.arange(Q.shape[0])
    if active is not None:
        runs, x, a, reward, y = runs[active], x[active], a[active], reward[active], y[active]
    counts[runs, x, a] += 1
    alpha = config.learning_rate(counts[runs, x, a])
    target = reward + config.gamma * Q[runs, y].max(axis=-1)
    Q[runs, x, a] = (1.0 - alpha) * Q[runs, x, a] + alpha * target


def q_learning(
    P: np.ndarray | SparseModel,
    r: np.ndarray,
    Q0: np.ndarray,
    start_states: np.ndarray,
    uniforms: np.ndarray,
    config: QLearningConfig = QLearningConfig(),
    goal_state: int | tuple[int, ...] | None = None,
) -> QLearningRun:
    """Vectorised Q-learning of many runs at once on the model ``(P, r)``.

    ``Q0[run, x, a]`` (or one ``Q0[x, a]`` for every run), ``start_states[run]``,
    ``uniforms[run, t, k]`` from :func:`draw_uniforms`.  Each step samples
    ``x_{t+1} ~ P[a_t, x_t, :]`` exactly as the Gymnasium env does.  ``P`` may be a
    :class:`~lor_sim.mdp.sparse.SparseModel`, whose sampler draws the very same next
    states from the same uniforms.
    """
    P = P if isinstance(P, SparseModel) else np.asarray(P, dtype=float)
    n_actions, n_states, _ = P.shape
    sample = next_state_sampler(P)
    r = np.asarray(r, dtype=float)
    state_action = r.ndim == 2
    start_states = np.asarray(start_states, dtype=int)
    n_runs = start_states.shape[0]
    if uniforms.shape[:2] != (n_runs, config.steps) or uniforms.shape[2] < N_UNIFORMS:
        raise ValueError(
            f"uniforms must have shape ({n_runs}, {config.steps}, {N_UNIFORMS}), got {uniforms.shape}"
        )
    Q = np.array(np.broadcast_to(Q0, (n_runs, n_states, n_actions)), dtype=float)
    counts = np.zeros(Q.shape, dtype=np.int64)
    states = np.empty((n_runs, config.steps), dtype=int)
    actions = np.empty((n_runs, config.steps), dtype=int)
    rewards = np.empty((n_runs, config.steps))
    x = start_states.copy()
    for t in range(config.steps):
        u = uniforms[:, t]
        a = choose_actions(Q, x, u, float(config.epsilon(t)), config.tie_atol)
        y = sample(a, x, u[:, 3])
        reward = r[x, a] if state_action else r[x]
        td_update(Q, counts, x, a, reward, y, config)
        states[:, t], actions[:, t], rewards[:, t] = x, a, reward
        x = y
    visits = None if goal_state is None else np.isin(states, goal_state).sum(axis=-1)
    return QLearningRun(Q, states, actions, rewards, visits)


def q_learning_reference(
    P: np.ndarray,
    r: np.ndarray,
    Q0: np.ndarray,
    start_state: int,
    uniforms: np.ndarray,
    config: QLearningConfig = QLearningConfig(),
    goal_state: int | None = None,
) -> QLearningRun:
    """One run of eq. (2) as a plain Python loop: the baseline :func:`q_learning` must match."""
    require_dense(P, "q_learning_reference")
    P = np.asarray(P, dtype=float)
    Q = np.array(Q0, dtype=float)
    n_actions, n_states, _ = P.shape
    counts = np.zeros((n_states, n_actions), dtype=np.int64)
    cdf = np.cumsum(P, axis=-1)
    states, actions, rewards = [], [], []
    x = int(start_state)
    for t in range(config.steps):
        u0, u1, u2, u3 = uniforms[t, :N_UNIFORMS]
        q = Q[x]
        if u0 < float(config.epsilon(t)):
            a = min(int(u1 * n_actions), n_actions - 1)
        else:
            best = q.max()
            tied = [b for b in range(n_actions) if q[b] >= best - config.tie_atol]
            a = tied[int(np.floor(u2 * len(tied)))]
        y = min(int((cdf[a, x] <= u3).sum()), n_states - 1)
        reward = float(r[x, a] if r.ndim == 2 else r[x])
        counts[x, a] += 1
        alpha = float(config.learning_rate(counts[x, a]))
        Q[x, a] = (1.0 - alpha) * Q[x, a] + alpha * (reward + config.gamma * Q[y].max())
        states.append(x)
        actions.append(a)
        rewards.append(reward)
        x = y
    states_arr = np.array(states)
    visits = None if goal_state is None else np.array((states_arr == goal_state).sum())
    return QLearningRun(Q, states_arr, np.array(actions), np.array(rewards), visits)


def q_learning_env(
    step: Callable[[int], tuple[int, float]],
    start_state: int,
    Q0: np.ndarray,
    rng: np.random.Generator,
    config: QLearningConfig = QLearningConfig(),
    goal_state: int | None = None,
) -> QLearningRun:
    """Eq. (2) against any world: ``step(action) -> (next_state, reward)``.

    The same exploration and update as :func:`q_learning`, for worlds with no
    transition matrix (the physics robot, a Gymnasium env).  The transition
    uniform of each step is drawn but unused, so the exploration draws line up
    with :func:`q_learning`'s for the same generator.
    """
    Q = np.array(Q0, dtype=float)[None]
    counts = np.zeros(Q.shape, dtype=np.int64)
    states, actions, rewards = [], [], []
    x = np.array([int(start_state)])
    for t in range(config.steps):
        u = rng.random((1, N_UNIFORMS))
        a = choose_actions(Q, x, u, float(config.epsilon(t)), config.tie_atol)
        y, reward = step(int(a[0]))
        td_update(Q, counts, x, a, np.array([float(reward)]), np.array([int(y)]), config)
        states.append(int(x[0]))
        actions.append(int(a[0]))
        rewards.append(float(reward))
        x = np.array([int(y)])
    states_arr = np.array(states)
    visits = None if goal_state is None else np.array((states_arr == goal_state).sum())
    return QLearningRun(Q[0], states_arr, np.array(actions), np.array(rewards), visits)


def q_learning_replay(
    Q0: np.ndarray,
    x: np.ndarray,
    a: np.ndarray,
    reward: np.ndarray,
    y: np.ndarray,
    mask: np.ndarray,
    config: QLearningConfig = QLearningConfig(),
) -> np.ndarray:
    """Apply eq. (2) once per observed tuple ``(x_i, a_i, r_i, y_i)``, in order (Method 4.1.4).

    Batched: ``x[run, i]`` etc. with ``mask[run, i]`` marking real tuples (padding
    is skipped).  Step sizes follow ``config.learning_rate`` with counts local to
    the replay.  Returns the new ``Q[run, x, a]``.
    """
    x, a, y = (np.asarray(v, dtype=int) for v in (x, a, y))
    reward = np.asarray(reward, dtype=float)
    mask = np.asarray(mask, dtype=bool)
    Q = np.array(np.broadcast_to(Q0, (x.shape[0],) + np.shape(Q0)[-2:]), dtype=float)
    counts = np.zeros(Q.shape, dtype=np.int64)
    for i in range(x.shape[1]):
        td_update(Q, counts, x[:, i], a[:, i], reward[:, i], y[:, i], config, active=mask[:, i])
    return Q
