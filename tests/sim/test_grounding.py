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


def _rollout_digest(seed: int, jitter: float = 0.006, randomize: bool = False) -> str:
    import hashlib

    from lor_sim.sim import RecyclingScene

    scene = RecyclingScene(seed=seed, jitter=jitter, randomize=randomize)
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
    assert _rollout_digest(5, 0.02, True) == _rollout_digest(5, 0.02, True)


def test_two_seeds_place_objects_differently_and_one_seed_the_same():
    from lor_sim.sim import RecyclingScene

    def placed(seed, jitter=0.02):
        scene = RecyclingScene(seed=seed, jitter=jitter)
        scene.seed(seed)
        scene.arrange("(c, b)")
        return scene.world.data.qpos.copy(), scene.get_state()

    (q1, s1), (_, s1b), (q2, _) = placed(1), placed(1), placed(2)
    np.testing.assert_array_equal(s1, s1b)
    moved = np.abs(q1 - q2).max()
    assert moved > 0.001, f"seeds 1 and 2 placed the objects within {moved * 1000:.2f} mm of each other"
    assert np.abs(placed(1, 0.0)[0] - placed(2, 0.0)[0]).max() < 1e-9  # without jitter the seed does not matter


def test_the_jitter_is_uniform_over_the_square_it_names(scene):
    """Placement offsets of many arranges fill +-J in x and y (read back from the placed bodies)."""
    jitter, offsets, before = 0.02, [], scene.jitter
    scene.jitter = jitter
    try:
        for k in range(40):
            scene.seed(np.random.default_rng([9, k]))
            world = scene.world
            world.reset()
            scene._place("c", "0")
            offsets.append(world.data.xpos[world.model.body("box_0").id][:2] - world.slot_positions["left"][:2])
    finally:
        scene.jitter = before
    offsets = np.array(offsets)
    assert np.abs(offsets).max() <= jitter + 1e-9 and np.abs(offsets).max() > 0.8 * jitter
    # Uniform on [-J, J] per axis: mean 0 (standard error J / sqrt(3 * 40) = 1.8 mm), half within J / 2.
    assert np.all(np.abs(offsets.mean(axis=0)) < 0.3 * jitter), offsets.mean(axis=0)
    inner = np.mean(np.abs(offsets) < jitter / 2, axis=0)
    assert np.all((0.3 < inner) & (inner < 0.7)), inner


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
@pytest.mark.parametrize("jitter, randomize", [(0.006, False), (0.02, True)])
def test_same_seed_same_physics_across_processes(jitter, randomize):
    code = textwrap.dedent(f"""
        from tests.sim.test_grounding import _rollout_digest
        print(_rollout_digest(5, {jitter}, {randomize}))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()[-1]
    assert out == _rollout_digest(5, jitter, randomize)


def test_the_largest_jitter_is_accepted_and_one_beyond_refused():
    from lor_sim.sim import MAX_JITTER, RecyclingScene

    assert RecyclingScene(seed=0, jitter=MAX_JITTER).jitter == MAX_JITTER
    for bad in (MAX_JITTER * 1.001, -1e-9, float("nan"), float("inf"), "2 cm", None):
        with pytest.raises(ValueError, match="jitter must"):
            RecyclingScene(seed=0, jitter=bad)
