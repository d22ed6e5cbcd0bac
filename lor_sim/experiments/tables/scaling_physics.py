"""The methods over the game's size with the robot as the world (``reproduce scaling --world physics``).

Per size N (2 to 5 slots: the robot's table has 2 to 6, and the study's Method 4.2.2 plans on the
dense model of at most five), the scaling study's Table 1 block and its steps to 90 %
(:mod:`~lor_sim.experiments.tables.scaling`) take from the robot what
:mod:`~lor_sim.experiments.tables.physics` takes from it for the paper's Table 1:

* **demonstrations** -- a pool of ``K`` (``--physics-seeds``) per expert, each
  :func:`~lor_sim.experiments.tables.scaling.demo_length` primitives played by the expert on the
  robot's table of N slots and cut at the last clear
  (:func:`~lor_sim.experiments.tables.physics.record_demonstrations`, keys ``pool/<expert>/<i>``,
  seeded as there); run ``i`` learns from pool demonstration ``i mod K``.  A game the expert has
  not cleared in :func:`~lor_sim.experiments.tables.physics.game_step_cap` primitives is
  abandoned and the scene restarted (counted in ``demo_pool``);
* **the model**, wherever a method assumes it known (4.1.1's ``Q0``) and as the learners' world --
  ``P[a, x, y]`` estimated from ``rollouts`` physics rollouts of every state-action pair
  (``estimate-model``; cached by :func:`~lor_sim.experiments.tables.model.load_or_estimate_model`,
  the cache ``reproduce --world physics`` reads), but for the empty table's row, which is the
  scene's restart (a uniform draw of the non-empty states, whose objects it places):
  :func:`~lor_sim.experiments.tables.model.with_known_restart`.  Estimated from a few rollouts
  per action that row reaches only a few states, and the learners would play an easier game
  (the optimal share under it was 50 % at two and at three slots, against the rules' 44 % and
  41 %); the reward is the game's ``r(x)``;
* **the ceiling** the steps to 90 % are measured against -- the long-run goal share of the policy
  optimal under the estimated ``P`` (:func:`~lor_sim.experiments.tables.physics.physics_ceiling`;
  the rules' ceiling beside it).

The learners' streams are the symbolic study's (run ``i``: ``SeedSequence([seed, i]).spawn(2)[1]``),
common random numbers with the rules' column and with ``reproduce table1 --world physics``: at two
slots, with the same ``--seeds``, pool and rollouts, the block is that table's physics-model rows
on the same model with the known restart, bit for bit (:func:`~lor_sim.experiments.tables.physics.model_runs`
computes both; ``reproduce table1 --world physics`` keeps its estimated restart, from 20 rollouts
of each of the six actions by default).

Table 4's emulation and imitation rows and Method 4.2.2 against demonstration length stay on the
game's rules (the symbolic study's units: the same numbers as ``reproduce scaling``): they need
demonstrations of other experts and lengths than the pool's (up to four times the scaled length,
6 400 primitives a run at four slots).  ``sources`` in the result says which part came from where.

The physics stages are :func:`~lor_sim.experiments.tables.physics.run_stage`'s: workers,
``resume``, Ray; the demonstrations' checkpoints (``OUT/slots<N>/demonstrations.partial.json``)
are kept, as the physics tables keep theirs, for another run of the same settings.
"""

from __future__ import annotations

import dataclasses
import time
from functools import partial
from pathlib import Path

import numpy as np

from lor_sim.experiments.core.world import WorldSpec
from lor_sim.experiments.tables.model import with_known_restart
from lor_sim.experiments.tables.physics import PhysicsSettings, Timings, demo_pool, game_step_cap, \
    model_and_demos, model_runs, physics_ceiling, pool_summary, run_stage
from lor_sim.experiments.tables.scaling import block_rows, check_sizes, demo_length, game_of_size, horizon, \
    scaling_settings, scaling_unit, size_result, unit_keys
from lor_sim.experiments.tables.table1 import goal_fraction_ceiling
from lor_sim.game.rules import GAMMA
from lor_sim.lor.experts import EXPERTS
from lor_sim.placement import TABLE_SLOTS

DEFAULT_ROLLOUTS = 3
"""Physics rollouts per state and action behind each size's model (four slots: 3 060 pairs, 9 180
primitives; ``estimate-model``'s own default is 20)."""
DEFAULT_POOL = 4
"""Physics demonstrations per expert and size (four slots: 2 x 4 x 1 600 primitives)."""
SOURCES = {
    "table1": "physics: demonstrations played on the robot (a pool per expert), learning on the model estimated "
              "from the robot's rollouts",
    "steps_to_90": "physics: the same runs, against the goal share of the policy optimal under the estimated model",
    "table4": "symbolic: the game's rules (demonstrations, model and scores), as reproduce scaling",
    "birl_by_length": "symbolic: the game's rules, as reproduce scaling",
}


def check_physics_sizes(slots) -> list[int]:
    """The sizes the robot plays, sorted, each once; ``ValueError`` for one below the robot's table
    or above the study's largest game (before any work)."""
    slots = check_sizes(slots)
    if slots[0] < TABLE_SLOTS[0]:
        raise ValueError(f"the robot's table has {TABLE_SLOTS[0]} to {TABLE_SLOTS[1]} slots, got {slots[0]}: "
                         f"reproduce scaling --world physics runs {TABLE_SLOTS[0]} slots and more (the game of "
                         f"{slots[0]} slot is the symbolic reproduce scaling's)")
    return slots


def size_settings(slots: int, base: PhysicsSettings) -> PhysicsSettings:
    """``base`` for the robot's table of ``slots``: the scaled horizon and demonstration length,
    checkpoints in ``base.out_dir/slots<N>``."""
    game = game_of_size(slots)
    return dataclasses.replace(base, world=dataclasses.replace(base.world, slots=slots), steps=horizon(game),
                               demo_steps=demo_length(game), out_dir=Path(base.out_dir) / f"slots{slots}")


def physics_blocks(settings: PhysicsSettings, P, pool: dict[str, list[dict]]) -> dict[str, dict]:
    """The size's Table 1 blocks (``<N>/table1/<expert>``, the symbolic units' shape) learnt on the
    estimated ``P`` from the physics pool; pure RL in the first expert's block only."""
    game = settings.world.table_game
    ceiling = physics_ceiling(P, game)
    blocks = {e: {"ceiling": ceiling, "demo_steps": float(np.mean([len(d["x"]) for d in pool[e]])), "rows": {}}
              for e in EXPERTS}
    for (method, expert), run in model_runs(settings, P, pool):
        blocks[expert]["rows"].update(block_rows([(method, run)], game, settings.steps, ceiling))
    return {f"{game.slots}/table1/{e}": block for e, block in blocks.items()}


def _robot_size(settings: PhysicsSettings) -> tuple[dict, dict]:
    """One size on the robot: its Table 1 blocks and what the report says of its physics."""
    timings = Timings()
    model, demos = model_and_demos(settings, None, None, timings, tables=False)
    pool = demo_pool(demos, settings)
    game = settings.world.table_game
    with timings.part("table1_model"):
        blocks = physics_blocks(settings, with_known_restart(model.P, game), pool)
    summary = pool_summary(pool)
    for expert in EXPERTS:
        summary[expert]["abandoned_games"] = int(sum(d["abandoned_games"] for d in pool[expert]))
    return blocks, {"model": {**model.summary(), "slots": game.slots, "pairs": game.n_states * game.n_actions,
                              "rebuilt": model.rebuilt},
                    "demo_pool": summary, "game_step_cap": game_step_cap(game),
                    "rules_ceiling": goal_fraction_ceiling(GAMMA, game), "timings": dict(timings.seconds)}


def scaling_physics(*, slots, seeds: int, runs: int, seed: int = 0, world: WorldSpec, rollouts: int | None = None,
                    physics_seeds: int | None = None, workers: int | None = None, out: str | Path,
                    resume: bool = False, progress: bool = True, executor: str = "local",
                    ray_address: str | None = None) -> dict:
    """The experiment of the module docstring over the sizes ``slots`` in the physics ``world``
    (its jitter and randomisation; the size is each slot count's); ``rollouts`` per pair
    (default :data:`DEFAULT_ROLLOUTS`), ``physics_seeds`` pool demonstrations per expert (default
    :data:`DEFAULT_POOL`).  Returns the symbolic study's JSON plus ``world``, ``sources`` and, per
    size, ``model`` (its agreement with the rules), ``demo_pool``, ``rules_ceiling``."""
    from lor_sim.experiments.core.runner import check_positive_integers

    rollouts = DEFAULT_ROLLOUTS if rollouts is None else rollouts
    pool = DEFAULT_POOL if physics_seeds is None else physics_seeds
    slots = check_physics_sizes(slots)
    check_positive_integers(seeds=seeds, runs=runs, rollouts=rollouts, physics_seeds=pool)
    if world.kind != "physics":
        raise ValueError(f"scaling_physics runs on the robot, got the {world.kind} world")
    base = PhysicsSettings(seeds=seeds, physics_seeds=0, demo_pool=pool, seed=seed, rollouts=rollouts,
                           workers=workers, out_dir=Path(out), resume=resume, progress=progress, executor=executor,
                           ray_address=ray_address, world=world, randomized_table1=False)
    t0 = time.perf_counter()
    keys = [k for k in unit_keys(slots, runs) if "/table1/" not in k]
    signature = {"slots": slots, "seeds": seeds, "runs": runs, "seed": seed, "parts": "the rules' (physics run)"}
    units = run_stage(base, keys, partial(scaling_unit, seeds=seeds, seed=seed), "scaling", signature,
                      "scaling, the rules' parts")
    robot = {}
    for n in slots:
        blocks, robot[n] = _robot_size(size_settings(n, base))
        units.update(blocks)
    sizes = [{**size_result(n, units, runs), **robot[n]} for n in slots]
    return {"world": "physics", "slots": slots, "seeds": seeds, "runs": runs, "seed": seed, "rollouts": rollouts,
            "physics_seeds": pool, "jitter_m": world.placement_jitter, "randomize": world.randomize,
            "settings": {**scaling_settings(), "physics": {"rollouts": rollouts, "demo_pool": pool,
                                                           "jitter_m": world.placement_jitter,
                                                           "randomize": world.randomize}},
            "sources": SOURCES, "sizes": sizes, "wall_s": time.perf_counter() - t0}
