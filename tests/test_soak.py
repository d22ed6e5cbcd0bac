"""scripts/soak.py: a short soak passes its checks, and each check catches what it is for.

The long soak (2000 primitives, >= 200 frames per minute) runs on demand:
``python scripts/soak.py`` or ``python -m pytest -m slow tests/test_soak.py``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.scripts import load_script


@pytest.fixture(scope="module")
def soak_script():
    return load_script("soak")


@pytest.fixture(scope="module")
def scene():
    from lor_sim.sim import RecyclingScene

    return RecyclingScene(seed=0)


@pytest.mark.render
def test_short_soak_passes_and_writes_its_summary(soak_script, tmp_path, capsys):
    out = tmp_path / "soak.json"
    code = soak_script.main(["--primitives", "100", "--frames-per-minute", "200", "--seed", "3",
                             "--warmup", "20", "--no-progress", "--json", str(out)])
    printed = capsys.readouterr().out
    result = json.loads(out.read_text())
    assert code == 0, printed
    assert result["ok"] and result["primitives"] == 100 and result["violations"] == 0
    assert result["faults"] == 0 and result["mujoco_warnings"] == 0
    assert result["frames"] >= 2 and result["frame_rate_ok"]
    assert result["games_cleared"] > 0
    assert np.isfinite(result["memory"]["slope_mb_per_1000_primitives"])
    assert "soak: OK" in printed


def test_soak_without_frames_runs_the_checks_only(soak_script):
    result = soak_script.soak(primitives=30, frames_per_minute=0, seed=1, progress=False)
    assert result["ok"] and result["frames"] == 0 and result["violations"] == 0


def test_an_outcome_against_the_games_rule_fails_the_soak(soak_script, monkeypatch):
    """The soak compares every outcome with the rule: a disagreement is a violation, not a statistic
    (here the rule is made to disagree with the physics for every Grasp)."""
    import lor_sim.game.rules as rules

    true_outcome = rules.outcome
    monkeypatch.setattr(rules, "outcome", lambda x, a: x if a in (4, 5) else true_outcome(x, a))
    result = soak_script.soak(primitives=40, frames_per_minute=0, seed=2, epsilon=0.5, progress=False)
    grasps = sum(n for what, n in result["rule_mismatch_counts"].items() if " G" in what)
    assert not result["ok"] and result["rule_mismatches"] > 0 and grasps == result["rule_mismatches"]
    assert result["violations"] >= result["rule_mismatches"]
    assert any("against the game's rule" in v["problem"] for v in result["first_violations"])


def test_soak_on_the_randomised_jittered_world(soak_script):
    result = soak_script.soak(primitives=40, frames_per_minute=0, seed=4, progress=False, jitter=0.02,
                              randomize=True)
    assert result["ok"], soak_script.summary_lines(result)
    assert result["randomize"] and result["jitter_m"] == 0.02 and result["rule_mismatches"] == 0


def test_object_check_finds_an_object_out_of_the_world_and_a_drifting_parked_one(soak_script, scene):
    world = scene.world
    scene.arrange("(c, b)")
    assert soak_script.object_problems(world) == []
    try:
        box = world.qpos_adr[list(world.parked).index("box_0")]
        world.data.qpos[box:box + 3] = (0.0, 0.0, 10.0)
        parked = [name for name, is_parked in world.parked.items() if is_parked][0]
        adr = world.qpos_adr[list(world.parked).index(parked)]
        world.data.qpos[adr] += 0.05
        import mujoco

        mujoco.mj_forward(world.model, world.data)
        problems = soak_script.object_problems(world)
        assert any("box_0 left the world" in p for p in problems)
        assert any(f"parked {parked} drifted" in p for p in problems)
    finally:
        scene.restart()


def test_warning_watch_sees_a_counter_that_rose(soak_script, scene):
    film = soak_script._Film(None, 0.0, 0.0)
    film(scene.physics)
    assert film.warnings == []
    scene.world.data.warning.number[0] = 1  # what MuJoCo's silent auto-reset leaves behind
    try:
        film(scene.physics)
    finally:
        scene.world.data.warning.number[:] = 0
    assert len(film.warnings) == 1 and "x1" in film.warnings[0]


def test_memory_slope_is_per_thousand_primitives_after_warmup(soak_script):
    flat = [100.0] * 50 + list(100.0 + 0.001 * np.arange(200))  # 1 kB per primitive after 50
    assert soak_script.memory_slope(flat, 50) == pytest.approx(1.0)
    assert soak_script.memory_slope([5.0, 300.0] + [300.0] * 100, 2) == pytest.approx(0.0, abs=1e-9)


@pytest.fixture(scope="module")
def long_soak(soak_script):
    return soak_script.soak(progress=False)


@pytest.fixture(scope="module")
def long_randomized_soak(soak_script):
    return soak_script.soak(progress=False, frames_per_minute=0, jitter=0.02, randomize=True, seed=1)


@pytest.mark.slow
@pytest.mark.render
def test_long_soak_keeps_every_invariant(soak_script, long_soak):
    result = long_soak
    assert result["primitives"] >= 2000 and result["frame_rate_ok"], soak_script.summary_lines(result)
    assert result["violations"] == 0 and result["faults"] == 0 and result["mujoco_warnings"] == 0
    assert result["memory"]["ok"], result["memory"]


@pytest.mark.slow
@pytest.mark.render
def test_long_soak_has_no_stuck_game(soak_script, long_soak):
    assert long_soak["stuck_games"] == 0, soak_script.summary_lines(long_soak)


@pytest.mark.slow
def test_long_randomized_soak_keeps_every_invariant_and_the_games_rule(soak_script, long_randomized_soak):
    result = long_randomized_soak
    assert result["primitives"] >= 2000 and result["ok"], soak_script.summary_lines(result)
    assert result["faults"] == 0 and result["stuck_games"] == 0 and result["rule_mismatches"] == 0
