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
``camera/table/<expert>``), checkpointed in ``partial_camera.json``.
"""

from __future__ import annotations

import tempfile
from functools import partial
from pathlib import Path

import numpy as np

from lor_sim.experiments.tables.physics import (
    DEMO_STREAM,
    EXPERTS,
    GAMMA,
    PhysicsSettings,
    _new_scene,
    _run_stage,
    run_model_table1,
    table2_physics,
    table3_physics,
    table_rows,
)
from lor_sim.game.rules import reward_vector

CAMERA_POOL = 4
PERCEPTION_FPS = 4.0


def _watch_unit(params: tuple, key: str) -> dict:
    """``camera/pool/<expert>/<i>`` or ``camera/table/<expert>``: replay, film, watch."""
    from lor_sim.experiments.perception.eval import _score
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
        scene, rng, steps = _new_scene(scene_ss, world), np.random.default_rng(policy_ss), demo_steps
    else:
        expert = parts[1]
        demo_seed = seed + TABLE_DEMO_SEED[expert]
        scene = _new_scene(np.random.SeedSequence([demo_seed, 0]), world)
        rng, steps = np.random.default_rng([demo_seed, 1]), table_demo_steps
    calibration, table = scene_view(camera, 640, 480)
    with tempfile.TemporaryDirectory() as folder:
        video = Path(folder) / "demo.mp4"
        filmed = film_episode(scene, expert_policy(expert, GAMMA), rng, steps, video, camera, 640, 480, fps, 23)
        result = watch_frames(read_frames(video), calibration, table, filmed["fps"])
    scored = _score(filmed, result)
    demo, account = demonstration_from_watch(result, "transitions")
    x, a, y = ([], [], []) if demo is None else (demo.x.tolist(), demo.a.tolist(), demo.y.tolist())
    hits = [i for i, v in enumerate(y) if v == 0]
    n = hits[-1] + 1 if hits else len(x)
    x, a, y = x[:n], a[:n], y[:n]
    return {"x": x, "a": a, "r": [float(reward_vector()[v]) for v in x], "y": y, "faults": len(filmed["faulted"]),
            "dropped": len(account["dropped"]), "frames": filmed["frames"],
            "states": _counts(scored["states"]), "actions": _counts(scored["actions"])}


def _counts(records: list[dict]) -> dict:
    n = len(records)
    correct = sum(r["seen"] == r["truth"] for r in records)
    unknown = sum(r["seen"] in ("unknown", "missed") for r in records)
    return {"n": n, "correct": correct, "unknown": unknown, "wrong": n - correct - unknown}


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
                 **settings.world_signature()}
    done = _run_stage(settings, keys, partial(_watch_unit, params), "camera", signature, "filming and watching")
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


def camera_markdown(table1: dict | None = None, tables: dict | None = None, truth_tables: dict | None = None) -> str:
    """Ground truth and camera side by side: Table 1 (``table1``) and whichever of Tables 2-3
    ``tables`` holds (``truth_tables``: the same tables from the ground truth)."""
    from lor_sim.game.labels import STATES
    from lor_sim.lor.registry import KNOWN_TASK_METHODS

    lines = []
    if table1 is not None:
        r = table1["recognition"]
        lines += [f"Table 1 on the physics model from {table1['pool']} demonstrations per expert, filmed at "
                  f"{table1['fps']:g} frames/s and watched ({r['states']['correct']}/{r['states']['n']} states and "
                  f"{r['actions']['correct']}/{r['actions']['n']} actions recognised, {r['dropped_steps']} steps "
                  "left out); ground truth: the same demonstrations as the abstraction reads them.", "",
                  "| | ground truth (optimal) | camera (optimal) | ground truth (suboptimal) | camera (suboptimal) |",
                  "|---|---|---|---|---|"]
        for m in KNOWN_TASK_METHODS:
            cells = []
            for e in EXPERTS:
                for rows in (table1["ground_truth_rows"], table1["rows"]):
                    c = rows[m][e]
                    cells.append(f"{100 * c['mean']:.1f} % [{100 * c['ci95'][0]:.1f}, {100 * c['ci95'][1]:.1f}]")
            lines.append(f"| {'Pure RL' if m == 'pure-rl' else 'Method ' + m} | " + " | ".join(cells) + " |")
    if tables is not None:
        r = tables["recognition"]
        lines += ["", f"Tables 2-3 from the two 300-step demonstrations filmed and watched "
                      f"({r['states']['correct']}/{r['states']['n']} states, {r['actions']['correct']}/"
                      f"{r['actions']['n']} actions recognised):", "",
                  "| policy | non-optimal states, ground truth | non-optimal states, camera | cells that differ |",
                  "|---|---|---|---|"]
        for name, columns in (("table2", EXPERTS), ("table3", ("optimal", "suboptimal", "no-model"))):
            if name not in tables:
                continue
            for c in columns:
                truth, cam = truth_tables[name], tables[name]
                differ = sum(truth[c][s] != cam[c][s] for s in STATES)
                lines.append(f"| {name} {c} | {len(truth['non_optimal'][c])} | {len(cam['non_optimal'][c])} | "
                             f"{differ} |")
    return "\n".join(lines)


__all__ = ["CAMERA_POOL", "PERCEPTION_FPS", "camera_demonstrations", "camera_markdown", "table1_camera",
           "tables23_camera"]
