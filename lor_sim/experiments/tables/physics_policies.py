"""The paper's Tables 2-3 with the physics robot as the world (``reproduce table2|table3
--world physics``): the policies learnt from physics demonstrations, and played on the robot.

Method 4.2.1 (goal-state reward, value iteration) and Method 4.2.2 (Bayesian IRL) learn
from the two 300-step physics demonstrations of :func:`~lor_sim.experiments.tables.physics.record_demonstrations`
(those of ``lor-sim record-demo --world physics --seed seed+k --steps 300``, ``k`` = 0
optimal, 1 suboptimal), with the physics-estimated model wherever they assume a model
(:mod:`lor_sim.experiments.tables.physics`).  Every learnt policy and the optimal expert then
play ``robot_games`` games on the robot: robot game ``g`` starts from the scene of
``SeedSequence([seed, 3, g])``, the same start and jitter for every policy.  Each game is
one unit of :func:`lor_sim.experiments.core.runner.run_units` (keys ``<policy>/<game>``),
checkpointed with the physics tables' other stages.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from lor_sim.experiments.core.paper import PAPER_TABLE2, PAPER_TABLE3
from lor_sim.experiments.tables.model import PhysicsModel
from lor_sim.experiments.tables.physics import (
    PhysicsSettings,
    Timings,
    _digest,
    as_demonstration,
    model_and_demos,
    physics_optimal_mask,
    run_stage,
)
from lor_sim.game.labels import ACTIONS, EMPTY_TABLE, N_STATES, STATES, state_index
from lor_sim.game.rules import GAMMA
from lor_sim.lor.experts import EXPERTS, optimal_policy
from lor_sim.lor.methods import BIRL_DEFAULTS, infer_reward, non_optimal_states, policy_dict

ROBOT_STREAM = 3


# ------------------------------------------------------------------ policies on the robot


def _robot_game_unit(params: tuple, key: str) -> dict:
    """``<policy>/<game>``: one game from robot start ``game``, at most ``max_steps`` primitives;
    a physics fault ends it, not cleared."""
    from lor_sim.sim.faults import PhysicsFault

    seed, max_steps, policies, world = params
    name, game = key.rsplit("/", 1)
    policy = [ACTIONS.index(a) for a in policies[name]]
    scene = world.scene(np.random.SeedSequence([seed, ROBOT_STREAM, int(game)]))
    start = label = scene.label
    steps, cleared, fault = 0, False, None
    while steps < max_steps and not cleared:
        try:
            label = scene.execute(policy[state_index(label)])
        except PhysicsFault as err:
            fault = err.as_dict()
            break
        steps += 1
        cleared = label == EMPTY_TABLE
    return {"start": start, "steps": steps, "cleared": cleared, "fault": fault}


def evaluate_on_robot(policies: dict[str, list[str]], settings: PhysicsSettings, name: str) -> dict:
    """Each policy (``{name: [action per state]}``) plays ``robot_games`` games on the robot.

    Game ``g`` starts from the same arranged state (and jitter) for every policy.  Per
    policy: ``success_rate`` (cleared within ``max_game_steps`` primitives),
    ``mean_steps`` over its cleared games, ``extra_steps`` -- mean of (its steps - the
    expert's) over the games both cleared -- when an ``"expert"`` entry is given.
    """
    keys = [f"{p}/{g}" for p in policies for g in range(settings.robot_games)]
    signature = {"stage": f"robot-{name}", "seed": settings.seed, "max_game_steps": settings.max_game_steps,
                 "inputs": _digest(policies), **settings.world.signature()}
    params = (settings.seed, settings.max_game_steps, policies, settings.world)
    done = run_stage(settings, keys, partial(_robot_game_unit, params), f"robot_{name}", signature,
                      f"{name} on the robot")
    out = {}
    for p in policies:
        games = [done[f"{p}/{g}"] for g in range(settings.robot_games)]
        cleared = [g["steps"] for g in games if g["cleared"]]
        out[p] = {"games": len(games), "success_rate": len(cleared) / len(games),
                  "mean_steps": float(np.mean(cleared)) if cleared else None,
                  "faults": sum(g["fault"] is not None for g in games),
                  "per_game": [[g["start"], g["steps"], g["cleared"]] for g in games]}
    if "expert" in out:
        expert_games = out["expert"]["per_game"]
        for p, stats in out.items():
            both = [(s[1], e[1]) for s, e in zip(stats["per_game"], expert_games) if s[2] and e[2]]
            stats["extra_steps"] = float(np.mean([s - e for s, e in both])) if both else None
    return out


# ------------------------------------------------------------------ Tables 2 and 3


def _uncovered(record: dict) -> list[str]:
    """States the demonstration never acts in (its policy there is a guess)."""
    return [STATES[x] for x in range(N_STATES) if x not in set(record["x"])]


def _policy_data(policy: np.ndarray, P: np.ndarray) -> dict:
    mask = physics_optimal_mask(P)
    return {"policy": policy_dict(policy), "non_optimal": non_optimal_states(policy, GAMMA),
            "non_optimal_physics_model": [STATES[x] for x, a in enumerate(policy) if not mask[x, int(a)]]}


def table2_physics(settings: PhysicsSettings, model: PhysicsModel, demos: dict) -> dict:
    """Method 4.2.1 (goal state reward, value iteration on the physics model) from physics
    demonstrations, each policy played on the robot.  The symbolic ``table2`` fields
    (``optimal``, ``suboptimal``, ``non_optimal``, ``paper``, ``solver``) plus ``world``,
    ``non_optimal_physics_model``, ``coverage``, ``demonstrations`` and ``robot``."""
    from lor_sim.lor.unknown_task import learn_goal_state

    data = {"world": "physics", "solver": "value-iteration", "non_optimal": {}, "non_optimal_physics_model": {},
            "coverage": {}, "uncovered": {}, "demonstrations": {}}
    for expert in EXPERTS:
        record = demos[f"table/{expert}"]
        task = learn_goal_state(as_demonstration(record, "states", expert), model.P, GAMMA)
        info = _policy_data(task.policy, model.P)
        data[expert] = info["policy"]
        data["non_optimal"][expert] = info["non_optimal"]
        data["non_optimal_physics_model"][expert] = info["non_optimal_physics_model"]
        data["uncovered"][expert] = _uncovered(record)
        data["coverage"][expert] = N_STATES - len(data["uncovered"][expert])
        data["demonstrations"][expert] = {"steps": len(record["x"]), "faults": record["faults"],
                                          "goal": STATES[task.goal]}
    data["paper"] = {c: dict(zip(STATES, v)) for c, v in PAPER_TABLE2.items()}
    return data


TABLE3_COLUMNS = {"optimal": ("optimal", "physics"), "suboptimal": ("suboptimal", "physics"),
                  "no-model": ("optimal", "estimated")}
"""Table 3's columns: (expert, model); ``physics`` = the physics-estimated model,
``estimated`` = the model estimated from the demonstration itself (the paper's "No Model")."""


def table3_physics(settings: PhysicsSettings, model: PhysicsModel, demos: dict) -> dict:
    """Method 4.2.2 (Bayesian IRL, PolicyWalk, MAP reward) from physics demonstrations,
    with the physics-estimated model or ("no-model") the demonstration's own; the
    symbolic ``table3`` fields plus ``world``, ``non_optimal``, ``non_optimal_physics_model``
    and ``robot``."""
    from lor_sim.lor.unknown_task import policy_agreement

    settings_data = {**BIRL_DEFAULTS, "n_steps": settings.birl_steps, "demo_steps": settings.table_demo_steps,
                     "gamma": GAMMA}
    data = {"world": "physics", "settings": settings_data, "details": {}, "coverage": {}, "uncovered": {},
            "non_optimal": {}, "non_optimal_physics_model": {}, "demonstrations": {}}
    for column, (expert, which) in TABLE3_COLUMNS.items():
        record = demos[f"table/{expert}"]
        x, a, y = (np.asarray(record[k]) for k in "xay")
        result = infer_reward(x, a, y, np.random.default_rng(settings.seed),
                              P=model.P if which == "physics" else None, n_steps=settings.birl_steps, gamma=GAMMA)
        info = _policy_data(result.map_policy, model.P)
        data[column] = info["policy"]
        data["non_optimal"][column] = info["non_optimal"]
        data["non_optimal_physics_model"][column] = info["non_optimal_physics_model"]
        data["details"][column] = {
            "log_likelihood": float(result.map_log_likelihood),
            "acceptance_rate": float(result.acceptance_rate),
            "demonstrated_actions_reproduced": list(policy_agreement(result.map_policy, x, a)),
            "non_optimal_states": info["non_optimal"],
            "reward": [float(v) for v in result.map_reward],
            "model": which,
        }
        data["uncovered"][column] = _uncovered(record)
        data["coverage"][column] = N_STATES - len(data["uncovered"][column])
        data["demonstrations"][column] = {"steps": len(record["x"]), "faults": record["faults"]}
    data["paper"] = {c: dict(zip(STATES, v)) for c, v in PAPER_TABLE3.items()}
    return data


def policies_of(table: dict, columns) -> dict[str, list[str]]:
    return {c: [table[c][s] for s in STATES] for c in columns}


def tables23_physics(settings: PhysicsSettings, model: PhysicsModel | None = None, demos: dict | None = None,
                     which: tuple[str, ...] = ("table2", "table3"), timings: Timings | None = None) -> dict:
    """Tables 2 and/or 3 on physics, every learnt policy and the optimal expert played on
    the robot in one batch of units; returns ``{"table2": data, "table3": data}``."""
    timings = Timings() if timings is None else timings
    model, demos = model_and_demos(settings, model, demos, timings, pool=False)
    out, policies = {}, {"expert": [ACTIONS[a] for a in optimal_policy(GAMMA)]}
    if "table2" in which:
        with timings.part("table2_learn"):
            out["table2"] = table2_physics(settings, model, demos)
        policies.update({f"table2/{c}": p for c, p in policies_of(out["table2"], EXPERTS).items()})
    if "table3" in which:
        with timings.part("table3_learn"):
            out["table3"] = table3_physics(settings, model, demos)
        policies.update({f"table3/{c}": p for c, p in policies_of(out["table3"], TABLE3_COLUMNS).items()})
    with timings.part("robot_games"):
        robot = evaluate_on_robot(policies, settings, "+".join(which))
    for name, data in out.items():
        data["model"] = model.summary()
        data["robot"] = {"expert": robot["expert"],
                         **{p.split("/", 1)[1]: s for p, s in robot.items() if p.startswith(name + "/")}}
        data["timings"] = dict(timings.seconds)
    return out
