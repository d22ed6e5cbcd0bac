"""Physics speed of the recycling scene, as ratios measured in one run.

* ``raw_steps_per_s``: bare ``mujoco.mj_step(model, data, substeps)`` calls replaying
  the same primitives' recorded commands (and sweeper positions) from the same
  start states -- the same physics with none of the loop's bookkeeping;
* ``raw_static_steps_per_s``: one ``mujoco.mj_step(model, data, nstep)`` call per
  start state with the robot holding its home pose (a lighter physics load: no
  moving contacts), and ``loop_ratio_vs_static`` against it;
* ``env_steps_per_s``: physics steps per second through ``RecyclingScene.execute``
  (the env's primitive loop: command rows, touch sensing, clearing, settling,
  fault checks, abstraction);
* ``loop_ratio``: env over raw (target >= 0.85);
* ``median_ms_per_primitive`` and ``real_time_factor`` (simulated over wall
  seconds, target >= 20) of those primitives, one core;
* ``randomized``: the same figures on the randomised robot with objects placed
  within +-20 mm (``RecyclingScene(jitter=0.02, randomize=True)``);
* ``tables``: the same figures on the robot's tables of 3 and 4 slots (a seeded sample of
  their state x action pairs, ``TABLE_PAIRS``), randomised at +-20 mm, where bodies sleep
  (the parked objects, and the objects in play at rest), with
  ``awake_median_ms_per_primitive`` and ``sleep_speedup``: the same pairs, interleaved, on
  the same table with every body awake (its parked objects held by a force, as on the
  paper's table), ``parked_median_ms_per_primitive``: with the parked objects alone asleep,
  and ``awake_same_outcomes`` / ``parked_same_outcomes``: how many ended in the same state; and
  ``build_s``: the median seconds to build and compile the scene of 2 to 6 slots in memory.

Run standalone: ``python scripts/bench_physics.py [--quick] [--json PATH]``.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np


TABLE_PAIRS = 96
"""State x action pairs timed on a table of 3 or 4 slots (a seeded sample; 18 with ``--quick``)."""


def run(quick: bool = False) -> dict:
    """The nominal figures, with the randomised robot's under ``randomized`` and the wider
    tables' under ``tables``."""
    out = measure(quick)
    out["randomized"] = measure(quick, jitter=0.02, randomize=True)
    out["tables"] = {str(n): measure(quick, jitter=0.02, randomize=True, slots=n) for n in (3, 4)}
    out["build_s"] = build_times()
    return out


def build_times(repeats: int = 3) -> dict:
    """Median seconds to build the scene of N slots with ``MjSpec`` and compile it, N = 2 .. 6."""
    from lor_sim.sim.build import scene_spec  # chooses the GL backend before MuJoCo

    out = {}
    for slots in range(2, 7):
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            scene_spec(slots).compile()
            times.append(time.perf_counter() - t0)
        out[str(slots)] = float(np.median(times))
    return out


def measure(quick: bool = False, jitter: float | None = None, randomize: bool = False, slots: int = 2) -> dict:
    from lor_sim.sim import RecyclingScene, scene_jitter  # chooses the GL backend before MuJoCo

    import mujoco

    jitter = scene_jitter(jitter)
    scene = RecyclingScene(seed=0, jitter=jitter, randomize=randomize, slots=slots)
    world, game = scene.world, scene.game
    model, data = world.model, world.data
    rng = np.random.default_rng(0)
    pairs = [(game.states[x], game.actions[a]) for x in game.non_empty_states for a in range(game.n_actions)]
    if quick or slots != 2:
        take = 18 if quick else min(TABLE_PAIRS, len(pairs))
        pairs = [pairs[i] for i in rng.choice(len(pairs), take, replace=False)]
    env_steps, env_wall, env_sim, per_primitive = 0, 0.0, 0.0, []
    raw_steps, raw_wall, replay_steps, replay_wall = 0, 0.0, 0, 0.0
    # a rail table's bodies sleep (parked, and at rest in play); the same table with every body awake,
    # and with the parked objects alone asleep, on the same pairs
    others = {mode: RecyclingScene(seed=0, jitter=jitter, randomize=randomize, slots=slots, sleep=mode)
              for mode in ("awake", "parked")} if scene.world.sleep != "awake" else {}
    other_times = {mode: [] for mode in others}
    other_same = {mode: 0 for mode in others}
    for label, action in pairs:  # interleaved, so load changes hit every mode alike
        seed = int(rng.integers(2**31))
        other_labels = {}
        for mode, other in others.items():
            other.seed(seed)
            other.arrange(label)
            t0 = time.perf_counter()
            other_labels[mode] = other.execute(action)
            other_times[mode].append(time.perf_counter() - t0)
        scene.seed(seed)
        scene.arrange(label)
        start = scene.get_state()
        t0_sim = data.time
        t0 = time.perf_counter()
        outcome = scene.execute(action)
        wall = time.perf_counter() - t0
        for mode, other_label in other_labels.items():
            other_same[mode] += outcome == other_label
        sim = data.time - t0_sim
        steps = int(round(sim / model.opt.timestep))
        env_wall += wall
        env_sim += sim
        env_steps += steps
        per_primitive.append(wall)
        scene.set_state(start)
        data.ctrl[:] = world.home_ctrl
        t0 = time.perf_counter()
        mujoco.mj_step(model, data, steps)
        raw_wall += time.perf_counter() - t0
        raw_steps += steps
        # the same trajectory again, recorded (untimed), then replayed with bare mj_step
        scene.set_state(start)
        rows = []
        scene.seed(0)
        scene.execute(action, callback=lambda physics: rows.append(
            (physics.data.ctrl.copy(), physics.data.mocap_pos.copy())))
        scene.set_state(start)
        substeps = world.substeps
        t0 = time.perf_counter()
        for ctrl, mocap in rows:
            data.ctrl[:] = ctrl
            data.mocap_pos[:] = mocap
            mujoco.mj_step(model, data, substeps)
        replay_wall += time.perf_counter() - t0
        replay_steps += substeps * len(rows)
    raw_rate, env_rate = raw_steps / raw_wall, env_steps / env_wall
    replay_rate = replay_steps / replay_wall
    asleep = {}
    for mode, times in other_times.items():
        asleep[f"{mode}_median_ms_per_primitive"] = 1000 * float(np.median(times))
        asleep[f"{mode}_same_outcomes"] = other_same[mode]
    if others:
        asleep["sleep_speedup"] = float(np.median(other_times["awake"]) / np.median(per_primitive))
    return {
        **asleep,
        "primitives": len(pairs),
        "raw_steps_per_s": replay_rate,
        "raw_static_steps_per_s": raw_rate,
        "env_steps_per_s": env_rate,
        "loop_ratio": env_rate / replay_rate,
        "loop_ratio_vs_static": env_rate / raw_rate,
        "median_ms_per_primitive": 1000 * float(np.median(per_primitive)),
        "median_sim_s_per_primitive": env_sim / len(pairs),
        "real_time_factor": env_sim / env_wall,
        "timestep": model.opt.timestep,
        "jitter_m": jitter,
        "randomize": randomize,
        "slots": slots,
        "mujoco_version": mujoco.__version__,
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args(argv)
    result = run(quick=args.quick)
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        with open(args.json, "w") as stream:
            stream.write(text + "\n")


if __name__ == "__main__":
    main()
