"""Table 4 (``compare``): rows checked against a small case solved by hand, the behaviour
classes told apart, bad input, determinism."""

import json

import numpy as np
import pytest

from lor_sim.cli import main
from lor_sim.experiments.commands.compare import compare
from lor_sim.experiments.tables.table4 import held_out_starts, indistinguishable_ties
from lor_sim.lor.methods import expected_goal_fraction
from lor_sim.game import ACTIONS, STATES, slots_of
from lor_sim.lor.experts import side_first_policy


def steps_by_hand(label: str) -> int:
    """Primitives the optimal expert needs: one if a large ball is on the table (a touch
    sweeps everything), else one per occupied slot."""
    slots = slots_of(label)
    return 1 if "B" in slots else sum(s != "0" for s in slots)


@pytest.fixture(scope="module")
def emulation():
    return compare(experts=["optimal-left-first", "optimal-right-first"], methods=["4.2.1"], seeds=2,
                   held_out=12, workers=1, progress=False)


def row(data, expert, method):
    return next(r for r in data["rows"] if r["expert"] == expert and r["method"] == method)


def test_rows_of_the_emulator_match_the_hand_solution(emulation):
    """Method 4.2.1 builds +10 at the last demonstrated state, the empty table, for both
    demonstrators: its policy is the optimal one with ties to the lowest action index,
    i.e. left-first.  So against the left-first demonstrator it agrees in 16/16 states and
    copies every tie; against the right-first one it agrees in 12/16 (the four tie states
    differ) and copies none; it is optimal everywhere, and clears each held-out start in
    the expert's number of steps."""
    left, right = row(emulation, "optimal-left-first", "4.2.1"), row(emulation, "optimal-right-first", "4.2.1")
    assert left["agreement"]["mean"] == 1.0 and right["agreement"]["mean"] == 12 / 16
    assert left["ties_copied"]["mean"] == 4 and right["ties_copied"]["mean"] == 0
    assert set(right["ties"]) == {"(0, 0)", "(B, B)", "(c, c)", "(b, c)"} and not any(right["ties"].values())
    expected_policy = [ACTIONS[a] for a in side_first_policy("L")]
    assert left["policies"] == right["policies"] == [expected_policy] * 2
    for r in (left, right):
        assert r["optimal_states"]["mean"] == 16 and r["cleared"] == 1.0
        assert r["goal_fraction"]["mean"] == pytest.approx(expected_goal_fraction(side_first_policy("L")))
    starts = emulation["held_out_starts"]
    assert starts == [STATES[x] for x in held_out_starts(0, 12)] and len(starts) == 12
    assert right["steps_to_clear"]["mean"] == pytest.approx(np.mean([steps_by_hand(s) for s in starts]))
    summary = emulation["summaries"][0]
    assert summary["same_policy_across_experts"]["mean"] == 16
    assert not any(summary["follows_ties"].values())


def test_every_row_plays_the_same_held_out_starts_and_the_demonstrator_leads(emulation):
    demonstrators = [r for r in emulation["rows"] if r["method"] == "demonstrator"]
    assert [r["expert"] for r in demonstrators] == ["optimal-left-first", "optimal-right-first"]
    for r in demonstrators:
        assert r["agreement"]["mean"] == 1.0 and r["ties_copied"]["mean"] == 4
        assert r["steps_to_clear"]["mean"] == pytest.approx(
            np.mean([steps_by_hand(s) for s in emulation["held_out_starts"]]))


def test_the_finding_and_table_quote_the_numbers(emulation):
    text = emulation["markdown"]
    assert text.startswith("Table 4") and "| optimal-right-first | 4.2.1 | emulation | 75 % [75, 75]" in text
    sentence = next(s for s in emulation["finding"] if s.startswith("**4.2.1**"))
    assert "copies the goal" in sentence and "not the route ((c, c) 0 %, (b, c) 0 %)" in sentence
    assert "agree in 16.0/16 states" in sentence
    json.dumps(emulation, allow_nan=False)  # JSON-ready


def test_indistinguishable_ties_are_read_off_the_model():
    assert indistinguishable_ties() == ["(0, 0)", "(B, B)"]


def test_true_imitation_copies_the_route_and_r_x_a_the_action_too():
    """The §6 distinction, measured: with r(x) Method 4.2.2 copies the right-first choice
    where the tied actions lead to different states, and cannot where they have the same
    effect; with r(x, a) it copies all four."""
    data = compare(experts=["optimal-right-first"], methods=["4.2.2", "4.2.2:state-action"], seeds=1,
                   held_out=5, workers=1, progress=False)
    state, action = row(data, "optimal-right-first", "4.2.2"), row(data, "optimal-right-first", "4.2.2:state-action")
    assert state["ties"] == {"(0, 0)": 0.0, "(B, B)": 0.0, "(c, c)": 1.0, "(b, c)": 1.0}
    assert action["ties"] == {"(0, 0)": 1.0, "(B, B)": 1.0, "(c, c)": 1.0, "(b, c)": 1.0}
    assert state["optimal_states"]["mean"] == action["optimal_states"]["mean"] == 16
    assert any(s.startswith("Action level against program level") for s in data["finding"])


def test_same_seed_same_rows():
    kwargs = dict(experts=["suboptimal"], methods=["4.1.2", "4.2.1"], seeds=2, held_out=4, workers=1, progress=False)
    a, b = compare(**kwargs), compare(**kwargs)
    assert [r["policies"] for r in a["rows"]] == [r["policies"] for r in b["rows"]]
    assert a["finding"] == b["finding"]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(methods=[]), "at least one method"),
        (dict(experts=[]), "at least one expert"),
        (dict(experts=["sloppy"]), "unknown expert 'sloppy'"),
        (dict(methods=["4.9"]), "unknown method '4.9'"),
        (dict(experts=["policy:nowhere.json"]), "nowhere.json: no such file"),
        (dict(world="moon"), "unknown world"),
        (dict(video="grid.avi"), "must end in .mp4"),
    ],
)
def test_bad_input_is_refused_before_any_work(kwargs, message):
    with pytest.raises(ValueError, match=message):
        compare(progress=False, **kwargs)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["compare", "--methods"], "expected at least one argument"),
        (["compare", "--experts", "sloppy"], "unknown expert 'sloppy'"),
        (["compare", "--experts", "policy:demo.json"], "demo.json: expected an object with a 'policy' field"),
        (["record-demo", "--expert", "policy:demo.json", "--out", "d2.json"], "'policy' field"),
        (["record-demo", "--expert", "sloppy", "--out", "d2.json"], "unknown expert"),
        (["demo", "--expert", "policy:missing.json", "--out", "renders"], "missing.json: no such file"),
    ],
)
def test_cli_bad_input_is_one_error_line_and_exit_2(tmp_path, capsys, monkeypatch, args, needle):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "demo.json").write_text(json.dumps({"format": "lor-demonstration", "steps": []}))
    assert main(args + ["--json", "out.json"] if args[0] == "compare" else args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and needle in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.json"]


def test_cli_compare_writes_table_4_and_its_json(tmp_path, capsys):
    out = tmp_path / "t4.json"
    assert main(["compare", "--experts", "optimal-right-first", "--methods", "4.2.1", "--seeds", "1",
                 "--held-out", "3", "--workers", "1", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert [r["method"] for r in data["rows"]] == ["demonstrator", "4.2.1"]
    assert "Table 4" in capsys.readouterr().out


def test_a_styled_expert_on_the_robot_acts_on_its_side():
    """--expert optimal-right-first in the physics world: the robot touches the right ball in (B, B)."""
    from lor_sim.experiments.episodes.play import play
    from lor_sim.lor.experts import expert_policy
    from lor_sim.sim import RecyclingScene

    scene = RecyclingScene(seed=3)
    scene.arrange("(B, B)")
    episode = play(scene, expert_policy("optimal-right-first"), np.random.default_rng(0), games=1)
    assert [ACTIONS[s.a] for s in episode.steps] == ["TR"] and episode.games[0]["cleared"]


@pytest.mark.slow
def test_compare_in_the_physics_world():
    """Demonstrations and held-out games on the robot; the learners as in the symbolic world."""
    data = compare(experts=["optimal-right-first"], methods=["4.2.1", "4.2.2:state-action"], world="physics",
                   seeds=1, demo_steps=120, held_out=4, workers=1, progress=False)
    assert data["world"] == "physics" and data["demonstrations"]["optimal-right-first"]["steps"]["mean"] > 100
    for r in data["rows"]:
        assert r["cleared"] == 1.0 and r["optimal_states"]["mean"] == 16
    assert row(data, "optimal-right-first", "4.2.1")["ties"]["(B, B)"] == 0.0
    starts = data["held_out_starts"]
    assert row(data, "optimal-right-first", "demonstrator")["steps_to_clear"]["mean"] == pytest.approx(
        np.mean([steps_by_hand(s) for s in starts]))


def test_a_demonstrator_that_errs_is_imitated_by_true_imitation_only(tmp_path):
    """A policy file as the demonstrator, wrong in (B, c) (it grasps the box before touching
    the ball): the emulator never copies the error, 4.2.2 with r(x, a) does."""
    from lor_sim.game import state_index

    policy = side_first_policy("R").copy()
    policy[state_index("(B, c)")] = ACTIONS.index("GR")
    path = tmp_path / "errs.json"
    path.write_text(json.dumps({"policy": {STATES[x]: ACTIONS[a] for x, a in enumerate(policy)}}))
    data = compare(experts=[f"policy:{path}"], methods=["4.2.1", "4.2.2:state-action"], seeds=1, held_out=4,
                   workers=1, progress=False)
    expert = f"policy:{path}"
    assert row(data, expert, "4.2.1")["errors_copied"]["mean"] == 0.0
    assert row(data, expert, "4.2.2:state-action")["errors_copied"]["mean"] == 1.0
    assert row(data, expert, "demonstrator")["optimal_states"]["mean"] == 15
    assert "errors copied" in data["markdown"]
    assert any(s.startswith("Where a demonstrator's action is not optimal") for s in data["finding"])
