"""The paper's recycling game's rules as data built once (paper §5); any size: :mod:`lor_sim.game.spec`.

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

import numpy as np

from lor_sim.game.spec import GOAL_REWARD, PAPER_GAME, STEP_REWARD

GAMMA = 0.9
"""The discount every experiment uses (the paper leaves it open; the optimal policy is the same for any
gamma in (0, 1))."""

NON_EMPTY_STATES: tuple[int, ...] = PAPER_GAME.non_empty_states
"""Indices of the 15 non-empty states, over which the game restarts uniformly."""


def outcome(state: int, action: int) -> int | None:
    """The deterministic next state of ``action`` in a non-empty ``state`` of the paper's game.

    Returns ``None`` for the empty table, whose successor is random (uniform over
    :data:`NON_EMPTY_STATES`).  Any game: :meth:`lor_sim.game.spec.Game.outcome`.
    """
    return PAPER_GAME.outcome(state, action)


def transition_matrix() -> np.ndarray:
    """``P[a, x, y]``: the paper's game's transition probabilities (read-only, built once)."""
    return PAPER_GAME.transition_matrix()


def reward_vector() -> np.ndarray:
    """``r[x]``: +10 at the empty table, -1 elsewhere (read-only, built once)."""
    return PAPER_GAME.reward_vector()
