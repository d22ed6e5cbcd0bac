#!/usr/bin/env python3
"""Success of the robot's primitives against placement jitter, nominal and randomised.

    python scripts/jitter_curve.py [--jitters-mm 0 5 10 ... 40] [--rollouts 20] [--workers 2]
                                   [--slots N] [--sample K]
                                   [--json docs/physics_jitter.json] [--png docs/physics_jitter.png]

For every jitter ``J`` (objects placed uniformly within +-J of the slot centres in
x and y) and for both worlds -- nominal physics, and every rollout with its own
masses, frictions, sizes and actuator gains -- this runs ``estimate-model``: every
non-empty state x action ``--rollouts`` times (on a table of ``--slots``; with ``--sample K``
a stratified sample of K states per stratum, as ``estimate-model --sample`` plays it).  A rollout succeeds when the state
read off the physics afterwards is the game's outcome; placements that leave an
object in no slot, faults and wrong outcomes all count as failures (nothing is
retried).  Each point is the share of the pairs x K rollouts that succeed (90 pairs on the
paper's table) with its Wilson 95 % interval, and the pairs that failed at least once.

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
"""The paper's table's targets: (jitter, success rate) per world."""
WIDE_TARGETS = {"nominal": (0.020, 0.995), "randomized": (0.020, 0.995)}
"""The targets of a table of three or more slots: both worlds at +-20 mm."""


def targets_for(slots: int) -> dict:
    return TARGETS if slots == 2 else WIDE_TARGETS


def curve_point(jitter: float, randomize: bool, *, rollouts: int, seed: int, workers: int, cache: Path,
                progress: bool = True, slots: int = 2, sample: int | None = None) -> dict:
    """One point of the curve: ``estimate_model`` at ``jitter``, read from ``cache`` when
    a run of the same rollouts, seed and world is there."""
    from lor_sim.experiments.core.runner import checkpoint_path, remove_checkpoint
    from lor_sim.experiments.core.world import WorldSpec
    from lor_sim.experiments.tables.model import checkpoint_signature, estimate_model
    import numpy as np

    from lor_sim.io import atomic_write_json, read_json_file

    size = "" if slots == 2 else f"_slots{slots}" + ("" if sample is None else f"_sample{sample}")
    path = cache / f"point_{1000 * jitter:g}mm_{'randomized' if randomize else 'nominal'}{size}.json"
    world = WorldSpec("physics", jitter, randomize, slots=slots)
    signature = checkpoint_signature(rollouts, seed, world, sample)
    if path.exists():
        cached = read_json_file(path)
        if isinstance(cached, dict) and cached.get("signature") == signature:
            return cached["point"]
    cache.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    data = estimate_model(rollouts=rollouts, seed=seed, workers=workers, progress=progress, world=world,
                          checkpoint=checkpoint_path(path), resume=True, sample=sample)
    a = data["agreement"]
    point = {
        "jitter_m": jitter, "randomize": randomize, "rollouts_per_pair": rollouts, "pairs": a["pairs"],
        "successes": a["successes"], "trials": a["trials"], "success_rate": a["success_rate"],
        "wilson95": a["wilson95"], "mode_matches": a["mode_matches"], "faulted_rollouts": int(np.sum(data["faults"])),
        "per_action": {k: v["success_rate"] for k, v in data["per_action"].items()},
        "failing_pairs": [{k: p[k] for k in ("state", "action", "expected", "successes", "rollouts", "faults", "counts")}
                          for p in data["pairs"] if p["successes"] < p["rollouts"]],
        "wall_s": time.perf_counter() - t0,
    }
    if sample is not None:  # the sample over-weights the small strata: the estimate over all the pairs
        point["population_success_rate"] = data["sample"]["population"]["success_rate"]
    atomic_write_json(path, {"signature": signature, "point": point})
    remove_checkpoint(checkpoint_path(path))
    return point


def jitter_curve(*, jitters_mm=DEFAULT_JITTERS_MM, rollouts: int = DEFAULT_ROLLOUTS, seed: int = 0,
                 workers: int = 2, cache: Path = Path("renders/jitter_curve"), progress: bool = True,
                 slots: int = 2, sample: int | None = None) -> dict:
    """Both worlds at every jitter (module docstring); the JSON-ready curve."""
    import mujoco

    from lor_sim.sim.build import scene_hash
    from lor_sim.sim.randomization import DEFAULT_RANGES

    worlds = {}
    for world, randomize in (("nominal", False), ("randomized", True)):
        worlds[world] = [curve_point(mm / 1000, randomize, rollouts=rollouts, seed=seed, workers=workers,
                                     cache=Path(cache), progress=progress, slots=slots, sample=sample)
                          for mm in jitters_mm]
    pairs = worlds["nominal"][0]["pairs"]
    return {"rollouts_per_pair": rollouts, "pairs": pairs, "slots": slots, "sample_per_stratum": sample,
            "seed": seed, "jitters_mm": list(jitters_mm),
            "worlds": worlds, "targets": {w: {"jitter_m": j, "success_rate": r} for w, (j, r) in targets_for(slots).items()},
            "variation_ranges": DEFAULT_RANGES.describe(), "model_hash": scene_hash(slots),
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
    for world in ("nominal", "randomized"):
        weighted = [p.get("population_success_rate") for p in curve["worlds"][world]]
        if all(w is not None for w in weighted):
            lines.append(f"{world}, over all the pairs (each stratum weighted by its pairs): "
                         + ", ".join(f"{100 * w:.2f} % at {mm:g} mm" for w, mm in zip(weighted, curve["jitters_mm"])))
    for world, (jitter, level) in targets_for(curve.get("slots", 2)).items():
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
    goals = targets_for(curve.get("slots", 2))
    targets = [(1000 * j, 100 * r) for j, r in goals.values()]
    label = "targets: " + ", ".join(f">= {100 * r:g} % at {1000 * j:g} mm ({w})" for w, (j, r) in goals.items())
    ax.plot(*zip(*targets), marker="v", color="black", markersize=7, linestyle="none", label=label)
    ax.set_xlabel("placement jitter: objects within +-J mm of the slot centre (x and y)")
    ax.set_ylabel("rollouts ending in the game's outcome (%)")
    table = "" if curve.get("slots", 2) == 2 else f"{curve['slots']} slots, "
    sampled = "" if curve.get("sample_per_stratum") is None else " sampled"
    ax.set_title(f"Primitive success against jitter ({table}{curve['rollouts_per_pair']} rollouts x "
                 f"{curve['pairs']}{sampled} pairs per point, Wilson 95 %)", fontsize=9)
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
    parser.add_argument("--slots", type=int, default=2, help="slots on the robot's table (2: the paper's)")
    parser.add_argument("--sample", type=int, default=None, metavar="K",
                        help="a stratified sample of K states per stratum instead of every pair")
    parser.add_argument("--json", type=Path, default=None,
                        help="the curve's JSON (default docs/physics_jitter.json, _slotsN for another table)")
    parser.add_argument("--png", type=Path, default=None, help="the curve's plot (default beside the JSON)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    args = parser.parse_args(argv)
    from lor_sim.io import atomic_write_json, check_writable
    from lor_sim.sim.scene import check_jitter

    size = "" if args.slots == 2 else f"_slots{args.slots}"
    args.json = args.json or Path(f"docs/physics_jitter{size}.json")
    args.png = args.png or args.json.with_suffix(".png")
    try:
        from lor_sim.sim.layout import TableLayout

        TableLayout(args.slots)
        if args.sample is not None and args.sample < 1:
            raise ValueError("--sample must be a positive number of states per stratum")
        for mm in args.jitters_mm:
            check_jitter(mm / 1000)
        if args.rollouts < 1 or args.workers < 1 or args.seed < 0:
            raise ValueError("--rollouts and --workers must be positive, --seed non-negative")
        for path in (args.json, args.png):
            check_writable(path)
    except ValueError as err:
        parser.error(str(err))
    curve = jitter_curve(jitters_mm=args.jitters_mm, rollouts=args.rollouts, seed=args.seed, workers=args.workers,
                         cache=args.cache, progress=not args.no_progress, slots=args.slots, sample=args.sample)
    atomic_write_json(args.json, curve)
    plot(curve, args.png)
    print("\n".join(summary_lines(curve)))
    print(f"wrote {args.json} and {args.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
