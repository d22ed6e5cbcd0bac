import numpy as np
import pytest

from lor_sim.game import reward_vector, state_index, transition_matrix
from lor_sim.lor.demonstration import DemonstrationError, demonstration_from_dict
from lor_sim.lor.experts import optimal_policy, record_demonstration
from lor_sim.lor.registry import TAXONOMY, taxonomy_json
from lor_sim.lor.unknown_task import demo_goal, goal_state_reward, learn_goal_state, policy_agreement

P = transition_matrix()


def test_goal_state_reward():
    r = goal_state_reward(5, 16)
    assert r[5] == 10 and np.count_nonzero(r == -1) == 15
    with pytest.raises(ValueError):
        goal_state_reward(16, 16)


def test_method_4_2_1_rebuilds_the_true_reward_from_any_demo_ending_at_the_empty_table():
    for expert in ("optimal", "suboptimal"):
        demo = record_demonstration(expert, "states", seed=3)
        task = learn_goal_state(demo, P)
        assert task.goal == 0
        np.testing.assert_array_equal(task.reward, reward_vector())
        np.testing.assert_array_equal(task.policy, optimal_policy())


def test_method_4_2_1_is_emulation_same_end_same_task():
    a = demonstration_from_dict({"format": "lor-demonstration", "version": 1, "kind": "states",
                                 "steps": [{"x": "(c, b)"}, {"x": "(0, b)"}]})
    b = demonstration_from_dict({"format": "lor-demonstration", "version": 1, "kind": "states",
                                 "steps": [{"x": "(b, b)"}, {"x": "(b, b)"}, {"x": "(0, b)"}]})
    ta, tb = learn_goal_state(a, P), learn_goal_state(b, P)
    assert demo_goal(a) == demo_goal(b) == state_index("(0, b)")
    np.testing.assert_array_equal(ta.policy, tb.policy)
    # reaching (0, b) from (c, b): grasp the box
    assert ta.policy[state_index("(c, b)")] == 4


def test_method_4_2_1_by_q_learning_agrees_with_value_iteration():
    demo = record_demonstration("optimal", "states", seed=0)
    vi = learn_goal_state(demo, P)
    ql = learn_goal_state(demo, P, solver="q-learning", rng=np.random.default_rng(0), q_steps=20_000)
    from lor_sim.lor.methods import non_optimal_states

    assert non_optimal_states(ql.policy, 0.9) == []
    assert vi.solver == "value-iteration" and ql.solver == "q-learning"
    with pytest.raises(ValueError, match="rng"):
        learn_goal_state(demo, P, solver="q-learning")


def test_method_4_2_1_refuses_state_actions():
    demo = record_demonstration("optimal", "state-actions", seed=0)
    with pytest.raises(DemonstrationError, match="final state"):
        learn_goal_state(demo, P)


def test_policy_agreement():
    assert policy_agreement(np.array([1, 2, 3]), np.array([0, 1, 1]), np.array([1, 2, 0])) == (2, 3)


def test_taxonomy_is_the_papers():
    behaviours = {e.id: e.behaviour for e in TAXONOMY}
    assert behaviours == {
        "4.1.1": "emulation",
        "4.1.2": "stimulus enhancement",
        "4.1.3": "contextual learning",
        "4.1.4": "contextual learning with response facilitation",
        "4.2.1": "emulation",
        "4.2.2": "true imitation",
    }
    data = taxonomy_json()
    assert [m["true_imitation"] for m in data["methods"]].count(True) == 1
    for m in data["methods"]:
        assert {"method", "behaviour", "demo_kind", "knows", "uses_demo_as"} <= set(m)
        assert ("reward" in m["knows"]) == m["method"].startswith("4.1")


def test_the_goal_of_a_demonstration_that_ends_by_restarting_the_game_is_the_table_it_cleared():
    from lor_sim.game.spec import PAPER_GAME as g
    from lor_sim.lor.demonstration import from_transitions
    from lor_sim.lor.unknown_task import demo_goal

    s = g.state_index
    x, a, y = [s("(c, 0)"), s("(0, 0)")], [g.action_index("GL"), g.action_index("TL")], [s("(0, 0)"), s("(b, c)")]
    pressed_once_more = from_transitions("transitions", x, a, g.reward_vector()[x], y, "person")
    assert demo_goal(pressed_once_more) == g.empty_index  # not (b, c), where the robot restarted the game
    assert demo_goal(pressed_once_more.as_kind("states")) == g.empty_index
    stopped = from_transitions("transitions", x[:1], a[:1], g.reward_vector()[x[:1]], y[:1], "person")
    assert demo_goal(stopped) == g.empty_index
    midway = from_transitions("transitions", [s("(c, b)")], [g.action_index("GL")], [-1.0], [s("(0, b)")], "person")
    assert demo_goal(midway) == s("(0, b)")  # the last state, as the paper reads it
