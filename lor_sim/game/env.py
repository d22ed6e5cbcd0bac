"""The recycling game as a Gymnasium environment (symbolic world).

Registered as ``lor_sim/Recycling-v0`` (``import lor_sim`` first).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from lor_sim.game.spec import KINDS, Game


def checked_action(action, actions: tuple[str, ...] = Game().actions) -> int:
    """The action as an index, or ``TypeError``/``ValueError`` saying what is wrong with it.

    Accepts Python and numpy integers (0-d arrays too); refuses booleans, floats,
    strings and anything out of ``0 .. len(actions) - 1`` (``0..5`` in the paper's game).
    """
    last, names = len(actions) - 1, ", ".join(actions)
    if isinstance(action, np.ndarray) and action.shape == () and np.issubdtype(action.dtype, np.integer):
        action = action.item()
    if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)):
        raise TypeError(f"action must be an integer in 0..{last} ({names}), got {action!r}")
    a = int(action)
    if not 0 <= a < len(actions):
        raise ValueError(f"action {a} out of range 0..{last} ({names})")
    return a


class RecyclingEnv(gym.Env):
    """The paper's recycling game (§5) with its two slots and six actions, or the same game
    with ``slots`` slots and the object ``kinds`` given (:mod:`lor_sim.game.spec`).

    ## Observation space
    ``Discrete(16)``: the state index ``4 * left + right``, slot contents in the
    order ``0`` (empty), ``B`` (large ball), ``c`` (box), ``b`` (small ball);
    ``info["label"]`` gives the paper's label, e.g. ``"(c, b)"``.  With ``slots=N``:
    ``Discrete((K + 1) ** N)``, labels like ``"(B, c, 0)"``.

    ## Action space
    ``Discrete(6)``: ``TL, TR, KL, KR, GL, GR`` (Touch/Kick/Grasp x Left/Right); with
    ``slots=N`` (not 2), ``Discrete(3 N)``: ``T1 .. TN, K1 .. KN, G1 .. GN``.

    ## Transitions
    The same moves as the ``P[a, x, y]`` that the planners read
    (:meth:`lor_sim.game.spec.Game.transition_matrix`), read from the game's successor table
    (:meth:`~lor_sim.game.spec.Game.successors`) so that a large game needs no dense model;
    the restart is the model row's inverse-CDF draw, so the simulator and the model can
    never disagree (tested).  From the empty table every action restarts the game in
    a non-empty state drawn uniformly.

    ## Rewards
    ``r(x_t)`` of the state acted in (§3.1, the paper's ``R_t = r(X_t)``): +10 at
    the empty table, -1 elsewhere.

    ## Episodes
    The game has no terminal state; episodes are continuing.  Use
    ``max_episode_steps`` (registered: 200, the paper's learning horizon) or a
    ``TimeLimit`` wrapper.  ``reset`` starts in a uniformly drawn non-empty state.

    ## Version history
    * v0: initial version; ``slots`` and ``kinds`` added (the default is the paper's game).
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, render_mode: str | None = None, slots: int = 2, kinds: tuple[str, ...] = KINDS) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; expected one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self.game = Game(slots, tuple(kinds))
        self.observation_space = spaces.Discrete(self.game.n_states)
        self.action_space = spaces.Discrete(self.game.n_actions)
        self._successors = self.game.successors()
        n_restarts = self.game.n_states - 1
        self._restart_cdf = np.cumsum(np.full(n_restarts, 1.0 / n_restarts))
        self._r = self.game.reward_vector()
        self._state = self.game.empty_index
        self._last_action: int | None = None

    def _info(self) -> dict[str, Any]:
        return {"label": self.game.states[self._state]}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        starts = self.game.non_empty_states
        self._state = int(starts[self.np_random.integers(len(starts))])
        self._last_action = None
        return self._state, self._info()

    def step(self, action):
        a = checked_action(action, self.game.actions)
        reward = float(self._r[self._state])
        u = self.np_random.random()
        y = int(self._successors[a, self._state])
        if y < 0:  # the empty table: the same inverse-CDF draw as the model's row, over the restarts
            y = int(min(1 + (self._restart_cdf <= u).sum(), self.game.n_states - 1))
        self._state = y
        self._last_action = a
        return y, reward, False, False, self._info()

    def render(self):
        if self.render_mode == "ansi":
            action = "-" if self._last_action is None else self.game.actions[self._last_action]
            return f"{self.game.states[self._state]} (last action {action})\n"
        return None
