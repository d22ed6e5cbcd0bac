"""The recycling game on the physics scene as a Gymnasium env (paper §5).

``lor_sim/RecyclingPhysics-v0`` has the same discrete interface as the symbolic
game: one step is one motion primitive of the robot run to completion in MuJoCo,
and the observation is the state read off the physics.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from lor_sim.game.env import checked_action
from lor_sim.game.labels import STATES
from lor_sim.game.spec import PAPER_GAME, Game
from lor_sim.envs import PHYSICS_ID, register_envs
from lor_sim.sim.appearance import sample_conditions
from lor_sim.sim.scene import DEFAULT_APPEARANCE, JITTER, RecyclingScene, check_jitter


class RecyclingPhysicsEnv(gym.Env):
    """The robot playing the recycling game, in MuJoCo.

    ## Action space
    ``Discrete(6)``: ``TL, TR, KL, KR, GL, GR`` (``lor_sim.game.labels.ACTIONS``);
    ``Discrete(3N)`` on a table of N slots (``Game(slots=N).actions``).

    ## Observation space
    ``Discrete(16)``: the index of the state ``(left, right)``
    (``lor_sim.game.labels.STATES``), read off the object positions after the
    primitive by :func:`lor_sim.sim.abstraction.abstract_state`; ``Discrete(4**N)``
    on a table of N slots.

    ## Rewards
    ``r(x_t)`` of the state acted in, read off the physics before the primitive:
    +10 at the empty table ``(0, 0)``, -1 elsewhere -- the convention of the
    symbolic env and of the paper (``R_t = r(X_t)``, §3.1), so every learner sees
    the same signal in both worlds.

    ## Episode
    ``reset`` arranges a state drawn uniformly from the 15 non-empty states (the game's, on a
    wider table).  The game never terminates; registered with ``max_episode_steps=200`` (the paper's
    horizon), as the symbolic env.  From the empty table any action is played and
    the game restarts.

    ## Faults
    A physics divergence or an unreadable end state is reported as
    ``info["fault"]`` (a :class:`lor_sim.sim.faults.PhysicsFault`, with
    ``primitive``, ``state`` and ``warning``) and the game restarts cleanly: the
    observation is then the freshly arranged state, never a silent auto-reset.

    ## Info
    ``label`` (the state label), ``sim_time`` (seconds of simulated time).

    ## Arguments
    ``jitter`` (metres, default 6 mm, at most the slot radius): half-width of the
    uniform x/y offset of every placed object; ``randomize``: every game draws its
    own object masses, frictions and sizes and actuator gains
    (:mod:`lor_sim.sim.randomization`); ``info["variation"]`` then holds them.  With
    ``randomize`` the scene's look (lights, camera pose, colours) is drawn once per env, from
    the first ``reset``'s seed, and kept (``info["viewing"]``).
    ``render_mode="rgb_array"``, ``camera``, ``width``, ``height``: frames.  ``slots`` (2 to 6,
    default the paper's 2): the robot's table of that size (:mod:`lor_sim.sim.layout`), playing
    ``Game(slots=slots)``.

    ## Version history
    * v0: initial version; ``jitter`` and ``randomize`` keywords; later the ``slots`` keyword.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None, jitter: float = JITTER, randomize: bool = False,
                 camera: str = "front", width: int = 640, height: int = 480, slots: int = 2):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        from lor_sim.sim.layout import TableLayout

        self.slots = TableLayout(slots).slots  # refuses a table it cannot build, before any physics
        self.game = PAPER_GAME if self.slots == 2 else Game(slots=self.slots)
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(self.game.n_states)
        self.action_space = spaces.Discrete(self.game.n_actions)
        self.jitter = check_jitter(jitter)
        self.randomize = bool(randomize)
        self.camera, self.width, self.height = camera, int(width), int(height)
        self.scene: RecyclingScene | None = None
        self._rewards = self.game.reward_vector()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if self.scene is None:  # built once; its own first arrange does not touch np_random
            self.scene = RecyclingScene(seed=0, jitter=self.jitter, randomize=self.randomize, appearance=None,
                                        slots=self.slots)
            if self.randomize:  # the look (lights, camera, colours): once per env, from the first reset's
                # seed, by a child of np_random's seed sequence, so that np_random's own stream is untouched
                look = np.random.default_rng(self.np_random.bit_generator.seed_seq.spawn(1)[0])
                self.scene.set_viewing(sample_conditions(self.scene.world.model, look, DEFAULT_APPEARANCE))
        self.scene.seed(self.np_random)  # so reset(seed=s) is the same, first call or later
        label = self.scene.restart()
        return self.game.state_index(label), self._info(label)

    def step(self, action):
        if self.scene is None:
            raise RuntimeError("call reset() before step()")
        a = checked_action(action, self.game.actions)
        reward = float(self._rewards[self.game.state_index(self.scene.label)])
        label, faults = self.scene.step_or_restart(a)
        info = self._info(label)
        if faults:
            info["fault"] = faults[0]
        return self.game.state_index(label), reward, False, False, info

    def render(self):
        if self.render_mode != "rgb_array" or self.scene is None:
            return None
        frame = self.scene.physics.render(self.height, self.width, camera_id=self.camera)
        return np.array(frame, copy=True)

    def close(self):
        self.scene = None

    def _info(self, label: str) -> dict:
        info = {"label": label, "sim_time": float(self.scene.physics.data.time)}
        if self.randomize:
            info["variation"] = self.scene.variation
            info["viewing"] = self.scene.viewing
        return info


ENV_ID = PHYSICS_ID


def register() -> None:
    """Registers the package's envs with Gymnasium (idempotent; see :mod:`lor_sim.envs`)."""
    register_envs()


__all__ = ["ENV_ID", "RecyclingPhysicsEnv", "STATES", "register"]
