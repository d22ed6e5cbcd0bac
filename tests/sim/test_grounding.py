"""Restart uniformity, seeding, determinism (in one process and across processes)."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from lor_sim.game.labels import STATES
from lor_sim.game.rules import NON_EMPTY_STATES

SEQUENCE = ("KR", "TL", "GL", "KL")


def _rollout_digest(seed: int) -> str:
    import hashlib

    from lor_sim.sim import RecyclingScene

    scene = RecyclingScene(seed=seed)
    for action in SEQUENCE:
        scene.execute(action)
    data = scene.physics.data
    return hashlib.sha256(np.concatenate([data.qpos, data.qvel]).tobytes()).hexdigest()


def test_restart_draws_are_uniform_and_seeded(scene):
    scene.seed(11)
    draws = [scene.random_state_label() for _ in range(3000)]
    counts = np.array([draws.count(STATES[x]) for x in NON_EMPTY_STATES])
    assert "(0, 0)" not in draws
    expected = len(draws) / len(NON_EMPTY_STATES)
    chi2 = float(((counts - expected) ** 2 / expected).sum())
    assert chi2 < 36.1, f"chi-square {chi2:.1f} over 14 dof (p < 0.001): {counts}"
    scene.seed(11)
    assert [scene.random_state_label() for _ in range(50)] == draws[:50]


def test_same_seed_same_physics_in_process():
    assert _rollout_digest(5) == _rollout_digest(5)


def test_arrange_is_independent_of_history(scene):
    scene.seed(np.random.default_rng(4))
    scene.arrange("(c, b)")
    first = scene.get_state()
    scene.execute("KR")
    scene.seed(np.random.default_rng(4))
    scene.arrange("(c, b)")
    np.testing.assert_array_equal(scene.get_state(), first)


def test_state_restore_replays_bit_identically(scene):
    scene.seed(6)
    scene.arrange("(b, c)")
    saved = scene.get_state()
    scene.execute("KL")
    after = scene.get_state()
    scene.set_state(saved)
    assert scene.abstract_state() == "(b, c)"
    scene.execute("KL")
    np.testing.assert_array_equal(scene.get_state(), after)


@pytest.mark.slow
def test_same_seed_same_physics_across_processes():
    code = textwrap.dedent("""
        from tests.sim.test_grounding import _rollout_digest
        print(_rollout_digest(5))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()[-1]
    assert out == _rollout_digest(5)
