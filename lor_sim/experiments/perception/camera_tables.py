"""``reproduce --world physics --perception camera``: the tables learnt from what the camera saw.

The physics tables (:mod:`lor_sim.experiments.tables.physics`) learn from the
demonstrations as the physics abstraction reads them (ground truth).  With the camera,
each of those demonstrations is played again on the robot from the same seeds, in the same
world (jitter, randomisation) -- the same primitives, the same outcomes -- filmed by the
scene camera (with a randomised world, in the scene's own viewing conditions) at
``perception_fps`` frames per second, and watched (:mod:`lor_sim.perception.watch`); the methods then learn from the
watched demonstration (transitions, unknown steps left out, cut after its last visit to
the empty table, rewards ``r(x)`` of the known task where Method 4.1.4 needs them).

Filming is the cost (about ``steps x 2.7 s x perception_fps`` frames per demonstration),
so Table 1's camera column watches a pool of ``camera_pool`` demonstrations per expert
(run ``i`` learns from camera demonstration ``i mod camera_pool``), and compares with the
same model-based runs on the same pool's ground truth; Tables 2-3 watch their two
300-step demonstrations.  Every filmed demonstration is one unit of
:func:`lor_sim.experiments.core.runner.run_units` (keys ``camera/pool/<expert>/<i>``,
``camera/table/<expert>``), checkpointed in ``camera.partial.json``.  The tables come out as
Markdown by :func:`lor_sim.experiments.reports.physics.camera_markdown`.
"""

from __future__ import annotations

import tempfile
from functools import partial
from pathlib import Path

import numpy as np

from lor_sim.experiments.tables.physics import DEMO_STREAM, PhysicsSettings, run_model_table1, run_stage, table_rows
from lor_sim.experiments.tables.physics_policies import table2_physics, table3_physics
from lor_sim.game.rules import GAMMA, reward_vector
from lor_sim.lor.experts import EXPERTS


def _watch_unit(params: tuple, key: str) -> dict:
    """``camera/pool/<expert>/<i>`` or ``camera/table/<expert>``: replay, film, watch."""
    from lor_sim.experiments.perception.scoring import counts, score
    from lor_sim.experiments.episodes.truth import film_episode
    from lor_sim.experiments.core.paper import TABLE_DEMO_SEED
    from lor_sim.experiments.perception.watching import demonstration_from_watch, scene_view
    from lor_sim.lor.experts import expert_policy
    from lor_sim.perception.frames import read_frames
    from lor_sim.perception.watch import watch_frames

    seed, demo_steps, table_demo_steps, fps, camera, world = params
    parts = key.split("/")[1:]
    if parts[0] == "pool":
        expert, run = parts[1], int(parts[2])
        scene_ss, policy_ss = np.random.SeedSequence([seed, run, DEMO_STREAM]).spawn(2)
        scene, rng, steps = world.scene(scene_ss), np.random.default_rng(policy_ss), demo_steps
    else:
        expert = parts[1]
        demo_seed = seed + TABLE_DEMO_SEED[expert]
        scene = world.scene(np.random.SeedSequence([demo_seed, 0]))
        rng, steps = np.random.default_rng([demo_seed, 1]), table_demo_steps
    calibration, table = scene_view(camera, 640, 480)
    with tempfile.TemporaryDirectory() as folder:
        video = Path(folder) / "demo.mp4"
        filmed = film_episode(scene, expert_policy(expert, GAMMA), rng, steps, video, camera, 640, 480, fps, 23)
        result = watch_frames(read_frames(video), calibration, table, filmed["fps"])
    scored = score(filmed, result)
    demo, account = demonstration_from_watch(result, "transitions")
    x, a, y = ([], [], []) if demo is None else (demo.x.tolist(), demo.a.tolist(), demo.y.tolist())
    hits = [i for i, v in enumerate(y) if v == 0]
    n = hits[-1] + 1 if hits else len(x)
    x, a, y = x[:n], a[:n], y[:n]
    return {"x": x, "a": a, "r": [float(reward_vector()[v]) for v in x], "y": y, "faults": len(filmed["faulted"]),
            "dropped": len(account["dropped"]), "frames": filmed["frames"],
            "states": counts(scored["states"]), "actions": counts(scored["actions"])}


def camera_demonstrations(settings: PhysicsSettings, pool: bool = True, tables: bool = True) -> dict[str, dict]:
    """Watched demonstrations keyed ``pool/<expert>/<i>`` (``i < camera_pool``) and ``table/<expert>``."""
    keys = []
    if pool:
        keys += [f"camera/pool/{e}/{i}" for e in EXPERTS for i in range(settings.camera_pool)]
    if tables:
        keys += [f"camera/table/{e}" for e in EXPERTS]
    params = (settings.seed, settings.demo_steps, settings.table_demo_steps, settings.perception_fps, settings.camera,
              settings.world)
    signature = {"stage": "camera-demonstrations", "params": list(params[:-1]),  # the world: in its own signature
                 **settings.world.signature()}
    done = run_stage(settings, keys, partial(_watch_unit, params), "camera", signature, "filming and watching")
    return {k.split("/", 1)[1]: v for k, v in done.items()}


def recognition_summary(watched: dict[str, dict]) -> dict:
    out = {}
    for name in ("states", "actions"):
        total = {k: sum(w[name][k] for w in watched.values()) for k in ("n", "correct", "unknown", "wrong")}
        total["accuracy"] = total["correct"] / total["n"] if total["n"] else None
        out[name] = total
    out["dropped_steps"] = sum(w["dropped"] for w in watched.values())
    out["frames"] = sum(w["frames"] for w in watched.values())
    return out


def table1_camera(settings: PhysicsSettings, P: np.ndarray, truth_demos: dict, watched: dict) -> dict:
    """Table 1 on the physics model from the camera pool, and from the same pool's ground truth."""
    pool = {e: [watched[f"pool/{e}/{i}"] for i in range(settings.camera_pool)] for e in EXPERTS}
    truth = {e: [truth_demos[f"pool/{e}/{i}"] for i in range(settings.camera_pool)] for e in EXPERTS}
    camera = run_model_table1(settings, P, pool)
    same_pool = run_model_table1(settings, P, truth)
    return {"pool": settings.camera_pool, "fps": settings.perception_fps, "rows": table_rows(camera),
            "ground_truth_rows": table_rows(same_pool),
            "recognition": recognition_summary({k: v for k, v in watched.items() if k.startswith("pool/")})}


def tables23_camera(settings: PhysicsSettings, model, watched: dict) -> dict:
    """Tables 2 and 3 from the watched 300-step demonstrations (no robot games)."""
    demos = {k: v for k, v in watched.items() if k.startswith("table/")}
    return {"table2": table2_physics(settings, model, demos), "table3": table3_physics(settings, model, demos),
            "recognition": recognition_summary(demos)}


__all__ = ["camera_demonstrations", "recognition_summary", "table1_camera", "tables23_camera"]
