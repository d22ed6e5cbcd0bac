"""A Gymnasium env over any :class:`~lor_sim.task.task.Task`: :class:`TaskEnv` (``Task.env()``)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from lor_sim.game.env import checked_action
from lor_sim.mdp.qlearning import next_state_sampler


class TaskEnv(gym.Env):
    """The task as the paper's learners see it, one step at a time.

    ## Spaces
    ``Discrete(n_states)`` observations, ``Discrete(n_actions)`` actions; ``info["label"]`` is
    the state's name.

    ## Transitions
    Sampled from the task's own ``P[a, x, y]`` by the same inverse-CDF draw as the learners'
    (:func:`lor_sim.mdp.qlearning.next_state_sampler`), so the env and the model never disagree.
    A terminal state restarts from the start distribution, as the model says.

    ## Rewards
    ``r(x_t)`` of the state acted in, or ``R(x_t, a_t)`` for a state-action reward.

    ## Episodes
    Continuing, as the recycling game's: ``terminated`` is never set (a terminal state restarts
    the task); use ``max_episode_steps`` or a ``TimeLimit``.  ``info["goal"]`` says whether the
    state acted in is a goal state.
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, task, render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; expected one of {self.metadata['render_modes']}")
        self.task = task
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(task.n_states)
        self.action_space = spaces.Discrete(task.n_actions)
        self._sample = next_state_sampler(task.model())
        self._state = task.start_states[0]
        self._last_action: int | None = None

    def _info(self, goal: bool | None = None) -> dict[str, Any]:
        info: dict[str, Any] = {"label": self.task.states[self._state]}
        if goal is not None:
            info["goal"] = goal
        return info

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._state = self.task.draw_start(self.np_random)
        self._last_action = None
        return self._state, self._info()

    def step(self, action):
        a = checked_action(action, self.task.actions)
        x = self._state
        reward = self.task.reward
        value = float(reward[x] if reward.ndim == 1 else reward[x, a])
        y = int(self._sample(np.array([a]), np.array([x]), np.array([self.np_random.random()]))[0])
        self._state, self._last_action = y, a
        return y, value, False, False, self._info(bool(self.task.goal_mask[x]))

    def render(self):
        if self.render_mode == "ansi":
            action = "-" if self._last_action is None else self.task.actions[self._last_action]
            return f"{self.task.states[self._state]} (last action {action})\n"
        return None
