"""The field's inverse reinforcement learning as a peer of Method 4.2.2.

Method 4.2.2 turns demonstrated transitions into a reward; so does maximum-entropy IRL,
the field's standard, here through the PyPI package ``irl-maxent`` (qzed/irl-maxent):

* maximum entropy IRL, Ziebart, Maas, Bagnell & Dey (2008), Algorithm 1;
* maximum causal entropy IRL, Ziebart (2010, PhD thesis), Algorithms 9.1 and 9.3 with
  the discounted soft-value backup of §9.3, and exponentiated gradient ascent
  (Algorithm 10.5).

Everything here works on arrays: the model ``P[a, x, y]`` and the demonstrated
transitions ``x[i] -a[i]-> y[i]`` (the layout of :mod:`lor_sim.mdp`), so any task -- the
recycling game or another -- can be handed to the peer.  :func:`policy_quality` grades
any deterministic policy against a true reward ``r[x]`` or ``R[x, a]`` with its own exact
solver (Howard policy iteration), independent of the solvers under comparison.

``irl_maxent`` is an optional dependency (the ``peer`` extra), imported when
:func:`maxent_irl` is called.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from lor_sim.mdp import greedy_policy, value_iteration

PEER_INSTALL_HINT = "the peer IRL needs the 'peer' extra: pip install -e '.[peer]'"

DEFAULT_LR0 = 0.2
"""Initial learning rate of the exponentiated gradient ascent, decayed as
``lr0 / (1 + k)`` (``irl_maxent.optimizer.linear_decay``, the package's README example)."""

_NON_FINITE = {
    False: "irl_maxent's MaxEnt backward pass (2 * {n_states} undiscounted sweeps of exp(reward) over "
           "{n_actions} actions) overflowed to a non-finite reward; use causal=True on a model this large",
    True: "irl_maxent's causal MaxEnt returned a non-finite reward; try a smaller lr0 ({lr0})",
}
"""Why each method can end with a non-finite reward, for the error it raises."""

Transition = tuple[int, int, int]
"""One demonstrated transition ``(x, a, y)``, as ``irl_maxent.trajectory.Trajectory`` holds it."""


@dataclass(frozen=True)
class PeerIRLResult:
    """What :func:`maxent_irl` recovered.

    ``reward[x]`` -- the recovered state reward (one weight per one-hot state feature);
    ``policy[x]`` -- the greedy optimal policy of ``reward`` on the given ``P`` (ties to the
    lowest action index); ``wall_s`` -- seconds the whole call took; ``method`` --
    ``"maxent-causal"`` (Ziebart 2010) or ``"maxent"`` (Ziebart et al. 2008);
    ``trajectories`` -- how many trajectories the transitions were split into.
    """

    reward: np.ndarray
    policy: np.ndarray
    wall_s: float
    method: str
    trajectories: int


def split_trajectories(
    x: np.ndarray, a: np.ndarray, y: np.ndarray, terminal: Sequence[int] = ()
) -> list[list[Transition]]:
    """Cut demonstrated transitions into trajectories of chained ``(x, a, y)`` tuples.

    A new trajectory starts wherever a transition does not continue the previous one
    (``y[i] != x[i + 1]``).  With ``terminal`` states given, a trajectory also ends on
    arriving in one, and transitions leaving a terminal state are dropped: irl_maxent's
    episodes end there (its forward pass never leaves a terminal state).
    """
    x, a, y = (np.asarray(v, dtype=int).ravel() for v in (x, a, y))
    if not x.shape == a.shape == y.shape:
        raise ValueError(f"x, a, y must have one length, got {x.shape[0]}, {a.shape[0]}, {y.shape[0]}")
    ends = set(int(s) for s in terminal)
    trajectories: list[list[Transition]] = []
    current: list[Transition] = []
    for xi, ai, yi in zip(x.tolist(), a.tolist(), y.tolist()):
        if current and current[-1][2] != xi:
            trajectories.append(current)
            current = []
        if xi in ends:
            continue
        current.append((xi, ai, yi))
        if yi in ends:
            trajectories.append(current)
            current = []
    if current:
        trajectories.append(current)
    return trajectories


def _checked_problem(
    P: np.ndarray, x: np.ndarray, a: np.ndarray, y: np.ndarray, gamma: float, terminal: Sequence[int]
) -> tuple[np.ndarray, list[int], list[list[Transition]]]:
    """``P[a, x, y]`` as floats, the terminal states and the demonstrated trajectories, each
    checked before irl_maxent runs (``ValueError`` naming what is wrong), so that a bad input
    fails with a message instead of inside the package or in an endless forward pass."""
    P = np.asarray(P, dtype=float)
    if P.ndim != 3 or P.shape[1] != P.shape[2]:
        raise ValueError(f"P must be P[a, x, y] of shape (n_actions, n_states, n_states), got {P.shape}")
    n_states = P.shape[1]
    if not 0.0 < gamma < 1.0:
        raise ValueError(f"gamma ({gamma}) must lie in (0, 1)")
    ends = _terminal_states(terminal, n_states)
    trajectories = split_trajectories(x, a, y, ends)
    _check_demonstrations(trajectories, n_states, P.shape[0])
    _check_episodes_end(P, [t[0][0] for t in trajectories], ends)
    return P, ends, trajectories


def maxent_irl(
    P: np.ndarray,
    x: np.ndarray,
    a: np.ndarray,
    y: np.ndarray,
    gamma: float,
    *,
    terminal: Sequence[int] = (),
    causal: bool = True,
    seed: int = 0,
    init: float | str = 1.0,
    lr0: float = DEFAULT_LR0,
    eps: float = 1e-4,
    eps_svf: float = 1e-5,
    eps_lap: float = 1e-5,
    max_steps: int | None = None,
) -> PeerIRLResult:
    """Maximum (causal) entropy IRL of the transitions ``x[i] -a[i]-> y[i]`` on ``P[a, x, y]``.

    The features are one-hot states (the identity matrix), so the recovered reward has
    one free weight per state.  ``causal=True`` runs ``irl_maxent.maxent.irl_causal``
    (maximum causal entropy, Ziebart 2010) with ``discount=gamma``; ``causal=False`` runs
    ``irl_maxent.maxent.irl`` (Ziebart et al. 2008, which has no discount).  Both follow the
    gradient with irl_maxent's exponentiated gradient ascent ``ExpSga`` at learning rate
    ``lr0 / (1 + k)`` until no weight moves by more than ``eps`` in a step; ``eps_svf`` and
    ``eps_lap`` are the package's tolerances of the visitation frequencies and the soft
    values.

    ``terminal`` lists the states where an episode ends, at least one of which must be
    reachable from every state the demonstrations lead to: irl_maxent's expected
    visitation frequencies are summed over an undiscounted episode and diverge without
    one (so no terminal state is an error here, not an endless loop).  The transitions
    are cut into trajectories by :func:`split_trajectories`.

    Determinism: ``init`` a number starts every weight there (irl_maxent's ``Constant``;
    ExpSga needs it positive); ``init="uniform"`` draws the start weights from
    ``U(0, 1)`` with ``np.random.default_rng(seed)`` -- irl_maxent's own ``Uniform`` would
    draw from the global ``np.random``, so it is never used, and nothing else here draws.
    ``seed`` matters only for ``init="uniform"``.

    ``max_steps`` caps the gradient steps (``None``: irl_maxent's own criterion alone).  The
    package stops when no weight moves by more than ``eps``, and with the decaying rate a
    demonstration the model cannot match exactly (a few pairs on a slippery task) takes
    thousands of steps, each a full soft-value and visitation pass; past the cap the optimiser
    holds the weights, so the package's loop ends at its next check.
    """
    try:
        from irl_maxent import maxent, optimizer
        from irl_maxent.trajectory import Trajectory
    except ImportError as error:
        raise ImportError(PEER_INSTALL_HINT) from error
    started = time.perf_counter()
    P, ends, trajectories = _checked_problem(P, x, a, y, gamma, terminal)
    n_states = P.shape[1]

    p_transition = np.ascontiguousarray(np.transpose(P, (1, 2, 0)))  # [x, y, a], irl_maxent's layout
    features = np.eye(n_states)
    demonstrations = [Trajectory(t) for t in trajectories]
    optim = optimizer.ExpSga(lr=optimizer.linear_decay(lr0=lr0))
    if max_steps is not None:
        optim = _capped(optimizer, optim, max_steps)
    initializer = _initializer(optimizer, init, seed)
    with _numpy_float_alias(), np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # checked below
        if causal:
            reward = maxent.irl_causal(p_transition, features, ends, demonstrations, optim, initializer,
                                       gamma, eps=eps, eps_svf=eps_svf, eps_lap=eps_lap)
        else:
            reward = maxent.irl(p_transition, features, ends, demonstrations, optim, initializer,
                                eps=eps, eps_esvf=eps_svf)
    reward = np.asarray(reward, dtype=float)
    if not np.all(np.isfinite(reward)):
        raise FloatingPointError(_NON_FINITE[causal].format(n_states=n_states, n_actions=P.shape[0], lr0=lr0))
    _, Q = value_iteration(P, reward, gamma)
    return PeerIRLResult(reward=reward, policy=greedy_policy(Q), wall_s=time.perf_counter() - started,
                         method="maxent-causal" if causal else "maxent", trajectories=len(trajectories))


def policy_quality(
    policy: np.ndarray,
    P: np.ndarray,
    R_true: np.ndarray,
    gamma: float,
    start: np.ndarray,
    *,
    states: np.ndarray | None = None,
    atol: float = 1e-6,
) -> dict:
    """How good a deterministic ``policy[x]`` is for the true reward ``r[x]`` or ``R[x, a]``.

    Returns ``{"optimal_share", "relative_return", "return", "optimal_return"}``:
    ``optimal_share`` -- the share of the distinct ``states`` (default: all) whose action is
    optimal, within ``atol`` of ``max_a Q*(x, a)``; ``return`` -- ``start . V^policy`` with
    ``V^pi = (I - gamma P_pi)^{-1} r_pi``, ``r_pi[x] = R[x, pi[x]]``; ``optimal_return`` --
    ``start . V*``; ``relative_return`` -- ``(J^pi - J^rand) / (J* - J^rand)``, 1 for an optimal
    policy and 0 for the uniformly random one (1.0 where ``J* - J^rand`` is within ``atol``
    of zero: the task has no spread to measure).
    """
    P = np.asarray(P, dtype=float)
    n_actions, n_states = P.shape[0], P.shape[1]
    R = _state_action_reward(R_true, n_states, n_actions)
    policy = np.asarray(policy, dtype=int)
    start = np.asarray(start, dtype=float)
    if policy.shape != (n_states,) or policy.min() < 0 or policy.max() >= n_actions:
        raise ValueError(f"policy must hold one action in [0, {n_actions}) per state ({n_states}), "
                         f"got shape {policy.shape}")
    if start.shape != (n_states,) or not np.isclose(start.sum(), 1.0) or start.min() < 0:
        raise ValueError(f"start must be a distribution over the {n_states} states, got shape {start.shape} "
                         f"summing to {start.sum()}")
    graded = np.arange(n_states) if states is None else np.unique(np.asarray(states, dtype=int))
    V_star, Q_star = _optimal_values(P, R, gamma)
    x = np.arange(n_states)
    V_pi = _policy_value(P[policy, x], R[x, policy], gamma)
    V_random = _policy_value(P.mean(axis=0), R.mean(axis=1), gamma)
    j_pi, j_star, j_random = float(start @ V_pi), float(start @ V_star), float(start @ V_random)
    spread = j_star - j_random
    optimal = Q_star[graded, policy[graded]] >= Q_star[graded].max(axis=1) - atol
    return {
        "optimal_share": float(optimal.mean()),
        "relative_return": 1.0 if abs(spread) <= atol else (j_pi - j_random) / spread,
        "return": j_pi,
        "optimal_return": j_star,
    }


def _terminal_states(terminal: Sequence[int], n_states: int) -> list[int]:
    ends = sorted(set(int(s) for s in terminal))
    if not ends:
        raise ValueError("irl_maxent needs terminal states (terminal=()): its expected state visitation "
                         "frequencies sum over an episode that must end; pass the goal/absorbing states")
    if ends[0] < 0 or ends[-1] >= n_states:
        raise ValueError(f"terminal states {ends} must lie in [0, {n_states})")
    if len(ends) == n_states:
        raise ValueError(f"all {n_states} states are terminal: nothing is left to demonstrate")
    return ends


def _check_demonstrations(trajectories: list[list[Transition]], n_states: int, n_actions: int) -> None:
    if not trajectories:
        raise ValueError("no demonstrated transition outside the terminal states")
    flat = np.array([t for trajectory in trajectories for t in trajectory])
    for column, bound, name in ((0, n_states, "x"), (1, n_actions, "a"), (2, n_states, "y")):
        values = flat[:, column]
        if values.min() < 0 or values.max() >= bound:
            raise ValueError(f"{name} must lie in [0, {bound}), got values in [{values.min()}, {values.max()}]")


def _check_episodes_end(P: np.ndarray, starts: list[int], ends: list[int]) -> None:
    """Every state reachable from ``starts`` (never leaving a terminal) must reach a terminal
    state, else irl_maxent's forward pass accumulates visits forever."""
    edges = P.sum(axis=0) > 0  # [x, y]: some action moves x to y
    edges[ends, :] = False
    reached = np.zeros(P.shape[1], dtype=bool)
    reached[starts] = True
    ending = np.zeros(P.shape[1], dtype=bool)
    ending[ends] = True
    for _ in range(P.shape[1]):
        grown_reached = reached | edges[reached].any(axis=0)
        grown_ending = ending | edges[:, ending].any(axis=1)
        if (grown_reached == reached).all() and (grown_ending == ending).all():
            break
        reached, ending = grown_reached, grown_ending
    stuck = np.flatnonzero(reached & ~ending)
    if stuck.size:
        raise ValueError(f"no terminal state {ends} is reachable from states {stuck[:10].tolist()} that the "
                         f"demonstrations lead to ({stuck.size} in all): the episodes would never end")


def _capped(optimizer, inner, max_steps: int):
    """``inner`` (an irl_maxent optimiser) that stops moving the weights after ``max_steps`` steps."""
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")

    class Capped(optimizer.Optimizer):
        def reset(self, parameters):
            super().reset(parameters)
            inner.reset(parameters)
            self.steps = 0

        def step(self, grad, *args, **kwargs):
            if self.steps < max_steps:
                self.steps += 1
                inner.step(grad, *args, **kwargs)

    return Capped()


def _initializer(optimizer, init: float | str, seed: int):
    if isinstance(init, str):
        if init != "uniform":
            raise ValueError(f"init must be a positive number or 'uniform', got {init!r}")
        rng = np.random.default_rng(seed)
        return lambda shape: rng.uniform(0.0, 1.0, size=shape)
    if not init > 0:
        raise ValueError(f"init ({init}) must be positive: ExpSga multiplies the weights")
    return optimizer.Constant(float(init))


@contextmanager
def _numpy_float_alias() -> Iterator[None]:
    """irl_maxent 0.1.0's causal soft-value pass names ``np.float``, which numpy 1.24
    removed; alias it to ``float`` for the call only, where it is missing."""
    if "float" in vars(np):
        yield
        return
    np.float = float
    try:
        yield
    finally:
        del np.float


def _state_action_reward(R_true: np.ndarray, n_states: int, n_actions: int) -> np.ndarray:
    R = np.asarray(R_true, dtype=float)
    if R.shape == (n_states,):
        return np.repeat(R[:, None], n_actions, axis=1)
    if R.shape == (n_states, n_actions):
        return R
    raise ValueError(f"R_true must be r[x] of shape ({n_states},) or R[x, a] of shape "
                     f"({n_states}, {n_actions}), got {R.shape}")


def _policy_value(P_pi: np.ndarray, r_pi: np.ndarray, gamma: float) -> np.ndarray:
    return np.linalg.solve(np.eye(P_pi.shape[0]) - gamma * P_pi, r_pi)


def _optimal_values(P: np.ndarray, R: np.ndarray, gamma: float,
                    max_iter: int = 1000) -> tuple[np.ndarray, np.ndarray]:
    """``(V*, Q*)`` for ``R[x, a]`` by Howard policy iteration with exact evaluation."""
    x = np.arange(P.shape[1])
    policy = R.argmax(axis=1)
    for _ in range(max_iter):
        V = _policy_value(P[policy, x], R[x, policy], gamma)
        Q = R + gamma * (P @ V).T
        best = Q.argmax(axis=1)
        improve = Q[x, best] > Q[x, policy] + 1e-12 * max(1.0, np.abs(V).max())
        if not improve.any():
            return V, Q
        policy = np.where(improve, best, policy)
    raise RuntimeError(f"policy iteration did not settle in {max_iter} improvements")
