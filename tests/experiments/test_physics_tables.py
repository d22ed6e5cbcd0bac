"""``reproduce --world physics``: worker-count determinism, resume, the model cache, JSON shapes.

The physics runs here are tiny (2 runs per cell of 20 learning steps, 30-step pool
demonstrations, 2 robot games) and read a model file written by the test (the game's
own ``P`` under the current scene's signature), so no rollouts are estimated.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lor_sim.experiments.commands.physics import report_physics
from lor_sim.experiments.core.world import WorldSpec
from lor_sim.experiments.reports.physics import comparable
from lor_sim.experiments.tables import physics as T, physics_policies
from lor_sim.experiments.tables.model import load_or_estimate_model, model_signature, sampleable_model
from lor_sim.game.labels import ACTIONS, STATES
from lor_sim.game.rules import transition_matrix
from lor_sim.io import atomic_write_json
from lor_sim.lor.registry import KNOWN_TASK_METHODS


def fake_model(rollouts: int, seed: int, jitter=None, randomize: bool = False) -> dict:
    """estimate_model's fields, with the game's P standing in for the physics'."""
    P = transition_matrix()
    return {**model_signature(rollouts, seed, WorldSpec("physics", jitter, randomize)), "P": P.tolist(), "counts": (P * rollouts).round().astype(int).tolist(),
            "agreement": {"pairs": 90, "mode_matches": 90, "success_rate": 1.0},
            "per_action_success": {a: 1.0 for a in ACTIONS}, "faults": np.zeros((6, 16), int).tolist(),
            "mismatches": []}


def counting_estimator(calls: list):
    def estimate(rollouts, seed, workers, progress, world, executor="local", ray_address=None):
        jitter, randomize = world.placement_jitter, world.randomize
        calls.append((rollouts, seed) if (jitter, randomize) == (0.006, False) else (rollouts, seed, jitter, randomize))
        return fake_model(rollouts, seed, jitter, randomize)

    return estimate


def test_model_cache_reused_when_the_signature_matches_and_rebuilt_otherwise(tmp_path):
    path, calls = tmp_path / "model.json", []
    estimate = counting_estimator(calls)
    first = load_or_estimate_model(path, rollouts=1, seed=0, estimate=estimate, progress=False)
    again = load_or_estimate_model(path, rollouts=1, seed=0, estimate=estimate, progress=False)
    assert (first.rebuilt, again.rebuilt, calls) == (True, False, [(1, 0)])
    np.testing.assert_array_equal(first.P, again.P)

    stale = json.loads(path.read_text())
    stale["model_hash"] = "0" * 64  # the scene changed since the file was written
    atomic_write_json(path, stale)
    assert load_or_estimate_model(path, rollouts=1, seed=0, estimate=estimate, progress=False).rebuilt
    assert json.loads(path.read_text())["model_hash"] == model_signature(1, 0)["model_hash"]
    assert load_or_estimate_model(path, rollouts=2, seed=0, estimate=estimate, progress=False).rebuilt
    assert load_or_estimate_model(path, rollouts=2, seed=4, estimate=estimate, progress=False).rebuilt
    assert calls == [(1, 0), (1, 0), (2, 0), (2, 4)]
    assert json.loads(path.read_text())["rollouts"] == 2


def test_a_randomised_or_jittered_model_never_reuses_another_worlds_cache(tmp_path):
    path, calls = tmp_path / "model.json", []
    estimate = counting_estimator(calls)
    load_or_estimate_model(path, rollouts=1, seed=0, estimate=estimate, progress=False)
    randomised = load_or_estimate_model(path, rollouts=1, seed=0, estimate=estimate, progress=False,
                                        world=WorldSpec("physics", randomize=True))
    jittered = load_or_estimate_model(path, rollouts=1, seed=0, estimate=estimate, progress=False,
                                      world=WorldSpec("physics", 0.02))
    assert randomised.rebuilt and jittered.rebuilt
    assert calls == [(1, 0), (1, 0, 0.006, True), (1, 0, 0.02, False)]
    assert randomised.signature["randomize"] and randomised.signature["variation_ranges"]["mass"] == 0.2
    assert jittered.signature["jitter_m"] == 0.02 and not jittered.signature["randomize"]
    assert not load_or_estimate_model(path, rollouts=1, seed=0, estimate=estimate, progress=False,
                                      world=WorldSpec("physics", 0.02)).rebuilt  # the file now holds the jittered world


def test_default_model_paths_name_the_world():
    from lor_sim.experiments.tables.model import default_model_path

    assert default_model_path(20, 0).name == "model_K20_seed0.json"
    assert default_model_path(20, 0, world=WorldSpec("physics", 0.006)).name == "model_K20_seed0.json"
    assert default_model_path(20, 0, world=WorldSpec("physics", 0.015, True)).name == \
        "model_K20_seed0_jitter15mm_randomized.json"


def test_unobserved_pairs_become_self_loops():
    P = np.zeros((2, 3, 3))
    P[0, :, 1] = 1.0
    filled = sampleable_model(P)
    np.testing.assert_allclose(filled.sum(axis=2), 1.0)
    assert filled[1, 2, 2] == 1.0 and filled[0, 2, 1] == 1.0


def test_run_i_learns_from_pool_demonstration_i_mod_k():
    pool = [{"x": [1], "a": [1], "r": [-1.0], "y": [0]}, {"x": [2, 4], "a": [5, 0], "r": [-1.0, -1.0], "y": [4, 0]}]
    batch = T.pool_rollouts(pool, 5)
    assert batch.length.tolist() == [1, 2, 1, 2, 1]
    assert batch.x[3].tolist() == [2, 4] and batch.x[4].tolist() == [1, 0]


def test_agreement_of_two_samples():
    rng = np.random.default_rng(0)
    same = T.compare_cells(rng.normal(0.4, 0.05, 1000), rng.normal(0.4, 0.05, 20))
    apart = T.compare_cells(rng.normal(0.4, 0.01, 1000), rng.normal(0.2, 0.01, 20))
    assert same["agree"] and same["overlap"] and same["difference_ci95"][0] < 0 < same["difference_ci95"][1]
    assert apart["agree"] is False and apart["overlap"] is False
    assert T.compare_cells(np.array([0.3, 0.4]), np.array([0.3]))["agree"] is None


def tiny_settings(out_dir: Path, model_path: Path, workers: int, resume: bool = False) -> T.PhysicsSettings:
    """The randomised Table 1 (a second report's worth of work) with 1 worker only."""
    return T.PhysicsSettings(seeds=20, physics_seeds=2, steps=20, demo_steps=30, table_demo_steps=40, robot_games=2,
                             birl_steps=2000, rollouts=1, workers=workers, out_dir=out_dir, model_path=model_path,
                             resume=resume, progress=False, randomized_table1=workers == 1)


@pytest.fixture(scope="module")
def tiny_runs(tmp_path_factory):
    """The whole physics report on a tiny configuration, with 1 and with 2 workers."""
    root = tmp_path_factory.mktemp("physics")
    model_path = root / "model.json"
    atomic_write_json(model_path, fake_model(1, 0))
    randomized = T.randomized_settings(tiny_settings(root, model_path, 1))
    atomic_write_json(randomized.model_path, fake_model(1, 0, randomized.world.placement_jitter, True))
    runs = {}
    for workers in (1, 2):
        settings = tiny_settings(root / f"w{workers}", model_path, workers)
        runs[workers] = (settings, *report_physics(settings))
    return runs


def test_one_and_two_workers_give_identical_results(tiny_runs):
    (_, _, first), (_, _, second) = tiny_runs[1], tiny_runs[2]
    assert first["workers"] == 1 and second["workers"] == 2
    one, two = json.loads(comparable(first)), json.loads(comparable(second))
    assert "randomized" in one["table1"] and "randomized" not in two["table1"]
    del one["table1"]["randomized"]
    assert set(two.pop("differences")) <= set(one.pop("differences"))  # one's also speak of the randomised rows
    assert one == two


def test_resume_reads_every_unit_back_from_the_checkpoints(tiny_runs, monkeypatch):
    settings, _, first = tiny_runs[1]

    def no_physics(*args, **kwargs):
        raise AssertionError("a unit ran again although its result was in the checkpoint")

    for module, unit in ((T, "_demo_unit"), (T, "_direct_unit"), (physics_policies, "_robot_game_unit")):
        monkeypatch.setattr(module, unit, no_physics)
    resumed = tiny_settings(settings.out_dir, settings.model_path, 1, resume=True)
    _, again = report_physics(resumed)
    assert comparable(again) == comparable(first)


def test_json_has_the_symbolic_shapes_plus_world(tiny_runs):
    from lor_sim.experiments.commands import symbolic as R

    _, _, data = tiny_runs[1]
    t1 = data["table1"]
    symbolic1 = R.table1(seeds=3, steps=20)[0]
    assert set(symbolic1) <= set(t1) and t1["world"] == "physics"
    for rows in (t1["rows"], t1["physics_direct"]["rows"], t1["symbolic"]["rows"]):
        assert set(rows) == set(symbolic1["rows"]) == set(KNOWN_TASK_METHODS)
        for method, cells in rows.items():
            assert set(cells) == set(symbolic1["rows"][method])
            assert all(set(c) == {"mean", "ci95"} for c in cells.values())
    assert all(set(a) >= {"agree", "overlap", "difference_ci95"} for row in t1["agreement"].values()
               for a in row.values())
    assert t1["physics_direct"]["seeds"] == 2 and t1["seeds"] == 20
    randomized = t1["randomized"]
    assert randomized["settings"]["randomize"] and randomized["settings"]["jitter_m"] == T.RANDOMIZED_JITTER
    assert randomized["model"]["randomize"] and set(randomized["rows"]) == set(KNOWN_TASK_METHODS)
    assert set(randomized["physics_direct"]["rows"]) == set(KNOWN_TASK_METHODS)
    assert not t1["settings"]["physics"]["randomize"] and t1["settings"]["physics"]["jitter_m"] == 0.006
    for name, symbolic in (("table2", R.table2()[0]), ("table3", R.table3(n_steps=500)[0])):
        table = data[name]
        assert table["world"] == "physics" and set(symbolic) <= set(table)
        columns = [c for c in symbolic["paper"]]
        for c in columns:
            assert set(table[c]) == set(STATES) and set(table[c].values()) <= set(ACTIONS)
            robot = table["robot"][c]
            assert 0.0 <= robot["success_rate"] <= 1.0 and robot["games"] == 2
        assert table["robot"]["expert"]["success_rate"] == 1.0


def test_report_puts_paper_symbolic_and_physics_side_by_side(tiny_runs):
    settings, path, data = tiny_runs[1]
    text = Path(path).read_text()
    assert "| | paper | symbolic | physics model | physics direct |" in text
    assert "randomised model | randomised direct |" in text and "Table 1 on the randomised robot" in text
    assert "optimal: paper | symbolic | physics" in text and "## Differences, and why" in text
    assert len(data["differences"]) >= 6
    for name in data["figures"]:
        assert (settings.out_dir / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"]({name})" in text


@pytest.mark.slow
def test_cli_table1_physics_json(tmp_path):
    from lor_sim.cli import main

    model_path = tmp_path / "model.json"
    atomic_write_json(model_path, fake_model(20, 0))
    out = tmp_path / "t1.json"
    assert main(["reproduce", "table1", "--world", "physics", "--seeds", "10", "--physics-seeds", "1", "--steps", "10",
                 "--workers", "1", "--model", str(model_path), "--out", str(tmp_path), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["world"] == "physics" and data["seeds"] == 10 and data["physics_direct"]["seeds"] == 1
    assert (tmp_path / "table1.partial.json").exists()  # kept: another table of the same settings reuses it


def test_malformed_model_cache_is_reported_not_overwritten(tmp_path):
    from lor_sim.experiments.tables.model import ModelFileError

    path = tmp_path / "model.json"
    path.write_text('{"rollouts": 1, "P": [[0.5')
    calls = []
    with pytest.raises(ModelFileError, match="model.json"):
        load_or_estimate_model(path, rollouts=1, seed=0, progress=False, estimate=lambda **kw: calls.append(kw))
    assert not calls and path.read_text() == '{"rollouts": 1, "P": [[0.5'


def test_the_world_is_checked_once_and_gives_the_signature_and_the_scene():
    from lor_sim.sim.scene import JITTER, world_signature

    with pytest.raises(ValueError, match="do not apply to the symbolic game"):
        WorldSpec("symbolic", jitter=0.01)
    with pytest.raises(ValueError, match="do not apply to the symbolic game"):
        WorldSpec("symbolic", randomize=True)
    with pytest.raises(ValueError, match="jitter must be between 0 and"):
        WorldSpec("physics", 0.5)
    with pytest.raises(ValueError, match="world must be one of"):
        WorldSpec("mars")
    assert WorldSpec("symbolic").signature() == {}
    nominal, rough = WorldSpec("physics"), WorldSpec("physics", 0.015, True)
    assert nominal.jitter is None and nominal.placement_jitter == JITTER
    assert nominal.signature() == world_signature() and rough.signature() == world_signature(0.015, True)
    scene = rough.scene(0)
    assert (scene.jitter, scene.randomize) == (0.015, True)
    with pytest.raises(ValueError, match="symbolic game has no scene"):
        WorldSpec("symbolic").scene(0)
    with pytest.raises(ValueError, match="physics WorldSpec"):
        T.PhysicsSettings(world=WorldSpec("symbolic"))
