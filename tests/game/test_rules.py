import numpy as np
import pytest

from lor_sim.game import (
    ACTIONS,
    EMPTY_INDEX,
    STATES,
    action_index,
    outcome,
    reward_vector,
    slots_of,
    state_index,
    state_of,
    transition_matrix,
)

P = transition_matrix()


def nxt(label, action):
    return STATES[outcome(state_index(label), action_index(action))]


def test_labels_in_table_order():
    assert STATES[:5] == ("(0, 0)", "(0, B)", "(0, c)", "(0, b)", "(B, 0)")
    assert STATES[-1] == "(b, b)" and len(STATES) == 16
    assert ACTIONS == ("TL", "TR", "KL", "KR", "GL", "GR")
    for i, label in enumerate(STATES):
        left, right = slots_of(i)
        assert state_of(left, right) == i == state_index(label)
    assert state_index("(c,b)") == state_index(" (c, b) ") == 11


@pytest.mark.parametrize("bad", ["(x, 0)", "c, b", "", "(0, 0, 0)"])
def test_unknown_labels_raise_naming_them(bad):
    with pytest.raises(KeyError, match="unknown state label"):
        state_index(bad)


def test_unknown_action_raises():
    with pytest.raises(KeyError, match="unknown action 'XX'"):
        action_index("XX")


def test_touching_a_large_ball_empties_the_table():
    for label in STATES[1:]:
        left, right = slots_of(label)
        assert (nxt(label, "TL") == "(0, 0)") == (left == "B")
        assert (nxt(label, "TR") == "(0, 0)") == (right == "B")


def test_grasp_removes_boxes_and_kick_removes_small_balls():
    assert nxt("(c, b)", "GL") == "(0, b)"
    assert nxt("(b, c)", "GR") == "(b, 0)"
    assert nxt("(b, c)", "KL") == "(0, c)"
    assert nxt("(0, b)", "KR") == "(0, 0)"
    assert nxt("(c, c)", "GR") == "(c, 0)"


def test_blocked_right_kick():
    for left in "Bcb":
        label = f"({left}, b)"
        assert nxt(label, "KR") == label
    assert nxt("(0, b)", "KR") == "(0, 0)"


def test_wrong_actions_change_nothing():
    assert nxt("(c, b)", "GR") == "(c, b)"  # grasping a ball
    assert nxt("(c, b)", "KL") == "(c, b)"  # kicking a box
    assert nxt("(B, 0)", "KL") == "(B, 0)"  # kicking a large ball
    assert nxt("(b, c)", "TL") == "(b, c)"  # touching a small ball
    assert nxt("(b, c)", "TR") == "(b, c)"  # touching a box
    assert nxt("(B, b)", "GL") == "(B, b)"  # grasping a large ball
    assert nxt("(0, c)", "GL") == "(0, c)"  # acting on an empty slot


def test_every_transition_state_by_state():
    """The whole table of deterministic outcomes, against a direct statement of the rules."""
    for x in range(1, 16):
        left, right = slots_of(x)
        for a, name in enumerate(ACTIONS):
            verb, side = name
            obj = left if side == "L" else right
            if verb == "T" and obj == "B":
                expected = EMPTY_INDEX
            elif (verb, obj) in (("G", "c"), ("K", "b")) and not (side == "R" and verb == "K" and left != "0"):
                expected = state_of("0", right) if side == "L" else state_of(left, "0")
            else:
                expected = x
            assert P[a, x, expected] == 1.0, (STATES[x], name)


def test_restart_is_uniform_over_non_empty_states():
    for a in range(6):
        assert P[a, 0, 0] == 0.0
        np.testing.assert_allclose(P[a, 0, 1:], 1 / 15)


def test_model_properties():
    np.testing.assert_allclose(P.sum(axis=-1), 1.0)
    r = reward_vector()
    assert r[0] == 10 and np.all(r[1:] == -1)
    with pytest.raises(ValueError):
        P[0, 0, 0] = 1.0  # built once, read-only
