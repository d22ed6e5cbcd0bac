import numpy as np

from lor_sim.experiments.core.stats import mean_ci95
from lor_sim.experiments.tables.table1 import goal_fraction_ceiling, run_known_task
from lor_sim.experiments.commands.symbolic import table1


def test_table1_has_the_papers_shape():
    results = run_known_task(seeds=300, seed=0)
    table = results.table()
    ceiling = table["ceiling"]
    assert abs(ceiling - 15 / 34) < 1e-9  # one goal step per 1 + 19/15 steps under the optimal policy
    pure = table["rows"]["pure-rl"]["optimal"]
    for method in ("4.1.1", "4.1.2", "4.1.3", "4.1.4"):
        cell = table["rows"][method]["optimal"]
        assert cell["ci95"][0] > pure["ci95"][1], method  # clearly above pure RL
        for expert in ("optimal", "suboptimal"):
            assert table["rows"][method][expert]["mean"] <= ceiling
            lo, hi = table["rows"][method][expert]["ci95"]
            assert 0 <= lo <= table["rows"][method][expert]["mean"] <= hi <= 1


def test_runs_are_independent_of_the_batch_and_deterministic():
    a = run_known_task(seeds=40, seed=5)
    b = run_known_task(seeds=40, seed=5)
    part = run_known_task(seeds=10, seed=5, runs=range(30, 40))
    for key, values in a.goal_fraction.items():
        assert np.array_equal(values, b.goal_fraction[key])
        assert np.array_equal(values[30:], part.goal_fraction[key])
    c = run_known_task(seeds=40, seed=6)
    assert not np.array_equal(a.goal_fraction[("4.1.2", "optimal")], c.goal_fraction[("4.1.2", "optimal")])


def test_json_shape_and_markdown():
    data, markdown = table1(seeds=20, seed=1)
    assert data["seeds"] == 20 and data["steps"] == 200
    assert set(data["rows"]) == {"pure-rl", "4.1.1", "4.1.2", "4.1.3", "4.1.4"}
    assert set(data["rows"]["4.1.1"]) == {"optimal", "suboptimal"}
    assert "34.6 %" in markdown and "Method 4.1.4" in markdown


def test_mean_ci95():
    mean, lo, hi = mean_ci95(np.array([0.0, 1.0, 0.0, 1.0]))
    assert mean == 0.5
    assert np.isclose(hi - mean, 1.96 * np.std([0, 1, 0, 1], ddof=1) / 2)
    assert goal_fraction_ceiling(0.95) == goal_fraction_ceiling(0.9)
