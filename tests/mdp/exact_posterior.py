"""The tests' exact references for Bayesian IRL on grids small enough to enumerate: the whole
posterior and PolicyWalk's transition kernel, against which the sampler in
:mod:`lor_sim.mdp.birl` is tested (Ramachandran & Amir's PolicyWalk, the paper's §4.2.2)."""

from __future__ import annotations

from itertools import product

import numpy as np

from lor_sim.mdp.birl import (LogPrior, _validated_model, acceptance_probability, log_posterior, reward_levels,
                              reward_shape)


def enumerate_posterior(
    P: np.ndarray,
    states: np.ndarray,
    actions: np.ndarray,
    gamma: float,
    alpha: float,
    *,
    r_max: float,
    delta: float,
    log_prior: LogPrior | None = None,
    max_points: int = 200_000,
    reward: str = "state",
) -> tuple[np.ndarray, np.ndarray]:
    """The exact posterior on the whole grid, for MDPs small enough to enumerate.

    Returns ``(rewards[g, ...], log_post[g])``: every grid point ``g`` in C order of
    the index array ``k`` over the ``n`` reward coordinates (``g =
    np.ravel_multi_index(k, (L,) * n)`` with ``r = levels[k]``, ``L =
    len(reward_levels(r_max, delta))``; ``rewards[g]`` has :func:`reward_shape`) and
    its *normalised* log posterior.  Raises ``ValueError`` when the grid has more
    than ``max_points``.
    """
    P = _validated_model(P, gamma)
    levels = reward_levels(r_max, delta)
    shape = reward_shape(reward, P.shape[1], P.shape[0])
    n_coords = int(np.prod(shape))
    n_points = len(levels) ** n_coords
    if n_points > max_points:
        raise ValueError(
            f"the grid has {len(levels)}^{n_coords} = {n_points} points, more than "
            f"max_points ({max_points}); use policy_walk to sample it"
        )
    rewards = np.array(list(product(levels, repeat=n_coords))).reshape((n_points,) + shape)
    log_post = np.array(
        [log_posterior(P, r, gamma, alpha, states, actions, log_prior) for r in rewards]
    )
    peak = log_post.max()
    return rewards, log_post - (peak + np.log(np.exp(log_post - peak).sum()))


def policywalk_kernel(log_post_grid: np.ndarray) -> np.ndarray:
    """The transition matrix ``K[g, h]`` of PolicyWalk on a grid of ``n`` coordinates.

    ``log_post_grid`` has shape ``(L,) * n`` (the log posterior at each index array
    ``k``, e.g. :func:`enumerate_posterior`'s second output reshaped).  From ``g`` the
    chain picks one of the ``2 n`` moves ``k[x] +- 1`` with probability ``1 / (2n)``;
    a move off the grid leaves it at ``g`` (so the proposal is symmetric), a move to
    ``h`` is accepted with :func:`acceptance_probability`.  ``K`` is indexed in the
    C order of ``k`` and is reversible with respect to ``exp(log_post_grid)``.
    """
    log_post_grid = np.asarray(log_post_grid, dtype=float)
    shape = log_post_grid.shape
    flat = log_post_grid.ravel()
    n_coords = len(shape)
    K = np.zeros((flat.size, flat.size))
    for g, k in enumerate(np.ndindex(shape)):
        for x in range(n_coords):
            for step in (-1, 1):
                k_new = list(k)
                k_new[x] += step
                if 0 <= k_new[x] < shape[x]:
                    h = int(np.ravel_multi_index(k_new, shape))
                    K[g, h] += acceptance_probability(flat[g], flat[h]) / (2 * n_coords)
        K[g, g] = 1.0 - K[g].sum()
    return K
