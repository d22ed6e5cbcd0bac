"""``lor-sim perception-eval``: the watcher against the physics' ground truth, over varied viewing.

Every *episode* is one unit of :func:`lor_sim.experiments.core.runner.run_units` (key
``episode/<i>``, seeded from the key only), so the evaluation has ``--workers``,
checkpoints, ``--resume`` and a progress bar, and runs on any executor of the runner:

1. a fresh scene (placement jitter drawn per episode; with ``randomize``, the default, every
   game with its own masses, frictions, sizes within 5 % and gains, as
   ``--randomize`` gives them -- the watcher is told only the nominal sizes), viewing
   conditions drawn from
   :func:`lor_sim.sim.appearance.sample_conditions` (lights moved, dimmed, brightened and
   tinted; the camera moved by up to 2 cm and turned by up to 2 degrees per axis; object
   colours varied) and an x264 quality drawn from ``crf``;
2. ``steps`` primitives of a demonstrator that errs half of the time (so that every action
   is seen in many states, effective or not), filmed by the camera at ``fps`` frames per
   second into an H.264 file -- rendering is the cost, so the evaluation films at a lower
   rate than ``record-demo``'s 25 frames/s (the sweep measures what the rate changes);
3. ``probes`` extra frames of a random state with the arm held partly in front of the
   objects (a pose taken from a primitive), JPEG-compressed, each with the share of every
   slot's content the arm hides (from MuJoCo's segmentation rendering);
4. the watcher reads the video with the *nominal* calibration (the camera moved, the
   calibration did not: the watcher's registration has to find it), and the probes with
   the calibration it registered.

Ground truth stays here, on the sim side: the states are the abstraction's
(:func:`lor_sim.sim.abstraction.abstract_state` via the scene), the actions the executed
primitives.  A watched motion is matched to the true primitive whose frames it overlaps
most.  A state or action counts as correct only with the right label; ``unknown`` is
counted apart, and is the right answer for a probe whose arm hides more than half of a
slot's content.  The report has accuracies, confusion matrices (JSON and PNG), the
registration's residuals, timings, and the worst cases as annotated images.
"""

from __future__ import annotations

import dataclasses
import json
import tempfile
import time
from functools import partial
from pathlib import Path

import numpy as np

from lor_sim.game.labels import ACTIONS, STATES

UNKNOWN = "unknown"
EVAL_FPS = 4.0
"""Frame rate the evaluation films at (``record-demo`` films at 25)."""
EVAL_STEPS = 10
HIDDEN_LIMIT = 0.5
"""Probes whose arm hides more than this share of a slot's content may answer unknown."""


@dataclasses.dataclass(frozen=True)
class EvalSettings:
    """Everything an evaluation's numbers depend on (see the module docstring)."""

    episodes: int = 50
    steps: int = EVAL_STEPS
    seed: int = 0
    camera: str = "front"
    width: int = 640
    height: int = 480
    fps: float = EVAL_FPS
    crf: tuple[int, int] = (18, 30)
    jitter: tuple[float, float] = (0.0, 0.020)
    """Each episode's placement jitter is drawn from this range (metres): objects put by hand
    anywhere the slots hold them (issue 11's +-20 mm)."""
    suboptimal_prob: float = 0.5
    probes: int = 3
    worst_cases: int = 12
    randomize: bool = True

    def __post_init__(self):
        for name in ("episodes", "steps", "width", "height"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if not self.fps > 0:
            raise ValueError(f"fps must be positive, got {self.fps}")
        if self.probes < 0:
            raise ValueError(f"probes must be 0 or more, got {self.probes}")

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


# ------------------------------------------------------------------ one episode


def _match(spans: list[tuple[int, int]], motions: list[tuple[int, int]]) -> dict[int, int]:
    """True primitive index -> watched motion index, by largest frame overlap, one to one, in order."""
    out, used = {}, set()
    for k, (b, e) in enumerate(spans):
        best, overlap = None, 0
        for j, (s, t) in enumerate(motions):
            o = min(e, t) - max(b, s)
            if o > overlap and j not in used:
                best, overlap = j, o
        if best is not None:
            out[k] = best
            used.add(best)
    return out


def _label(reading) -> str:
    return reading.label if reading.label is not None else UNKNOWN


def episode_unit(settings_dict: dict, out_dir: str | None, key: str) -> dict:
    """``episode/<i>``: film, watch and score one episode (module docstring)."""
    from lor_sim.experiments.episodes.truth import film_episode, probe_frames
    from lor_sim.lor.experts import expert_policy
    from lor_sim.perception.state import recognise_state
    from lor_sim.perception.frames import read_frames
    from lor_sim.perception.watch import watch_frames
    from lor_sim.sim import RecyclingScene
    from lor_sim.sim.appearance import sample_conditions
    from lor_sim.experiments.perception.watching import scene_view

    settings = EvalSettings(**{k: tuple(v) if isinstance(v, list) else v for k, v in settings_dict.items()})
    episode = int(key.split("/")[1])
    scene_ss, policy_ss, look_ss, probe_ss = np.random.SeedSequence([settings.seed, episode, 7]).spawn(4)
    look = np.random.default_rng(look_ss)
    jitter = float(look.uniform(*settings.jitter))
    scene = RecyclingScene(seed=np.random.default_rng(scene_ss), jitter=jitter, randomize=settings.randomize,
                           appearance=None)  # the viewing conditions are this evaluation's own, below
    model = scene.physics.model.ptr
    calibration, table = scene_view(settings.camera, settings.width, settings.height)  # the nominal camera, table
    conditions = sample_conditions(model, look)
    crf = int(look.integers(settings.crf[0], settings.crf[1] + 1))
    policy = expert_policy("suboptimal", suboptimal_prob=settings.suboptimal_prob)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        video = Path(folder) / "episode.mp4"
        filmed = film_episode(scene, policy, np.random.default_rng(policy_ss), settings.steps, video,
                              settings.camera, settings.width, settings.height, settings.fps, crf, conditions)
        probes = probe_frames(scene, np.random.default_rng(probe_ss), settings.probes, settings.camera,
                              settings.width, settings.height, conditions)
        t_film = time.perf_counter() - t0
        t1 = time.perf_counter()
        watched = watch_frames(read_frames(video), calibration, table, filmed["fps"])
        t_watch = time.perf_counter() - t1
        probe_results = []
        for p in probes:
            reading = recognise_state(p["frame"], watched.registration.calibration, table)
            probe_results.append({"truth": p["label"], "seen": _label(reading), "confidence": reading.confidence,
                                  "reason": reading.reason, "hidden": p["hidden"]})
        records = _score(filmed, watched)
        worst = _save_worst(records, probes, probe_results, video, watched, table, out_dir, key) if out_dir else []
    camera_change = conditions.camera(settings.camera)
    return {
        "key": key, "jitter": jitter, "crf": crf, "fps": filmed["fps"], "frames": filmed["frames"],
        "camera_offset_m": list(camera_change.offset) if camera_change else None,
        "camera_turn_deg": list(camera_change.turn_deg) if camera_change else None,
        "registration": watched.registration.to_dict(), "motions_seen": len(watched.motions),
        "primitives": len(filmed["steps"]), "faulted": filmed["faulted"], **records,
        "probes": probe_results, "worst": worst,
        "seconds": {"film": t_film, "render": filmed["render_s"], "encode": filmed["encode_s"], "watch": t_watch,
                    **{f"watch_{k}": v for k, v in watched.seconds.items()}},
    }


def _score(filmed: dict, watched) -> dict:
    """Per true primitive: the state before it, its action, and (for the last) the state after."""
    motions = [(m.start, m.end) for m in watched.motions]
    match = _match(filmed["spans"], motions)
    states, actions = [], []
    steps = filmed["steps"]
    for k, (x, a, y) in enumerate(steps):
        if k in filmed["faulted"]:
            continue
        j = match.get(k)
        if j is None:
            actions.append({"step": k, "truth": a, "seen": "missed", "confidence": 0.0, "reason": "no motion seen"})
            states.append({"step": k, "truth": x, "seen": "missed", "confidence": 0.0, "reason": "no motion seen"})
            continue
        act, before = watched.actions[j], watched.states[j]
        actions.append({"step": k, "truth": a, "seen": _label(act), "confidence": act.confidence,
                        "reason": act.reason, "motion": j, "features": act.to_dict()["features"]})
        states.append({"step": k, "truth": x, "seen": _label(before), "confidence": before.confidence,
                       "reason": before.reason, "rest": j, "frame": watched.state_frames[j]})
    if steps and (len(steps) - 1) not in filmed["faulted"] and match.get(len(steps) - 1) is not None:
        j = match[len(steps) - 1] + 1
        if j < len(watched.states):
            final = watched.states[j]
            states.append({"step": len(steps), "truth": steps[-1][2], "seen": _label(final),
                           "confidence": final.confidence, "reason": final.reason, "rest": j,
                           "frame": watched.state_frames[j]})
    spurious = len(motions) - len(match)
    return {"states": states, "actions": actions, "spurious_motions": spurious}


def _save_worst(records, probes, probe_results, video, watched, table, out_dir, key) -> list[str]:
    """Annotated images of every wrong or unknown reading of this episode (at most a few)."""
    import cv2

    from lor_sim.io import atomic_path
    from lor_sim.perception.debug import draw_action, draw_state
    from lor_sim.perception.state import recognise_state
    from lor_sim.perception.frames import read_frames

    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    wanted: dict[int, list[tuple[str, dict]]] = {}
    for r in records["states"]:
        if r["seen"] != r["truth"] and r.get("frame") is not None:
            wanted.setdefault(r["frame"], []).append(("state", r))
    for r in records["actions"]:
        if r["seen"] != r["truth"] and "motion" in r and "lowest_frame" in r.get("features", {}):
            wanted.setdefault(r["features"]["lowest_frame"], []).append(("action", r))
    calibration = watched.registration.calibration
    saved = []
    stem = key.replace("/", "_")
    for index, frame in enumerate(read_frames(video)):
        for kind, r in wanted.get(index, ()):
            if kind == "state":
                image = draw_state(frame, recognise_state(frame, calibration, table), calibration, table,
                                   caption=f"truth {r['truth']}: ")
            else:
                image = draw_action(frame, watched.actions[r["motion"]], scale=frame.shape[1] / 320,
                                    caption=f"truth {r['truth']}: ")
            path = folder / f"{stem}_{kind}_{r['step']}.png"
            with atomic_path(path) as temp:
                cv2.imwrite(str(temp), image[:, :, ::-1])
            saved.append(str(path))
    for i, (p, result) in enumerate(zip(probes, probe_results)):
        if result["seen"] != result["truth"]:
            image = draw_state(p["frame"], recognise_state(p["frame"], calibration, table), calibration, table,
                               caption=f"probe, truth {result['truth']}: ")
            path = folder / f"{stem}_probe_{i}.png"
            with atomic_path(path) as temp:
                cv2.imwrite(str(temp), image[:, :, ::-1])
            saved.append(str(path))
    return saved


# ------------------------------------------------------------------ the whole evaluation


def confusion(records: list[dict], labels: tuple[str, ...]) -> dict:
    """``matrix[truth][seen]`` counts, ``seen`` over the labels plus unknown and missed."""
    columns = list(labels) + [UNKNOWN, "missed"]
    matrix = {t: {c: 0 for c in columns} for t in labels}
    for r in records:
        matrix[r["truth"]][r["seen"] if r["seen"] in columns else UNKNOWN] += 1
    return {"labels": list(labels), "columns": columns, "matrix": matrix}


def _accuracy(records: list[dict]) -> dict:
    n = len(records)
    correct = sum(r["seen"] == r["truth"] for r in records)
    unknown = sum(r["seen"] in (UNKNOWN, "missed") for r in records)
    return {"n": n, "correct": correct, "accuracy": correct / n if n else None, "unknown": unknown,
            "wrong": n - correct - unknown, "accuracy_of_known": correct / (n - unknown) if n > unknown else None}


def _probe_summary(probes: list[dict]) -> dict:
    hidden = [p for p in probes if max(p["hidden"]) > HIDDEN_LIMIT]
    visible = [p for p in probes if max(p["hidden"]) <= HIDDEN_LIMIT]
    honest = sum(p["seen"] in (p["truth"], UNKNOWN) for p in hidden)
    return {"n": len(probes), "mostly_visible": {**_accuracy(visible)},
            "mostly_hidden": {"n": len(hidden), "correct": sum(p["seen"] == p["truth"] for p in hidden),
                              "honest": honest, "wrong": len(hidden) - honest}}


def summarise(settings: EvalSettings, units: dict[str, dict], wall_s: float) -> dict:
    states = [r for u in units.values() for r in u["states"]]
    actions = [r for u in units.values() for r in u["actions"]]
    probes = [p for u in units.values() for p in u["probes"]]
    seconds = {}
    for u in units.values():
        for k, v in u["seconds"].items():
            seconds[k] = seconds.get(k, 0.0) + v
    frames = sum(u["frames"] for u in units.values())
    residuals = [u["registration"]["residual_px"] for u in units.values()]
    worst = sorted((p for u in units.values() for p in u["worst"]), key=lambda p: ("_probe_" in p, p))
    worst = worst[: settings.worst_cases]  # readings of the episodes first, then the probes
    return {
        "settings": settings.to_dict(),
        "states": {**_accuracy(states), "confusion": confusion(states, STATES)},
        "actions": {**_accuracy(actions), "confusion": confusion(actions, ACTIONS)},
        "probes": _probe_summary(probes),
        "segmentation": {"primitives": sum(u["primitives"] for u in units.values()),
                         "motions_seen": sum(u["motions_seen"] for u in units.values()),
                         "missed": sum(r["seen"] == "missed" for r in actions),
                         "spurious": sum(u["spurious_motions"] for u in units.values())},
        "registration": {"corrected": sum(u["registration"]["corrected"] for u in units.values()),
                         "episodes": len(units), "median_residual_px": float(np.median(residuals)) if residuals else None},
        "errors": {"states": [dict(r, episode=k) for k, u in units.items() for r in u["states"] if r["seen"] != r["truth"]],
                   "actions": [dict(r, episode=k) for k, u in units.items() for r in u["actions"] if r["seen"] != r["truth"]]},
        "worst_cases": worst,
        "timings": {"wall_s": wall_s, "frames_filmed": frames, **{f"{k}_s": v for k, v in seconds.items()}},
    }


def plot_confusions(summary: dict, path: Path) -> Path:
    """Both confusion matrices side by side (rows: truth; columns: what the watcher said)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lor_sim.io import atomic_path

    fig, axes = plt.subplots(1, 2, figsize=(15, 7), gridspec_kw={"width_ratios": [2.2, 1]})
    for ax, name in zip(axes, ("states", "actions")):
        c = summary[name]["confusion"]
        grid = np.array([[c["matrix"][t][s] for s in c["columns"]] for t in c["labels"]], float)
        shown = grid / np.maximum(grid.sum(axis=1, keepdims=True), 1)
        ax.imshow(shown, cmap="Blues", vmin=0, vmax=1)
        ax.set_xticks(range(len(c["columns"])), c["columns"], rotation=90, fontsize=8)
        ax.set_yticks(range(len(c["labels"])), c["labels"], fontsize=8)
        for (i, j), v in np.ndenumerate(grid):
            if v:
                ax.text(j, i, f"{int(v)}", ha="center", va="center", fontsize=7,
                        color="white" if shown[i, j] > 0.5 else "black")
        acc = summary[name]["accuracy"]
        ax.set_title(f"{name}: {100 * acc:.2f}% of {summary[name]['n']} correct" if acc is not None else name)
        ax.set_xlabel("seen")
        ax.set_ylabel("truth")
    fig.tight_layout()
    with atomic_path(path) as temp:
        fig.savefig(temp, format="png", dpi=110)
    plt.close(fig)
    return path


def _pct(value) -> str:
    return "-" if value is None else f"{100 * value:.2f} %"


def summary_markdown(summary: dict) -> str:
    """The headline numbers of an evaluation as Markdown."""
    st, ac, pr, sg = summary["states"], summary["actions"], summary["probes"], summary["segmentation"]
    t = summary["timings"]
    s = summary["settings"]
    lines = [
        f"Perception, {s['episodes']} episodes x {s['steps']} primitives, camera {s['camera']!r} at "
        f"{s['width']}x{s['height']}, filmed at {t.get('fps', s['fps']):g} frames/s, seed {s['seed']}.", "",
        "| | n | correct | unknown | wrong | accuracy | accuracy of the known |", "|---|---|---|---|---|---|---|",
        f"| states | {st['n']} | {st['correct']} | {st['unknown']} | {st['wrong']} | {_pct(st['accuracy'])} | "
        f"{_pct(st['accuracy_of_known'])} |",
        f"| actions | {ac['n']} | {ac['correct']} | {ac['unknown']} | {ac['wrong']} | {_pct(ac['accuracy'])} | "
        f"{_pct(ac['accuracy_of_known'])} |",
        f"| arm in front, mostly visible | {pr['mostly_visible']['n']} | {pr['mostly_visible']['correct']} | "
        f"{pr['mostly_visible']['unknown']} | {pr['mostly_visible']['wrong']} | {_pct(pr['mostly_visible']['accuracy'])} "
        f"| {_pct(pr['mostly_visible']['accuracy_of_known'])} |",
        f"| arm in front, mostly hidden | {pr['mostly_hidden']['n']} | {pr['mostly_hidden']['correct']} | "
        f"{pr['mostly_hidden']['honest'] - pr['mostly_hidden']['correct']} | {pr['mostly_hidden']['wrong']} | - | - |",
        "",
        f"Segmentation: {sg['motions_seen']} motions seen for {sg['primitives']} primitives "
        f"({sg['missed']} missed, {sg['spurious']} spurious).  Registration corrected "
        f"{summary['registration']['corrected']}/{summary['registration']['episodes']} cameras, median residual "
        f"{summary['registration']['median_residual_px']:.1f} px.",
        f"Wall {t['wall_s']:.0f} s for {t['frames_filmed']} frames: filming {t.get('film_s', 0):.0f} s "
        f"(rendering {t.get('render_s', 0):.0f} s), watching {t.get('watch_s', 0):.0f} s (summed over workers).",
    ]
    return "\n".join(lines)


def perception_eval(*, episodes: int = 50, steps: int = EVAL_STEPS, seed: int = 0, camera: str = "front",
                    fps: float = EVAL_FPS, probes: int = 3, workers: int = 1, out: str = "renders/perception",
                    json_path: str | None = None, resume: bool = False, progress: bool = True,
                    executor: str = "local", ray_address: str | None = None, randomize: bool = True) -> dict:
    """``lor-sim perception-eval``: the summary of :func:`summarise`, plus the files written."""
    from lor_sim.experiments.core.runner import run_units
    from lor_sim.io import atomic_write_json, check_writable

    from lor_sim.experiments.core import executors

    settings = EvalSettings(episodes=episodes, steps=steps, seed=seed, camera=camera, fps=fps, probes=probes,
                            randomize=randomize)
    check_camera(camera)
    executors.start(executor, workers, ray_address)
    json_file = check_writable(json_path) if json_path else None
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    png = check_writable(out_dir / "perception_confusion.png")
    t0 = time.perf_counter()
    from lor_sim.sim.world import asset_hash

    signature = {"stage": "perception-eval", **settings.to_dict(), "model_hash": asset_hash()}
    units = run_units([f"episode/{i}" for i in range(episodes)],
                      partial(episode_unit, settings.to_dict(), str(out_dir / "worst")), workers=workers,
                      checkpoint=out_dir / "partial_perception_eval.json", signature=signature, resume=resume,
                      progress=progress, description="perception-eval", executor=executor, ray_address=ray_address)
    summary = summarise(settings, units, time.perf_counter() - t0)
    summary["confusion_png"] = str(plot_confusions(summary, png))
    summary["episodes"] = list(units.values())
    summary = json.loads(json.dumps(summary, default=_json_default))
    if json_file is not None:
        atomic_write_json(json_file, summary)
        summary["json"] = str(json_file)
    (out_dir / "partial_perception_eval.json").unlink(missing_ok=True)
    return summary


def check_camera(camera: str) -> None:
    """``ValueError`` naming the scene's cameras unless ``camera`` is one of them."""
    from lor_sim.sim import RecyclingScene
    from lor_sim.sim.calibration import camera_names

    names = camera_names(RecyclingScene(seed=0).physics)
    if camera not in names:
        raise ValueError(f"unknown camera {camera!r}; the scene's cameras are: {', '.join(names)}")


def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    raise TypeError(f"not JSON-serialisable: {type(value).__name__}")


__all__ = ["EvalSettings", "check_camera", "confusion", "episode_unit", "perception_eval", "plot_confusions",
           "summarise", "summary_markdown"]
