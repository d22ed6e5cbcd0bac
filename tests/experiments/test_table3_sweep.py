"""``reproduce table3-sweep``: Table 3's non-optimal states as a distribution over length x alpha."""

import json

import numpy as np
import pytest

from lor_sim.cli import main
from lor_sim.experiments.commands.table3_sweep import run_table3_sweep
from lor_sim.experiments.tables.table3_sweep import COLUMNS, SWEEP_STREAM, sweep_unit, table3_sweep
from lor_sim.experiments.reports.table3_sweep import reaches
from lor_sim.lor.experts import record_demonstration

SMALL = dict(lengths=(10, 300), alphas=(0.1, 1.0), seeds=4, chain_steps=300, workers=1, progress=False)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    return run_table3_sweep(out=folder, **SMALL), folder


def test_cells_are_means_and_intervals_over_the_seeds(sweep):
    data, _ = sweep
    assert set(data["cells"]) == set(COLUMNS) == {"suboptimal", "no-model"}
    for column, grid in data["cells"].items():
        assert list(grid) == ["10", "300"]
        for row in grid.values():
            assert list(row) == ["0.1", "1"]
            for cell in row.values():
                lo, hi = cell["ci95"]
                assert lo <= cell["mean"] <= hi and 0 <= cell["mean"] <= 16  # a t interval may reach below 0
                assert cell["runs"] + cell["no_demonstration"] == 4 and cell["max"] <= 16
    # Short demonstrations show few states; long ones all sixteen.
    assert data["cells"]["no-model"]["10"]["1"]["states_visited"] < 16 == data["cells"]["no-model"]["300"]["1"]["states_visited"]
    json.dumps(data, allow_nan=False)


def test_no_model_errors_fall_as_the_demonstration_grows(sweep):
    """Table 3's no-model column (fixed seeds): a 300-step demonstration shows every state, so the
    estimated model holds what the optimal policy uses and fewer states are learnt wrong than from
    10 steps, at every alpha; the interval of the long one lies below the short one's mean."""
    data, _ = sweep
    grid = data["cells"]["no-model"]
    for alpha in ("0.1", "1"):
        short, long = grid["10"][alpha], grid["300"][alpha]
        assert long["mean"] < short["mean"], (alpha, short, long)
        assert long["ci95"][1] < short["mean"], (alpha, short, long)


def test_a_cell_is_the_units_it_summarises(sweep):
    data, _ = sweep
    runs = [sweep_unit(f"no-model/10/{r}", alphas=(1.0,), seed=0, chain_steps=300) for r in range(4)]
    values = [u["non_optimal"]["1"] for u in runs if u["non_optimal"] is not None]
    assert data["cells"]["no-model"]["10"]["1"]["mean"] == pytest.approx(np.mean(values))


def test_a_short_demonstration_is_a_prefix_of_a_long_one():
    """Common random numbers over the lengths: run r's 10-step demonstration is the start of its 300-step one."""
    short, long = (record_demonstration("optimal", "transitions", None, n, rng=np.random.default_rng([0, SWEEP_STREAM, 2]))
                   for n in (10, 300))
    np.testing.assert_array_equal(short.x, long.x[:len(short)])
    np.testing.assert_array_equal(short.a, long.a[:len(short)])


def test_finding_markdown_and_heatmap(sweep):
    data, folder = sweep
    assert data["paper"] == {"suboptimal": 12, "no-model": 9}
    assert "**no-model** (paper: 9)" in data["markdown"]
    assert any(s.startswith("**suboptimal** (paper 12)") for s in data["finding"])
    assert any(s.startswith("What would reach the no-model column's 9") for s in data["finding"])
    png = (folder / "table3_sweep.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert set(data["probes"]) == {"alpha", "no-model", "suboptimal"}


def test_reaches_is_the_interval_or_the_mean():
    assert reaches({"mean": 8.0, "ci95": [7.0, 9.5]}, 9)
    assert reaches({"mean": 12.5, "ci95": [12.1, 12.9]}, 12)
    assert not reaches({"mean": 3.0, "ci95": [2.0, 4.0]}, 12)


def test_resume_from_a_checkpoint_gives_the_same_result(tmp_path):
    kwargs = dict(SMALL, lengths=(10,), alphas=(1.0,), seeds=3, probes=False)
    full = table3_sweep(**kwargs)
    checkpoint = tmp_path / "partial.json"
    first = table3_sweep(**kwargs, checkpoint=str(checkpoint))
    data = json.loads(checkpoint.read_text())
    data["results"].pop(next(iter(data["results"])))  # as if interrupted before the last unit
    checkpoint.write_text(json.dumps(data))
    resumed = table3_sweep(**kwargs, checkpoint=str(checkpoint), resume=True)
    assert full["cells"] == first["cells"] == resumed["cells"]


def test_cli_table3_sweep(tmp_path, capsys):
    out = tmp_path / "sweep.json"
    assert main(["reproduce", "table3-sweep", "--lengths", "10", "--alphas", "1", "--seeds", "3", "--chain-steps",
                 "200", "--no-probes", "--workers", "1", "--out", str(tmp_path), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["seeds"] == 3 and data["chain_steps"] == 200 and not data["probes"]
    assert (tmp_path / "table3_sweep.png").exists() and not (tmp_path / "table3_sweep.partial.json").exists()
    assert "Table 3 as a distribution" in capsys.readouterr().out


@pytest.mark.parametrize("args, needle", [
    (["--alphas", "0"], "positive"),
    (["--lengths", "0"], "positive"),
    (["--world", "physics"], "symbolic world only"),
])
def test_cli_bad_sweep_input(tmp_path, capsys, args, needle):
    assert main(["reproduce", "table3-sweep", "--out", str(tmp_path / "o"), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and needle in err[0]
    assert not (tmp_path / "o").exists()
