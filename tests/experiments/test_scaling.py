"""``reproduce scaling``: the methods over the game's size."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lor_sim.cli import main
from lor_sim.experiments.commands.scaling import run_scaling
from lor_sim.experiments.tables import scaling as S
from lor_sim.experiments.tables.table1 import run_known_task
from lor_sim.game.spec import Game


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("scaling")
    return out, run_scaling(out=out, slots=(1, 2), seeds=20, runs=2, workers=1, progress=False)


def test_the_two_slot_row_is_table_1_bit_for_bit(small):
    _, data = small
    two = data["sizes"][1]
    assert (two["slots"], two["states"], two["horizon"], two["demo_length"]) == (2, 16, 200, 100)
    table1 = run_known_task(seeds=20).table()
    for method, row in table1["rows"].items():
        for expert, cell in row.items():
            got = two["table1"][method][expert]
            assert (got["mean"], got["ci95"], got["runs"]) == (cell["mean"], cell["ci95"], 20), (method, expert)
    assert two["ceiling"] == pytest.approx(table1["ceiling"], abs=1e-12)


def test_the_scaling_of_horizon_demonstration_and_chain():
    assert [S.horizon(Game(n)) for n in (1, 2, 3, 4, 5)] == [50, 200, 800, 3200, 12800]
    assert [S.demo_length(Game(n)) for n in (1, 2, 3, 4, 5)] == [25, 100, 400, 1600, 6400]
    assert S.chain_length(Game(2)) == 20_000 and S.chain_length(Game(5)) == 20_480


def test_steps_to_share_is_the_first_window_at_90_percent_of_the_ceiling():
    at_goal = np.zeros((4, 20), dtype=bool)
    at_goal[:, 10:] = True  # every run at the goal from step 11 on
    assert S.steps_to_share(at_goal, 1.0, 1) == 11
    assert S.steps_to_share(at_goal, 1.0, 5) == 15  # the window must be 90 % full
    assert S.steps_to_share(at_goal, 0.5, 5) == 13  # 3 of 5 steps at the goal: 0.6 >= 0.45
    at_goal[:2, :] = False  # half the runs never arrive: the share stays at 0.5
    assert S.steps_to_share(at_goal, 1.0, 1) is None
    assert S.steps_to_share(at_goal, 0.5, 1) == 11


def test_the_report_figure_and_finding_come_from_the_numbers(small):
    out, data = small
    assert (out / "scaling.png").stat().st_size > 10_000 and not (out / "scaling.partial.json").exists()
    md = data["markdown"]
    assert "| 1 slot | 2 slots |" in md and "4.2.2 imitation" in md and data["finding"] in md
    one = data["sizes"][0]
    speedup = one["speedup"]["4.1.1"]["optimal"]
    assert speedup == one["steps_to_90"]["pure-rl"]["optimal"] / one["steps_to_90"]["4.1.1"]["optimal"]
    assert f"; {one['steps_to_90']['4.1.1']['optimal']} ({speedup:.1f}x)" in md  # the table's 1-slot cell
    ranked = sorted(("4.1.1", "4.1.2", "4.1.3", "4.1.4"), key=lambda m: data["sizes"][1]["speedup"][m]["optimal"]
                    / one["speedup"][m]["optimal"])
    top = data["sizes"][1]["speedup"][ranked[-1]]["optimal"]
    assert f"goes from {one['speedup'][ranked[-1]]['optimal']:.1f}x at 4 states to {top:.1f}x at 16" in data["finding"]
    for size in data["sizes"]:
        for row in size["table4"].values():
            assert 0 <= row["non_optimal"]["mean"] <= size["states"]
            assert 0 <= row["goal_share_of_optimal"]["mean"] <= 1 + 1e-9


def test_resume_continues_from_the_checkpoint_with_the_same_result(tmp_path, small):
    _, data = small
    from lor_sim.experiments.core.runner import checkpoint_path, save_checkpoint

    keys = S.unit_keys([1, 2], 2)
    partial = {k: S.scaling_unit(k, seeds=20, seed=0) for k in keys[:3]}
    save_checkpoint(checkpoint_path(tmp_path / "scaling"), {"slots": [1, 2], "seeds": 20, "runs": 2, "seed": 0},
                    partial)
    again = run_scaling(out=tmp_path, slots=(2, 1), seeds=20, runs=2, workers=1, progress=False, resume=True)
    assert again["sizes"] == data["sizes"]


@pytest.mark.parametrize("argv, message", [
    (["--slots", "7"], "expected a number of slots from 1 to 6, got 7"),
    (["--slots", "6"], "reproduce scaling runs games of up to 5 slots"),
    (["--slots", "2", "--seeds", "0"], "expected a positive integer, got 0"),
])
def test_bad_sizes_are_refused_and_nothing_is_written(tmp_path, capsys, argv, message):
    target = tmp_path / "s.json"
    assert main(["reproduce", "scaling", *argv, "--out", str(tmp_path / "o"), "--json", str(target),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and message in err and not target.exists()


def test_the_cli_writes_the_json(tmp_path, capsys):
    target = tmp_path / "s.json"
    assert main(["reproduce", "scaling", "--slots", "1", "--seeds", "5", "--runs", "1", "--workers", "1",
                 "--out", str(tmp_path), "--json", str(target), "--no-progress"]) == 0
    data = json.loads(target.read_text())
    assert data["slots"] == [1] and data["sizes"][0]["states"] == 4
    assert "one size only (1 slot)" in data["finding"] and "wrote" in capsys.readouterr().out


def test_where_pure_rl_never_gets_there_the_speed_up_is_a_lower_bound():
    from lor_sim.experiments.reports.scaling import scaling_markdown

    units = {k: S.scaling_unit(k, seeds=10, seed=0) for k in S.unit_keys([1], 1)}
    assert "pure-rl" not in units["1/table1/suboptimal"]["rows"]  # learnt once, in the first block
    units["1/table1/optimal"]["rows"]["pure-rl"]["steps_to_90"] = None
    size = S.size_result(1, units, 1)
    steps = size["steps_to_90"]["4.1.1"]["optimal"]
    assert size["speedup"]["4.1.1"]["optimal"] is None
    assert size["speedup_at_least"]["4.1.1"]["optimal"] == S.horizon(Game(1)) / steps
    md = scaling_markdown({"sizes": [size], "seeds": 10, "runs": 1})
    assert f"{steps} (>= {S.horizon(Game(1)) / steps:.1f}x)" in md
