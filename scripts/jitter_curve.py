#!/usr/bin/env python3
"""Success of the robot's primitives against placement jitter, nominal and randomised.

    python scripts/jitter_curve.py [--jitters-mm 0 5 10 ... 40] [--rollouts 20] [--workers 2]
                                   [--json docs/physics_jitter.json] [--png docs/physics_jitter.png]

For every jitter ``J`` (objects placed uniformly within +-J of the slot centres in
x and y) and for both worlds -- nominal physics, and every rollout with its own
masses, frictions, sizes and actuator gains -- this runs ``estimate-model``: every
non-empty state x action ``--rollouts`` times.  A rollout succeeds when the state
read off the physics afterwards is the game's outcome; placements that leave an
object in no slot, faults and wrong outcomes all count as failures (nothing is
retried).  Each point is the share of the 90 x K rollouts that succeed with its
Wilson 95 % interval, and the pairs that failed at least once.

Every point is cached in ``--cache`` (JSON, with its signature: rollouts, seed,
world), so an interrupted run continues where it stopped, and a changed scene
re-runs everything.  Writes the curve's JSON and a PNG of both worlds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

DEFAULT_JITTERS_MM = (0, 5, 10, 15, 20, 25, 30, 35, 40)
DEFAULT_ROLLOUTS = 20
TARGETS = {"nominal": (0.020, 0.995), "randomized": (0.015, 0.99)}
"""The issue's targets: (jitter, success rate) per world."""


def curve_point(jitter: float, randomize: bool, *, rollouts: int, seed: int, workers: int, cache: Path,
                progress: bool = True) -> dict:
    """One point of the curve: ``estimate_model`` at ``jitter``, read from ``cache`` when
    a run of the same rollouts, seed and world is there."""
    from lor_sim.experiments.core.runner import checkpoint_path, remove_checkpoint
    from lor_sim.experiments.core.world import WorldSpec
    from lor_sim.experiments.tables.model import checkpoint_signature, estimate_model
    from lor_sim.io import atomic_write_json, read_json_file

    path = cache / f"point_{1000 * jitter:g}mm_{'randomized' if randomize else 'nominal'}.json"
    world = WorldSpec("physics", jitter, randomize)
    signature = checkpoint_signature(rollouts, seed, world)
    if path.exists():
        cached = read_json_file(path)
        if isinstance(cached, dict) and cached.get("signature") == signature:
            return cached["point"]
    cache.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    data = estimate_model(rollouts=rollouts, seed=seed, workers=workers, progress=progress, world=world,
                          checkpoint=checkpoint_path(path), resume=True)
    a = data["agreement"]
    point = {
        "jitter_m": jitter, "randomize": randomize, "rollouts_per_pair": rollouts,
        "successes": a["successes"], "trials": a["trials"], "success_rate": a["success_rate"],
        "wilson95": a["wilson95"], "mode_matches": a["mode_matches"], "faulted_rollouts": int(sum(map(sum, data["faults"]))),
        "per_action": {k: v["success_rate"] for k, v in data["per_action"].items()},
        "failing_pairs": [{k: p[k] for k in ("state", "action", "expected", "successes", "rollouts", "faults", "counts")}
                          for p in data["pairs"] if p["successes"] < p["rollouts"]],
        "wall_s": time.perf_counter() - t0,
    }
    atomic_write_json(path, {"signature": signature, "point": point})
    remove_checkpoint(checkpoint_path(path))
    return point


def jitter_curve(*, jitters_mm=DEFAULT_JITTERS_MM, rollouts: int = DEFAULT_ROLLOUTS, seed: int = 0,
                 workers: int = 2, cache: Path = Path("renders/jitter_curve"), progress: bool = True) -> dict:
    """Both worlds at every jitter (module docstring); the JSON-ready curve."""
    import mujoco

    from lor_sim.sim.randomization import DEFAULT_RANGES
    from lor_sim.sim.table_physics import asset_hash

    worlds = {}
    for world, randomize in (("nominal", False), ("randomized", True)):
        worlds[world] = [curve_point(mm / 1000, randomize, rollouts=rollouts, seed=seed, workers=workers,
                                     cache=Path(cache), progress=progress) for mm in jitters_mm]
    return {"rollouts_per_pair": rollouts, "pairs": 90, "seed": seed, "jitters_mm": list(jitters_mm),
            "worlds": worlds, "targets": {w: {"jitter_m": j, "success_rate": r} for w, (j, r) in TARGETS.items()},
            "variation_ranges": DEFAULT_RANGES.describe(), "model_hash": asset_hash(),
            "mujoco_version": mujoco.__version__}


def falls_off(points: list[dict], level: float) -> float | None:
    """The smallest jitter (m) whose success rate is below ``level``, or ``None``."""
    below = [p["jitter_m"] for p in points if p["success_rate"] < level]
    return min(below) if below else None


def summary_lines(curve: dict) -> list[str]:
    lines = [f"success against jitter, {curve['rollouts_per_pair']} rollouts per pair x {curve['pairs']} pairs "
             "per point:", "| jitter | nominal | randomised |", "|---|---|---|"]
    for k, mm in enumerate(curve["jitters_mm"]):
        cells = []
        for world in ("nominal", "randomized"):
            p = curve["worlds"][world][k]
            lo, hi = p["wilson95"]
            cells.append(f"{100 * p['success_rate']:.2f} % [{100 * lo:.2f}, {100 * hi:.2f}] "
                         f"({p['successes']}/{p['trials']})")
        lines.append(f"| {mm:g} mm | " + " | ".join(cells) + " |")
    for world, (jitter, level) in TARGETS.items():
        point = next((p for p in curve["worlds"][world] if abs(p["jitter_m"] - jitter) < 1e-9), None)
        if point is not None:
            verdict = "met" if point["success_rate"] >= level else "NOT met"
            lines.append(f"target {world}: >= {100 * level:g} % at {1000 * jitter:g} mm: "
                         f"{100 * point['success_rate']:.2f} % ({verdict})")
        for threshold in (0.995, 0.99, 0.95):
            j = falls_off(curve["worlds"][world], threshold)
            lines.append(f"  {world}: below {100 * threshold:g} % from "
                         + (f"{1000 * j:g} mm" if j is not None else "nowhere in the range"))
    return lines


def plot(curve: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import numpy as np

    from lor_sim.io import atomic_path

    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    r = {k: f"{100 * v:g}" for k, v in curve["variation_ranges"].items()}
    randomised = (f"randomised (mass +-{r['mass']} %, friction +-{r['friction']} %, size +-{r['size']} %, "
                  f"gains +-{r['actuator_gain']} %)")
    for world, colour, label in (("nominal", "tab:blue", "nominal physics"), ("randomized", "tab:orange", randomised)):
        points = curve["worlds"][world]
        x = np.array([1000 * p["jitter_m"] for p in points])
        y = np.array([100 * p["success_rate"] for p in points])
        lo = np.array([100 * p["wilson95"][0] for p in points])
        hi = np.array([100 * p["wilson95"][1] for p in points])
        ax.plot(x, y, "o-", color=colour, label=label, linewidth=1.6, markersize=4)
        ax.fill_between(x, lo, hi, color=colour, alpha=0.2, linewidth=0)
    targets = [(1000 * j, 100 * r) for j, r in TARGETS.values()]
    ax.plot(*zip(*targets), marker="v", color="black", markersize=7, linestyle="none",
            label="targets: >= 99.5 % at 20 mm (nominal), >= 99 % at 15 mm (randomised)")
    ax.set_xlabel("placement jitter: objects within +-J mm of the slot centre (x and y)")
    ax.set_ylabel("rollouts ending in the game's outcome (%)")
    ax.set_title(f"Primitive success against jitter ({curve['rollouts_per_pair']} rollouts x 90 pairs per point, "
                 "Wilson 95 %)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jitters-mm", type=float, nargs="+", default=list(DEFAULT_JITTERS_MM),
                        help="jitters to measure, in mm (at most 40, the slot radius)")
    parser.add_argument("--rollouts", type=int, default=DEFAULT_ROLLOUTS, help="rollouts per state and action")
    parser.add_argument("--seed", type=int, default=0, help="seed of the rollouts")
    parser.add_argument("--workers", type=int, default=2, help="worker processes")
    parser.add_argument("--cache", type=Path, default=Path("renders/jitter_curve"),
                        help="folder of the per-point results (reused when their signature matches)")
    parser.add_argument("--json", type=Path, default=Path("docs/physics_jitter.json"), help="the curve's JSON")
    parser.add_argument("--png", type=Path, default=Path("docs/physics_jitter.png"), help="the curve's plot")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    args = parser.parse_args(argv)
    from lor_sim.io import atomic_write_json, check_writable
    from lor_sim.sim.scene import check_jitter

    try:
        for mm in args.jitters_mm:
            check_jitter(mm / 1000)
        if args.rollouts < 1 or args.workers < 1 or args.seed < 0:
            raise ValueError("--rollouts and --workers must be positive, --seed non-negative")
        for path in (args.json, args.png):
            check_writable(path)
    except ValueError as err:
        parser.error(str(err))
    curve = jitter_curve(jitters_mm=args.jitters_mm, rollouts=args.rollouts, seed=args.seed, workers=args.workers,
                         cache=args.cache, progress=not args.no_progress)
    atomic_write_json(args.json, curve)
    plot(curve, args.png)
    print("\n".join(summary_lines(curve)))
    print(f"wrote {args.json} and {args.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
