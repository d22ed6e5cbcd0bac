"""Each primitive's physical outcome, correct and wrong, from jittered starts (paper §5)."""

from __future__ import annotations

import numpy as np
import pytest

CASES = [
    ("(B, c)", "TL", "(0, 0)"),   # touching the large ball clears the table
    ("(c, B)", "TR", "(0, 0)"),
    ("(c, b)", "GL", "(0, b)"),   # the box goes to the container
    ("(b, c)", "GR", "(b, 0)"),
    ("(b, c)", "KL", "(0, c)"),   # the small ball leaves the table
    ("(0, b)", "KR", "(0, 0)"),
    ("(b, b)", "KR", "(b, b)"),   # blocked kick: the ball rolls back to the right slot
    ("(c, b)", "KR", "(c, b)"),
    ("(B, b)", "KR", "(B, b)"),
    # wrong actions are inert
    ("(b, c)", "TL", "(b, c)"),   # too low to touch
    ("(c, 0)", "TL", "(c, 0)"),
    ("(B, b)", "GL", "(B, b)"),   # a large ball slips out of the fingers
    ("(0, b)", "GR", "(0, b)"),   # a small ball is narrower than the closed fingers
    ("(c, 0)", "KL", "(c, 0)"),   # a box is too heavy and grippy to kick
    ("(B, 0)", "KL", "(B, 0)"),   # so is a large ball
    ("(0, B)", "KR", "(0, B)"),
]


@pytest.mark.parametrize("start, action, expected", CASES)
def test_primitive_outcome(scene, start, action, expected):
    for k in range(2):
        scene.seed(np.random.default_rng([7, k]))
        assert scene.arrange(start) == start
        assert scene.execute(action) == expected, f"{action} on {start}, start {k}"


def test_the_robot_moves_even_when_the_action_is_inert(scene):
    scene.seed(1)
    scene.arrange("(b, c)")
    tips = []
    scene.execute("TL", callback=lambda physics: tips.append(
        physics.named.data.site_xpos["grip"].copy()))
    tips = np.array(tips)
    assert tips[:, 2].min() < tips[0, 2] - 0.15  # the hand went down to the slot


def test_callback_sees_every_control_step_including_clearing(scene):
    scene.seed(2)
    scene.arrange("(B, 0)")
    times = []
    scene.execute("TL", callback=lambda physics: times.append(physics.data.time))
    steps = np.diff(times)
    np.testing.assert_allclose(steps, scene.control_timestep, atol=1e-9)
    assert scene.substeps * scene.physics.model.opt.timestep == pytest.approx(
        scene.control_timestep)
    sweep = len(scene.world.sweep)
    assert len(times) > scene.world.motions["TL"].steps + sweep


def test_restart_after_empty_table(scene):
    scene.seed(3)
    scene.arrange("(0, b)")
    assert scene.execute("KR") == "(0, 0)"
    assert scene.execute("GL") != "(0, 0)"  # any action from the empty table restarts
