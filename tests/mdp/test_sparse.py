import numpy as np
import pytest
import scipy.sparse as sp

from lor_sim.game.spec import GOAL_REWARD, STEP_REWARD, Game
from lor_sim.mdp import (
    FiniteMDP,
    greedy_policy,
    policy_evaluation,
    policy_iteration,
    policy_matrix,
    q_from_v,
    value_iteration,
    value_iteration_result,
)
from lor_sim.mdp.qlearning import QLearningConfig, draw_uniforms, q_learning, q_learning_reference, sample_next_states
from lor_sim.mdp.sparse import SparseModel


def random_model(rng, n_states, n_actions, sparsity=0.3):
    P = rng.random((n_actions, n_states, n_states)) * (rng.random((n_actions, n_states, n_states)) < sparsity)
    P[:, np.arange(n_states), rng.integers(0, n_states, n_states)] += 0.1
    P /= P.sum(axis=-1, keepdims=True)
    return P, rng.uniform(-1.0, 1.0, n_states)


# ---------------------------------------------------------------- the model


def test_from_dense_round_trip_and_layout():
    P, _ = random_model(np.random.default_rng(0), 7, 3)
    model = SparseModel.from_dense(P)
    assert model.n_states == 7 and model.n_actions == 3 and model.shape == P.shape
    assert np.array_equal(model.dense(), P)
    assert np.array_equal(model.rows.toarray(), P.reshape(21, 7))  # row a * n + x is P[a, x, :]
    assert model.nnz == np.count_nonzero(P)
    assert model.rows.has_canonical_format
    assert "n_states=7" in repr(model)


def test_constructor_takes_any_sparse_and_canonicalises():
    # duplicates summed, columns sorted, stored zeros dropped, the input left alone
    rows = sp.coo_array(([0.25, 0.25, 0.5, 0.0, 1.0], ([0, 0, 0, 0, 1], [1, 1, 0, 0, 1])), shape=(2, 2))
    model = SparseModel(rows, 1)
    assert np.array_equal(model.dense(), [[[0.5, 0.5], [0.0, 1.0]]])
    assert model.nnz == 3 and list(model.rows.indices) == [0, 1, 1]
    assert SparseModel.from_csr(sp.csr_matrix(rows), 1).nnz == 3
    with pytest.raises(ValueError):
        model.rows.data[0] = 0.0  # read-only


def test_the_games_sparse_model_equals_its_dense_model():
    for slots in (1, 2, 3, 4):
        game = Game(slots=slots)
        model = game.sparse_model()
        assert (model.rows != SparseModel.from_dense(game.transition_matrix()).rows).nnz == 0
        assert np.array_equal(model.dense(), game.transition_matrix())
        fresh = Game(slots=slots)
        r = fresh.reward_vector()
        assert "_model" not in fresh.__dict__  # the reward does not build the dense P (2.4 GB at six slots)
        assert r[0] == GOAL_REWARD and (r[1:] == STEP_REWARD).all()


@pytest.mark.parametrize(
    "rows, n_actions, error, match",
    [
        (np.eye(2), 1, TypeError, "from_dense"),
        (sp.eye_array(2), 0, ValueError, "n_actions"),
        (sp.eye_array(2), True, ValueError, "n_actions"),
        (sp.eye_array(3), 2, ValueError, r"\(2 \* 3, 3\)"),
        (sp.csr_array(np.array([[0.5, 0.5], [0.2, 0.2]])), 1, ValueError, r"P\[a=0, x=1, :\] sums to 0.4"),
        (sp.csr_array(np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0], [0.0, 0.0]])), 2, ValueError,
         r"P\[a=1, x=1, :\] sums to 0.0.*none"),
        (sp.csr_array(np.array([[np.nan, 1.0], [0.5, 0.5]])), 1, ValueError, r"P\[a=0, x=0, y=0\] = nan"),
        (sp.csr_array(np.array([[1.0, 0.0], [1.5, -0.5]])), 1, ValueError, r"P\[a=0, x=1, y=1\] = -0.5 is negative"),
    ],
)
def test_validation_names_the_culprit(rows, n_actions, error, match):
    with pytest.raises(error, match=match):
        SparseModel(rows, n_actions)


def test_from_dense_and_from_successors_validation():
    with pytest.raises(ValueError, match="shape"):
        SparseModel.from_dense(np.ones((2, 3)))
    with pytest.raises(ValueError, match=r"P\[a=0, x=1, :\] sums"):
        SparseModel.from_dense(np.array([[[1.0, 0.0], [0.3, 0.3]]]))
    with pytest.raises(ValueError, match="is not a state"):
        SparseModel.from_successors(np.array([[0, 2]]))
    with pytest.raises(ValueError, match="no row for state 1"):
        SparseModel.from_successors(np.array([[0, -1]]))
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        SparseModel.from_successors(np.array([[0, -1]]), {1: np.ones(3) / 3})
    with pytest.raises(ValueError, match="integer"):
        SparseModel.from_successors(np.array([[0.0, 1.0]]))


def test_dense_only_functions_refuse_a_sparse_model():
    game = Game(slots=2)
    model, r = game.sparse_model(), game.reward_vector()
    for call in (
        lambda: value_iteration_result(model, r, 0.9),
        lambda: policy_iteration(model, r, 0.9),
        lambda: FiniteMDP(model, r, 0.9),
        lambda: q_learning_reference(model, r, np.zeros((16, 6)), 1, np.zeros((200, 4))),
    ):
        with pytest.raises(TypeError, match="needs a dense P"):
            call()
    with pytest.raises(ValueError, match=r"r must have shape \(16,\)"):
        value_iteration(model, np.zeros((2, 16)), 0.9)


def test_policy_matrix_evaluation_and_q_from_v_match_dense():
    rng = np.random.default_rng(1)
    P, r = random_model(rng, 12, 4)
    model = SparseModel.from_dense(P)
    policy = rng.integers(0, 4, 12)
    assert sp.issparse(policy_matrix(model, policy))
    assert np.array_equal(policy_matrix(model, policy).toarray(), policy_matrix(P, policy))
    V = policy_evaluation(model, r, 0.9, policy)
    np.testing.assert_allclose(V, policy_evaluation(P, r, 0.9, policy), atol=1e-12)
    np.testing.assert_allclose(q_from_v(model, r, 0.9, V), q_from_v(P, r, 0.9, V), atol=1e-12)
    with pytest.raises(ValueError, match="policy"):
        policy_matrix(model, np.full(12, 4))


# ---------------------------------------------------------------- value iteration


@pytest.mark.parametrize("gamma", [0.0, 0.5, 0.9, 0.99])
def test_value_iteration_equals_dense_on_random_mdps(gamma):
    rng = np.random.default_rng(11)
    for n_states, n_actions in [(1, 1), (2, 3), (5, 2), (16, 6), (40, 4), (90, 3)]:
        P, r = random_model(rng, n_states, n_actions)
        V, Q = value_iteration(P, r, gamma)
        Vs, Qs = value_iteration(SparseModel.from_dense(P), r, gamma)
        assert np.max(np.abs(Vs - V)) <= 1e-9 and np.max(np.abs(Qs - Q)) <= 1e-9
        np.testing.assert_array_equal(greedy_policy(Qs), greedy_policy(Q))


@pytest.mark.parametrize("slots", [1, 2, 3, 4])
def test_value_iteration_equals_dense_on_the_game(slots):
    game = Game(slots=slots)
    r = game.reward_vector()
    V, Q = value_iteration(game.transition_matrix(), r, 0.9)
    Vs, Qs = value_iteration(game.sparse_model(), r, 0.9)
    assert np.max(np.abs(Vs - V)) <= 1e-9 and np.max(np.abs(Qs - Q)) <= 1e-9
    np.testing.assert_array_equal(greedy_policy(Qs, atol=1e-6), greedy_policy(Q, atol=1e-6))


def test_value_iteration_keeps_exact_ties():
    P = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 1.0], [1.0, 0.0]], [[0.0, 1.0], [1.0, 0.0]]])
    V, Q = value_iteration(SparseModel.from_dense(P), np.array([1.0, 0.0]), 0.5)
    np.testing.assert_allclose(V, [2.0, 1.0], atol=1e-12)
    np.testing.assert_array_equal(Q[:, 1], Q[:, 2])


def test_six_slot_game_value_iteration_against_independent_computations():
    game = Game(slots=6)
    model, r, gamma = game.sparse_model(), game.reward_vector(), 0.9
    assert model.n_states == 4096 and model.n_actions == 18
    V, Q = value_iteration(model, r, gamma)

    # 1. plain sweeps of H on the sparse rows, far enough to be within 1e-9 of V*
    W = np.zeros(4096)
    for _ in range(260):  # 0.9 ** 260 * 100 < 1e-10
        W = r + gamma * (model.rows @ W).reshape(18, 4096).max(axis=0)
    assert np.max(np.abs(V - W)) <= 1e-9

    # 2. closed form: a non-empty state x is d(x) moves from the empty table along a shortest
    # path (every step there pays -1), V(x) = -(1 - g^d) / (1 - g) + g^d V(0), and the empty
    # table restarts uniformly: V(0) = 10 + g mean_{x != 0} V(x)
    nxt = game.successors()
    d = np.full(4096, np.inf)
    d[0] = 0
    for _ in range(game.slots + 1):
        d[1:] = np.minimum(d[1:], 1 + d[nxt[:, 1:]].min(axis=0))
    assert np.isfinite(d).all() and d.max() == 6
    discount = gamma ** d[1:]
    V0 = (10.0 + gamma * np.mean(-(1 - discount) / (1 - gamma))) / (1 - gamma * np.mean(discount))
    assert abs(V[0] - V0) <= 1e-9
    np.testing.assert_allclose(V[1:], -(1 - discount) / (1 - gamma) + discount * V0, atol=1e-9)
    # Q*: from the empty table every action restarts alike; elsewhere the best action is a
    # shortest-path move and a move that changes nothing costs one step
    np.testing.assert_allclose(Q[0], V[0], atol=1e-12)
    stay = nxt[:, 1:] == np.arange(1, 4096)
    np.testing.assert_allclose(Q[1:][stay.T], np.broadcast_to(-1 + gamma * V[1:, None], (4095, 18))[stay.T],
                               atol=1e-9)


# ---------------------------------------------------------------- sampling and Q-learning


def test_sampler_equals_the_dense_inverse_cdf_sampler():
    rng = np.random.default_rng(5)
    P, _ = random_model(rng, 30, 3, sparsity=0.2)
    P[1, 4] = 0.0
    P[1, 4, 7] = 1.0  # one-entry rows
    P[2, 5] = 0.0
    P[2, 5, [3, 29]] = [0.5, 0.5 - 1e-9]  # sums to 1 - 1e-9: a u beyond it falls to n - 1
    model = SparseModel.from_dense(P)
    cdf = np.cumsum(P, axis=-1)
    a = rng.integers(0, 3, 20_000)
    x = rng.integers(0, 30, 20_000)
    u = rng.random(20_000)
    u[:5000] = cdf[a[:5000], x[:5000], rng.integers(0, 30, 5000)]  # u exactly on a CDF value
    u[5000:5100] = 1.0 - 1e-10
    a[5000:5200], x[5000:5200] = 2, 5
    np.testing.assert_array_equal(model.sample_next_states(a, x, u), sample_next_states(cdf, a, x, u))
    assert (model.sample_next_states(a[5000:5100], x[5000:5100], u[5000:5100]) == 29).all()


def _runs(model_dense, model_sparse, r, n_runs, seed, steps=200, **config):
    config = QLearningConfig(steps=steps, **config)
    n_states, n_actions = model_sparse.n_states, model_sparse.n_actions
    rngs = [np.random.default_rng([seed, i]) for i in range(n_runs)]
    starts = np.array([g.integers(n_states) for g in rngs])
    U = draw_uniforms(rngs, steps)
    Q0 = np.random.default_rng(seed).normal(size=(n_runs, n_states, n_actions))
    return (q_learning(model_dense, r, Q0, starts, U, config, goal_state=0),
            q_learning(model_sparse, r, Q0, starts, U, config, goal_state=0))


def _assert_same_run(dense, sparse):
    for field in ("states", "actions", "rewards", "Q", "goal_visits"):
        assert np.array_equal(getattr(dense, field), getattr(sparse, field)), field


@pytest.mark.parametrize("slots", [2, 3, 4])
def test_q_learning_on_the_game_is_the_same_run_dense_or_sparse(slots):
    game = Game(slots=slots)
    dense, sparse = _runs(game.transition_matrix(), game.sparse_model(), game.reward_vector(), 30, slots,
                          epsilon_start=0.5)
    assert (dense.states == 0).any()  # the random restart row is exercised
    _assert_same_run(dense, sparse)


def test_q_learning_on_a_random_dense_mdp_is_the_same_run():
    rng = np.random.default_rng(8)
    P = rng.random((4, 25, 25))  # every row full: the bisection on every step
    P /= P.sum(axis=-1, keepdims=True)
    r = rng.normal(size=25)
    _assert_same_run(*_runs(P, SparseModel.from_dense(P), r, 40, 3, epsilon_start=1.0, epsilon_end=0.1))
    P, r = random_model(rng, 25, 4, sparsity=0.15)  # rows of many lengths
    _assert_same_run(*_runs(P, SparseModel.from_dense(P), r, 40, 4))


def test_q_learning_runs_on_the_six_slot_game():
    game = Game(slots=6)
    model, r = game.sparse_model(), game.reward_vector()
    rngs = [np.random.default_rng([6, i]) for i in range(8)]
    starts = np.array([1 + g.integers(4095) for g in rngs])
    run = q_learning(model, r, np.zeros((4096, 18)), starts, draw_uniforms(rngs, 300), QLearningConfig(steps=300),
                     goal_state=0)
    assert run.Q.shape == (8, 4096, 18)
    nxt = game.successors()
    follows = run.states[:, 1:] == nxt[run.actions[:, :-1], run.states[:, :-1]]
    restarted = (run.states[:, :-1] == 0) & (run.states[:, 1:] != 0)
    assert (follows | restarted).all()  # every move is the game's
    assert (run.goal_visits > 0).all()


def test_the_sparse_terminal_model_is_the_terminal_rules_model_with_an_absorbing_state():
    from lor_sim.mdp.estimation import estimate_sparse_terminal_model, estimate_transition_model

    rng = np.random.default_rng(5)
    n, A = 9, 3
    xs, acts, ys = rng.integers(n, size=40), rng.integers(A, size=40), rng.integers(n, size=40)
    dense = estimate_transition_model(xs, acts, ys, n, A, unseen="terminal")
    sparse_model = estimate_sparse_terminal_model(xs, acts, ys, n, A).dense()  # [a, x, y] over n + 1
    np.testing.assert_array_equal(sparse_model[:, :n, :n], dense)  # the same divisions
    unseen = dense.sum(axis=2) == 0
    np.testing.assert_array_equal(sparse_model[:, :n, n], unseen.astype(float))  # untried -> T
    assert (sparse_model[:, n, n] == 1).all()
    r = rng.normal(size=n)
    V, Q = value_iteration(dense, r, 0.9)
    V_t, Q_t = value_iteration(estimate_sparse_terminal_model(xs, acts, ys, n, A), np.append(r, 0.0), 0.9)
    np.testing.assert_allclose(Q_t[:n], Q, atol=1e-9)
