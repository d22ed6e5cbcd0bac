"""The recycling game as a Gymnasium environment (symbolic world).

Registered as ``lor_sim/Recycling-v0`` (``import lor_sim`` first).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from lor_sim.game.labels import ACTIONS, EMPTY_INDEX, N_ACTIONS, N_STATES, STATES
from lor_sim.game.rules import NON_EMPTY_STATES, reward_vector, transition_matrix


def checked_action(action) -> int:
    """The action as an index, or ``TypeError``/``ValueError`` saying what is wrong with it.

    Accepts Python and numpy integers (0-d arrays too); refuses booleans, floats,
    strings and anything out of ``0..5``.
    """
    if isinstance(action, np.ndarray) and action.shape == () and np.issubdtype(action.dtype, np.integer):
        action = action.item()
    if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)):
        raise TypeError(f"action must be an integer in 0..{N_ACTIONS - 1} ({', '.join(ACTIONS)}), got {action!r}")
    a = int(action)
    if not 0 <= a < N_ACTIONS:
        raise ValueError(f"action {a} out of range 0..{N_ACTIONS - 1} ({', '.join(ACTIONS)})")
    return a


class RecyclingEnv(gym.Env):
    """The paper's recycling game (§5) with its two slots and six actions.

    ## Observation space
    ``Discrete(16)``: the state index ``4 * left + right``, slot contents in the
    order ``0`` (empty), ``B`` (large ball), ``c`` (box), ``b`` (small ball);
    ``info["label"]`` gives the paper's label, e.g. ``"(c, b)"``.

    ## Action space
    ``Discrete(6)``: ``TL, TR, KL, KR, GL, GR`` (Touch/Kick/Grasp x Left/Right).

    ## Transitions
    Sampled from the same ``P[a, x, y]`` that the planners read
    (:func:`lor_sim.game.rules.transition_matrix`), so the simulator and the model
    can never disagree.  From the empty table every action restarts the game in
    a non-empty state drawn uniformly.

    ## Rewards
    ``r(x_t)`` of the state acted in (§3.1, the paper's ``R_t = r(X_t)``): +10 at
    the empty table, -1 elsewhere.

    ## Episodes
    The game has no terminal state; episodes are continuing.  Use
    ``max_episode_steps`` (registered: 200, the paper's learning horizon) or a
    ``TimeLimit`` wrapper.  ``reset`` starts in a uniformly drawn non-empty state.

    ## Version history
    * v0: initial version.
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; expected one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(N_STATES)
        self.action_space = spaces.Discrete(N_ACTIONS)
        self._cdf = np.cumsum(transition_matrix(), axis=-1)
        self._r = reward_vector()
        self._state = EMPTY_INDEX
        self._last_action: int | None = None

    def _info(self) -> dict[str, Any]:
        return {"label": STATES[self._state]}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._state = int(NON_EMPTY_STATES[self.np_random.integers(len(NON_EMPTY_STATES))])
        self._last_action = None
        return self._state, self._info()

    def step(self, action):
        a = checked_action(action)
        reward = float(self._r[self._state])
        u = self.np_random.random()
        y = int(min((self._cdf[a, self._state] <= u).sum(), N_STATES - 1))
        self._state = y
        self._last_action = a
        return y, reward, False, False, self._info()

    def render(self):
        if self.render_mode == "ansi":
            action = "-" if self._last_action is None else ACTIONS[self._last_action]
            return f"{STATES[self._state]} (last action {action})\n"
        return None
