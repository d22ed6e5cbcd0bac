"""The commands on any finite task (``--task``), and their refusals: one ``error:`` line, exit 2,
nothing written."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lor_sim.cli import main


def run(capsys, *args) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def test_a_frozen_lake_demonstration_is_recorded_learnt_from_and_its_policy_replayed(tmp_path, capsys):
    demo, policy = tmp_path / "lake.json", tmp_path / "policy.json"
    code, out, _ = run(capsys, "record-demo", "--task", "gym:FrozenLake-v1", "--starts", "uniform", "--kind",
                       "transitions", "--steps", "300", "--out", demo)
    assert code == 0 and "FrozenLake-v1" in out
    data = json.loads(demo.read_text())
    assert data["task"] == {"gym": "FrozenLake-v1", "kwargs": {}} and data["starts"] == "uniform"
    code, out, _ = run(capsys, "learn", "--method", "4.2.2", "--demo", demo, "--chain-steps", "3000",
                       "--json", policy)
    assert code == 0
    learnt = json.loads(policy.read_text())
    assert learnt["task"] == data["task"] and set(learnt["policy"]) == {f"{t}({r},{c})" for r, row in enumerate(
        ["SFFF", "FHFH", "FFFH", "HFFG"]) for c, t in enumerate(row)}
    mean = tmp_path / "mean.json"
    assert run(capsys, "learn", "--method", "4.2.2", "--demo", demo, "--chain-steps", "3000", "--estimate", "mean",
               "--json", mean)[0] == 0
    assert json.loads(mean.read_text())["estimate"] == "mean" and "estimate" not in learnt  # the paper's: the MAP
    # the learnt policy demonstrates in turn
    code, _, _ = run(capsys, "record-demo", "--task", "gym:FrozenLake-v1", "--expert", f"policy:{policy}",
                     "--steps", "400", "--out", tmp_path / "again.json")
    assert code == 0


def test_table1_on_a_task_has_its_optimal_share_and_no_paper_column(tmp_path, capsys):
    out = tmp_path / "t1.json"
    code, text, _ = run(capsys, "reproduce", "table1", "--task", "gym:FrozenLake-v1:is_slippery=false", "--seeds",
                        "30", "--steps", "400", "--starts", "uniform", "--json", out)
    assert code == 0 and "Table 1 on FrozenLake-v1" in text
    table = json.loads(out.read_text())
    assert "paper" not in table and table["settings"]["demo_starts"] == "uniform"
    assert 0 < table["rows"]["pure-rl"]["optimal"]["mean"] < table["optimal_share"] <= 1


def test_the_model_of_taxi_has_its_action_dependent_reward(tmp_path, capsys):
    out = tmp_path / "taxi.json"
    code, _, _ = run(capsys, "model", "--task", "gym:Taxi-v4", "--json", out)
    data = json.loads(out.read_text())
    assert code == 0 and np.shape(data["r"]) == (500, 6) and len(data["goal"]) == 4 and np.shape(data["P"]) == (
        6, 500, 500)


def _bad_task_file(path, what: str):
    """A task file written by hand, its arrays broken as ``what`` says."""
    P = np.zeros((2, 3, 3))
    P[:, :, 0] = 1.0
    reward = np.zeros(3)
    if what == "negative":
        P[1, 2, 0], P[1, 2, 1] = 1.5, -0.5
    elif what == "row":
        P[0, 1, 0] = 0.5
    elif what == "nan":
        reward[2] = np.nan
    header = {"format": "lor-task", "version": 1, "name": "bad", "gamma": 0.9, "n_actions": 2, "terminal": [0],
              "goal": [0], "states": ["s0", "s1", "s2"], "actions": ["a0", "a1"], "source": {}}
    np.savez(path, header=np.array(json.dumps(header)), P=P, reward=reward, start=np.array([0.0, 0.5, 0.5]))
    return path


@pytest.mark.parametrize("what, message", [("negative", r"P\[a=1, x=2, y=1\] = -0.5 is negative"),
                                           ("row", r"row P\[a=0, x=1, :\] sums to 0.5"),
                                           ("nan", "reward of state 's2' .* nan")])
def test_a_broken_task_file_is_refused_naming_the_action_and_state(tmp_path, capsys, what, message):
    import re

    path = _bad_task_file(tmp_path / f"{what}.npz", what)
    code, _, err = run(capsys, "learn", "--method", "pure-rl", "--task", path, "--json", tmp_path / "out.json")
    assert code == 2 and err.count("\n") == 1 and err.startswith("error:") and re.search(message, err)
    assert not (tmp_path / "out.json").exists()


def test_bad_tasks_and_mismatched_demonstrations_are_refused(tmp_path, capsys):
    lake = tmp_path / "lake.json"
    assert run(capsys, "record-demo", "--task", "gym:FrozenLake-v1", "--kind", "transitions", "--steps", "300",
               "--out", lake)[0] == 0
    file_task = tmp_path / "lake.npz"
    from lor_sim.task import from_gymnasium

    from_gymnasium("FrozenLake-v1").save(file_task)
    file_demo = tmp_path / "file.json"
    assert run(capsys, "record-demo", "--task", file_task, "--kind", "transitions", "--steps", "300",
               "--out", file_demo)[0] == 0
    out = tmp_path / "out.json"
    cases = [
        (("task", "describe", "--task", "gym:CartPole-v1"), "Box observation space"),
        (("model", "--task", "gym:NoSuchEnv-v0", "--json", out), "unknown Gymnasium env id"),
        (("model", "--task", "gym:FrozenLake-v1:map_name", "--json", out), "is not key=value"),
        (("model", "--task", "gym:FrozenLake-v1", "--slots", "3", "--json", out), "not both"),
        (("learn", "--method", "4.2.1", "--demo", lake, "--slots", "3", "--json", out), "recycling game"),
        (("learn", "--method", "4.2.1", "--demo", lake, "--task", "gym:Taxi-v4", "--json", out), "not of Taxi-v4"),
        (("learn", "--method", "4.2.1", "--demo", file_demo, "--json", out), "pass that task"),
        (("record-demo", "--task", "gym:FrozenLake-v1", "--world", "physics", "--out", out), "--world symbolic"),
        (("reproduce", "table2", "--task", "gym:FrozenLake-v1", "--json", out), "--task and --starts run Table 1"),
    ]
    for args, message in cases:
        code, _, err = run(capsys, *args)
        assert code == 2 and err.startswith("error:") and err.count("\n") == 1 and message in err, (args, err)
        assert not out.exists(), args
    code, _, _ = run(capsys, "learn", "--method", "4.2.1", "--demo", file_demo, "--task", file_task, "--json", out)
    assert code == 0 and json.loads(out.read_text())["task"]["sha256"]


def test_table4_on_a_task_names_its_states_and_plays_its_held_out_games(tmp_path, capsys):
    out = tmp_path / "t4.json"
    code, text, _ = run(capsys, "compare", "--task", "gym:FrozenLake-v1:is_slippery=false", "--starts", "uniform",
                        "--methods", "4.2.1", "4.2.2", "--seeds", "2", "--held-out", "5", "--workers", "1",
                        "--json", out, "--no-progress")
    assert code == 0 and "on FrozenLake-v1:is_slippery=False" in text
    data = json.loads(out.read_text())
    assert data["n_states"] == 16 and data["held_out_starts"] == ["S(0,0)"] * 5
    emulation = next(r for r in data["rows"] if r["method"] == "4.2.1")
    assert emulation["optimal_states"]["mean"] == 16 and emulation["cleared"] == 1.0  # the goal, found
    assert emulation["steps_to_clear"]["mean"] == 6  # the shortest way from S to G, not slippery
    code, _, err = run(capsys, "compare", "--task", "gym:FrozenLake-v1", "--world", "physics", "--json", out)
    assert code == 2 and "--world symbolic" in err
