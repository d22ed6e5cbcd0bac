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
