"""Methods in combination (§6): the registry reads their ids, and a combination learns in the world
with the reward it holds, not the world's."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lor_sim.cli import main
from lor_sim.lor.combined import hold, initial_q_of, learn_combined
from lor_sim.lor.demonstration import DemonstrationError
from lor_sim.lor.experts import record_demonstration
from lor_sim.lor.methods import learn
from lor_sim.lor.registry import COMBINATIONS, Combination, REGISTRY, learner
from lor_sim.mdp.qlearning import QLearningConfig
from lor_sim.task import as_task, parse_task


@pytest.fixture(scope="module")
def demo():
    return record_demonstration("optimal", "transitions", 0, 100)


@pytest.mark.parametrize("given, canonical, kind, knows", [
    ("4.2.2+4.1.1", "4.2.2+4.1.1", "transitions", ()),
    ("4.1.1+4.2.2", "4.2.2+4.1.1", "transitions", ()),
    ("4.2.2+4.1.4:model-free", "4.2.2+4.1.4", "transitions", ()),
    ("4.2.2:model-free", "4.2.2:model-free", "transitions", ()),
    ("4.2.2+4.1.1:known-model", "4.2.2+4.1.1:known-model", "state-actions", ("model",)),
    ("4.2.2:state-action+4.1.2", "4.2.2:state-action+4.1.2", "transitions", ()),
    ("4.2.1+4.1.2", "4.2.1+4.1.2", "transitions", ()),  # the last state shown and the actions: triplets
    ("4.2.1:model-free", "4.2.1:model-free", "states", ()),
    ("4.1.1:estimated-model", "4.1.1:estimated-model", "transitions", ("reward",)),
    ("4.2.2:known-model:model-free", "4.2.2:model-free:known-model", "state-actions", ("model",)),
])
def test_an_id_of_parts_is_read_into_one_learner(given, canonical, kind, knows):
    combination = learner(given)
    assert isinstance(combination, Combination)
    assert combination.id == canonical and learner(canonical) == combination
    assert combination.demo_kind == kind and combination.knows == knows


def test_a_combination_that_is_a_papers_method_is_that_method():
    assert learner("4.1.1:known-model") is REGISTRY["4.1.1"]
    assert learner("4.2.2") is REGISTRY["4.2.2"]


@pytest.mark.parametrize("bad, says", [
    ("4.2.2+4.2.1", "two reward sources"),
    ("4.1.1+4.1.2", "two initial Qs"),
    ("4.2.2+4.1.9", "unknown part '4.1.9'"),
    ("4.2.2+pure-rl", "pure-rl is a learner of its own"),
    ("4.2.1+4.1.2:known-model", "no part of it reads a model"),
    ("4.2.1:state-action+4.1.1", "':state-action' belongs to 4.2.2"),
    ("4.2.2+4.1.1:fast", "unknown flag 'fast'"),
    ("4.2.2+4.1.1:known-model:estimated-model", "both a known and an estimated model"),
    ("4.2.2:known-model", "needs a start"),
    ("4.9", "unknown method '4.9'"),
])
def test_an_id_that_does_not_combine_is_refused_saying_why(bad, says):
    with pytest.raises(ValueError, match=says.replace("(", r"\(").replace("+", r"\+")):
        learner(bad)


def test_every_listed_combination_reads_back_as_itself():
    assert len(COMBINATIONS) == len({c.id for c in COMBINATIONS}) == 15
    for combination in COMBINATIONS:
        assert learner(combination.id) == combination and combination.knows == ()
        assert combination.true_imitation == combination.reward.startswith("4.2.2")


def test_a_demonstration_without_a_field_the_parts_read_is_refused_naming_it(demo):
    with pytest.raises(DemonstrationError, match="states one, without a, y"):
        learn("4.2.2+4.1.1", demo.as_kind("states"), 0)
    with pytest.raises(DemonstrationError, match="state-actions one, without y"):
        learn("4.2.1+4.1.2", demo.as_kind("state-actions"), 0)
    with pytest.raises(ValueError, match="estimate 'mean' is Method 4.2.2's"):
        learn("4.2.1+4.1.1", demo, 0, estimate="mean")
    with pytest.raises(ValueError, match="write 4.2.2:state-action in it"):  # the id, not --reward, says
        learn("4.2.2+4.1.1", demo, 0, reward="state-action")


def test_the_learner_holds_its_reward_and_is_scored_on_the_worlds(demo):
    report = learn("4.2.2+4.1.1", demo, 3, steps=300, chain_steps=2000)
    again = learn("4.2.2+4.1.1", demo, 3, steps=300, chain_steps=2000)
    data = report.to_json()
    assert data == again.to_json()  # seeded: the chain and the learner stream from one seed
    assert data["method"] == "4.2.2+4.1.1" and data["combination"]["model"] == "estimated"
    held = np.asarray(data["reward"])
    task = as_task(None)
    assert held.shape == (task.n_states,) and not np.array_equal(held, task.reward)
    # the reward the learner collected is the one it holds; the world's differs, and the goal share is the world's
    assert data["total_reward"] != data["true_total_reward"]
    assert 0.0 <= data["goal_fraction"] <= 1.0
    other = learn("4.2.2+4.1.1", demo, 4, steps=300, chain_steps=2000).to_json()
    assert other["reward"] != data["reward"]


def test_4_1_4_in_a_combination_replays_the_reward_it_holds_not_the_demonstrators(demo):
    """The demonstrator's rewards are the task's, which a learner of an unknown task does not have."""
    rich = record_demonstration("optimal", "transition-rewards", 0, 100)
    combination = learner("4.2.2+4.1.4")
    holding = hold(combination, rich, np.random.default_rng(0), chain_steps=500)
    config = QLearningConfig()
    from_rich = initial_q_of(combination, rich, holding.reward(), holding.model, config)
    from_plain = initial_q_of(combination, rich.as_kind("transitions"), holding.reward(), holding.model, config)
    np.testing.assert_array_equal(from_rich, from_plain)
    known = initial_q_of(learner("4.2.1+4.1.4"), rich, as_task(None).reward, None, config)
    assert not np.array_equal(known, from_rich)


def test_the_goal_reward_of_the_papers_game_is_its_own_so_4_2_1_with_4_1_2_is_4_1_2(demo):
    """4.2.1's reward, +10 at the empty table where every demonstration ends and -1 elsewhere, is the
    game's: Q-learning from the same Q0 on the same streams is then the known-task learner exactly."""
    from lor_sim.experiments.tables.combined import combined_unit

    unit = combined_unit("slots=2/optimal/1/0", seeds=3, seed=0)
    assert unit["goal_reward_is_task_reward"]
    assert unit["rows"]["4.2.1+4.1.2"] == unit["rows"]["4.1.2"]
    assert unit["rows"]["4.2.1+4.1.4"] == unit["rows"]["4.1.4"]
    assert unit["rows"]["4.2.1:model-free"] == unit["rows"]["pure-rl"]
    assert unit["reward_in_world"]["4.2.1"] > 0.4 > unit["reward_in_world"]["4.2.2"]


def test_learn_on_the_command_line_takes_a_combination_and_refuses_a_bad_one(tmp_path, capsys, demo):
    path = tmp_path / "d.json"
    path.write_text(json.dumps(demo.to_dict()))
    out = tmp_path / "l.json"
    assert main(["learn", "--method", "4.2.1+4.1.1", "--demo", str(path), "--json", str(out)]) == 0
    assert json.loads(out.read_text())["method"] == "4.2.1+4.1.1"
    capsys.readouterr()
    for argv in (["--method", "4.2.2+4.2.1", "--demo", str(path)],
                 ["--method", "4.2.2+4.1.1", "--demo", str(tmp_path / "s.json")]):
        if "s.json" in argv[-1]:
            (tmp_path / "s.json").write_text(json.dumps(demo.as_kind("states").to_dict()))
        target = tmp_path / "refused.json"
        assert main(["learn", *argv, "--json", str(target)]) == 2 and not target.exists()
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error:")


def test_methods_lists_the_combinations_with_the_flag_only(tmp_path):
    plain, full = tmp_path / "m.json", tmp_path / "c.json"
    assert main(["methods", "--json", str(plain)]) == 0
    assert main(["methods", "--combinations", "--json", str(full)]) == 0
    assert set(json.loads(plain.read_text())) == {"methods"}
    listed = json.loads(full.read_text())["combinations"]
    assert [c["method"] for c in listed] == [c.id for c in COMBINATIONS]


def test_learn_combined_on_another_task():
    task = parse_task("gym:FrozenLake-v1")
    demo = record_demonstration("optimal", "transitions", 0, 200, task=task, starts="uniform")
    report = learn_combined(learner("4.2.1+4.1.1"), demo, 0, steps=500, gamma=task.gamma)
    data = report.to_json()
    assert report.task == task and len(report.policy) == task.n_states and data["task"]["gym"] == "FrozenLake-v1"
    assert data == learn_combined(learner("4.2.1+4.1.1"), demo, 0, steps=500, gamma=task.gamma).to_json()
    # the goal reward is +10 at the goal shown, -1 elsewhere: not FrozenLake's own (1 at the goal), so the reward
    # the learner collected and the world's differ, while the goal share is the world's
    assert data["goal"] in task.states and data["total_reward"] != data["true_total_reward"]
    assert 0.0 <= data["goal_fraction"] <= 1.0
