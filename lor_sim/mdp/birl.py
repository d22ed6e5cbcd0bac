"""Bayesian inverse reinforcement learning by PolicyWalk (paper Method 4.2.2, §4.4).

Ramachandran & Amir, "Bayesian Inverse Reinforcement Learning", IJCAI 2007 (the
paper's ref. [23]).  Given demonstrated pairs ``(x_i, a_i)``, ``i = 1..N``, and a model
``P[a, x, y]``, the reward ``r[x]`` is searched on the grid
``{-r_max, -r_max + delta, ..., r_max}^n`` (§4.4: "a fine discretization of the
space of reward functions") under the posterior

    log P(r | D) = sum_i [alpha Q*(x_i, a_i; r) - log sum_b exp(alpha Q*(x_i, b; r))]
                   + log prior(r) + const,

where ``Q*(.; r)`` is the optimal Q-function for ``r`` and ``alpha > 0`` is the
*confidence on the optimality of the demonstrated policy* of §4.4.  The first sum is
:func:`log_likelihood`, the paper's imitation metric.

PolicyWalk (R&A, Fig. 3) is a Metropolis chain on the grid that carries the policy
``pi`` optimal for its current reward, so that ``Q*`` of a proposal is usually
``Q^pi``, a linear function of the reward, and policy iteration is re-run (warm-started
from ``pi``) only when ``pi`` is no longer greedy.  See :func:`policy_walk`; over a state
reward the walk is incremental (:mod:`lor_sim.mdp.policy_walk_ops`: one column of
``(I - gamma P_pi)^{-1}`` per step, low-rank updates when the policy changes).

The reward is a state reward ``r[x]`` (the paper's, ``reward="state"``) or, with
``reward="state-action"``, a reward ``R[x, a]`` on the same grid per pair: §6's
*action level*.  A state reward cannot tell apart two actions with the same effect
(in the recycling game's ``(B, B)`` both touches clear the table, so
``Q*(x, TL; r) = Q*(x, TR; r)`` for every ``r[x]``); ``R[x, a]`` can.  Everything
below -- the posterior, the grid, the kernel, PolicyWalk -- is the same with the
``n x n_actions`` coordinates of ``R`` in place of the ``n`` of ``r`` (flattened in C
order, coordinate ``x * n_actions + a``).

Notes for a reader of the results:

* the reward is identified only in part: adding a constant to ``r`` or scaling it
  leaves the greedy policy unchanged, and states the demonstration never reaches
  are barely constrained, so read the *policy* and the *likelihood*, not single
  reward entries;
* with the uniform prior on a box, a larger scale sharpens the likelihood, so the
  MAP reward tends to sit on the faces of the box ``[-r_max, r_max]^n``.

Array layout as in :mod:`lor_sim.mdp.solvers`: ``P[a, x, y]``, ``r[x]``, ``Q[x, a]``,
``policy[x]``.  Numpy only; this module knows nothing of the game or of MuJoCo.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from lor_sim.mdp.estimation import UNSEEN_RULES, estimate_transition_model
from lor_sim.mdp.policy_walk_ops import GREEDY_TOLERANCE, StateRewardWalk
from lor_sim.mdp.solvers import greedy_policy, policy_iteration, validate_model
from lor_sim.mdp.walk_chain import OperatorWalk, run_walk

REWARD_KINDS = ("state", "state-action")
"""What the reward depends on: ``r[x]`` (the paper's) or ``R[x, a]`` (§6's action level)."""

LogPrior = Callable[[np.ndarray], float]
"""``log_prior(r) -> float``: the log prior density of a reward (``r[x]`` or ``R[x, a]``)
up to a constant; ``-inf`` marks rewards outside its support."""


def reward_shape(reward: str, n_states: int, n_actions: int) -> tuple[int, ...]:
    """``(n_states,)`` for a state reward, ``(n_states, n_actions)`` for a state-action one."""
    if reward not in REWARD_KINDS:
        raise ValueError(f"unknown reward kind {reward!r}; expected one of {', '.join(REWARD_KINDS)}")
    return (n_states,) if reward == "state" else (n_states, n_actions)


# --------------------------------------------------------------------------- likelihood


def demonstration_counts(
    states: np.ndarray, actions: np.ndarray, n_states: int, n_actions: int
) -> np.ndarray:
    """``N[x, a]``: how often the demonstration shows action ``a`` in state ``x``.

    ``states[i]``, ``actions[i]`` are the demonstrated pair ``(x_i, a_i)``; raises
    ``ValueError`` naming the first bad entry if they mismatch or leave the range.
    """
    states, actions = _validate_pairs(states, actions, n_states, n_actions)
    counts = np.zeros((n_states, n_actions))
    np.add.at(counts, (states, actions), 1.0)
    return counts


def log_likelihood_from_counts(Q: np.ndarray, counts: np.ndarray, alpha: float) -> float:
    """``sum_{x,a} N[x, a] [alpha Q(x, a) - log sum_b exp(alpha Q(x, b))]``.

    The Boltzmann likelihood of R&A eq. (3) over counts ``N[x, a]``
    (:func:`demonstration_counts`); ``Q[x, a]`` is ``Q*`` of the candidate reward.
    """
    scaled = alpha * np.asarray(Q, dtype=float)
    peak = scaled.max(axis=1)
    log_norm = peak + np.log(np.exp(scaled - peak[:, None]).sum(axis=1))
    return float((counts * scaled).sum() - counts.sum(axis=1) @ log_norm)


def log_likelihood(Q: np.ndarray, states: np.ndarray, actions: np.ndarray, alpha: float) -> float:
    """Log-likelihood of the demonstration, the imitation metric of §4.4.

    ``sum_i [alpha Q(x_i, a_i) - log sum_b exp(alpha Q(x_i, b))]`` for ``Q[x, a]``
    (normally ``Q*`` of a learnt reward) and demonstrated pairs ``states[i]``,
    ``actions[i]``; ``alpha > 0`` is the confidence of §4.4.  It is ``<= 0``, and ``0``
    only in the limit where every demonstrated action is strictly optimal by a margin
    that ``alpha`` makes infinite.
    """
    Q = np.asarray(Q, dtype=float)
    if Q.ndim != 2:
        raise ValueError(f"Q must have shape (n_states, n_actions), got {Q.shape}")
    _validate_alpha(alpha)
    return log_likelihood_from_counts(
        Q, demonstration_counts(states, actions, *Q.shape), float(alpha)
    )


def log_posterior(
    P: np.ndarray,
    r: np.ndarray,
    gamma: float,
    alpha: float,
    states: np.ndarray,
    actions: np.ndarray,
    log_prior: LogPrior | None = None,
) -> float:
    """Unnormalised ``log P(r | D)`` (R&A eq. (4)), solving ``Q*(.; r)`` from scratch.

    ``r`` is ``r[x]`` or ``R[x, a]`` (:func:`~lor_sim.mdp.solvers.policy_iteration` takes both).
    """
    Q = policy_iteration(P, r, gamma, atol=GREEDY_TOLERANCE).Q
    prior = 0.0 if log_prior is None else float(log_prior(np.asarray(r, dtype=float)))
    return log_likelihood(Q, states, actions, alpha) + prior


# --------------------------------------------------------------------------- the grid


def reward_levels(r_max: float, delta: float) -> np.ndarray:
    """The ``2 r_max / delta + 1`` values ``-r_max, -r_max + delta, ..., r_max`` one
    reward entry takes; ``delta`` must divide ``r_max`` (raises ``ValueError``)."""
    if not (np.isfinite(r_max) and r_max > 0):
        raise ValueError(f"r_max must be a positive number, got {r_max!r}")
    if not (np.isfinite(delta) and delta > 0):
        raise ValueError(f"delta must be a positive number, got {delta!r}")
    half = r_max / delta
    if abs(half - round(half)) > 1e-9 * max(1.0, half):
        raise ValueError(
            f"delta ({delta}) must divide r_max ({r_max}) into a whole number of steps; "
            f"r_max / delta = {half!r}"
        )
    half = int(round(half))
    return delta * np.arange(-half, half + 1, dtype=float)


def acceptance_probability(log_post_current: float, log_post_proposed: float) -> float:
    """Metropolis acceptance ``min(1, exp(log_post_proposed - log_post_current))``.

    :func:`policy_walk` accepts when ``log u < log_post_proposed - log_post_current``
    for ``u ~ U(0, 1)``, which happens with exactly this probability.
    """
    return float(np.exp(min(0.0, log_post_proposed - log_post_current)))


# --------------------------------------------------------------------------- PolicyWalk


@dataclass(frozen=True)
class BIRLResult:
    """What :func:`policy_walk` returns (Method 4.2.2).

    ``map_reward`` (``[x]``, or ``[x, a]`` when ``reward == "state-action"``) is the
    paper's "most likely reward": the highest-posterior grid point the chain visited.  Where
    several tie up to round-off (a saturated likelihood), the incremental walk scores the tied
    points again through the operators, so that every walk picks the same one, or on models too
    large for the operators takes the first in chain order
    (:func:`~lor_sim.mdp.walk_chain.map_index`).  ``mean_reward[x]`` is the
    average of ``chain[burn_in:]`` (same shape).  ``map_policy`` / ``mean_policy`` are greedy for
    ``map_Q`` / ``mean_Q``, the optimal Q-functions of those rewards (ties to the
    lowest action index): the learnt policy is optimal for the chosen estimate.
    ``map_log_likelihood`` / ``mean_log_likelihood`` are :func:`log_likelihood` of the
    demonstration under them, the imitation metric of §4.4.

    ``chain[t, ...]`` is the reward after step ``t`` and ``log_posterior_trace[t]`` its
    unnormalised log posterior (both of length ``n_steps``; the initial reward is not
    included).  ``acceptance_rate`` counts proposals off the grid as rejected.
    ``n_policy_iterations`` is how many times policy iteration was run during the
    walk (once per step with ``warm_start=False``).
    """

    map_reward: np.ndarray
    mean_reward: np.ndarray
    map_policy: np.ndarray
    mean_policy: np.ndarray
    map_Q: np.ndarray
    mean_Q: np.ndarray
    map_log_posterior: float
    map_log_likelihood: float
    mean_log_likelihood: float
    acceptance_rate: float
    log_posterior_trace: np.ndarray
    chain: np.ndarray
    burn_in: int
    n_policy_iterations: int
    reward_levels: np.ndarray
    alpha: float
    reward: str = "state"


def policy_walk(
    P: np.ndarray,
    states: np.ndarray,
    actions: np.ndarray,
    gamma: float,
    alpha: float,
    rng: np.random.Generator,
    *,
    n_steps: int = 10_000,
    r_max: float = 10.0,
    delta: float = 1.0,
    burn_in: int | None = None,
    r0: np.ndarray | None = None,
    log_prior: LogPrior | None = None,
    warm_start: bool = True,
    reward: str = "state",
    incremental: bool | None = None,
) -> BIRLResult:
    """Sample the BIRL posterior over rewards by PolicyWalk (R&A, Fig. 3; Method 4.2.2).

    ``P[a, x, y]`` is the model (known, or estimated: see :func:`birl_from_transitions`),
    ``states[i]``, ``actions[i]`` the demonstrated pairs ``(x_i, a_i)``, ``alpha > 0``
    the confidence of §4.4.  ``reward`` is ``"state"`` (``r[x]``, the paper's) or
    ``"state-action"`` (``R[x, a]``, §6's action level); each of its ``n`` coordinates
    lives on ``reward_levels(r_max, delta)``; the chain starts at ``r0`` (default: all
    zeros, the grid's centre) and the prior is ``log_prior`` (default: uniform on the grid).

    One step, from reward ``r`` with ``pi`` optimal for it:

    1. pick a coordinate ``i`` and a sign uniformly (``2 n`` moves) and propose
       ``r' = r +- delta e_i``; a proposal off the grid is a rejected move (the chain
       stays), which keeps the proposal symmetric and detailed balance exact;
    2. ``Q^pi(.; r')`` by policy evaluation; if ``pi`` is no longer greedy for it (up to
       :data:`GREEDY_TOLERANCE`), re-run policy iteration from ``pi`` to get ``pi'`` and
       ``Q*(.; r')``, else ``Q* = Q^pi``;
    3. accept with probability ``min(1, P(r' | D) / P(r | D))``, in log space.

    ``Q^pi`` is linear in the reward, and the loop (:func:`~lor_sim.mdp.walk_chain.run_walk`)
    reads it one of two ways.  Over a state reward ``r[x]`` with the default warm start the walk
    is incremental (:class:`~lor_sim.mdp.policy_walk_ops.StateRewardWalk`, the fastest at every
    size measured): ``M = (I - gamma P_pi)^{-1}`` is carried, a step adds ``+-delta`` times one
    column of it to ``V^pi`` and reads ``Q^pi`` through the sparse rows of ``P``, policy
    iteration is replayed step for step with its evaluations by the Woodbury identity, and an
    accepted change of policy updates ``M`` by a low-rank term.  Over a state-action reward
    ``R[x, a]`` (or with ``incremental=False``) ``Q^pi(.; R) = R @ L_pi`` through the operator
    ``L_pi`` of each policy, built once and cached
    (:class:`~lor_sim.mdp.walk_chain.OperatorWalk`).  With ``warm_start=False`` (a reference)
    every step solves ``r'`` from scratch by policy iteration from the all-zeros policy.  All
    give the same chain (the decisions compare with margins far above round-off);
    ``n_policy_iterations`` may differ by a few where a policy iteration meets actions whose
    values tie but for round-off.

    The random draws (state, sign and ``u`` for every step) are made up front from
    ``rng`` in blocks of :data:`RANDOM_BLOCK` steps: the same seed gives the same
    chain, and a shorter chain is a prefix of a longer one.  ``burn_in`` (default
    ``n_steps // 10``) steps are left out of the posterior mean only.
    """
    P = _validated_model(P, gamma)
    n_actions, n_states, _ = P.shape
    shape = reward_shape(reward, n_states, n_actions)
    _validate_alpha(alpha)
    counts = demonstration_counts(states, actions, n_states, n_actions)
    levels = reward_levels(r_max, delta)
    n_steps, burn_in = _validate_steps(n_steps, burn_in)
    k0 = _initial_indices(r0, levels, shape)
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy Generator (np.random.default_rng(seed)), got {rng!r}")
    walk = _run(P, gamma, levels, k0, _random_draws(rng, k0.size, n_steps), counts, float(alpha), log_prior, shape,
                warm_start, incremental is not False)
    return _result(P, gamma, walk, counts, float(alpha), burn_in, levels, reward, shape)


def _result(P, gamma, walk, counts, alpha, burn_in, levels, reward, shape) -> BIRLResult:
    """:class:`BIRLResult` of a finished :class:`~lor_sim.mdp.walk_chain.Walk`."""
    n_steps = len(walk.trace)
    chain = walk.chain.reshape((n_steps,) + shape)
    map_reward = chain[walk.map_step].copy()
    mean_reward = chain[burn_in:].mean(axis=0)
    map_Q = policy_iteration(P, map_reward, gamma, policy0=walk.map_policy, atol=GREEDY_TOLERANCE).Q
    mean_Q = policy_iteration(P, mean_reward, gamma, atol=GREEDY_TOLERANCE).Q
    return BIRLResult(
        map_reward=map_reward,
        mean_reward=mean_reward,
        map_policy=greedy_policy(map_Q),
        mean_policy=greedy_policy(mean_Q),
        map_Q=map_Q,
        mean_Q=mean_Q,
        map_log_posterior=float(walk.trace[walk.map_step]),
        map_log_likelihood=log_likelihood_from_counts(map_Q, counts, alpha),
        mean_log_likelihood=log_likelihood_from_counts(mean_Q, counts, alpha),
        acceptance_rate=walk.n_accepted / n_steps,
        log_posterior_trace=walk.trace,
        chain=chain,
        burn_in=burn_in,
        n_policy_iterations=walk.n_policy_iterations,
        reward_levels=levels,
        alpha=alpha,
        reward=reward,
    )


def _run(P, gamma, levels, k0, draws, counts, alpha, log_prior, shape, warm_start, incremental):
    """:func:`~lor_sim.mdp.walk_chain.run_walk` with the walker that serves the reward: the
    incremental :class:`~lor_sim.mdp.policy_walk_ops.StateRewardWalk` over a state reward with the
    warm start (unless ``incremental`` is false), else the cached operators of
    :class:`~lor_sim.mdp.walk_chain.OperatorWalk`, which is also the reference the incremental
    walk's MAP ties are scored by."""
    def score(Q: np.ndarray) -> float:
        return log_likelihood_from_counts(Q, counts, alpha)

    r0 = levels[k0]
    if len(shape) == 1 and warm_start and incremental:
        walker = StateRewardWalk(P, gamma, r0, counts, alpha)
        operators = OperatorWalk(P, gamma, r0, shape, score)

        def reference(r: np.ndarray, policy: np.ndarray) -> float:
            return score(operators.q_of(policy, r))

        # the reference's operators are as cheap as the one the walker keeps (walk_chain.map_index)
        return run_walk(walker, levels, k0, draws, log_prior, shape, reference if walker.small else None)
    return run_walk(OperatorWalk(P, gamma, r0, shape, score, warm_start), levels, k0, draws, log_prior, shape)


def birl_from_transitions(
    xs: np.ndarray,
    actions: np.ndarray,
    ys: np.ndarray,
    gamma: float,
    alpha: float,
    rng: np.random.Generator,
    *,
    P: np.ndarray | None = None,
    n_states: int | None = None,
    n_actions: int | None = None,
    unseen: str | None = None,
    **walk_options,
) -> BIRLResult:
    """Method 4.2.2 from transition triplets ``H = {(x_i, a_i, y_i)}``.

    With a known model ``P[a, x, y]`` (Table 3, "Optimal" and "Suboptimal" columns)
    only the pairs ``(x_i, a_i)`` are used.  Without one (``P=None``, the "No Model"
    column) the model is ``estimate_transition_model(xs, actions, ys, n_states,
    n_actions, unseen)`` (Method 4.1.3): the demonstration's own transitions, with
    pairs ``(x, a)`` never observed filled by the rule ``unseen`` (one of
    :data:`~lor_sim.mdp.estimation.UNSEEN_RULES`; ``None`` takes
    :func:`~lor_sim.mdp.estimation.estimate_transition_model`'s default, documented
    there).  ``walk_options`` go to :func:`policy_walk` (``reward="state-action"``
    among them for a reward ``R[x, a]``).
    """
    if P is None:
        if n_states is None or n_actions is None:
            raise ValueError("without a model P, give n_states and n_actions to estimate one")
        if unseen is not None and unseen not in UNSEEN_RULES:
            raise ValueError(
                f"unknown rule for unseen pairs {unseen!r}; expected one of {UNSEEN_RULES}"
            )
        xs, actions = _validate_pairs(xs, actions, n_states, n_actions)
        ys, _ = _validate_pairs(ys, actions, n_states, n_actions, name="ys")
        rule = {} if unseen is None else {"unseen": unseen}
        P = estimate_transition_model(xs, actions, ys, n_states, n_actions, **rule)
    return policy_walk(P, xs, actions, gamma, alpha, rng, **walk_options)


# --------------------------------------------------------------------------- helpers


RANDOM_BLOCK = 1024
"""PolicyWalk draws its randomness in blocks of this many steps, so that a chain of
``n`` steps is the prefix of a longer chain from the same seed."""


def _random_draws(
    rng: np.random.Generator, n_coords: int, n_steps: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per step: the coordinate to move, the sign of the move and ``log u``, ``u ~ U(0, 1)``."""
    moves, log_u = [], []
    for _ in range(-(-n_steps // RANDOM_BLOCK)):
        moves.append(rng.integers(2 * n_coords, size=RANDOM_BLOCK))
        log_u.append(np.log(rng.random(RANDOM_BLOCK)))
    move = np.concatenate(moves)[:n_steps]
    return move // 2, 2 * (move % 2) - 1, np.concatenate(log_u)[:n_steps]


def _validated_model(P: np.ndarray, gamma: float) -> np.ndarray:
    """``P[a, x, y]`` as floats, checked by :func:`validate_model`.

    An all-zero row ``P[a, x, :]`` is allowed: it is a *terminal* pair (the run ends
    after it, as an estimated model may mark pairs never observed), and every
    solver used here handles it since ``I - gamma P_pi`` stays invertible.  A model that
    passes is seen in two passes (row sums, minimum); only one that may fail goes through
    :func:`validate_model`, for its message.
    """
    P = np.asarray(P, dtype=float)
    if P.ndim != 3 or P.shape[1] != P.shape[2]:
        raise ValueError(f"P must have shape (n_actions, n_states, n_states), got {P.shape}")
    if P.size and isinstance(gamma, (int, float, np.floating)) and 0.0 <= float(gamma) < 1.0:
        sums = P.sum(axis=2)  # not finite if any entry is not
        if np.isfinite(sums).all() and P.min() >= 0.0 and np.all((np.abs(sums - 1.0) <= 1e-8) | (sums == 0.0)):
            return P
    terminal = np.all(P == 0.0, axis=2)
    validate_model(P + terminal[:, :, None] * np.eye(P.shape[1]), np.zeros(P.shape[1]), gamma)
    return P


def _as_index_array(values: np.ndarray, name: str) -> np.ndarray:
    array = np.asarray(values)
    if array.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array of indices, got shape {array.shape}")
    if array.size and not np.issubdtype(array.dtype, np.integer):
        if not (np.issubdtype(array.dtype, np.number) and np.all(array == np.round(array))):
            raise ValueError(f"{name} must hold integer indices, got {array[:5]!r}...")
    return array.astype(int)


def _validate_pairs(
    states: np.ndarray,
    actions: np.ndarray,
    n_states: int,
    n_actions: int,
    name: str = "states",
) -> tuple[np.ndarray, np.ndarray]:
    states = _as_index_array(states, name)
    actions = _as_index_array(actions, "actions")
    if states.shape != actions.shape:
        raise ValueError(
            f"{name} and actions must pair up, got {states.size} {name} and {actions.size} actions"
        )
    for array, label, bound in ((states, name, n_states), (actions, "actions", n_actions)):
        bad = np.flatnonzero((array < 0) | (array >= bound))
        if bad.size:
            raise ValueError(f"{label}[{bad[0]}] = {array[bad[0]]} is outside 0..{bound - 1}")
    return states, actions


def _validate_alpha(alpha: float) -> None:
    if not isinstance(alpha, (int, float, np.number)) or not (np.isfinite(alpha) and alpha > 0):
        raise ValueError(
            f"alpha (the confidence of §4.4) must be a positive number, got {alpha!r}"
        )


def _validate_steps(n_steps: int, burn_in: int | None) -> tuple[int, int]:
    if int(n_steps) != n_steps or n_steps < 1:
        raise ValueError(f"n_steps must be a positive integer, got {n_steps!r}")
    n_steps = int(n_steps)
    burn_in = n_steps // 10 if burn_in is None else burn_in
    if int(burn_in) != burn_in or not 0 <= burn_in < n_steps:
        raise ValueError(f"burn_in must be an integer in [0, n_steps={n_steps}), got {burn_in!r}")
    return n_steps, int(burn_in)


def _initial_indices(r0: np.ndarray | None, levels: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """Flat grid indices ``k[i]`` of the start ``r0`` (default: the centre, reward 0)."""
    centre = (len(levels) - 1) // 2
    if r0 is None:
        return np.full(int(np.prod(shape)), centre)
    r0 = np.asarray(r0, dtype=float)
    if r0.shape != shape:
        raise ValueError(f"r0 must have shape {shape}, got {r0.shape}")
    r0 = r0.ravel()
    delta = levels[1] - levels[0] if len(levels) > 1 else 1.0
    k = np.round((r0 - levels[0]) / delta).astype(int)
    nearest = levels[np.clip(k, 0, len(levels) - 1)]
    off = np.flatnonzero((k < 0) | (k >= len(levels)) | ~np.isclose(nearest, r0))
    if off.size:
        x = off[0]
        where = x if len(shape) == 1 else tuple(int(i) for i in np.unravel_index(x, shape))
        raise ValueError(
            f"r0[{where}] = {r0[x]} is not on the reward grid "
            f"{levels[0]}, {levels[0] + delta}, ..., {levels[-1]}"
        )
    return k
