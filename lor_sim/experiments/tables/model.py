"""The recycling game's transition model estimated from the physics (paper §5).

Every state x and action a is played ``rollouts`` times from jittered starts in
:class:`lor_sim.sim.RecyclingScene`; the outcomes are tallied into
``counts[a][x][y]`` and normalised into ``P[a][x][y]`` (the package's ``P[a, x, y]``
layout).  A non-empty pair *matches* when its most frequent physics outcome is the
symbolic game's outcome (``lor_sim.game.rules.outcome``, used here for comparison
only); the 90 non-empty pairs are scored.  From the empty table the rollouts
sample the physics restart.

The world is honestly stochastic: every rollout counts, once, as it fell out (no
retries).  Each non-empty pair reports its successes (outcome = the game's) with a
Wilson 95 % interval (``pairs``), and so do the whole model and each primitive.  A
rollout that faults (divergence, or an end state with no honest label) counts in
``faults`` and towards no outcome -- and as a failure of its pair.

The world (:class:`~lor_sim.experiments.core.world.WorldSpec`) places objects with its
``jitter`` (half-width in metres, uniform in x and y) and, with ``randomize``, each rollout
is its own game with its own masses, frictions, sizes and actuator gains.  Rollout ``(x, a, k)`` draws everything from
``SeedSequence([seed, x, a, k])``, so the result is the same whatever the number of
worker processes.

The 96 pairs are the units of :func:`lor_sim.experiments.core.runner.run_units`: with a
``checkpoint`` path the outcomes so far are rewritten atomically after every pair,
and ``resume=True`` reads them back and plays only the missing pairs, so an
interrupted run resumed gives the same JSON as an uninterrupted one.  The
checkpoint's signature holds the rollouts, the seed and the world (scene hash,
jitter, randomisation), so a run of another world is never resumed from it.

**The cache.**  Where a method assumes the model is known (4.1.1's ``Q0``, the model-based
learner's world, 4.2.1, 4.2.2 with a model), ``reproduce --world physics`` uses this
estimate, never the game's rules.  It costs ``96 x rollouts`` primitives (about 45 s for 20
rollouts on two processes), so :func:`load_or_estimate_model` keeps ``estimate_model``'s
whole output in a JSON file, used only when its *signature* -- rollouts, seed, ``model_hash``
(sha256 of the scene's XML) and the world
(:meth:`~lor_sim.experiments.core.world.WorldSpec.signature`) -- matches the request, else
estimated again and rewritten atomically: editing the scene invalidates every cache, and a
randomised model never reuses a nominal one's file (nor the other way round).  Pairs whose
rollouts all faulted have no outcome: their row of ``P`` is made a self-loop ("the action
changed nothing", the game's own rule), so every row is a distribution a learner can sample.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from lor_sim.experiments.core.world import WorldSpec
from lor_sim.game.labels import N_STATES
from lor_sim.game.spec import PAPER_GAME, Game, game_from_dict
from lor_sim.io import atomic_write_json
from lor_sim.mdp.estimation import wilson_interval

DEFAULT_ROLLOUTS = 20
"""Physics rollouts per state and action behind the cached model."""
DEFAULT_CACHE_DIR = Path("renders/physics")
SIGNATURE_FIELDS = ("rollouts", "seed", "model_hash", "jitter_m", "randomize", "variation_ranges", "slot_radius_m")
NOMINAL = WorldSpec("physics")
"""The robot's default world: the scene's jitter, nominal physics."""

DENSE_MODEL_STATES = 64
"""Up to this many states (three slots) the report holds the dense ``counts`` and ``P``; a larger
game's outcomes are the per-pair ``counts`` of ``pairs`` (its dense arrays would be megabytes)."""
SAMPLE_PER_STRATUM = 4
"""States per stratum of a stratified sample (:func:`stratified_pairs`)."""

_SCENES: dict = {}


def _scene(world: WorldSpec):
    """One scene per worker process and world (building one costs ~0.2 s)."""
    key = (world.placement_jitter, world.randomize, world.slots)
    if key not in _SCENES:
        _SCENES[key] = world.scene(0)
    return _SCENES[key]


def _rollout_batch(seed: int, x: int, a: int, rollouts: int, world: WorldSpec) -> list[int]:
    """Outcome indices (-1 for a fault) of ``rollouts`` plays of action a from state x."""
    from lor_sim.sim.faults import PhysicsFault

    scene = _scene(world)
    game = scene.game
    results = []
    for k in range(rollouts):
        scene.seed(np.random.default_rng(np.random.SeedSequence([seed, x, a, k])))
        try:
            scene.arrange(game.states[x])
            results.append(game.state_index(scene.execute(game.actions[a])))
        except PhysicsFault:
            results.append(-1)
    return results


def stratified_pairs(game: Game, per_stratum: int, seed: int) -> list[tuple[int, int]]:
    """A stratified sample of ``(state, action)`` pairs: for every action, the states are split
    by what the game's outcome depends on -- the content of the acted slot and, for a kick of a
    small ball, whether an object lies on the slot's left (blocked) -- and ``per_stratum``
    states are drawn from each (all of a smaller stratum), without replacement, from
    ``SeedSequence([seed, a])``; the empty table is played once per action (the restart)."""
    pairs = []
    for a, strata in enumerate(_strata(game)):
        rng = np.random.default_rng(np.random.SeedSequence([seed, a]))
        chosen = [game.empty_index]
        for key in sorted(strata):
            states = strata[key]
            take = min(per_stratum, len(states))
            chosen.extend(int(x) for x in rng.choice(states, size=take, replace=False))
        pairs.extend((x, a) for x in sorted(chosen))
    return pairs


def _strata(game: Game) -> list[dict[tuple, list[int]]]:
    """Per action, the non-empty states by stratum (:func:`stratified_pairs`): ``(content of the
    acted slot, blocked)`` -> states, in state order."""
    contents = np.array([game.contents(x) for x in range(game.n_states)])
    out = []
    for a in range(game.n_actions):
        verb, slot = game.verb_and_slot(a)
        strata: dict[tuple, list[int]] = {}
        for x in game.non_empty_states:
            blocked = verb == "K" and contents[x, slot] == "b" and bool(np.any(contents[x, :slot] != "0"))
            strata.setdefault((contents[x, slot], blocked), []).append(x)
        out.append(strata)
    return out


def stratified_estimate(game: Game, pairs: list[dict]) -> dict:
    """The share of all the game's non-empty pairs' rollouts that succeed, estimated from a stratified
    sample's ``pairs`` (``_score``'s): each stratum's success rate weighted by its share of the
    pairs (the sample holds a few states of every stratum, so its plain rate over-weights the
    small strata: a blocked kick's), with the strata's Wilson 95 % bounds weighted alike (a
    conservative interval), and the strata whose rate is below one."""
    seen = {(p["state"], p["action"]): p for p in pairs}
    total = len(game.non_empty_states) * game.n_actions
    rate = low = high = 0.0
    weak = []
    for a, strata in enumerate(_strata(game)):
        name = game.actions[a]
        for (content, blocked), states in sorted(strata.items()):
            sampled = [seen[game.states[x], name] for x in states if (game.states[x], name) in seen]
            if not sampled:
                continue
            good, trials = sum(p["successes"] for p in sampled), sum(p["rollouts"] for p in sampled)
            lo, hi = wilson_interval(good, trials)
            weight = len(states) / total
            rate, low, high = rate + weight * good / trials, low + weight * lo, high + weight * hi
            if good < trials:
                weak.append({"action": name, "content": str(content), "blocked": bool(blocked),
                             "pairs": len(states), "sampled": len(sampled), **_rate(good, trials)})
    return {"success_rate": rate, "bounds95": [low, high], "strata_below_one": weak}


def pair_key(x: int, a: int) -> str:
    """The runner's key of the unit that plays action ``a`` from state ``x``: ``"x,a"``."""
    return f"{x},{a}"


def _rollout_unit(params: tuple, key: str) -> list[int]:
    """One runner unit: the outcomes of pair ``key`` (module level: sent to workers)."""
    seed, rollouts, world = params
    x, a = (int(part) for part in key.split(","))
    return _rollout_batch(seed, x, a, rollouts, world)


def _check_unit(key: str, results, rollouts: int, checkpoint, keys: set[str], n_states: int = N_STATES) -> None:
    """Refuse a checkpointed unit that no run of ``rollouts`` rollouts could have written."""
    from lor_sim.experiments.core.runner import CheckpointError

    if key not in keys or not isinstance(results, list) or len(results) != rollouts or any(
            type(y) is not int or not -1 <= y < n_states for y in results):
        raise CheckpointError(f"{checkpoint}: unit {key!r} should hold {rollouts} outcomes in "
                              f"-1..{n_states - 1}, holds {results!r}; delete it to start afresh")


def checkpoint_signature(rollouts: int, seed: int, world: WorldSpec = NOMINAL, sample: int | None = None) -> dict:
    """What an ``estimate-model`` checkpoint must match to be resumed: rollouts, seed, the world
    (and the stratified sample's size, when there is one)."""
    extra = {} if sample is None else {"sample_per_stratum": int(sample)}
    return {"command": "estimate-model", "rollouts": int(rollouts), "seed": int(seed), **world.signature(), **extra}


def _rate(successes: int, trials: int) -> dict:
    lo, hi = wilson_interval(successes, trials)
    return {"successes": int(successes), "trials": int(trials),
            "success_rate": float(successes / trials) if trials else None, "wilson95": [lo, hi]}


def _tally(results: list[int], game: Game) -> dict[str, int]:
    """``{state: count}`` of the outcomes that did not fault, in state order."""
    row = np.bincount([y for y in results if y >= 0], minlength=game.n_states)
    return {game.states[y]: int(c) for y, c in enumerate(row) if c}


def _score(outcomes: dict[tuple[int, int], list[int]], rollouts: int, game: Game) -> dict:
    """Agreement with the game: per non-empty pair played, per primitive and overall."""
    pairs, mismatches, per_action, per_action_rate = [], [], {}, {}
    matches = total_good = played = 0
    states = game.states
    for a, name in enumerate(game.actions):
        good = trials = 0
        for x in game.non_empty_states:
            if (x, a) not in outcomes:
                continue
            row = np.bincount([y for y in outcomes[x, a] if y >= 0], minlength=game.n_states)
            fault = sum(1 for y in outcomes[x, a] if y < 0)
            expected = game.outcome(x, a)
            k = int(row[expected])
            good, trials, played = good + k, trials + rollouts, played + 1
            observed = _tally(outcomes[x, a], game)
            pairs.append({"state": states[x], "action": name, "expected": states[expected],
                          "rollouts": rollouts, "faults": fault, "counts": observed,
                          **_rate(k, rollouts)})
            if row.sum() and int(np.argmax(row)) == expected:
                matches += 1
            else:
                mismatches.append({"state": states[x], "action": name, "expected": states[expected],
                                   "counts": observed, "faults": fault})
        per_action[name] = float(good / trials)
        per_action_rate[name] = _rate(good, trials)
        total_good += good
    trials = rollouts * played
    overall = _rate(total_good, trials)
    return {"agreement": {"pairs": played, "mode_matches": matches,
                          "success_rate": overall["success_rate"], "successes": overall["successes"],
                          "trials": trials, "wilson95": overall["wilson95"],
                          "pairs_below_one": sum(1 for p in pairs if p["successes"] < rollouts)},
            "per_action_success": per_action, "per_action": per_action_rate, "pairs": pairs,
            "mismatches": mismatches}


def _tally_dense(by_pair: dict[tuple[int, int], list[int]], game: Game
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``counts[a, x, y]`` of the outcomes, ``faults[a, x]`` of the rollouts that faulted, and
    ``P[a, x, y]``, the counts normalised per row (a row with no outcome all zeros)."""
    counts = np.zeros((game.n_actions, game.n_states, game.n_states), dtype=int)
    faults = np.zeros((game.n_actions, game.n_states), dtype=int)
    for (x, a), results in by_pair.items():
        for y in results:
            if y < 0:
                faults[a, x] += 1
            else:
                counts[a, x, y] += 1
    totals = counts.sum(axis=2, keepdims=True)
    P = np.divide(counts, totals, out=np.zeros(counts.shape), where=totals > 0)
    return counts, faults, P


def estimate_model(rollouts: int, seed: int = 0, workers: int = 1,
                   progress: bool = True, checkpoint: str | Path | None = None,
                   resume: bool = False, world: WorldSpec = NOMINAL,
                   executor: str = "local", ray_address: str | None = None, sample: int | None = None) -> dict:
    """Runs every state x action ``rollouts`` times and tallies the physics outcomes.

    Returns the JSON-ready dict ``{"rollouts", "counts": [a][x][y], "P": [a][x][y],
    "agreement": {"pairs", "mode_matches", "success_rate", "successes", "trials",
    "wilson95", "pairs_below_one"}, "per_action_success": {"TL": f, ...},
    "per_action": {"TL": {"successes", "trials", "success_rate", "wilson95"}, ...},
    "pairs": [{"state", "action", "expected", "rollouts", "successes", "faults",
    "counts", "success_rate", "wilson95"}, ...] (the 90 non-empty pairs), "faults",
    "mismatches", "restart_counts", "jitter_m", "randomize", "variation_ranges",
    "seed", "mujoco_version", "model_hash"}``.  ``success_rate`` is the fraction of
    the non-empty rollouts whose outcome is the symbolic one.

    ``world`` (a physics :class:`~lor_sim.experiments.core.world.WorldSpec`; default the
    scene's 6 mm jitter, nominal physics) is the robot's.  ``checkpoint``: a JSON file
    (named by :func:`~lor_sim.experiments.core.runner.checkpoint_path`) rewritten atomically
    after every pair with the outcomes so far; with ``resume=True`` a checkpoint of
    the same rollouts, seed and world is read back and only the missing pairs are
    played (one of another run raises
    :class:`~lor_sim.experiments.core.runner.CheckpointError`).

    A table of ``world.slots`` other than two plays ``Game(slots=N)``; ``sample`` (states per
    stratum, :func:`stratified_pairs`) plays a stratified sample of its pairs instead of all
    of them, and the report says so (``sample``).  Above ``DENSE_MODEL_STATES`` states, or for a
    sample, the report has no dense ``counts``/``P``: each pair's outcomes are in ``pairs``.
    """
    if type(rollouts) is not int or rollouts < 1:
        raise ValueError(f"rollouts must be a positive integer, got {rollouts!r}")
    if sample is not None and (type(sample) is not int or sample < 1):
        raise ValueError(f"sample must be a positive number of states per stratum, got {sample!r}")
    signature = checkpoint_signature(rollouts, seed, world, sample)  # chooses the GL backend, then MuJoCo

    import mujoco

    from lor_sim.experiments.core import executors
    from lor_sim.experiments.core.runner import load_checkpoint, run_units

    game = world.table_game
    played = ([(x, a) for x in range(game.n_states) for a in range(game.n_actions)] if sample is None
              else stratified_pairs(game, sample, seed))
    keys = [pair_key(x, a) for x, a in played]
    key_set = set(keys)
    if resume and checkpoint is not None:  # refuse a bad checkpoint before any work
        for key, results in load_checkpoint(Path(checkpoint), signature).items():
            _check_unit(key, results, rollouts, checkpoint, key_set, game.n_states)
    executors.start(executor, workers, ray_address)  # a missing extra or cluster: before any work
    outcomes = run_units(
        keys, functools.partial(_rollout_unit, (seed, rollouts, world)), workers=workers,
        checkpoint=None if checkpoint is None else Path(checkpoint), signature=signature, resume=resume,
        progress=progress, description="estimate-model", executor=executor, ray_address=ray_address)
    by_pair = {}
    for key, results in outcomes.items():
        _check_unit(key, results, rollouts, checkpoint, key_set, game.n_states)
        x, a = (int(part) for part in key.split(","))
        by_pair[x, a] = results
    report = {"rollouts": rollouts}
    if sample is None and game.n_states <= DENSE_MODEL_STATES:
        counts, faults, P = _tally_dense(by_pair, game)
        report.update({"counts": counts.tolist(), "P": P.tolist()})
    report.update(_score(by_pair, rollouts, game))
    if "counts" in report:
        report.update({"faults": faults.tolist(), "restart_counts": counts[:, game.empty_index].sum(axis=0).tolist()})
    else:
        report["faults"] = int(sum(y < 0 for results in by_pair.values() for y in results))
        report["restart_outcomes"] = {game.actions[a]: _tally(results, game) for (x, a), results in by_pair.items()
                                      if x == game.empty_index}
    if not game.is_paper:
        report["game"] = game.to_dict()
    if sample is not None:
        report["sample"] = {"per_stratum": sample, "pairs": len(played), "of": game.n_states * game.n_actions,
                            "strata": "per action: the acted slot's content, and for a kick of a small ball "
                                      "whether an object lies on its left; the empty table once per action",
                            "population": stratified_estimate(game, report["pairs"])}
    report.update({"seed": seed, "mujoco_version": mujoco.__version__, **world.signature()})
    return report


class ModelFileError(ValueError):
    """A model file (``estimate-model --json`` output) is malformed; says the file and field."""


def check_model_data(data, source: str = "<model>"):
    """Validate ``estimate_model``'s JSON document; return its ``P[a, x, y]``: the dense array of a
    game of up to ``DENSE_MODEL_STATES`` states, else the :class:`~lor_sim.mdp.sparse.SparseModel` of
    its ``pairs`` and ``restart_outcomes`` (unobserved rows self-loops, as :func:`sampleable_model`).

    Raises :class:`ModelFileError` naming ``source``, the field and, for ``P`` and
    ``counts``, the action and state of the first bad row.  A stratified sample
    (``estimate-model --sample``) is refused: it holds some pairs only.
    """
    def fail(message: str) -> ModelFileError:
        return ModelFileError(f"{source}: {message}")

    if not isinstance(data, dict):
        raise fail(f"expected a JSON object at the top level, got {type(data).__name__}")
    try:
        game = game_from_dict(data["game"], source) if "game" in data else PAPER_GAME
    except ValueError as err:
        raise ModelFileError(str(err)) from None
    if "sample" in data:
        raise fail("a stratified sample of the pairs (estimate-model --sample) cannot stand for the model; "
                   "estimate every pair")
    dense = game.n_states <= DENSE_MODEL_STATES
    for key in ("rollouts", "seed", "model_hash") + (("P", "counts") if dense else ("pairs", "restart_outcomes")):
        if key not in data:
            raise fail(f"missing field {key!r}")
    for key in ("rollouts", "seed"):
        if type(data[key]) is not int or data[key] < (1 if key == "rollouts" else 0):
            raise fail(f"field {key!r} must be a {'positive' if key == 'rollouts' else 'non-negative'} "
                       f"integer, got {data[key]!r}")
    if not isinstance(data["model_hash"], str):
        raise fail(f"field 'model_hash' must be a string, got {data['model_hash']!r}")
    return _dense_model(data, game, fail) if dense else _sparse_model(data, game, fail)


def _dense_model(data: dict, game: Game, fail) -> np.ndarray:
    shape = (game.n_actions, game.n_states, game.n_states)
    arrays = {}
    for key in ("P", "counts"):
        try:
            value = np.array(data[key], dtype=float)
        except (TypeError, ValueError):
            raise fail(f"field {key!r} must be nested lists of numbers [a][x][y]") from None
        if value.shape != shape:
            raise fail(f"field {key!r} has shape {value.shape}, expected {shape} ([a][x][y])")
        arrays[key] = value
    P, counts = arrays["P"], arrays["counts"]
    actions, states = game.actions, game.states
    for key, bad in (("P", ~np.isfinite(P) | (P < 0) | (P > 1)),
                     ("counts", ~np.isfinite(counts) | (counts < 0) | (counts != np.round(counts)))):
        if bad.any():
            a, x, y = (int(i) for i in np.argwhere(bad)[0])
            value = float((P if key == "P" else counts)[a, x, y])
            raise fail(f"field {key!r} [{actions[a]}][{states[x]}][{states[y]}] is {value!r}: "
                       + ("a probability must be finite, in [0, 1]" if key == "P" else
                          "a count must be a non-negative integer"))
    sums = P.sum(axis=2)
    bad = (np.abs(sums - 1) > 1e-6) & (sums != 0)
    if bad.any():
        a, x = (int(i) for i in np.argwhere(bad)[0])
        raise fail(f"field 'P' row [{actions[a]}][{states[x]}] sums to {sums[a, x]:.6g}, not 1 (or 0: no outcome)")
    return P


def _sparse_model(data: dict, game: Game, fail):
    """The model of a large game's report: every pair's outcome counts (``pairs``, and the empty
    table's in ``restart_outcomes``), normalised; a pair with no outcome stays where it is."""
    import scipy.sparse

    from lor_sim.mdp.sparse import SparseModel

    rows: dict[tuple[int, int], dict] = {}
    try:
        for pair in data["pairs"]:
            rows[game.action_index(pair["action"]), game.state_index(pair["state"])] = pair["counts"]
        for action, counts in data["restart_outcomes"].items():
            rows[game.action_index(action), game.empty_index] = counts
        cells = [(a * game.n_states + x, game.state_index(y), c) for (a, x), counts in rows.items()
                 for y, c in counts.items()]
    except (TypeError, KeyError, AttributeError, ValueError) as err:
        raise fail(f"fields 'pairs' and 'restart_outcomes' must give each pair's outcome counts by state: {err}") \
            from None
    if len(rows) != game.n_states * game.n_actions:
        raise fail(f"holds the outcomes of {len(rows)} of the {game.n_states * game.n_actions} state-action pairs")
    if any(type(c) is not int or c < 0 for *_, c in cells):
        raise fail("an outcome count must be a non-negative integer")
    counts = scipy.sparse.coo_array(([c for *_, c in cells], ([r for r, *_ in cells], [y for _, y, _ in cells])),
                                    shape=(game.n_actions * game.n_states, game.n_states)).tocsr()
    totals = np.asarray(counts.sum(axis=1)).ravel()
    unobserved = np.flatnonzero(totals == 0)  # a self-loop: "the action changed nothing"
    loops = scipy.sparse.coo_array((np.ones(unobserved.size), (unobserved, unobserved % game.n_states)),
                                   shape=counts.shape)
    P = scipy.sparse.diags_array(1.0 / np.maximum(totals, 1)) @ counts + loops
    return SparseModel.from_csr(scipy.sparse.csr_array(P), game.n_actions)


def load_model_file(path) -> tuple:
    """Read and validate a model file written by ``lor-sim estimate-model --json``: ``(P, data)``
    (:func:`check_model_data`)."""
    from lor_sim.io import read_json_file

    data = read_json_file(path, ModelFileError)
    return check_model_data(data, str(path)), data


# ------------------------------------------------------------------ the cache


def default_model_path(rollouts: int = DEFAULT_ROLLOUTS, seed: int = 0, folder: Path = DEFAULT_CACHE_DIR,
                       world: WorldSpec = NOMINAL) -> Path:
    """``renders/physics/model_K{rollouts}_seed{seed}.json``; a jitter other than the
    default adds ``_jitter{mm}mm``, randomisation ``_randomized``."""
    from lor_sim.sim.scene import JITTER

    name = f"model_K{rollouts}_seed{seed}"
    if world.slots != 2:
        name += f"_slots{world.slots}"
    if world.placement_jitter != JITTER:
        name += f"_jitter{1000 * world.placement_jitter:g}mm"
    if world.randomize:
        name += "_randomized"
    return Path(folder) / f"{name}.json"


def model_signature(rollouts: int, seed: int, world: WorldSpec = NOMINAL) -> dict:
    """What a cached model must match to be reused: rollouts, seed and the world
    (the scene's hash, the jitter, the randomisation)."""
    return {"rollouts": int(rollouts), "seed": int(seed), **world.signature()}


@dataclass(frozen=True)
class PhysicsModel:
    """``P[a, x, y]`` estimated from the robot, with ``estimate_model``'s report.

    ``rebuilt`` says whether this call estimated it (else it was read from ``path``);
    ``seconds`` is the time the call took (estimate or read).
    """

    P: np.ndarray
    data: dict
    path: Path
    rebuilt: bool
    seconds: float

    @property
    def signature(self) -> dict:
        return {k: self.data[k] for k in SIGNATURE_FIELDS}

    def summary(self) -> dict:
        """The JSON-ready description a table carries (no counts, no timing)."""
        out = {**self.signature, "path": str(self.path)}
        for key in ("agreement", "per_action_success", "mismatches"):
            if key in self.data:
                out[key] = self.data[key]
        if "faults" in self.data:
            out["faulted_rollouts"] = int(np.sum(self.data["faults"]))
        return out


def with_known_restart(P, game: Game):
    """``P`` (dense, or a :class:`~lor_sim.mdp.sparse.SparseModel`) with every action's row at the
    empty table set to the game's restart (:meth:`~lor_sim.game.spec.Game.restart_distribution`).

    From the empty table the robot's primitive acts on nothing and the scene restarts the game: it
    draws a non-empty state uniformly and places its objects.  That row is the experiment's reset,
    known by construction; estimated from a few rollouts per action it reaches only a few of the
    states (3 rollouts x 9 actions for 63 states at three slots), which gives the learners an easier
    game than the one played.  Every other row stays as estimated."""
    restart = game.restart_distribution()
    if isinstance(P, np.ndarray):
        P = np.array(P, dtype=float)
        P[:, game.empty_index, :] = restart
        return P
    from lor_sim.mdp.sparse import SparseModel

    rows = P.rows.tolil()
    for a in range(P.n_actions):
        rows[a * game.n_states + game.empty_index] = restart
    return SparseModel(rows.tocsr(), P.n_actions)


def sampleable_model(P: np.ndarray) -> np.ndarray:
    """``P`` with every all-zero row (no outcome observed) replaced by a self-loop."""
    P = np.array(P, dtype=float)
    empty = P.sum(axis=2) == 0
    a, x = np.nonzero(empty)
    P[a, x, x] = 1.0
    return P


def _read_cache(path: Path, signature: dict) -> dict | None:
    """The cached model, ``None`` if there is none or it was made for another signature.

    A file that exists but is not a valid model (truncated, hand-edited) raises
    :class:`ModelFileError` naming the file and field rather than being silently overwritten.
    """
    if not path.exists():
        return None
    _, data = load_model_file(path)
    if any(data.get(k) != v for k, v in signature.items()):
        return None
    return data


def load_or_estimate_model(
    path: Path | None = None,
    rollouts: int = DEFAULT_ROLLOUTS,
    seed: int = 0,
    workers: int = 1,
    progress: bool = True,
    estimate: Callable[..., dict] | None = None,
    world: WorldSpec = NOMINAL,
    executor: str = "local",
    ray_address: str | None = None,
) -> PhysicsModel:
    """The physics model of ``rollouts`` rollouts per pair from ``seed`` in ``world``, cached at ``path``.

    ``path`` defaults to :func:`default_model_path`.  The cache is reused only when
    its rollouts, seed and world match (module docstring); otherwise
    ``estimate(rollouts=, seed=, workers=, progress=, world=, executor=, ray_address=)`` (default
    :func:`estimate_model`) runs and the file is rewritten atomically.
    """
    estimate = estimate_model if estimate is None else estimate
    path = default_model_path(rollouts, seed, world=world) if path is None else Path(path)
    start = time.perf_counter()
    signature = model_signature(rollouts, seed, world)
    data = _read_cache(path, signature)
    rebuilt = data is None
    if rebuilt:
        data = estimate(rollouts=rollouts, seed=seed, workers=workers, progress=progress, world=world,
                        executor=executor, ray_address=ray_address)
        for key, value in signature.items():
            if data.get(key) != value:
                raise ValueError(f"estimate_model returned {key} = {data.get(key)!r}, asked for {value!r}")
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_json(path, data)
    P = check_model_data(data, str(path))
    P = sampleable_model(P) if isinstance(P, np.ndarray) else P
    return PhysicsModel(P, data, path, rebuilt, time.perf_counter() - start)
