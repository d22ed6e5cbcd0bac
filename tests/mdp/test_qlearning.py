import numpy as np
import pytest

from lor_sim.game import EMPTY_INDEX, reward_vector, transition_matrix
from lor_sim.mdp import value_iteration
from lor_sim.mdp.qlearning import (
    QLearningConfig,
    draw_uniforms,
    q_learning,
    q_learning_env,
    q_learning_reference,
    q_learning_replay,
)

P, R = transition_matrix(), reward_vector()


def batch(n, seed, steps):
    rngs = [np.random.default_rng([seed, i]) for i in range(n)]
    starts = np.array([1 + g.integers(15) for g in rngs])
    return starts, draw_uniforms(rngs, steps)


def test_vectorised_equals_per_run_loop_exactly():
    config = QLearningConfig(steps=200)
    starts, U = batch(20, 1, 200)
    Q0 = np.random.default_rng(0).normal(size=(20, 16, 6))
    run = q_learning(P, R, Q0, starts, U, config, goal_state=EMPTY_INDEX)
    for i in range(20):
        ref = q_learning_reference(P, R, Q0[i], starts[i], U[i], config, goal_state=EMPTY_INDEX)
        assert np.array_equal(ref.states, run.states[i])
        assert np.array_equal(ref.actions, run.actions[i])
        assert np.array_equal(ref.Q, run.Q[i])
        assert ref.goal_visits == run.goal_visits[i]


def test_run_does_not_depend_on_its_batch():
    config = QLearningConfig(steps=50)
    starts, U = batch(10, 2, 50)
    full = q_learning(P, R, np.zeros((16, 6)), starts, U, config)
    part = q_learning(P, R, np.zeros((16, 6)), starts[3:5], U[3:5], config)
    assert np.array_equal(full.states[3:5], part.states)


def test_eq2_single_update_by_hand():
    # One step from (c, b) with epsilon 0: greedy tie over all actions; check the update.
    config = QLearningConfig(steps=1, epsilon_start=0.0, epsilon_end=0.0, gamma=0.9)
    Q0 = np.zeros((16, 6))
    Q0[11, 4] = 1.0  # GL is greedy in (c, b) -> (0, b) = state 3
    Q0[3, 3] = 5.0
    U = np.full((1, 1, 4), 0.5)
    run = q_learning(P, R, Q0, np.array([11]), U, config)
    assert run.actions[0, 0] == 4 and run.rewards[0, 0] == -1.0
    # alpha = 1 on the first visit: Q = r + gamma max Q(y) = -1 + 0.9 * 5
    assert run.Q[0, 11, 4] == pytest.approx(-1 + 0.9 * 5.0)


def test_converges_to_q_star_with_enough_steps():
    _, Q_star = value_iteration(P, R, 0.9)
    config = QLearningConfig(steps=60_000, epsilon_start=1.0, epsilon_end=1.0, lr_exponent=0.6)
    starts, U = batch(1, 5, 60_000)
    run = q_learning(P, R, np.zeros((16, 6)), starts, U, config)
    err = np.abs(run.Q[0] - Q_star)
    assert err[1:].max() < 1.0  # deterministic states: all pairs visited many times
    assert np.abs(run.Q[0, 0] - Q_star[0]).max() < 3.0  # the random restart state is noisier
    assert err.mean() < 0.5


def test_epsilon_decays_geometrically():
    config = QLearningConfig(steps=200, epsilon_start=0.3, epsilon_end=0.01)
    eps = config.epsilon(np.arange(200))
    assert eps[0] == pytest.approx(0.3) and eps[-1] == pytest.approx(0.01)
    assert np.all(np.diff(eps) < 0)
    assert config.learning_rate(1) == 1.0 and config.learning_rate(4) == pytest.approx(4**-0.8)


@pytest.mark.parametrize(
    "kwargs",
    [{"steps": 0}, {"gamma": 1.0}, {"epsilon_start": 1.5}, {"lr_exponent": 0.5}, {"lr_exponent": 1.2}],
)
def test_config_validation(kwargs):
    with pytest.raises(ValueError):
        QLearningConfig(**kwargs)


def test_env_loop_matches_model_learner_in_exploration_draws():
    # q_learning_env on a world that follows the model with a shared stream gives the same run.
    config = QLearningConfig(steps=100)
    rng = np.random.default_rng(11)
    U = rng.random((1, 100, 4))
    starts = np.array([7])
    model_run = q_learning(P, R, np.zeros((16, 6)), starts, U, config)
    cdf = np.cumsum(P, axis=-1)
    state = {"x": 7, "t": 0}

    def step(a):
        x, t = state["x"], state["t"]
        y = int(min((cdf[a, x] <= U[0, t, 3]).sum(), 15))
        state.update(x=y, t=t + 1)
        return y, R[x]

    class Replay:
        def __init__(self):
            self.t = 0

        def random(self, shape):
            out = U[0, self.t][None]
            self.t += 1
            return out

    env_run = q_learning_env(step, 7, np.zeros((16, 6)), Replay(), config)
    assert np.array_equal(env_run.states, model_run.states[0])
    assert np.array_equal(env_run.Q, model_run.Q[0])


def test_replay_applies_eq2_in_order_and_skips_padding():
    config = QLearningConfig(gamma=0.5)
    x = np.array([[3, 0, 9]])
    a = np.array([[3, 0, 1]])
    r = np.array([[-1.0, 10.0, 99.0]])
    y = np.array([[0, 5, 9]])
    mask = np.array([[True, True, False]])
    Q = q_learning_replay(np.zeros((16, 6)), x, a, r, y, mask, config)[0]
    assert Q[3, 3] == -1.0  # -1 + .5 * max Q(0) = -1 + 0 (Q(0) still 0 at that time)
    assert Q[0, 0] == 10.0
    assert Q[9, 1] == 0.0  # padding ignored
    assert np.count_nonzero(Q) == 2
