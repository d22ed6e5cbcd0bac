"""The recycling game's rules as data built once (paper §5).

The robot faces two slots.  Touching a large ball (``B``) empties the whole
table; grasping a box (``c``) drops it in the container (that slot becomes
empty); kicking a small ball (``b``) sends it off the table (that slot becomes
empty), *except* that kicking the right ball while any object lies on the left
leaves it where it is (the left object blocks the kick).  Every other action
changes nothing.  From the empty table the game restarts whatever the action:
the next state is uniform over the 15 non-empty states.  The reward depends on
the state alone: ``r(x) = +10`` at the empty table and ``-1`` elsewhere.

Arrays follow the package-wide layout: ``P[a, x, y]`` and ``r[x]``.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from lor_sim.game.labels import (
    ACTIONS,
    EMPTY_INDEX,
    N_ACTIONS,
    N_STATES,
    slots_of,
    state_of,
)

GAMMA = 0.9
"""The discount every experiment uses (the paper leaves it open; the optimal policy is the same for any
gamma in (0, 1))."""
GOAL_REWARD = 10.0
STEP_REWARD = -1.0

NON_EMPTY_STATES: tuple[int, ...] = tuple(range(1, N_STATES))
"""Indices of the 15 non-empty states, over which the game restarts uniformly."""


def outcome(state: int, action: int) -> int | None:
    """The deterministic next state of ``action`` in a non-empty ``state``.

    Returns ``None`` for the empty table, whose successor is random (uniform
    over :data:`NON_EMPTY_STATES`).
    """
    if state == EMPTY_INDEX:
        return None
    left, right = slots_of(state)
    name = ACTIONS[action]
    verb, side = name[0], name[1]
    here = left if side == "L" else right
    if verb == "T" and here == "B":
        return EMPTY_INDEX
    cleared = (verb == "G" and here == "c") or (verb == "K" and here == "b")
    if not cleared:
        return state
    if side == "L":
        return state_of("0", right)
    if verb == "K" and left != "0":  # the blocked kick: the ball stays on the right
        return state
    return state_of(left, "0")


@lru_cache(maxsize=1)
def _build() -> tuple[np.ndarray, np.ndarray]:
    P = np.zeros((N_ACTIONS, N_STATES, N_STATES))
    P[:, EMPTY_INDEX, list(NON_EMPTY_STATES)] = 1.0 / len(NON_EMPTY_STATES)
    for x in NON_EMPTY_STATES:
        for a in range(N_ACTIONS):
            P[a, x, outcome(x, a)] = 1.0
    r = np.full(N_STATES, STEP_REWARD)
    r[EMPTY_INDEX] = GOAL_REWARD
    P.flags.writeable = False
    r.flags.writeable = False
    return P, r


def transition_matrix() -> np.ndarray:
    """``P[a, x, y]``: the game's transition probabilities (read-only, built once)."""
    return _build()[0]


def reward_vector() -> np.ndarray:
    """``r[x]``: +10 at the empty table, -1 elsewhere (read-only, built once)."""
    return _build()[1]
