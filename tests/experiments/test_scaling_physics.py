"""``reproduce scaling --world physics``: Table 1 over the game's size from the robot's demonstrations
and its estimated model; the rules' parts and the symbolic run unchanged."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from lor_sim.cli import main
from lor_sim.experiments.commands.scaling import run_scaling
from lor_sim.experiments.core.world import WorldSpec
from lor_sim.experiments.tables import physics as T
from lor_sim.experiments.tables.model import check_model_data, with_known_restart
from lor_sim.experiments.tables.scaling_physics import SOURCES
from lor_sim.game.spec import Game

TINY = dict(seeds=4, runs=1, workers=1, progress=False)


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    """A two-slot run on the robot: 1 rollout per pair, 1 demonstration per expert (about 20 s)."""
    folder = tmp_path_factory.mktemp("scaling_physics")
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(folder)  # the model cache, renders/physics/, goes here
        data = run_scaling(out=folder / "out", slots=(2,), world=WorldSpec("physics"), rollouts=1, physics_seeds=1,
                           **TINY)
    return folder, data


@pytest.mark.parametrize("argv, message", [
    (["--slots", "1", "2"], "the robot's table has 2 to 6 slots, got 1"),
    (["--slots", "6"], "reproduce scaling runs games of up to 5 slots"),
    (["--slots", "2", "--rollouts", "0"], "expected a positive integer, got 0"),
    (["--slots", "2", "--physics-seeds", "-1"], "expected a non-negative integer, got -1"),
    (["--slots", "2", "--jitter", "0.5"], "jitter"),
    (["--slots", "2", "--world", "moon"], "invalid choice"),
])
def test_bad_physics_runs_are_refused_and_nothing_is_written(tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    argv = ["--world", "physics", *argv] if "--world" not in argv else argv
    assert main(["reproduce", "scaling", *argv, "--out", str(tmp_path / "o"), "--json", str(tmp_path / "s.json"),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and message in err and len(err.strip().splitlines()) == 1, err
    assert list(tmp_path.iterdir()) == [], "nothing is written"


@pytest.mark.parametrize("flag", [["--rollouts", "3"], ["--physics-seeds", "2"], ["--randomize"]])
def test_the_symbolic_game_refuses_the_robots_options(tmp_path, capsys, flag):
    assert main(["reproduce", "scaling", "--slots", "1", *flag, "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    assert capsys.readouterr().err.startswith("error:") and not (tmp_path / "o").exists()


def test_the_json_names_the_world_and_its_numbers_come_from_the_robot(robot):
    _, data = robot
    assert (data["world"], data["rollouts"], data["physics_seeds"], data["sources"]) == ("physics", 1, 1, SOURCES)
    size = data["sizes"][0]
    model = size["model"]
    assert (model["slots"], model["pairs"], model["rollouts"], model["rebuilt"]) == (2, 96, 1, True)
    agree = model["agreement"]
    assert agree["trials"] == 90 and agree["wilson95"][0] <= agree["success_rate"] <= agree["wilson95"][1] + 1e-12
    assert set(size["demo_pool"]) == {"optimal", "suboptimal"} and size["demo_pool"]["optimal"]["size"] == 1
    assert 0 < size["ceiling"] <= 1 and size["rules_ceiling"] == pytest.approx(0.4414, abs=5e-4)
    md = data["markdown"]
    assert "**World: the MuJoCo robot**" in md and "| 2 | 96 x 1 |" in md and "(from the game's rules)" in md
    assert f"{100 * agree['success_rate']:.2f} % [{100 * agree['wilson95'][0]:.2f}" in md
    assert data["finding"].startswith("Table 1 from the robot")


def test_the_pool_was_played_on_the_robot_and_the_two_slot_block_is_table_1_on_the_robot(robot):
    """Read back from the run's checkpoint and model cache: the demonstrations carry the robot's
    world in their signature, and ``reproduce table1 --world physics`` of the same settings (its
    model-based rows, no direct runs) on the same model with the known restart gives the block bit
    for bit."""
    folder, data = robot
    saved = json.loads((folder / "out" / "slots2" / "demonstrations.partial.json").read_text())
    assert saved["signature"]["model_hash"] == WorldSpec("physics").signature()["model_hash"]
    assert sorted(saved["results"]) == ["pool/optimal/0", "pool/suboptimal/0"]
    settings = T.PhysicsSettings(seeds=4, physics_seeds=0, demo_pool=1, rollouts=1, workers=1, progress=False,
                                 resume=True, out_dir=folder / "out" / "slots2",
                                 model_path=folder / "renders" / "physics" / "model_K1_seed0.json")
    estimated = T.physics_model(settings)
    empty, restart = Game().empty_index, Game().restart_distribution()
    assert not np.allclose(estimated.P[:, empty], restart), "one rollout per action: a few states"
    known = dataclasses.replace(estimated, P=with_known_restart(estimated.P, Game()))
    assert np.array_equal(known.P[:, empty], np.broadcast_to(restart, (6, 16)))
    others = np.arange(16) != empty
    assert np.array_equal(known.P[:, others], estimated.P[:, others]), "every other row as estimated"
    table, *_ = T.table1_physics(settings, known)
    block = data["sizes"][0]["table1"]
    for method, row in table["rows"].items():
        for expert, cell in row.items():
            assert (block[method][expert]["mean"], block[method][expert]["ci95"]) == (cell["mean"], cell["ci95"])
    assert data["sizes"][0]["ceiling"] == table["ceiling"]
    assert table["model"]["agreement"] == data["sizes"][0]["model"]["agreement"]


def test_the_rules_parts_are_the_symbolic_runs(robot, tmp_path):
    _, data = robot
    symbolic = run_scaling(out=tmp_path, slots=(2,), **TINY)
    assert "world" not in symbolic and "sources" not in symbolic and "World:" not in symbolic["markdown"]
    for part in ("table4", "birl_by_length"):
        assert data["sizes"][0][part] == symbolic["sizes"][0][part], part
    assert data["sizes"][0]["table1"] != symbolic["sizes"][0]["table1"], "Table 1 is the robot's, not the rules'"


def test_resume_reads_the_robot_back(robot, monkeypatch):
    folder, data = robot
    monkeypatch.chdir(folder)
    again = run_scaling(out=folder / "out", slots=(2,), world=WorldSpec("physics"), rollouts=1, physics_seeds=1,
                        resume=True, **TINY)
    assert not again["sizes"][0]["model"]["rebuilt"]
    for key in ("table1", "steps_to_90", "table4", "birl_by_length", "demo_pool"):
        assert again["sizes"][0][key] == data["sizes"][0][key], key


def _large_report(game: Game, rollouts: int = 2) -> dict:
    """An estimate-model report of a game above 64 states, the rules' outcomes standing in for the robot's."""
    from lor_sim.experiments.tables.model import model_signature

    pairs = [{"state": game.states[x], "action": game.actions[a], "expected": game.states[game.outcome(x, a)],
              "counts": {game.states[game.outcome(x, a)]: rollouts}}
             for a in range(game.n_actions) for x in game.non_empty_states]
    pairs[0]["counts"] = {}  # every rollout of this pair faulted
    restarts = {name: {game.states[1 + a]: rollouts} for a, name in enumerate(game.actions)}
    return {**model_signature(rollouts, 0, WorldSpec("physics", slots=game.slots)), "game": game.to_dict(),
            "pairs": pairs, "restart_outcomes": restarts}


def test_a_large_tables_model_is_sparse_with_unobserved_pairs_staying_put():
    game = Game(4)
    P = check_model_data(_large_report(game))
    assert P.shape == (12, 256, 256)
    dense = P.dense()
    np.testing.assert_allclose(dense.sum(axis=2), 1.0)
    x0 = game.non_empty_states[0]
    assert dense[0, x0, x0] == 1.0, "no outcome: a self-loop"
    a, x = 5, game.non_empty_states[7]
    assert dense[a, x, game.outcome(x, a)] == 1.0
    assert dense[3, game.empty_index, 4] == 1.0, "the empty table's row is its restarts"
    known = with_known_restart(P, game).dense()
    np.testing.assert_array_equal(known[:, game.empty_index], np.broadcast_to(game.restart_distribution(), (12, 256)))
    others = np.arange(256) != game.empty_index
    np.testing.assert_array_equal(known[:, others], dense[:, others])
    bad = _large_report(game)
    bad["pairs"] = bad["pairs"][1:]
    with pytest.raises(ValueError, match="holds the outcomes of 3071 of the 3072"):
        check_model_data(bad)
    with pytest.raises(ValueError, match="stratified sample"):
        check_model_data({**_large_report(game), "sample": {"per_stratum": 1}})


def test_the_ceiling_of_a_sparse_model_is_the_dense_ones():
    from lor_sim.mdp.sparse import SparseModel

    game = Game(3)
    P = game.transition_matrix()
    assert T.physics_ceiling(SparseModel.from_dense(P), game) == pytest.approx(T.physics_ceiling(P, game), abs=1e-9)


@pytest.mark.slow
def test_three_slots_on_the_robot(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    data = run_scaling(out=tmp_path / "out", slots=(3, 2), world=WorldSpec("physics"), rollouts=1, physics_seeds=1,
                       **TINY)
    three = data["sizes"][1]
    assert (data["slots"], three["states"], three["model"]["pairs"], three["horizon"]) == ([2, 3], 64, 576, 800)
    assert three["model"]["agreement"]["trials"] == 63 * 9
    assert (tmp_path / "renders" / "physics" / "model_K1_seed0_slots3.json").exists()
