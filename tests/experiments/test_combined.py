"""``reproduce combined``: methods in combination with neither the reward nor the model known."""

from __future__ import annotations

import json

import pytest

from lor_sim.cli import main
from lor_sim.experiments.reports.combined import CELLS
from lor_sim.experiments.tables.combined import (REWARDS, combined_study, combined_unit, parts_of, row_labels,
                                                  unit_keys)


@pytest.fixture(scope="module")
def study():
    return combined_study(slots=[2, 3], runs=4, seeds=3, workers=1, progress=False)


def test_every_row_in_every_cell_with_its_interval(study):
    assert [w["world"] for w in study["worlds"]] == ["slots=2", "slots=3"]
    for world in study["worlds"]:
        for expert, factor in CELLS:
            cell = world["cells"][expert][factor]
            assert cell["runs"] == 4
            for reward in REWARDS:
                plan, model_free, combos = row_labels(reward)
                for label in (plan, model_free, *combos):
                    stat = cell["rows"][label]
                    assert 0.0 <= stat["ci95"][0] <= stat["mean"] <= stat["ci95"][1] <= 1.0
                for label in combos:
                    verdict = cell["combinations"][label]
                    assert verdict["parts"] == list(parts_of(label)) == [plan, model_free]
                    low = cell["rows"][label]["ci95"][0]
                    assert verdict["beats_parts"] == all(low > cell["rows"][p]["ci95"][1] for p in verdict["parts"])
    # the scaled length is the scaling study's: 100 steps at two slots, 400 at three (cut at the last goal)
    assert study["worlds"][1]["demo_length"] == 400 and study["worlds"][1]["horizon"] == 800


def test_at_three_slots_the_goal_reward_with_an_informed_start_beats_both_its_parts(study):
    """The target of the study, at the size where 4.2.2 alone is trapped: 4.2.1's reward with 4.1.1's
    start (the model estimated from the demonstration) against planning on that model and against
    Q-learning from zero with that reward."""
    cell = study["worlds"][1]["cells"]["optimal"]["1"]
    assert cell["combinations"]["4.2.1+4.1.1"]["beats_parts"]
    assert cell["rows"]["4.2.1+4.1.1"]["ci95"][0] > cell["rows"]["pure-rl"]["ci95"][1]
    # 4.2.2's reward on the estimated model does not carry to the world: planned on the world's model
    # it spends well under a tenth of the optimal share at the goal
    assert cell["reward_in_world"]["4.2.2"]["mean"] < 0.1 * study["worlds"][1]["ceiling"]


def test_a_unit_is_seeded_by_its_key_alone():
    key = "slots=3/suboptimal/0.25/1"
    assert combined_unit(key, seeds=2, seed=0) == combined_unit(key, seeds=2, seed=0)
    assert combined_unit(key, seeds=2, seed=1) != combined_unit(key, seeds=2, seed=0)
    assert len(unit_keys(["slots=2", "slots=3"], 4)) == 2 * 2 * 2 * 4


def test_the_command_writes_the_report_and_refuses_bad_input(tmp_path, capsys):
    out, target = tmp_path / "out", tmp_path / "c.json"
    assert main(["reproduce", "combined", "--slots", "2", "--runs", "2", "--seeds", "2", "--workers", "1",
                 "--out", str(out), "--json", str(target), "--no-progress"]) == 0
    data = json.loads(target.read_text())
    assert data["finding"].startswith("A combination that knows neither") and (out / "combined.png").exists()
    assert not (out / "combined.partial.json").exists()
    capsys.readouterr()
    for argv in (["--slots", "9"], ["--slots", "2", "--tasks", "gym:NoSuchEnv-v0"], ["--runs", "0"]):
        refused = tmp_path / "refused"
        assert main(["reproduce", "combined", *argv, "--out", str(refused), "--json", str(tmp_path / "r.json"),
                     "--no-progress"]) == 2
        assert not refused.exists() and not (tmp_path / "r.json").exists()
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error:")


def test_the_measured_run_in_docs_is_written_as_the_report_writes_it():
    """docs/combined.json is the run the results page shows: its finding and report are the report's own
    words for its numbers, so a change to the report that changes them shows here."""
    from pathlib import Path

    from lor_sim.experiments.reports.combined import combined_finding, combined_markdown

    data = json.loads((Path(__file__).resolve().parents[2] / "docs" / "combined.json").read_text())
    assert data["finding"] == combined_finding(data) and data["markdown"] == combined_markdown(data)
    assert data["finding"].startswith("A combination that knows neither the reward nor the model beats every one of "
                                      "its parts (non-overlapping 95 % intervals) at 2 slots in 4 of 4 cells")
