"""Methods 4.1.1-4.1.4: a demonstration gives Q-learning an informed start ``Q0``.

The task (the reward ``r``) is known in all four (§4.1).  Every builder is a
function of index arrays with a leading batch axis -- ``x[run, i]``,
``a[run, i]``, ``r[run, i]``, ``y[run, i]`` and ``mask[run, i]`` marking real
entries of padded demonstrations -- and returns ``Q0[run, x, a]``, so one call
serves a thousand seeds.  :func:`initial_q` takes a single
:class:`~lor_sim.lor.demonstration.Demonstration`.

Choices where the paper is silent:

* 4.1.1 -- a state the demonstration never leaves has an all-zero row in
  ``P*``: its value is its own reward, ``V(x) = r(x)``, with no guess about its
  future (``I - gamma P*`` stays invertible).  Counts ``N(x, y)`` come from
  consecutive states of the path.
* 4.1.3 -- pairs ``(x, a)`` never observed get an all-zero row of ``P_hat`` (the
  ``"terminal"`` rule of :mod:`lor_sim.mdp.estimation`: the value of an untried
  pair is its immediate reward, nothing is guessed about its future), then value
  iteration on ``(P_hat, r)`` gives ``Q0 = Q*(P_hat, r)``.  The rule matters: with
  ``"self-loop"`` the untried actions at the empty table become a phantom
  ``+10``-forever loop that inflates every value, and with 1000 seeds 4.1.3 then
  falls *below* pure RL (31.7% vs 32.9% of steps at the goal with an optimal
  demonstration, against 41.8% with ``"terminal"``).
* 4.1.4 -- the ``N`` tuples are replayed once, in order, through eq. (2) from
  ``Q = 0`` with the learner's own step sizes (``alpha = n^-0.8``, ``n`` counting
  the replay's updates of the pair).  The learner that follows starts its counts
  afresh: ``Q0`` is only its initial estimate.

A task whose reward depends on the action, ``R[x, a]`` (Taxi's illegal pick-ups): 4.1.3 solves
``(P_hat, R)`` and an untried pair's value is ``R(x, a)``; 4.1.1 sees no actions, so the reward of
an observed move ``x -> y`` is ``R`` expected over the actions that make it, ``p(a | x, y) ∝
P_a(x, y)`` (the model is known in 4.1.1), a state's chain reward the mean over its observed moves,
and a state the path never leaves is worth ``max_a R(x, a)``; both are solved run by run on the
visited states.
"""

from __future__ import annotations

import numpy as np

from lor_sim.lor.demonstration import KIND_FIELDS, Demonstration, DemonstrationError
from lor_sim.mdp.estimation import estimate_sparse_terminal_model, model_from_counts
from lor_sim.mdp.qlearning import QLearningConfig, q_learning_replay
from lor_sim.mdp.solvers import bellman_q, chain_value, value_iteration_result
from lor_sim.lor.registry import KNOWN_TASK_METHODS, REGISTRY

Q0_TOLERANCE = 1e-8
COMPACT_STATES = 64
"""Above this many states (more than three slots) Methods 4.1.1 and 4.1.3 solve each run on
the states its demonstration visits (every other state's value is its own reward, as the
module docstring's rules say), exactly and in linear solves, instead of the batched dense
model of every run at once (six gigabytes at four slots)."""


def q0_pure_rl(n_runs: int, n_states: int, n_actions: int) -> np.ndarray:
    """Pure trial and error: ``Q0 = 0``."""
    return np.zeros((n_runs, n_states, n_actions))


def q0_state_sequence(
    x: np.ndarray, y: np.ndarray, mask: np.ndarray, P: np.ndarray, r: np.ndarray, gamma: float
) -> np.ndarray:
    """Method 4.1.1: ``Q0(x, a) = r(x) + gamma sum_y P_a(x, y) V*(y)``, ``V* = (I - gamma P*)^{-1} r``.

    ``P*(x, y) = N(x, y) / sum_z N(x, z)`` from the observed moves ``x -> y``
    (consecutive states of the path); unvisited rows are zero (module docstring).
    """
    n_runs = x.shape[0]
    n_states = P.shape[-1]
    if n_states > COMPACT_STATES or r.ndim == 2:
        return _compact_runs(_state_sequence_values, x, None, y, mask, P, r, gamma)
    counts = np.zeros((n_runs, n_states, n_states))
    runs = np.broadcast_to(np.arange(n_runs)[:, None], x.shape)
    np.add.at(counts, (runs[mask], x[mask], y[mask]), 1.0)
    totals = counts.sum(axis=-1, keepdims=True)
    P_chain = np.divide(counts, totals, out=np.zeros_like(counts), where=totals > 0)
    V = chain_value(P_chain, np.broadcast_to(r, (n_runs, n_states)), gamma)
    return bellman_q(P, r, gamma, V)


def q0_state_actions(x: np.ndarray, a: np.ndarray, mask: np.ndarray, n_states: int, n_actions: int) -> np.ndarray:
    """Method 4.1.2: ``Q0(x_i, a_i) = 1`` for every demonstrated pair, 0 otherwise."""
    n_runs = x.shape[0]
    Q0 = np.zeros((n_runs, n_states, n_actions))
    runs = np.broadcast_to(np.arange(n_runs)[:, None], x.shape)
    Q0[runs[mask], x[mask], a[mask]] = 1.0
    return Q0


def q0_transitions(
    x: np.ndarray,
    a: np.ndarray,
    y: np.ndarray,
    mask: np.ndarray,
    r: np.ndarray,
    gamma: float,
    n_actions: int,
    unseen: str = "terminal",
) -> np.ndarray:
    """Method 4.1.3: value iteration on the estimated model ``P_hat`` and the known ``r``."""
    n_runs = x.shape[0]
    n_states = r.shape[0]  # r[x] or R[x, a]
    if n_states > COMPACT_STATES and unseen == "terminal":
        return _compact_runs(_transition_values, x, a, y, mask, n_actions, r, gamma)
    counts = np.zeros((n_runs, n_actions, n_states, n_states))
    runs = np.broadcast_to(np.arange(n_runs)[:, None], x.shape)
    np.add.at(counts, (runs[mask], a[mask], x[mask], y[mask]), 1.0)
    P_hat = model_from_counts(counts, unseen)
    return value_iteration_result(P_hat, np.broadcast_to(r, (n_runs,) + r.shape), gamma, tol=Q0_TOLERANCE).Q


def q0_transition_rewards(
    x: np.ndarray,
    a: np.ndarray,
    rewards: np.ndarray,
    y: np.ndarray,
    mask: np.ndarray,
    n_states: int,
    n_actions: int,
    config: QLearningConfig,
) -> np.ndarray:
    """Method 4.1.4: ``N`` iterations of eq. (2) over the observed tuples, from ``Q = 0``."""
    return q_learning_replay(np.zeros((n_states, n_actions)), x, a, rewards, y, mask, config)


def _compact_runs(values, x, a, y, mask, model, r, gamma) -> np.ndarray:
    """``Q0[run, x, a]`` run by run from ``values(seen, xs, as, ys, model, r, gamma)``, which
    solves one run on its visited states ``seen`` (sorted; ``xs``, ``ys`` indices into it)."""
    out = []
    for run in range(x.shape[0]):
        keep = mask[run]
        seen, inverse = np.unique(np.concatenate([x[run, keep], y[run, keep]]), return_inverse=True)
        k = int(keep.sum())
        acts = None if a is None else a[run, keep]
        out.append(values(seen, inverse[:k], acts, inverse[k:], model, r, gamma))
    return np.stack(out)


def _state_sequence_values(seen, xs, _, ys, P, r, gamma) -> np.ndarray:
    """Method 4.1.1 on the visited states: ``V`` solved there by a sparse solve (a state the path
    never leaves keeps ``V = r``), ``V = r`` elsewhere, then ``Q0``."""
    from lor_sim.mdp.solvers import q_from_v

    chain = estimate_sparse_terminal_model(xs, np.zeros(len(xs), dtype=np.int64), ys, len(seen), 1)
    if r.ndim == 1:
        V, chain_reward = np.array(r, dtype=float), r[seen]
    else:
        V, chain_reward = r.max(axis=1), _move_rewards(P, r, seen, xs, ys)
    V[seen] = chain.policy_value(np.zeros(len(seen) + 1, dtype=np.int64), np.append(chain_reward, 0.0), gamma)[:-1]
    return q_from_v(P, r, gamma, V)


def _move_rewards(P, R: np.ndarray, seen: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Method 4.1.1 with a reward ``R[x, a]``: each visited state's mean over its observed moves
    ``x -> y`` of ``sum_a p(a | x, y) R(x, a)``, ``p(a | x, y) ∝ P_a(x, y)`` (module docstring); a
    state never left keeps ``max_a R(x, a)``."""
    from lor_sim.mdp.sparse import SparseModel

    x, y = seen[xs], seen[ys]
    if isinstance(P, SparseModel):
        flat = (np.arange(P.n_actions)[None, :] * P.n_states + x[:, None]).ravel()  # row a * n + x, move-major
        weights = np.asarray(P.rows[flat, np.repeat(y, P.n_actions)]).reshape(len(x), P.n_actions)
    else:
        weights = np.asarray(P)[:, x, y].T  # [move, a]
    totals = weights.sum(axis=1, keepdims=True)
    weights = np.divide(weights, totals, out=np.full_like(weights, 1.0 / weights.shape[1]), where=totals > 0)
    move_reward = (weights * R[x]).sum(axis=1)
    total = np.bincount(xs, weights=move_reward, minlength=len(seen))
    count = np.bincount(xs, minlength=len(seen))
    return np.where(count > 0, total / np.maximum(count, 1), R[seen].max(axis=1))


def _transition_values(seen, xs, acts, ys, n_actions, r, gamma) -> np.ndarray:
    """Method 4.1.3 on the visited states (the ``"terminal"`` rule: an untried pair's value is
    its reward, so every state never visited has ``Q = r``), solved exactly on the sparse model."""
    from lor_sim.mdp.solvers import value_iteration

    model = estimate_sparse_terminal_model(xs, acts, ys, len(seen), n_actions)
    absorbing = np.zeros((1,) + r.shape[1:])  # the estimated model's extra state: nothing more
    _, Q_seen = value_iteration(model, np.concatenate([r[seen], absorbing]), gamma, tol=Q0_TOLERANCE)
    Q = np.array(r, dtype=float) if r.ndim == 2 else np.repeat(np.asarray(r, dtype=float)[:, None], n_actions, axis=1)
    Q[seen] = Q_seen[:-1]
    return Q


def initial_q_batch(
    method: str,
    x: np.ndarray,
    a: np.ndarray,
    rewards: np.ndarray,
    y: np.ndarray,
    mask: np.ndarray,
    P: np.ndarray,
    r: np.ndarray,
    config: QLearningConfig,
    unseen: str = "terminal",
) -> np.ndarray:
    """``Q0[run, x, a]`` of ``method`` for a batch of padded demonstrations.

    For 4.1.1 the arrays are the path's moves ``x[run, i] -> y[run, i]``; ``unseen`` is
    4.1.3's rule for pairs the demonstration never shows.
    """
    n_actions, n_states = P.shape[0], P.shape[1]  # P[a, x, y], dense or a SparseModel
    gamma = config.gamma
    if method == "pure-rl":
        return q0_pure_rl(x.shape[0], n_states, n_actions)
    if method == "4.1.1":
        return q0_state_sequence(x, y, mask, P, r, gamma)
    if method == "4.1.2":
        return q0_state_actions(x, a, mask, n_states, n_actions)
    if method == "4.1.3":
        return q0_transitions(x, a, y, mask, r, gamma, n_actions, unseen)
    if method == "4.1.4":
        return q0_transition_rewards(x, a, rewards, y, mask, n_states, n_actions, config)
    raise ValueError(f"unknown method {method!r}; expected one of {', '.join(KNOWN_TASK_METHODS)}")


def initial_q(method: str, demo: Demonstration | None, P: np.ndarray, r: np.ndarray, config: QLearningConfig) -> np.ndarray:
    """``Q0[x, a]`` of ``method`` from one demonstration (``None`` for pure RL)."""
    if method not in KNOWN_TASK_METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of {', '.join(KNOWN_TASK_METHODS)}")
    if method == "pure-rl":
        return q0_pure_rl(1, P.shape[1], P.shape[0])[0]
    if demo is None:
        raise DemonstrationError(f"method {method} needs a demonstration")
    need = REGISTRY[method].demo_kind
    if not set(KIND_FIELDS[need]) <= set(demo.fields):
        raise DemonstrationError(
            f"method {method} needs a {need} demonstration (fields {', '.join(KIND_FIELDS[need])}); "
            f"got a {demo.kind} one"
        )
    if method == "4.1.1":
        x, y = demo.path_transitions()
        a = np.full(len(x), -1)
        rewards = np.full(len(x), np.nan)
    else:
        x, a, rewards, y = demo.x, demo.a, demo.r, demo.y
    mask = np.ones((1, len(x)), dtype=bool)
    return initial_q_batch(method, x[None], a[None], rewards[None], y[None], mask, P, r, config)[0]
