import numpy as np
import pytest

from lor_sim.game import reward_vector, state_index, action_index, transition_matrix
from lor_sim.lor.demonstration import DemonstrationError, demonstration_from_dict
from lor_sim.lor.initial_q import initial_q
from lor_sim.mdp import value_iteration
from lor_sim.mdp.qlearning import QLearningConfig

P, R = transition_matrix(), reward_vector()
CONFIG = QLearningConfig(gamma=0.9)
S = state_index
A = action_index


def demo(kind, steps):
    return demonstration_from_dict(
        {"format": "lor-demonstration", "version": 1, "kind": kind, "steps": steps}, "hand-made"
    )


def test_method_4_1_1_uses_the_observed_chain():
    # Path (c, b) -> (0, b) -> (0, 0) -> (B, 0)
    d = demo("states", [{"x": "(c, b)"}, {"x": "(0, b)"}, {"x": "(0, 0)"}, {"x": "(B, 0)"}])
    Q0 = initial_q("4.1.1", d, P, R, CONFIG)
    g = 0.9
    # P*: cb->0b, 0b->00, 00->B0, B0 never left (zero row, V = r)
    V_B0 = -1.0
    V_00 = 10 + g * V_B0
    V_0b = -1 + g * V_00
    V_cb = -1 + g * V_0b
    V = np.full(16, -1.0)  # unvisited states: V = r
    V[[S("(c, b)"), S("(0, b)"), S("(0, 0)"), S("(B, 0)")]] = [V_cb, V_0b, V_00, V_B0]
    expected = R[:, None] + g * np.einsum("axy,y->xa", P, V)
    np.testing.assert_allclose(Q0, expected)
    assert Q0[S("(c, b)")].argmax() == A("GL")


def test_method_4_1_2_sets_one_on_demonstrated_pairs():
    d = demo("state-actions", [{"x": "(c, b)", "a": "GL"}, {"x": "(0, b)", "a": "KR"}, {"x": "(c, b)", "a": "GL"}])
    Q0 = initial_q("4.1.2", d, P, R, CONFIG)
    assert Q0.sum() == 2
    assert Q0[S("(c, b)"), A("GL")] == 1 and Q0[S("(0, b)"), A("KR")] == 1


def test_method_4_1_3_plans_on_the_estimated_model():
    d = demo("transitions", [{"x": "(c, b)", "a": "GL", "y": "(0, b)"}, {"x": "(0, b)", "a": "KR", "y": "(0, 0)"}])
    Q0 = initial_q("4.1.3", d, P, R, CONFIG)
    g = 0.9
    # Unseen pairs are terminal (zero row): Q = r(x).  (0, 0) was never left: V(00) = 10.
    assert Q0[S("(0, 0)")] == pytest.approx(np.full(6, 10.0))
    assert Q0[S("(0, b)"), A("KR")] == pytest.approx(-1 + g * 10)
    assert Q0[S("(c, b)"), A("GL")] == pytest.approx(-1 + g * (-1 + g * 10))
    assert Q0[S("(c, b)"), A("KR")] == pytest.approx(-1.0)
    assert Q0[S("(B, B)")] == pytest.approx(np.full(6, -1.0))


def test_method_4_1_4_replays_eq2():
    d = demo(
        "transition-rewards",
        [{"x": "(0, b)", "a": "KR", "r": -1, "y": "(0, 0)"}, {"x": "(0, 0)", "a": "TL", "r": 10, "y": "(0, b)"},
         {"x": "(0, b)", "a": "KR", "r": -1, "y": "(0, 0)"}],
    )
    Q0 = initial_q("4.1.4", d, P, R, CONFIG)
    q_0b = -1.0  # first: alpha 1, target -1 + .9 * 0
    q_00 = 10 + 0.9 * max(0.0, q_0b)  # second: max over (0, b)'s row, whose other actions are 0
    alpha = 2 ** -0.8  # third: second update of (0b, KR)
    q_0b = (1 - alpha) * q_0b + alpha * (-1 + 0.9 * q_00)
    assert Q0[S("(0, b)"), A("KR")] == pytest.approx(q_0b)
    assert Q0[S("(0, 0)"), A("TL")] == pytest.approx(q_00)
    assert np.count_nonzero(Q0) == 2


def test_methods_refuse_the_wrong_kind_of_demonstration():
    d = demo("states", [{"x": "(c, b)"}, {"x": "(0, b)"}])
    with pytest.raises(DemonstrationError, match="4.1.2 needs a state-actions demonstration"):
        initial_q("4.1.2", d, P, R, CONFIG)
    with pytest.raises(ValueError, match="unknown method"):
        initial_q("9.9", d, P, R, CONFIG)


def test_richer_demonstrations_serve_poorer_methods():
    d = demo("transition-rewards", [{"x": "(c, b)", "a": "GL", "r": -1, "y": "(0, b)"}])
    for method in ("4.1.1", "4.1.2", "4.1.3", "4.1.4"):
        assert initial_q(method, d, P, R, CONFIG).shape == (16, 6)


def test_full_demonstration_makes_4_1_3_exact():
    # Every (x, a) observed once in a deterministic state: P_hat = P except the random restart.
    steps = []
    for x in range(1, 16):
        for a in range(6):
            y = int(np.argmax(P[a, x]))
            from lor_sim.game import STATES, ACTIONS
            steps.append({"x": STATES[x], "a": ACTIONS[a], "y": STATES[y]})
    from lor_sim.game import STATES, ACTIONS
    for y in range(1, 16):
        for a in range(6):
            steps.append({"x": STATES[0], "a": ACTIONS[a], "y": STATES[y]})
    Q0 = initial_q("4.1.3", demo("transitions", steps), P, R, CONFIG)
    _, Q_star = value_iteration(P, R, 0.9)
    np.testing.assert_allclose(Q0, Q_star, atol=1e-6)
