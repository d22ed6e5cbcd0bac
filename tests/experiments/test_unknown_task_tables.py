import json

import pytest

from lor_sim.cli import main
from lor_sim.experiments.tables.alpha_sweep import sweep_alpha
from lor_sim.lor.methods import expected_goal_fraction, learn_birl
from lor_sim.experiments.commands.symbolic import table2, table3
from lor_sim.game import STATES
from lor_sim.lor.experts import optimal_policy, record_demonstration


def test_table2_both_columns_optimal():
    data, markdown = table2()
    assert data["non_optimal"] == {"optimal": [], "suboptimal": []}
    assert set(data["optimal"]) == set(STATES)
    assert "(paper)" in markdown and "| non-optimal | 0 | 0 | 0 | 0 |" in markdown


def test_table3_optimal_column_optimal_everywhere_and_paper_counts():
    data, markdown = table3(n_steps=5000)
    assert data["details"]["optimal"]["non_optimal_states"] == []
    assert set(data) >= {"optimal", "suboptimal", "no-model", "paper"}
    last = [line for line in markdown.splitlines() if line.startswith("| non-optimal")][0]
    cells = [c.strip() for c in last.strip("|").split("|")][1:]
    assert cells[1] == "0" and cells[3] == "12" and cells[5] == "9"  # the paper's bold counts


def test_expected_goal_fraction():
    assert abs(expected_goal_fraction(optimal_policy(), 20_000) - 15 / 34) < 1e-3
    stuck = optimal_policy().copy()
    stuck[:] = 2  # kick left everywhere: only (b, 0) and (b, b)->(0, b)... most states never clear
    assert expected_goal_fraction(stuck) < expected_goal_fraction(optimal_policy())


def test_birl_learn_reports_the_imitation_metric():
    demo = record_demonstration("optimal", "transitions", seed=0, steps=300)
    report = learn_birl(demo, seed=0, n_steps=5000).to_json()
    assert report["non_optimal_states"] == []
    assert report["log_likelihood"] < 0 and 0 < report["acceptance_rate"] < 1
    matched, total = report["demonstrated_actions_reproduced"]
    assert matched == total == len(demo)


def test_low_confidence_moves_away_from_the_demonstration():
    demo = record_demonstration("optimal", "transitions", seed=0, steps=60)
    data = sweep_alpha(demo, [0.01, 1.0], n_steps=10_000)
    low, high = data["rows"]
    assert low["agreement"] < high["agreement"] == 1.0


def test_cli_table2_table3_sweep(tmp_path):
    out = tmp_path / "t2.json"
    assert main(["reproduce", "table2", "--json", str(out)]) == 0
    assert set(json.loads(out.read_text())["optimal"]) == set(STATES)
    demo = tmp_path / "demo.json"
    main(["record-demo", "--kind", "transitions", "--seed", "1", "--out", str(demo)])
    sweep = tmp_path / "sweep.json"
    assert main(["sweep-alpha", "--demo", str(demo), "--alphas", "0.1", "1", "--chain-steps", "2000",
                 "--json", str(sweep)]) == 0
    assert [r["alpha"] for r in json.loads(sweep.read_text())["rows"]] == [0.1, 1.0]
    learnt = tmp_path / "birl.json"
    assert main(["learn", "--method", "4.2.2", "--demo", str(demo), "--model", "estimated",
                 "--chain-steps", "2000", "--json", str(learnt)]) == 0
    data = json.loads(learnt.read_text())
    assert data["method"] == "4.2.2" and len(data["reward"]) == 16 and "log_likelihood" in data


@pytest.mark.slow
def test_reproduce_all_reports_table_4(tmp_path):
    import json

    from lor_sim.experiments.commands.symbolic import report_all

    report, data = report_all(tmp_path, seeds=30, progress=False, scaling_slots=(1, 2))
    text = report.read_text()
    assert "## Table 4 (beyond the paper)" in text and "Action level against program level" in text
    assert "## The game over its size" in text and data["scaling"]["finding"] in text
    assert (tmp_path / "scaling.png").exists() and data["scaling"]["slots"] == [1, 2]
    assert json.loads((tmp_path / "report.json").read_text())["table4"] == data["table4"]
    assert data["table4"]["experts"] == ["optimal-left-first", "optimal-right-first"]
