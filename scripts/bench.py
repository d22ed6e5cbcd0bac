#!/usr/bin/env python3
"""lor_sim benchmarks: every speed figure as a ratio against a baseline measured in the same run.

    python scripts/bench.py [--quick] [--json PATH] [--markdown PATH] [--only NAME ...]

Sections (each also runnable alone from its own script):

* ``table1``   -- ``reproduce table1`` with 1000 seeds x 10 cells, vectorised, against a
  plain per-seed loop (``q_learning_reference``) timed on a subset and scaled;
* ``birl``     -- PolicyWalk steps/s against re-solving the MDP at every step, over a
  state-action reward ``r(x, a)`` against the state reward, and at 2-5 slots against the
  cached-operator walk;
* ``sparse``   -- value iteration on the sparse model against the dense one at 4 and 5 slots, alone at
  6 (4 096 states); Q-learning on it;
* ``game``     -- Table 1 at four slots (1000 runs per cell) against the paper's in the same run, and
  ``learn --method 4.2.2`` on a four-slot demonstration against a two-slot one (fresh processes);
* ``physics``  -- the env's primitive loop against raw ``mujoco.mj_step`` on the same model,
  ms per primitive;
* ``render``   -- frames/s of the real scene (its ``front`` camera, the demo's 1024 shadow
  map) at 640x480 with and without shadows, and MP4 encode rate;
* ``demo``     -- ``lor-sim demo`` run as a user runs it (a fresh process, a temporary
  ``--out``), its wall time and its split into physics, rendering and encoding (from the
  ``timings`` of its JSON report);
* ``compare``  -- ``lor-sim compare`` (Table 4, symbolic) and ``lor-sim demo --compare``
  (physics, with the grid video) in fresh processes, their wall times and the video's split.
* ``solvers``  -- ``lor_sim.value_iteration`` against pymdptoolbox's ``PolicyIteration`` on
  random MDPs of 5-60 states, same answers checked (the ``bench`` extra);
* ``scale``    -- the runner's units on the local and the Ray executor with 1 and 2 workers,
  throughput as ratios, Ray's start-up apart; per-unit costs of the physics Table 1 and
  the sizing of Table 1 at 1000 runs per cell (the ``ray`` extra);
* ``perception`` -- ``watch`` on a 25 frames/s demonstration video against decoding the same
  video alone, its real-time factor, and one ``perception-eval`` episode's seconds per
  primitive projected to 500.
* ``irl``      -- Method 4.2.2 beside maximum causal entropy IRL (the ``peer`` extra) on the same
  demonstrations of four tasks, quality and wall time, and PolicyWalk steps/s at Taxi's size;
* ``studio``   -- ``lor-sim studio`` in headless Chromium: page ready against a plain command's
  start, key-to-primitive latency, the camera frames per second the page shows while the
  robot moves, the physics' real-time factor and its headroom against the same primitives
  unpaced (the ``browser`` extra and the system's Chromium).

Timings are wall-clock on whatever machine runs this (core count, mujoco version and the
GL renderer are recorded).  The JSON holds every section's figures; a Markdown table of
the headline figures is printed (and written with ``--markdown PATH``) for the README.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))


def _load(name: str):
    path = HERE / f"{name}.py"
    if not path.exists():
        return None
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def bench_table1(quick: bool = False) -> dict:
    """Vectorised Table 1 against the plain per-seed loop of the same runs."""
    from lor_sim.experiments.tables.table1 import (
        demonstrations,
        run_known_task,
        run_streams,
    )
    from lor_sim.game import EMPTY_INDEX, reward_vector, transition_matrix
    from lor_sim.lor.initial_q import initial_q_batch
    from lor_sim.lor.registry import KNOWN_TASK_METHODS, REGISTRY
    from lor_sim.mdp.qlearning import QLearningConfig, q_learning_reference

    seeds = 200 if quick else 1000
    run_known_task(seeds=20)  # warm-up
    t0 = time.perf_counter()
    results = run_known_task(seeds=seeds, seed=0)
    vectorised = time.perf_counter() - t0

    # Baseline: the same runs one seed at a time, each with the scalar loop.
    loop_seeds = 50 if quick else 100
    P, r = transition_matrix(), reward_vector()
    config = QLearningConfig()
    t0 = time.perf_counter()
    for run in range(loop_seeds):
        streams = run_streams(0, range(run, run + 1), 200, 100)
        for expert in ("optimal", "suboptimal"):
            demos = demonstrations(expert, streams, config.gamma, 0.3)
            for method in KNOWN_TASK_METHODS:
                if REGISTRY[method].demo_kind is None:
                    Q0 = np.zeros((16, 6))
                else:
                    Q0 = initial_q_batch(method, demos.x, demos.a, demos.r, demos.y, demos.mask, P, r, config)[0]
                q_learning_reference(P, r, Q0, streams.learn_starts[0], streams.learn_uniforms[0], config, EMPTY_INDEX)
    loop = (time.perf_counter() - t0) * seeds / loop_seeds
    return {
        "seeds": seeds,
        "cells": 10,
        "vectorised_s": vectorised,
        "per_seed_loop_s_scaled": loop,
        "per_seed_loop_measured_seeds": loop_seeds,
        "speedup": loop / vectorised,
        "target": "1000 seeds x 10 cells in < 10 s on one core",
        "check": results.seeds == seeds,
    }


def bench_render(quick: bool = False) -> dict:
    """Render speed on the real scene, with and without shadows, at 640x480."""
    from lor_sim.sim import RecyclingScene  # chooses the GL backend before MuJoCo

    module = _load("bench_render")
    scene = RecyclingScene(seed=0)
    return module.run(model=scene.physics, width=640, height=480, camera="front",
                      n_frames=15 if quick else 60, shadow_size=1024)


def _timed_command(args: list[str]) -> float:
    """Seconds ``lor-sim ARGS`` takes in a fresh process (its last error line if it fails)."""
    import subprocess

    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "lor_sim.cli", *args], capture_output=True, text=True, cwd=HERE.parent)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"lor-sim {args[0]} exited {done.returncode}: {done.stderr.strip().splitlines()[-1:]}")
    return wall


def bench_demo(quick: bool = False) -> dict:
    """``lor-sim demo`` in a fresh process with a temporary ``--out``; its timings split."""
    import tempfile

    games = 1 if quick else 3
    with tempfile.TemporaryDirectory() as folder:
        wall = _timed_command(["demo", "--out", folder, "--games", str(games)])
        report = json.loads((Path(folder) / "demo.json").read_text())
    t = report["timings"]
    inside = t["wall_s"]
    return {
        "games": games,
        "command_wall_s": wall,
        "demo_wall_s": inside,
        "startup_s": wall - inside,
        "physics_and_rest_s": t["physics_and_rest_s"],
        "render_s": t["render_s"],
        "encode_s": t["encode_s"],
        "learn_s": t["learn_s"],
        "frames": t["frames"],
        "physics_share": t["physics_and_rest_s"] / inside,
        "render_share": t["render_s"] / inside,
        "encode_share": t["encode_s"] / inside,
        "faults": len(report["faults"]),
        "learnt_policy_optimal": report["learnt_policy_optimal"],
    }


def bench_compare(quick: bool = False) -> dict:
    """``lor-sim compare`` (symbolic Table 4) and ``lor-sim demo --compare`` (the grid video)."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        seeds = ["--seeds", "3"] if quick else []
        compare_wall = _timed_command(["compare", *seeds, "--json", str(Path(folder) / "out.json")])
        table = json.loads((Path(folder) / "out.json").read_text())
        out = {"compare_command_wall_s": compare_wall, "compare_wall_s": table["wall_s"], "compare_seeds": table["seeds"],
               "compare_target_s": 30.0}
        if not quick:
            video_wall = _timed_command(["demo", "--compare", "--out", folder])
            report = json.loads((Path(folder) / "compare.json").read_text())
            v = report["video"]
            out.update(demo_compare_command_wall_s=video_wall, demo_compare_wall_s=report["wall_s"],
                       video_wall_s=v["timings"]["wall_s"], video_render_s=v["timings"]["render_s"],
                       video_frames=v["frames"], video_tiles=len(v["tiles"]), demo_compare_target_s=180.0)
    return out


SECTIONS = {"table1": bench_table1, "render": bench_render, "demo": bench_demo, "compare": bench_compare}


def run_sections(names: list[str], quick: bool) -> dict:
    out: dict = {}
    for name in names:
        t0 = time.perf_counter()
        try:
            if name in SECTIONS:
                out[name] = SECTIONS[name](quick)
            else:
                module = _load(f"bench_{name}")
                if module is None:
                    out[name] = {"skipped": f"scripts/bench_{name}.py not present"}
                    continue
                out[name] = module.run(quick=quick)
        except Exception as err:  # a broken section must not hide the others
            out[name] = {"error": f"{type(err).__name__}: {err}"}
        out[name]["section_wall_s"] = time.perf_counter() - t0
        print(f"{name}: {json.dumps(out[name], default=float)}", flush=True)
    return out


def machine() -> dict:
    info = {"cores": os.cpu_count(), "usable_cores": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
            else os.cpu_count(), "python": platform.python_version(), "numpy": np.__version__,
            "platform": platform.platform()}
    try:
        import mujoco

        info["mujoco"] = mujoco.__version__
    except ImportError:
        info["mujoco"] = None
    return info


def _fmt(value, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}g}"


def markdown_table(results: dict) -> str:
    """The headline figures as the README's Markdown table (sections that ran)."""
    m, sec = results["machine"], results["sections"]
    rows = []
    t1 = sec.get("table1", {})
    if "speedup" in t1:
        rows.append((f"Table 1, {t1['seeds']} seeds x {t1['cells']} cells", f"{t1['vectorised_s']:.2f} s vectorised",
                     f"{t1['per_seed_loop_s_scaled']:.1f} s per-seed loop", f"x{t1['speedup']:.0f}"))
    birl = sec.get("birl", {})
    if "steps_per_s" in birl:
        rows.append((f"PolicyWalk, {birl['policywalk_steps']} steps", f"{birl['steps_per_s']:.0f} steps/s",
                     f"{birl['policywalk_steps'] / birl['resolve_seconds']:.0f} steps/s re-solving",
                     f"x{birl['speedup_vs_resolve']:.1f}"))
    if "state_action_steps_per_s" in birl:
        rows.append((f"PolicyWalk over r(x, a), {birl['policywalk_steps']} steps",
                     f"{birl['state_action_steps_per_s']:.0f} steps/s", f"{birl['steps_per_s']:.0f} steps/s over r(x)",
                     f"{birl['state_action_ratio']:.2f}"))
    for row in birl.get("scaling", []):
        old = "skipped (hours)" if row["old_steps_per_s"] is None else \
            f"{row['old_steps_per_s']:.1f} steps/s cached-operator walk (first {row['old_steps']} steps)"
        rows.append((f"PolicyWalk, {row['slots']} slots ({row['states']} states), {row['steps']} steps",
                     f"{row['steps_per_s']:.0f} steps/s", old, "-" if row["ratio"] is None else f"x{row['ratio']:.0f}"))
    sp = sec.get("sparse", {})
    for name, vi in sp.get("value_iteration", {}).items():
        rows.append((f"value iteration, {vi['states']} states", f"{vi['sparse_s'] * 1e3:.1f} ms sparse",
                     "-" if "dense_s" not in vi else f"{vi['dense_s'] * 1e3:.1f} ms dense",
                     "-" if "speedup" not in vi else f"x{vi['speedup']:.1f}"))
    gm = sec.get("game", {})
    if "table1_4_slots_s" in gm:
        rows.append((f"Table 1, 4 slots (256 states, 3200 steps), {gm['table1_runs_per_cell']} runs x 10 cells",
                     f"{gm['table1_4_slots_s']:.1f} s one core", f"{gm['table1_2_slots_s']:.1f} s, 2 slots",
                     f"{gm['table1_4_over_2']:.0f}x"))
        rows.append(("`learn --method 4.2.2`, 4-slot demonstration (1600 steps)",
                     f"{gm['learn_4.2.2_4_slots_s']:.1f} s", f"{gm['learn_4.2.2_2_slots_s']:.1f} s, 2 slots (100)",
                     f"{gm['learn_4.2.2_4_over_2']:.1f}x"))
    if "reproduce_scaling_default_s" in gm:
        rows.append(("`reproduce scaling` (defaults: 1-5 slots)", f"{gm['reproduce_scaling_default_s']:.0f} s",
                     "target 900 s", "-"))
    ph = sec.get("physics", {})
    for randomised, world in ((False, ph), (True, ph.get("randomized", {}))):
        if "loop_ratio" in world:
            prefix = f"randomised, +-{1000 * world['jitter_m']:g} mm: " if randomised else ""
            rows.append((f"{prefix or 'physics '}env vs raw `mj_step`", f"{world['env_steps_per_s']:.0f} steps/s",
                         f"{world['raw_steps_per_s']:.0f} steps/s", f"{world['loop_ratio']:.2f}"))
            rows.append((f"{prefix}ms per primitive (median)", f"{world['median_ms_per_primitive']:.1f} ms",
                         f"{world['median_sim_s_per_primitive']:.2f} s simulated",
                         f"{world['real_time_factor']:.0f}x real time"))
    for slots, world in ph.get("tables", {}).items():
        rows.append((f"{slots} slots (rail), randomised, +-20 mm: env vs raw `mj_step`",
                     f"{world['env_steps_per_s']:.0f} steps/s", f"{world['raw_steps_per_s']:.0f} steps/s",
                     f"{world['loop_ratio']:.2f}"))
        rows.append((f"{slots} slots: ms per primitive (median of {world['primitives']})",
                     f"{world['median_ms_per_primitive']:.1f} ms", f"{world['median_sim_s_per_primitive']:.2f} s simulated",
                     f"{world['real_time_factor']:.0f}x real time"))
        if "sleep_speedup" in world:
            rows.append((f"{slots} slots: bodies at rest asleep against every body awake (same pairs)",
                         f"{world['median_ms_per_primitive']:.1f} ms",
                         f"{world['awake_median_ms_per_primitive']:.1f} ms awake, "
                         f"{world['parked_median_ms_per_primitive']:.1f} ms parked ones alone asleep; "
                         f"{world['awake_same_outcomes']} / {world['parked_same_outcomes']} of {world['primitives']} "
                         "same outcome", f"{world['sleep_speedup']:.2f}x"))
    if "build_s" in ph:
        rows.append(("build and compile the scene (`MjSpec`), 2 / 5 / 6 slots",
                     f"{1000 * ph['build_s']['5']:.0f} ms (5 slots)",
                     f"{1000 * ph['build_s']['2']:.0f} ms (2), {1000 * ph['build_s']['6']:.0f} ms (6)", "target 1 s"))
    rd = sec.get("render", {})
    if "render_fps_shadows" in rd:
        rows.append((f"render {rd['width']}x{rd['height']}, shadows", f"{rd['render_fps_shadows']:.1f} fps",
                     f"{rd['render_fps_no_shadows']:.1f} fps without",
                     f"{rd['render_fps_shadows'] / rd['render_fps_no_shadows']:.2f}"))
        rows.append(("MP4 encode", f"{rd['encode_fps']:.0f} fps", "-", "-"))
    so = sec.get("solvers", {})
    if "speedup_vs_peer" in so:
        t = so["seconds"]
        rows.append((f"`value_iteration`, {so['mdps']} random MDPs of {so['states'][0]}-{so['states'][1]} states",
                     f"{t['lor_sim_value_iteration'] * 1e3:.1f} ms ({so['same_answer']}/{so['mdps']} same answer)",
                     f"{t['peer_policy_iteration'] * 1e3:.1f} ms pymdptoolbox PolicyIteration",
                     f"x{so['speedup_vs_peer']:.1f}"))
    sc = sec.get("scale", {})
    if "throughput_vs_local_2" in sc:
        runs = sc["runs"]
        rows.append((f"Ray, 2 workers ({sc['units']} units of {sc['rollouts_per_unit']} primitives)",
                     f"{runs['ray_2']['units_per_s']:.2f} units/s (start-up {runs['ray_2']['startup_s']:.1f} s)",
                     f"{runs['local_2']['units_per_s']:.2f} units/s local processes",
                     f"{sc['throughput_vs_local_2']['ray_2']:.2f}"))
        rows.append(("1 -> 2 workers", f"Ray x{sc['speedup_2_workers']['ray']:.2f}",
                     f"local x{sc['speedup_2_workers']['local']:.2f}", "-"))
    dm = sec.get("demo", {})
    if "demo_wall_s" in dm:
        rows.append((f"`lor-sim demo` ({dm['games']} + {dm['games']} games, {dm['frames']} frames)",
                     f"{dm['command_wall_s']:.1f} s", f"physics {dm['physics_share']:.0%}, render "
                     f"{dm['render_share']:.0%}, encode {dm['encode_share']:.0%}", "-"))
    pe = sec.get("perception", {})
    if "watch_fps" in pe:
        rows.append((f"`watch`, {pe['video_frames']} frames of a 25 fps 640x480 video", f"{pe['watch_fps']:.0f} frames/s",
                     f"{pe['decode_fps']:.0f} frames/s decoding alone", f"{pe['watch_vs_decode']:.2f} "
                     f"({pe['real_time_factor']:.0f}x real time)"))
        for slots, wide in pe.get("tables", {}).items():
            rows.append((f"`watch --slots {slots}`, {wide['video_frames']} frames (rail)", f"{wide['watch_fps']:.0f} "
                         "frames/s", f"{wide['decode_fps']:.0f} frames/s decoding alone",
                         f"{wide['watch_vs_decode']:.2f} ({wide['real_time_factor']:.0f}x real time)"))
        rows.append((f"`perception-eval`, per primitive at {pe['eval_fps']:g} frames/s",
                     f"{pe['eval_s_per_primitive']:.2f} s", f"rendering {pe['eval_render_share']:.0%}",
                     f"{pe['eval_projected_500_s']:.0f} s per 500"))
    st = sec.get("studio", {})
    if "page_ready_s" in st:
        rows.append(("`lor-sim studio`: page ready (first camera frame shown)", f"{st['page_ready_s']:.1f} s",
                     f"`lor-sim methods` {st['baseline_command_s']:.1f} s", f"{st['ready_vs_command']:.1f}"))
        rows.append(("studio: key to primitive start (median, max; idle robot)",
                     f"{st['key_to_start_ms_median']:.0f} ms, {st['key_to_start_ms_max']:.0f} ms",
                     "one control step 20 ms", f"{st['key_to_start_ms_median'] / 20:.2f}"))
        rows.append((f"studio: camera frames/s shown while the robot moves (median, min of {st['primitives']})",
                     f"{st['view_fps_median']:.0f}, {st['view_fps_min']:.0f}",
                     f"stream {st['stream_fps_nominal']:.0f} frames/s", f"{st['view_vs_nominal']:.2f}"))
        rows.append((f"studio: physics real-time factor over {st['primitives']} primitives "
                     f"({st['late_steps']} of {st['control_steps']} steps late)", f"{st['real_time_factor']:.3f}",
                     f"unpaced {st['sim_s'] / st['unpaced_s']:.0f}x real time", f"headroom x{st['headroom']:.0f}"))
        dl = st.get("download")
        if dl:
            rows.append((f"studio: while another client downloads a {dl['file_mb']} MB video from /files "
                         f"({dl['mb_per_s']:.0f} MB/s): frames/s shown (median, min), key to start (median, max)",
                         f"{dl['view_fps_median']:.0f}, {dl['view_fps_min']:.0f}; "
                         f"{dl['key_to_start_ms_median']:.0f} ms, {dl['key_to_start_ms_max']:.0f} ms",
                         f"no download: {st['view_fps_median']:.0f} frames/s, {st['key_to_start_ms_median']:.0f} ms",
                         f"{dl['view_fps_vs_quiet']:.2f}"))
    cp = sec.get("compare", {})
    if "compare_command_wall_s" in cp:
        rows.append((f"`lor-sim compare` (Table 4, {cp['compare_seeds']} runs per row)",
                     f"{cp['compare_command_wall_s']:.1f} s", "target 30 s", "-"))
    if "demo_compare_command_wall_s" in cp:
        rows.append((f"`lor-sim demo --compare` ({cp['video_tiles']} tiles, {cp['video_frames']} frames)",
                     f"{cp['demo_compare_command_wall_s']:.1f} s",
                     f"video {cp['video_wall_s']:.0f} s, of which render {cp['video_render_s']:.0f} s", "target 180 s"))
    for name, value in sec.items():
        if "error" in value or "skipped" in value:
            rows.append((name, value.get("error") or value.get("skipped"), "-", "-"))
    gl = rd.get("gl_renderer") or rd.get("backend") or "?"
    lines = [f"Measured with `python scripts/bench.py` on {m['cores']} cores, mujoco {m['mujoco']}, "
             f"Python {m['python']}, GL: {gl}.", "",
             "| figure | measured | baseline (same run) | ratio |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", metavar="PATH")
    parser.add_argument("--markdown", metavar="PATH", help="also write the Markdown table here")
    parser.add_argument("--quick", action="store_true", help="smaller sizes, for a smoke run")
    parser.add_argument("--only", nargs="+",
                        default=["table1", "birl", "sparse", "game", "physics", "render", "demo", "compare", "solvers",
                                 "scale", "perception", "studio", "irl"],
                        help="sections to run (default: all)")
    args = parser.parse_args(argv)
    from lor_sim.io import atomic_write_json, atomic_write_text, check_writable
    from lor_sim.render.backend import select_gl_backend

    try:
        select_gl_backend()  # before anything imports mujoco (machine() does)
    except Exception:  # no GL here: the render and demo sections will say why
        pass

    for path in (args.json, args.markdown):
        if path:
            check_writable(path)
    results = {"machine": machine(), "quick": args.quick, "sections": run_sections(args.only, args.quick)}
    table = markdown_table(results)
    print("\n" + table)
    if args.json:
        atomic_write_json(args.json, json.loads(json.dumps(results, default=float)))
        print(f"wrote {args.json}")
    if args.markdown:
        atomic_write_text(args.markdown, table + "\n")
        print(f"wrote {args.markdown}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
