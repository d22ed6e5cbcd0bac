"""The physics-estimated model: JSON shape, agreement, worker-count determinism."""

from __future__ import annotations

import numpy as np
import pytest

from lor_sim.experiments.core.world import WorldSpec
from lor_sim.experiments.tables.model import estimate_model


@pytest.mark.slow
def test_estimate_model_shape_agreement_and_workers():
    single = estimate_model(rollouts=1, seed=3, workers=1, progress=False)
    double = estimate_model(rollouts=1, seed=3, workers=2, progress=False)
    assert single["counts"] == double["counts"]
    counts, P = np.array(single["counts"]), np.array(single["P"])
    assert counts.shape == P.shape == (6, 16, 16)
    np.testing.assert_allclose(P[:, 1:].sum(axis=2), 1.0)
    assert single["agreement"]["pairs"] == 90
    assert single["agreement"]["mode_matches"] == 90
    assert set(single["per_action_success"]) == {"TL", "TR", "KL", "KR", "GL", "GR"}
    assert single["rollouts"] == 1 and len(single["model_hash"]) == 64


@pytest.mark.slow
@pytest.mark.parametrize("jitter, randomize, target", [(0.02, False, 0.995), (0.015, True, 0.99)])
def test_every_pair_follows_the_game_from_hand_placed_starts(jitter, randomize, target):
    """All 90 non-empty pairs, 3 rollouts each, objects within +-jitter of the slot centres: the
    issue's targets (a regression check; the curve in docs/physics.md measures 1800 per point)."""
    data = estimate_model(rollouts=3, seed=11, workers=2, progress=False, world=WorldSpec("physics", jitter, randomize))
    failing = [(p["state"], p["action"], p["counts"]) for p in data["pairs"] if p["successes"] < p["rollouts"]]
    assert data["agreement"]["mode_matches"] == 90, failing
    assert data["agreement"]["success_rate"] >= target, failing


def test_pairs_carry_counts_and_wilson_intervals(monkeypatch):
    """Every non-empty pair reports its successes with a Wilson 95 % interval; failures stay in
    the counts (here a fake physics that fails one rollout in four of GL)."""
    from lor_sim.experiments.tables import model as E
    from lor_sim.game.labels import ACTIONS
    from lor_sim.game.rules import outcome

    def fake_batch(seed, x, a, rollouts, world):
        if x == 0:  # the empty table restarts the game
            return [1 + k for k in range(rollouts)]
        return [x if (ACTIONS[a] == "GL" and k % 4 == 0) else outcome(x, a) for k in range(rollouts)]

    monkeypatch.setattr(E, "_rollout_batch", fake_batch)
    data = E.estimate_model(rollouts=4, seed=0, progress=False, world=WorldSpec("physics", 0.015, True))
    assert data["jitter_m"] == 0.015 and data["randomize"] and data["variation_ranges"]["size"] == 0.05
    pairs = {(p["state"], p["action"]): p for p in data["pairs"]}
    assert len(pairs) == 90
    changed = [p for p in pairs.values() if p["action"] == "GL" and p["expected"] != p["state"]]
    assert changed and all(p["successes"] == 3 and p["rollouts"] == 4 for p in changed)
    lo, hi = changed[0]["wilson95"]
    assert 0.30 < lo < 0.75 < hi <= 1.0
    assert data["agreement"]["trials"] == 360 and data["agreement"]["pairs_below_one"] == len(changed)
    assert data["agreement"]["wilson95"][0] < data["agreement"]["success_rate"] < data["agreement"]["wilson95"][1]


def test_a_checkpoint_of_another_world_is_refused(tmp_path, monkeypatch):
    from lor_sim.experiments.tables import model as E
    from lor_sim.experiments.core.runner import CheckpointError
    from lor_sim.game.rules import outcome

    monkeypatch.setattr(E, "_rollout_batch", lambda seed, x, a, n, world: [outcome(x, a) if x else 1] * n)
    checkpoint = tmp_path / "m.partial.json"
    E.estimate_model(rollouts=1, seed=0, progress=False, checkpoint=checkpoint)
    with pytest.raises(CheckpointError):
        E.estimate_model(rollouts=1, seed=0, progress=False, checkpoint=checkpoint, resume=True,
                         world=WorldSpec("physics", randomize=True))
    with pytest.raises(CheckpointError):
        E.estimate_model(rollouts=1, seed=0, progress=False, checkpoint=checkpoint, resume=True,
                         world=WorldSpec("physics", 0.02))


def test_a_stratified_sample_is_weighted_by_its_strata():
    """A sample holds a few states of every stratum: a stratum of 3 states that fails half the time
    weighs 3 of the game's pairs, not a third of the sample."""
    from lor_sim.experiments.tables.model import stratified_estimate, stratified_pairs
    from lor_sim.game.spec import Game

    game = Game(slots=3)
    sampled = [(x, a) for x, a in stratified_pairs(game, 1, 0) if x != game.empty_index]
    kick = game.action_index("K3")
    contents = {x: game.contents(x) for x, _ in sampled}
    blocked = [x for x, a in sampled if a == kick and contents[x][2] == "b" and contents[x][:2] != ("0", "0")]
    assert len(blocked) == 1, "one state of the blocked-kick stratum"

    def report(x, a):
        bad = a == kick and x in blocked
        return {"state": game.states[x], "action": game.actions[a], "successes": 5 if bad else 10, "rollouts": 10}

    estimate = stratified_estimate(game, [report(x, a) for x, a in sampled])
    n_blocked = sum(1 for x in game.non_empty_states if game.contents(x)[2] == "b" and game.contents(x)[:2] != ("0", "0"))
    share = n_blocked / (len(game.non_empty_states) * game.n_actions)
    plain = sum(report(x, a)["successes"] for x, a in sampled) / (10 * len(sampled))
    assert abs(estimate["success_rate"] - (1 - 0.5 * share)) < 1e-12
    assert estimate["success_rate"] != plain
    lo, hi = estimate["bounds95"]
    assert lo < estimate["success_rate"] < hi
    (weak,) = estimate["strata_below_one"]
    assert weak["action"] == "K3" and weak["blocked"] and weak["pairs"] == n_blocked and weak["sampled"] == 1
