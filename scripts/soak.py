#!/usr/bin/env python3
"""Soak run: thousands of primitives on the physics robot, filmed, checked after every one.

    python scripts/soak.py [--primitives N] [--frames-per-minute F] [--seed S] [--jitter M] [--randomize]
                           [--json PATH]
    python scripts/soak.py --interrupts [--json PATH]     # Ctrl-C while workers start and run
    python scripts/soak.py --studio [--primitives N] [--fuzz M] [--json PATH]
                                                          # the studio: two tabs, a script, a fuzzer

The robot plays the recycling game with an epsilon-greedy expert (the optimal
action, else with probability ``--epsilon`` a uniformly random one, so every
primitive and every restart is exercised) for ``N`` primitives (default 2000), while
an :class:`~lor_sim.render.camera.OffscreenRenderer` (640x480, shadows) draws frames
of the running physics at ``F`` frames per minute of wall time or more (default
200): a frame is drawn at the next control step whenever the count falls behind
``F`` x the minutes elapsed.

After every primitive it checks that

* the primitive raised no :class:`~lor_sim.sim.faults.PhysicsFault` (a divergence,
  a MuJoCo warning, an unreadable end state);
* no MuJoCo warning counter (``data.warning``) rose at any control step -- read
  directly in the control-step callback, so MuJoCo's silent auto-reset (which sets
  ``mjWARN_BADQACC``) cannot pass unnoticed;
* the abstract state read back off the physics is one of the 16 labels and equals
  the one the primitive returned;
* ``qpos``, ``qvel`` and ``qacc`` are finite;
* every object is parked (at its park position, at rest) or in play inside the
  world's bounds, on the table or in the container;

* the outcome is the game's rule (``lor_sim.game.rules.outcome``, used here for
  comparison only): a physics outcome that disagrees with the game is a failure,
  listed with its start, action and result;

and records the resident memory (``/proc/self/statm``).  As ``play`` does, it
restarts a game not cleared in ``--max-game-steps`` primitives (default 20): such a
*stuck* game (the robot repeating a primitive that no longer works) fails the soak.
Objects are placed with ``--jitter`` (default the scene's, 6 mm) and, with
``--randomize``, every game draws its own masses, frictions, sizes and actuator
gains.  After a warm-up
(``--warmup``, default 10 % of the primitives, at least 20) it fits a line to the
memory against the primitive count: the slope, in MB per 1000 primitives, must stay
below ``--max-slope`` (default 2.0 MB / 1000 primitives; allocator noise on a 2000-
primitive run is a few tenths of that).

Prints a summary (and with ``--json`` writes it); exits 1 on any violation, on a
stuck game, on a frame rate below ``F`` or on memory growth above the threshold, 0
otherwise.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

DEFAULT_PRIMITIVES = 2000
DEFAULT_FRAMES_PER_MINUTE = 200.0
DEFAULT_MAX_SLOPE_MB = 2.0
"""MB per 1000 primitives of resident-memory growth tolerated after the warm-up."""
PARK_TOLERANCE = 1e-3
"""Metres a parked object may drift from its park position."""
MAX_VIOLATIONS_KEPT = 20
MAX_GAME_STEPS = 20


def resident_mb() -> float:
    """Resident set size of this process in MB (``/proc/self/statm``; peak RSS elsewhere)."""
    try:
        with open("/proc/self/statm") as handle:
            pages = int(handle.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # kB on Linux, bytes on macOS
        return peak / (2**20 if sys.platform == "darwin" else 2**10)


def memory_slope(rss_mb: list[float], warmup: int) -> float:
    """Least-squares slope of memory against primitive count after ``warmup``, MB / 1000."""
    samples = np.asarray(rss_mb[warmup:], dtype=float)
    if len(samples) < 3:
        return 0.0
    return float(np.polyfit(np.arange(len(samples)), samples, 1)[0] * 1000)


def object_problems(world) -> list[str]:
    """What is wrong with where the objects are (empty when all is well)."""
    from lor_sim.sim.faults import WORLD_BOUNDS
    from lor_sim.sim.table_physics import OBJECT_BODIES

    problems = []
    data = world.data
    floor = world.table_top_z - 0.05
    for index, (name, body) in enumerate(zip(OBJECT_BODIES, world.body_ids)):
        p = data.xpos[body]
        if world.parked[name]:
            drift = float(np.max(np.abs(p - world.park_positions[name])))
            speed = float(np.max(np.abs(data.qvel[world.dof_adr[index]:world.dof_adr[index] + 6])))
            if drift > PARK_TOLERANCE or speed > 1e-6:
                problems.append(f"parked {name} drifted {drift:.3g} m (speed {speed:.3g})")
            continue
        if np.any(p < WORLD_BOUNDS[0]) or np.any(p > WORLD_BOUNDS[1]):
            problems.append(f"{name} left the world at {np.round(p, 3).tolist()}")
        in_container = np.all(np.abs(p - world.container) <= world.container_half + 0.02)
        if p[2] < floor and not in_container:
            problems.append(f"{name} in play below the table at {np.round(p, 3).tolist()}")
    return problems


class _Film:
    """Control-step callback: draws frames at the asked rate and watches ``data.warning``."""

    def __init__(self, renderer, frames_per_minute: float, start: float):
        self.renderer = renderer
        self.per_second = frames_per_minute / 60.0
        self.start = start
        self.frames = 0
        self.render_s = 0.0
        self.blank_frames = 0
        self.warnings: list[str] = []

    def __call__(self, physics) -> None:
        counts = physics.data.ptr.warning.number
        if counts.any():
            from lor_sim.sim.faults import WARNING_NAMES

            self.warnings.append(", ".join(f"{WARNING_NAMES[i]} x{counts[i]}" for i in np.flatnonzero(counts)))
        if self.renderer is None:
            return
        now = time.perf_counter()
        if self.frames <= (now - self.start) * self.per_second:
            frame = self.renderer.render(physics)
            self.render_s += time.perf_counter() - now
            if self.frames == 0 and frame.std() < 1.0:
                self.blank_frames += 1
            self.frames += 1


def soak(
    primitives: int = DEFAULT_PRIMITIVES,
    frames_per_minute: float = DEFAULT_FRAMES_PER_MINUTE,
    seed: int = 0,
    epsilon: float = 0.3,
    warmup: int | None = None,
    max_slope_mb: float = DEFAULT_MAX_SLOPE_MB,
    width: int = 640,
    height: int = 480,
    camera: str = "front",
    progress: bool = True,
    max_game_steps: int = MAX_GAME_STEPS,
    jitter: float | None = None,
    randomize: bool = False,
) -> dict:
    """Run the soak (module docstring) and return its JSON-ready summary (``ok`` says it passed)."""
    from tqdm import tqdm

    from lor_sim.game.labels import ACTIONS, STATES
    from lor_sim.game.rules import outcome
    from lor_sim.lor.experts import optimal_policy
    from lor_sim.sim import RecyclingScene, scene_jitter
    from lor_sim.sim.abstraction import AbstractionError

    import mujoco

    if primitives < 1:
        raise ValueError(f"primitives must be at least 1, got {primitives}")
    if frames_per_minute < 0:
        raise ValueError(f"frames_per_minute must be >= 0, got {frames_per_minute}")
    warmup = max(20, primitives // 10) if warmup is None else warmup
    jitter = scene_jitter(jitter)
    scene = RecyclingScene(seed=np.random.SeedSequence([seed, 0]), jitter=jitter, randomize=randomize)
    world, data = scene.world, scene.world.data
    rng = np.random.default_rng([seed, 1])
    expert = optimal_policy()
    renderer = None
    if frames_per_minute > 0:
        from lor_sim.render.camera import OffscreenRenderer

        renderer = OffscreenRenderer(scene.physics, width, height, camera=camera, shadow_size=1024)
    violations: list[dict] = []
    n_violations, faults, cleared, in_game = 0, 0, 0, 0
    mismatches: dict[str, int] = {}
    stuck: list[dict] = []
    rss: list[float] = []
    per_primitive: list[float] = []

    def violation(step: int, what: str) -> None:
        nonlocal n_violations
        n_violations += 1
        if len(violations) < MAX_VIOLATIONS_KEPT:
            violations.append({"primitive": step, "problem": what})

    start = time.perf_counter()
    film = _Film(renderer, frames_per_minute, start)
    label = scene.label
    try:
        for step in tqdm(range(primitives), desc="soak", unit="primitive", disable=not progress):
            x = STATES.index(label)
            a = int(rng.integers(len(ACTIONS))) if rng.random() < epsilon else int(expert[x])
            warned = len(film.warnings)
            t0 = time.perf_counter()
            label, met = scene.step_or_restart(a, film)
            if met:
                faults += 1
                violation(step, f"physics fault: {met[0]}")
            per_primitive.append(time.perf_counter() - t0)
            if len(film.warnings) > warned:
                violation(step, f"MuJoCo warning during {ACTIONS[a]}: {film.warnings[warned]}")
            if label not in STATES:
                violation(step, f"state {label!r} is not one of the 16 labels")
            try:
                read = scene.abstract_state()
                if read != label:
                    violation(step, f"state read back {read}, primitive returned {label}")
            except AbstractionError as err:
                violation(step, f"state unreadable after {ACTIONS[a]}: {err}")
            if np.array(data.warning.number).any():
                violation(step, f"warning counters not zero after {ACTIONS[a]}: {np.array(data.warning.number)}")
            for field in ("qpos", "qvel", "qacc"):
                if not np.all(np.isfinite(getattr(data, field))):
                    violation(step, f"non-finite {field} after {ACTIONS[a]}")
            for problem in object_problems(world):
                violation(step, problem)
            if x != 0 and label in STATES and STATES.index(label) != outcome(x, a):
                key = f"{STATES[x]} {ACTIONS[a]} -> {label} (rule: {STATES[outcome(x, a)]})"
                mismatches[key] = mismatches.get(key, 0) + 1
                violation(step, f"outcome against the game's rule: {key}")
            cleared += x != 0 and label == STATES[0]
            in_game = 0 if x == 0 else in_game + 1
            if in_game >= max_game_steps and label != STATES[0]:
                stuck.append({"primitive": step, "state": label, "last_action": ACTIONS[a]})
                label, in_game = scene.restart(), 0
            rss.append(resident_mb())
    finally:
        if renderer is not None:
            renderer.close()
    wall = time.perf_counter() - start
    measured_rate = 60.0 * film.frames / wall
    slope = memory_slope(rss, warmup)
    rate_ok = frames_per_minute == 0 or measured_rate >= 0.98 * frames_per_minute
    memory_ok = slope <= max_slope_mb
    if film.blank_frames:
        violation(-1, "the first rendered frame is blank")
    return {
        "ok": n_violations == 0 and not stuck and rate_ok and memory_ok,
        "primitives": primitives,
        "seed": seed,
        "epsilon": epsilon,
        "jitter_m": jitter,
        "randomize": bool(randomize),
        "games_cleared": int(cleared),
        "wall_s": wall,
        "median_ms_per_primitive": 1000 * float(np.median(per_primitive)),
        "frames": film.frames,
        "frame_size": [width, height],
        "render_s": film.render_s,
        "frames_per_minute": measured_rate,
        "frames_per_minute_asked": frames_per_minute,
        "frame_rate_ok": rate_ok,
        "faults": faults,
        "mujoco_warnings": len(film.warnings),
        "violations": n_violations,
        "first_violations": violations,
        "stuck_games": len(stuck),
        "first_stuck_games": stuck[:MAX_VIOLATIONS_KEPT],
        "rule_mismatches": int(sum(mismatches.values())),
        "rule_mismatch_counts": dict(sorted(mismatches.items(), key=lambda kv: -kv[1])),
        "memory": {
            "rss_start_mb": rss[0] if rss else None,
            "rss_after_warmup_mb": rss[min(warmup, len(rss) - 1)] if rss else None,
            "rss_end_mb": rss[-1] if rss else None,
            "warmup_primitives": warmup,
            "slope_mb_per_1000_primitives": slope,
            "max_slope_mb_per_1000_primitives": max_slope_mb,
            "ok": memory_ok,
        },
        "cores": os.cpu_count(),
        "mujoco_version": mujoco.__version__,
    }


def summary_lines(result: dict) -> list[str]:
    m = result["memory"]
    lines = [
        f"soak: {result['primitives']} primitives ({result['games_cleared']} games cleared) in "
        f"{result['wall_s']:.1f} s, median {result['median_ms_per_primitive']:.1f} ms per primitive",
        f"  frames: {result['frames']} at {result['frame_size'][0]}x{result['frame_size'][1]}, "
        f"{result['frames_per_minute']:.0f} per minute (asked >= {result['frames_per_minute_asked']:g})",
        f"  faults {result['faults']}, MuJoCo warnings {result['mujoco_warnings']}, "
        f"violations {result['violations']}, stuck games {result['stuck_games']}, "
        f"outcomes against the game's rule {result['rule_mismatches']}",
        f"  memory {m['rss_start_mb']:.1f} -> {m['rss_end_mb']:.1f} MB, slope after {m['warmup_primitives']} "
        f"primitives {m['slope_mb_per_1000_primitives']:+.3f} MB / 1000 primitives "
        f"(limit {m['max_slope_mb_per_1000_primitives']:g})",
    ]
    lines += [f"  primitive {v['primitive']}: {v['problem']}" for v in result["first_violations"]]
    lines += [f"  primitive {g['primitive']}: game stuck at {g['state']} (last {g['last_action']}); restarted"
              for g in result["first_stuck_games"][:5]]
    lines += [f"  {n} x {what}" for what, n in list(result["rule_mismatch_counts"].items())[:5]]
    lines.append("soak: OK" if result["ok"] else "soak: FAILED")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--primitives", type=int, default=DEFAULT_PRIMITIVES)
    parser.add_argument("--frames-per-minute", type=float, default=DEFAULT_FRAMES_PER_MINUTE,
                        help="rendered frames per minute of wall time, at least (0: no rendering)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--epsilon", type=float, default=0.3, help="probability of a random action")
    parser.add_argument("--warmup", type=int, help="primitives left out of the memory fit (default 10%%)")
    parser.add_argument("--max-slope", type=float, default=DEFAULT_MAX_SLOPE_MB,
                        help="MB per 1000 primitives of memory growth tolerated")
    parser.add_argument("--max-game-steps", type=int, default=MAX_GAME_STEPS,
                        help="primitives after which an uncleared game counts as stuck and restarts")
    parser.add_argument("--jitter", type=float, default=None, metavar="M",
                        help="half-width in metres of the placement jitter (default: the scene's, 0.006)")
    parser.add_argument("--randomize", action="store_true",
                        help="draw masses, frictions, sizes and actuator gains for every game")
    parser.add_argument("--json", metavar="PATH", help="write the summary to this file")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--interrupts", action="store_true",
                        help="instead: Ctrl-C at 0.5, 2 and 10 s after the workers of `reproduce all --world physics` "
                             "and `reproduce combined` start, each checked for a clean stop (scripts/soak_interrupts.py)")
    parser.add_argument("--studio", action="store_true",
                        help="instead: --primitives (default 1000) from two tabs and a script at `lor-sim studio`, "
                             "with --fuzz malformed messages between them (scripts/soak_studio.py)")
    parser.add_argument("--fuzz", type=int, default=10_000, help="with --studio: fuzzed messages (default 10000)")
    parser.add_argument("--batch", type=int, default=50, help="with --studio: primitives per saved demonstration")
    args = parser.parse_args(argv)
    if args.studio:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from soak_studio import soak_studio, summary_lines as studio_lines

        from lor_sim.render.backend import select_gl_backend

        select_gl_backend()
        given = "--primitives" in (argv if argv is not None else sys.argv)
        result = soak_studio(args.primitives if given else 1000, args.fuzz, args.batch, args.seed,
                             progress=not args.no_progress)
        print("\n".join(studio_lines(result)))
        if args.json:
            from lor_sim.io import atomic_write_json

            atomic_write_json(args.json, result)
            print(f"wrote {args.json}")
        return 0 if result["ok"] else 1
    if args.interrupts:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from soak_interrupts import soak_interrupts

        return soak_interrupts(json_path=args.json)
    if args.primitives < 1 or args.seed < 0 or args.frames_per_minute < 0 or not 0 <= args.epsilon <= 1:
        parser.error("--primitives must be >= 1, --seed and --frames-per-minute >= 0, --epsilon in [0, 1]")
    if args.jitter is not None:
        from lor_sim.sim.scene import check_jitter

        try:
            check_jitter(args.jitter)
        except ValueError as err:
            parser.error(f"--jitter: {err}")
    if args.json:
        from lor_sim.io import check_writable

        check_writable(args.json)
    result = soak(args.primitives, args.frames_per_minute, args.seed, args.epsilon, args.warmup,
                  args.max_slope, progress=not args.no_progress, max_game_steps=args.max_game_steps,
                  jitter=args.jitter, randomize=args.randomize)
    print("\n".join(summary_lines(result)))
    if args.json:
        from lor_sim.io import atomic_write_json

        atomic_write_json(args.json, result)
        print(f"wrote {args.json}")
    return 0 if result["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
