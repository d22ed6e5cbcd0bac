"""Transition models estimated from observed transitions (Methods 4.1.3, 4.2.2).

``P_hat[a, x, y] = N(x, a, y) / sum_z N(x, a, z)`` (paper §4.1, Method 4.1.3), where
``N`` counts the observed triplets.  The paper is silent on pairs ``(x, a)`` never
observed; :func:`estimate_transition_model` fills them by a documented rule
(default ``"terminal"``):

* ``"self-loop"`` -- an untried action is assumed to change nothing,
  ``P_hat[a, x, x] = 1``.  In the recycling game most actions in most states do
  exactly that, and it keeps untried actions unattractive (their value is that
  of staying put) rather than inventing transitions to states never seen.
* ``"uniform"`` -- the next state is uniform over all states (maximum entropy);
* ``"terminal"`` -- the row is left all zero: the pair is treated as ending the
  run, so its value is its immediate reward and nothing is guessed about what
  follows (``I - gamma P_hat`` stays invertible and value iteration still
  contracts).
"""

from __future__ import annotations

import numpy as np

UNSEEN_RULES = ("self-loop", "uniform", "terminal")


def transition_counts(
    xs: np.ndarray, actions: np.ndarray, ys: np.ndarray, n_states: int, n_actions: int
) -> np.ndarray:
    """``N[a, x, y]``: how often each triplet ``(x, a, y)`` was observed."""
    counts = np.zeros((n_actions, n_states, n_states))
    np.add.at(counts, (np.asarray(actions, int), np.asarray(xs, int), np.asarray(ys, int)), 1.0)
    return counts


def model_from_counts(counts: np.ndarray, unseen: str = "terminal") -> np.ndarray:
    """Normalise counts ``N[..., a, x, y]`` into ``P_hat``; unseen rows follow ``unseen``."""
    if unseen not in UNSEEN_RULES:
        raise ValueError(f"unknown rule for unseen pairs {unseen!r}; expected one of {UNSEEN_RULES}")
    counts = np.asarray(counts, dtype=float)
    n_states = counts.shape[-1]
    totals = counts.sum(axis=-1, keepdims=True)
    seen = totals > 0
    P = np.divide(counts, totals, out=np.zeros_like(counts), where=seen)
    if unseen == "terminal":
        return P
    if unseen == "self-loop":
        fill = np.broadcast_to(np.eye(n_states), counts.shape)
    else:
        fill = np.full(counts.shape, 1.0 / n_states)
    return np.where(seen, P, fill)


def estimate_transition_model(
    xs: np.ndarray,
    actions: np.ndarray,
    ys: np.ndarray,
    n_states: int,
    n_actions: int,
    unseen: str = "terminal",
) -> np.ndarray:
    """``P_hat[a, x, y]`` from observed triplets (Method 4.1.3); see the module doc."""
    return model_from_counts(transition_counts(xs, actions, ys, n_states, n_actions), unseen)


def estimate_sparse_terminal_model(xs: np.ndarray, actions: np.ndarray, ys: np.ndarray, n_states: int,
                                   n_actions: int):
    """The ``"terminal"`` rule's ``P_hat`` as a :class:`~lor_sim.mdp.sparse.SparseModel` over
    ``n_states + 1`` states: the observed rows ``N(x, a, y) / N(x, a)`` (the same divisions as
    :func:`model_from_counts`), and every pair never observed going to an absorbing state
    ``T = n_states`` (give it reward 0), so an untried pair's value is its immediate reward, as
    the dense rule's all-zero row gives, with every row a distribution.  For models whose dense
    ``P_hat`` would be too large (the visited states of a long demonstration at five slots)."""
    from scipy import sparse

    from lor_sim.mdp.sparse import SparseModel

    n = n_states + 1
    xs, actions, ys = (np.asarray(v, dtype=np.int64) for v in (xs, actions, ys))
    counts = sparse.csr_array((np.ones(len(xs)), (actions * n + xs, ys)), shape=(n_actions * n, n))
    totals = counts.sum(axis=1)
    scale = np.divide(1.0, totals, out=np.zeros_like(totals), where=totals > 0)
    unseen = np.flatnonzero(totals == 0)
    to_terminal = sparse.csr_array((np.ones(unseen.size), (unseen, np.full(unseen.size, n_states))), shape=counts.shape)
    return SparseModel(sparse.csr_array(sparse.diags_array(scale) @ counts) + to_terminal, n_actions)


def wilson_interval(successes, trials, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % for ``z = 1.96``).

    Unlike the normal approximation it stays inside [0, 1] and is honest at the
    edges: 20 successes in 20 trials give [0.839, 1], not [1, 1].  ``trials = 0``
    gives the uninformative [0, 1].
    """
    n, k = int(trials), int(successes)
    if n < 0 or not 0 <= k <= n:
        raise ValueError(f"need 0 <= successes <= trials, got {k} of {n}")
    if n == 0:
        return 0.0, 1.0
    p = k / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denominator
    return float(max(0.0, centre - half)), float(min(1.0, centre + half))
