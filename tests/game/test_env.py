import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import lor_sim  # noqa: F401  (registers the envs)
from lor_sim.game import transition_matrix
from lor_sim.game.env import RecyclingEnv


def test_registered_and_passes_check_env():
    env = gym.make("lor_sim/Recycling-v0")
    check_env(env.unwrapped)
    assert env.observation_space == gym.spaces.Discrete(16)
    assert env.action_space == gym.spaces.Discrete(6)


def test_same_seed_same_episode():
    def rollout(seed):
        env = RecyclingEnv()
        obs, _ = env.reset(seed=seed)
        out = [obs]
        actions = np.random.default_rng(0).integers(6, size=100)
        for a in actions:
            obs, reward, *_ = env.step(int(a))
            out.append((obs, reward))
        return out

    assert rollout(3) == rollout(3)
    assert rollout(3) != rollout(4)


def test_env_samples_from_the_model():
    env = RecyclingEnv()
    env.reset(seed=0)
    P = transition_matrix()
    counts = np.zeros(16)
    for _ in range(3000):
        env._state = 0
        y, reward, *_ = env.step(2)
        assert reward == 10.0
        counts[y] += 1
    assert counts[0] == 0
    freq = counts[1:] / counts.sum()
    np.testing.assert_allclose(freq, P[2, 0, 1:], atol=0.02)
    env._state = 11  # (c, b)
    y, reward, _, _, info = env.step(4)  # GL
    assert info["label"] == "(0, b)" and reward == -1.0


@pytest.mark.parametrize("bad", [6, -1, 2.5, "GL", None])
def test_bad_actions_are_rejected(bad):
    env = RecyclingEnv()
    env.reset(seed=0)
    with pytest.raises((ValueError, TypeError), match="action"):
        env.step(bad)


def test_ansi_render():
    env = RecyclingEnv(render_mode="ansi")
    env.reset(seed=1)
    assert "last action -" in env.render()
