"""``reproduce tasks``: the paper's methods and the field's IRL on tasks lor_sim did not write."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lor_sim.experiments.tables.table1 import run_known_task
from lor_sim.experiments.tables.tasks import tasks_study, unit_keys
from lor_sim.task import from_arrays


def corridor(path, n: int = 6):
    """A corridor of ``n`` cells: left/right/stay, the right end the goal (reward 1, terminal)."""
    P = np.zeros((3, n, n))
    for x in range(n):
        P[0, x, max(x - 1, 0)] = 1.0
        P[1, x, min(x + 1, n - 1)] = 1.0
        P[2, x, x] = 1.0
    reward = np.zeros(n)
    reward[-1] = 1.0
    start = np.zeros(n)
    start[0] = 1.0
    return from_arrays(P, reward, start=start, terminal=[n - 1], states=[f"c{x}" for x in range(n)],
                       actions=["L", "R", "S"], name="corridor").save(path)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    path = corridor(tmp_path_factory.mktemp("tasks") / "corridor.npz")
    return tasks_study(tasks=["recycling", str(path)], seeds=40, runs=2, lengths=(10, 30), workers=1,
                       progress=False)


def test_the_papers_game_in_the_study_is_reproduce_table1(study):
    recycling = study["results"][0]
    table1 = run_known_task(seeds=40).table()
    for method, row in table1["rows"].items():
        for expert in ("optimal", "suboptimal"):
            assert recycling["table1"][method][expert]["mean"] == pytest.approx(row[expert]["mean"], abs=1e-12)
    assert recycling["ceiling"] == pytest.approx(table1["ceiling"])


def test_a_task_file_gets_every_row_and_learns_its_corridor(study):
    corridor_result = study["results"][1]
    assert corridor_result["states"] == 6 and corridor_result["preference_states"] == 5
    rows = corridor_result["table1"]
    # the demonstrations show the way right: every informed start beats trial and error
    for method in ("4.1.1", "4.1.3"):
        assert rows[method]["optimal"]["ci95"][0] > rows["pure-rl"]["optimal"]["ci95"][1]
    assert corridor_result["table4"]["4.2.1"]["optimal_share"]["mean"] == 1.0
    irl = corridor_result["irl"]["30"]
    assert irl["4.2.2"]["optimal_share"]["mean"] == 1.0 and irl["4.2.2"]["relative_return"]["mean"] == pytest.approx(1.0)
    if study["peer"]:  # the field's IRL finds the corridor's way too, on the same 30 pairs
        assert corridor_result["peer"] and irl["maxent-causal"]["optimal_share"]["mean"] == 1.0
        assert irl["maxent-causal"]["relative_return"]["mean"] == pytest.approx(1.0)


def test_the_report_names_each_task_and_its_finding_is_from_the_numbers(study, tmp_path):
    from lor_sim.experiments.reports.tasks import tasks_finding, tasks_markdown, tasks_png

    study = dict(study, finding=tasks_finding(study))
    assert "the game of 2 slots" in study["finding"] and "corridor" in study["finding"]
    markdown = tasks_markdown(study)
    assert markdown.count("### ") == 2 and "Inverse RL on the same optimal pairs" in markdown
    png = tasks_png(study, tmp_path / "tasks.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    json.dumps(study)  # the result is plain JSON


def test_units_are_keyed_by_task_names_that_may_hold_slashes():
    keys = unit_keys(["gym:FrozenLake-v1", "dir/task.npz"], 1, (10,))
    assert "dir/task.npz/irl/10/0" in keys and "gym:FrozenLake-v1/table1/optimal" in keys


def test_a_task_that_does_not_parse_is_refused_before_any_work(tmp_path):
    from lor_sim.cli import main

    out = tmp_path / "out"
    assert main(["reproduce", "tasks", "--tasks", "gym:CartPole-v1", "--out", str(out), "--no-progress"]) == 2
    assert not out.exists()
