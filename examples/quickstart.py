"""Start here: the paper's learners from Python, in the symbolic recycling game.

    python examples/quickstart.py            # about a second
    python examples/quickstart.py --robot    # also one demonstration played on the MuJoCo robot

Every ``lor-sim`` command is a function of ``lor_sim`` with keyword arguments named like its
options, returning the dict its ``--json`` writes (``.text`` holds what the command prints).
"""

from __future__ import annotations

import argparse

import lor_sim


def main(robot: bool = False, seed: int = 0) -> dict:
    # An expert demonstrates 100 steps of the game; every method learns from the same demonstration.
    demo = lor_sim.record_demo(expert="optimal", kind="transition-rewards", seed=seed, steps=100)
    print(f"demonstration: {len(demo['steps'])} steps, ending at {demo['steps'][-1]['y']}")

    results = {}
    for method in ("pure-rl", "4.1.1", "4.1.2", "4.1.3", "4.1.4", "4.2.1", "4.2.2"):
        learnt = lor_sim.learn(method=method, demo=demo, seed=seed, chain_steps=5000)
        results[method] = learnt
        goal = f"{100 * learnt['goal_fraction']:5.1f} % of 200 steps at the goal" if "goal_fraction" in learnt else ""
        print(f"{method:8s} non-optimal states: {len(learnt['non_optimal_states']):2d}  {goal}")

    # Table 1 with 100 runs per cell instead of the paper-sized 1000 (a second instead of a few).
    table1 = lor_sim.reproduce("table1", seeds=100, seed=seed)
    best = max(table1["rows"], key=lambda m: table1["rows"][m]["optimal"]["mean"])
    print(f"Table 1 (100 runs per cell): best method with an optimal demonstration is {best}, "
          f"{100 * table1['rows'][best]['optimal']['mean']:.1f} % at the goal")

    if robot:  # the same demonstration, played on the physics robot
        physics_demo = lor_sim.record_demo(world="physics", expert="optimal", kind="transitions", seed=seed,
                                           steps=10)
        birl = lor_sim.learn(method="4.2.2", demo=physics_demo, seed=seed, chain_steps=5000)
        print(f"robot demonstration of {len(physics_demo['steps'])} steps -> Method 4.2.2 policy with "
              f"{len(birl['non_optimal_states'])} non-optimal states")
    return {"methods": results, "table1": table1}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", action="store_true", help="also record a demonstration on the robot")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    options = parser.parse_args()
    main(robot=options.robot, seed=options.seed)
