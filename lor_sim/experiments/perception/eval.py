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
import tempfile
import time
from pathlib import Path

import numpy as np

from lor_sim.experiments.perception.scoring import MISSED, UNKNOWN, counts, label, score
from lor_sim.game.spec import PAPER_GAME, Game
from lor_sim.io import prepare_folder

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
    anywhere the slots hold them (up to +-20 mm)."""
    suboptimal_prob: float = 0.5
    probes: int = 3
    worst_cases: int = 12
    randomize: bool = True
    slots: int = 2
    """The robot's table's size (its game's states and actions are what is read)."""

    def __post_init__(self):
        for name in ("episodes", "steps", "width", "height"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if not self.fps > 0:
            raise ValueError(f"fps must be positive, got {self.fps}")
        if self.probes < 0:
            raise ValueError(f"probes must be 0 or more, got {self.probes}")

    def to_dict(self) -> dict:
        """The settings as JSON (``slots`` only when it is not the paper's 2, so a two-slot
        evaluation's files and checkpoints are as they were)."""
        out = {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}
        if self.slots == 2:
            del out["slots"]
        return out

    @property
    def game(self) -> Game:
        return PAPER_GAME if self.slots == 2 else Game(slots=self.slots)


# ------------------------------------------------------------------ one episode


def episode_unit(settings_dict: dict, out_dir: str | None, key: str) -> dict:
    """``episode/<i>``: film, watch and score one episode (module docstring)."""
    from lor_sim.experiments.episodes.truth import film_episode, probe_frames
    from lor_sim.experiments.perception.watching import scene_view
    from lor_sim.lor.experts import expert_policy
    from lor_sim.perception.frames import read_frames
    from lor_sim.perception.state import recognise_state
    from lor_sim.perception.watch import watch_frames
    from lor_sim.sim import RecyclingScene
    from lor_sim.sim.appearance import sample_conditions

    settings = EvalSettings(**{k: tuple(v) if isinstance(v, list) else v for k, v in settings_dict.items()})
    episode = int(key.split("/")[1])
    scene_ss, policy_ss, look_ss, probe_ss = np.random.SeedSequence([settings.seed, episode, 7]).spawn(4)
    look = np.random.default_rng(look_ss)
    jitter = float(look.uniform(*settings.jitter))
    scene = RecyclingScene(seed=np.random.default_rng(scene_ss), jitter=jitter, randomize=settings.randomize,
                           appearance=None, slots=settings.slots)  # the viewing conditions are this evaluation's own
    model = scene.physics.model.ptr
    calibration, table = scene_view(settings.camera, settings.width, settings.height,  # the nominal camera, table
                                    settings.slots)
    conditions = sample_conditions(model, look)
    crf = int(look.integers(settings.crf[0], settings.crf[1] + 1))
    policy = expert_policy("suboptimal", suboptimal_prob=settings.suboptimal_prob, task=scene.game)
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
            probe_results.append({"truth": p["label"], "seen": label(reading), "confidence": reading.confidence,
                                  "reason": reading.reason, "hidden": p["hidden"]})
        records = score(filmed, watched)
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


def _save_worst(records, probes, probe_results, video, watched, table, out_dir, key) -> list[str]:
    """Annotated images of every wrong or unknown reading of this episode (at most a few)."""
    import cv2

    from lor_sim.io import atomic_path
    from lor_sim.perception.debug import draw_action, draw_state
    from lor_sim.perception.frames import read_frames
    from lor_sim.perception.state import recognise_state

    folder = Path(out_dir)
    prepare_folder(folder)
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

    def save(image, name):
        path = folder / f"{stem}_{name}.png"
        with atomic_path(path) as temp:
            cv2.imwrite(str(temp), image[:, :, ::-1])
        saved.append(str(path))

    for index, frame in enumerate(read_frames(video)):
        for kind, r in wanted.get(index, ()):
            if kind == "state":
                image = draw_state(frame, recognise_state(frame, calibration, table), calibration, table,
                                   caption=f"truth {r['truth']}: ")
            else:
                image = draw_action(frame, watched.actions[r["motion"]], scale=frame.shape[1] / 320,
                                    caption=f"truth {r['truth']}: ")
            save(image, f"{kind}_{r['step']}")
    for i, (p, result) in enumerate(zip(probes, probe_results)):
        if result["seen"] != result["truth"]:
            save(draw_state(p["frame"], recognise_state(p["frame"], calibration, table), calibration, table,
                            caption=f"probe, truth {result['truth']}: "), f"probe_{i}")
    return saved


# ------------------------------------------------------------------ the whole evaluation


def confusion(records: list[dict], labels: tuple[str, ...]) -> dict:
    """``matrix[truth][seen]`` counts, ``seen`` over the labels plus unknown and missed."""
    columns = list(labels) + [UNKNOWN, MISSED]
    matrix = {t: {c: 0 for c in columns} for t in labels}
    for r in records:
        matrix[r["truth"]][r["seen"] if r["seen"] in columns else UNKNOWN] += 1
    return {"labels": list(labels), "columns": columns, "matrix": matrix}


def _accuracy(records: list[dict]) -> dict:
    c = counts(records)
    n, correct, unknown = c["n"], c["correct"], c["unknown"]
    return {"n": n, "correct": correct, "accuracy": correct / n if n else None, "unknown": unknown,
            "wrong": c["wrong"], "accuracy_of_known": correct / (n - unknown) if n > unknown else None}


def _probe_summary(probes: list[dict]) -> dict:
    hidden = [p for p in probes if max(p["hidden"]) > HIDDEN_LIMIT]
    visible = [p for p in probes if max(p["hidden"]) <= HIDDEN_LIMIT]
    honest = sum(p["seen"] in (p["truth"], UNKNOWN) for p in hidden)
    return {"n": len(probes), "mostly_visible": _accuracy(visible),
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
        "states": {**_accuracy(states), "confusion": confusion(states, settings.game.states)},
        "actions": {**_accuracy(actions), "confusion": confusion(actions, settings.game.actions)},
        "probes": _probe_summary(probes),
        "segmentation": {"primitives": sum(u["primitives"] for u in units.values()),
                         "motions_seen": sum(u["motions_seen"] for u in units.values()),
                         "missed": sum(r["seen"] == MISSED for r in actions),
                         "spurious": sum(u["spurious_motions"] for u in units.values())},
        "registration": {"corrected": sum(u["registration"]["corrected"] for u in units.values()),
                         "episodes": len(units), "median_residual_px": float(np.median(residuals)) if residuals else None},
        "errors": {"states": [dict(r, episode=k) for k, u in units.items() for r in u["states"] if r["seen"] != r["truth"]],
                   "actions": [dict(r, episode=k) for k, u in units.items() for r in u["actions"] if r["seen"] != r["truth"]]},
        "worst_cases": worst,
        "timings": {"wall_s": wall_s, "frames_filmed": frames, **{f"{k}_s": v for k, v in seconds.items()}},
    }


__all__ = ["EvalSettings", "confusion", "episode_unit", "summarise"]
