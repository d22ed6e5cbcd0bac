"""``lor-sim perception-sweep``: learning from a camera that gets worse (the paper's §6, partial observability).

The paper leaves "partially observable environments" to future work (§6).  Here the
demonstrations reach the learner through the camera, and the camera is degraded step by
step along one axis at a time: resolution (down to 160x120), sensor noise, blur, an occluder
in front of the table, and fewer frames per primitive.  At every level:

1. each expert's filmed demonstration (filmed once, nominal viewing, :func:`film_unit`) is
   decoded, degraded (:class:`lor_sim.perception.degrade.Degradation`) and watched with the
   calibration that fits the degraded frames;
2. recognition is scored against the physics' ground truth (states and actions: correct,
   unknown, wrong);
3. the watched demonstration (transitions; unknown steps left out, cut after its last visit
   to the empty table like every physics demonstration) is given to the paper's methods on
   the game's model: Methods 4.1.1-4.1.4 as in Table 1 (``runs`` seeded Q-learning runs, %
   of the 200 steps at the goal), Method 4.2.1 as in Table 2 and Method 4.2.2 as in Table 3
   (known model for both experts, and the "no model" column), each counted in non-optimal
   states.

Each level is one unit of :func:`lor_sim.experiments.core.runner.run_units` (key
``<axis>/<value>``), so the sweep has ``--workers``, checkpoints and ``--resume``.  The
report holds every number, a figure (recognition, Table 1 goal fraction and Table 3
non-optimal states against degradation) and a finding written from the numbers
(:func:`lor_sim.experiments.reports.perception.finding`).
"""

from __future__ import annotations

import dataclasses
import time
import zlib
from pathlib import Path

import numpy as np

from lor_sim.experiments.perception.scoring import counts, score
from lor_sim.game.labels import EMPTY_INDEX, action_index, state_index
from lor_sim.game.rules import GAMMA

AXES = {
    "resolution": [(640, 480), (320, 240), (160, 120), (120, 90), (80, 60)],
    "noise": [0.0, 12.0, 24.0, 40.0, 64.0],
    "blur": [0.0, 2.0, 4.0, 8.0, 12.0],
    "occluder": [0.0, 0.2, 0.35, 0.5, 0.65],
    "frame_stride": [1, 2, 3, 4, 6],
}
"""The levels of each axis; the first is the undegraded camera."""
BASE_FPS = 6.25
TABLE1_METHODS = ("4.1.1", "4.1.2", "4.1.3", "4.1.4")
TABLE3_COLUMNS = {"optimal": ("optimal", "known"), "suboptimal": ("suboptimal", "known"),
                  "no-model": ("optimal", "estimated")}


@dataclasses.dataclass(frozen=True)
class SweepSettings:
    seed: int = 0
    steps: int = 150
    fps: float = BASE_FPS
    runs: int = 1000
    birl_steps: int = 20_000
    camera: str = "front"
    axes: tuple[str, ...] = tuple(AXES)

    def __post_init__(self):
        unknown = [a for a in self.axes if a not in AXES]
        if unknown:
            raise ValueError(f"unknown sweep axes {unknown}; the axes are {', '.join(AXES)}")
        if self.steps < 2 or self.runs < 1 or self.birl_steps < 1 or not self.fps > 0:
            raise ValueError("steps must be 2 or more, runs and birl_steps positive, fps positive")

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


def degradation_of(axis: str, value, table_box: tuple[float, float, float, float]):
    """The :class:`Degradation` of one level (the occluder covers the table's image from its
    near edge up, over ``value`` of its height)."""
    from lor_sim.perception.degrade import Degradation

    if axis == "resolution":
        width, height = value
        return Degradation(width=int(width), height=int(height))
    if axis == "noise":
        return Degradation(noise=float(value))
    if axis == "blur":
        return Degradation(blur=float(value))
    if axis == "occluder":
        x0, y0, x1, y1 = table_box
        return Degradation(occluder=(x0, y1 - float(value) * (y1 - y0), x1, y1) if value > 0 else None)
    return Degradation(frame_stride=int(value))


def _level_key(axis: str, value) -> str:
    return f"{axis}/{value[0]}x{value[1]}" if axis == "resolution" else f"{axis}/{value}"


# ------------------------------------------------------------------ filming (sim side)


def film_unit(params: tuple[dict, str], key: str) -> dict:
    """``film/<expert>``: the expert plays ``steps`` primitives on the robot, filmed."""
    from lor_sim.experiments.episodes.truth import film_episode
    from lor_sim.lor.experts import expert_policy
    from lor_sim.sim import RecyclingScene

    settings_dict, folder = params
    settings = SweepSettings(**{k: tuple(v) if isinstance(v, list) else v for k, v in settings_dict.items()})
    expert = key.split("/")[1]
    k = {"optimal": 0, "suboptimal": 1}[expert]
    scene = RecyclingScene(seed=np.random.SeedSequence([settings.seed + k, 0]))
    video = Path(folder) / f"sweep_{expert}.mp4"
    filmed = film_episode(scene, expert_policy(expert), np.random.default_rng([settings.seed + k, 1]),
                          settings.steps, video, settings.camera, 640, 480, settings.fps, 18)
    return {"video": str(video), "steps": filmed["steps"], "spans": filmed["spans"], "faulted": filmed["faulted"],
            "fps": filmed["fps"], "frames": filmed["frames"], "render_s": filmed["render_s"]}


# ------------------------------------------------------------------ one level


def _cut_at_goal(x, a, y):
    hits = [i for i, v in enumerate(y) if v == EMPTY_INDEX]
    n = hits[-1] + 1 if hits else len(x)
    return x[:n], a[:n], y[:n]


def _truth_record(film: dict) -> dict:
    steps = [s for i, s in enumerate(film["steps"]) if i not in film["faulted"]]
    x = [state_index(s[0]) for s in steps]
    a = [action_index(s[1]) for s in steps]
    y = [state_index(s[2]) for s in steps]
    x, a, y = _cut_at_goal(x, a, y)
    return {"x": x, "a": a, "y": y}


def _watched_record(result) -> dict:
    from lor_sim.experiments.perception.watching import demonstration_from_watch

    demo, account = demonstration_from_watch(result, "transitions")
    if demo is None:
        return {"x": [], "a": [], "y": [], "dropped": len(account["dropped"])}
    x, a, y = _cut_at_goal(demo.x.tolist(), demo.a.tolist(), demo.y.tolist())
    return {"x": x, "a": a, "y": y, "dropped": len(account["dropped"])}


def learn_from(records: dict[str, dict], settings: SweepSettings) -> dict:
    """Methods 4.1.1-4.1.4 (goal fraction), 4.2.1 and 4.2.2 (non-optimal states) on the game's
    model from each expert's demonstration record ``{"x", "a", "y"}`` (empty: no demonstration)."""
    from lor_sim.experiments.tables.physics import pool_rollouts
    from lor_sim.experiments.tables.table1 import learn_batch, mean_ci95
    from lor_sim.game.rules import reward_vector, transition_matrix
    from lor_sim.lor.demonstration import from_transitions
    from lor_sim.lor.methods import infer_reward, non_optimal_states
    from lor_sim.lor.unknown_task import learn_goal_state

    P, r = transition_matrix(), reward_vector()
    config, streams = _q_runs(settings)
    table1, table2, table3 = {}, {}, {}
    for expert, record in records.items():
        have = len(record["x"]) > 0
        pool = [{"x": record["x"], "a": record["a"], "r": [float(r[v]) for v in record["x"]], "y": record["y"]}]
        demos = pool_rollouts(pool, settings.runs) if have else None
        for method in TABLE1_METHODS:
            run = learn_batch(method, demos, streams, config, P=P, r=r)
            mean, lo, hi = mean_ci95(run.goal_visits / config.steps)
            table1.setdefault(method, {})[expert] = {"mean": float(mean), "ci95": [float(lo), float(hi)]}
        if have:
            demo = from_transitions("states", np.array(record["x"]), np.array(record["a"]),
                                    r[np.array(record["x"])], np.array(record["y"]), expert, "physics")
            table2[expert] = len(non_optimal_states(learn_goal_state(demo, P, GAMMA).policy, GAMMA))
        else:
            table2[expert] = None
    for column, (expert, model) in TABLE3_COLUMNS.items():
        record = records[expert]
        if not record["x"]:
            table3[column] = None
            continue
        result = infer_reward(record["x"], record["a"], record["y"], np.random.default_rng(settings.seed),
                              P=P if model == "known" else None, n_steps=settings.birl_steps, gamma=GAMMA)
        table3[column] = len(non_optimal_states(result.map_policy, GAMMA))
    return {"table1": table1, "table2": table2, "table3": table3}


def pure_rl(settings: SweepSettings) -> float:
    """Table 1's pure RL (no demonstration) on the same runs: what every method falls back to."""
    from lor_sim.experiments.tables.table1 import learn_batch

    config, streams = _q_runs(settings)
    run = learn_batch("pure-rl", None, streams, config)
    return float(np.mean(run.goal_visits / config.steps))


def _q_runs(settings: SweepSettings):
    """Table 1's Q-learning settings and the streams of its ``runs`` seeded runs (the same in every cell)."""
    from lor_sim.experiments.tables.table1 import run_streams
    from lor_sim.mdp.qlearning import QLearningConfig

    config = QLearningConfig(steps=200, gamma=GAMMA)
    return config, run_streams(settings.seed, range(settings.runs), config.steps, 1)


def _recognition(film: dict, result) -> dict:
    scored = score(film, result)
    out = {}
    for name in ("states", "actions"):
        c = counts(scored[name])
        out[name] = {**c, "accuracy": c["correct"] / c["n"] if c["n"] else None}
    out["spurious_motions"] = scored["spurious_motions"]
    return out


def level_unit(params: tuple[dict, dict], key: str) -> dict:
    """``<axis>/<value>``: degrade, watch, score and learn at one level (module docstring)."""
    from lor_sim.experiments.perception.watching import scene_view
    from lor_sim.perception.frames import read_frames
    from lor_sim.perception.watch import NoRobotError, NoTableError, watch_frames

    settings_dict, films = params
    settings = SweepSettings(**{k: tuple(v) if isinstance(v, list) else v for k, v in settings_dict.items()})
    axis, text = key.split("/", 1)
    value = next(v for v in AXES[axis] if _level_key(axis, v) == key)
    calibration, table = scene_view(settings.camera, 640, 480)
    corners = calibration.project(table.table_corners())
    box = (corners[:, 0].min() / 640, corners[:, 1].min() / 480, corners[:, 0].max() / 640, corners[:, 1].max() / 480)
    degradation = degradation_of(axis, value, box)
    out = {"axis": axis, "value": list(value) if isinstance(value, tuple) else value, "key": key,
           "degradation": degradation.to_dict(), "experts": {}}
    records, t0 = {}, time.perf_counter()
    for expert, film in films.items():
        rng = np.random.default_rng([settings.seed, 11, zlib.crc32(f"{key}/{expert}".encode())])
        try:
            result = watch_frames(degradation.frames(read_frames(film["video"]), rng),
                                  degradation.calibration(calibration), table, degradation.fps(film["fps"]))
        except (NoTableError, NoRobotError) as err:
            out["experts"][expert] = {"failed": str(err)}
            records[expert] = {"x": [], "a": [], "y": []}
            continue
        strided = dict(film, spans=[(a // degradation.frame_stride, -(-b // degradation.frame_stride))
                                    for a, b in film["spans"]])
        records[expert] = _watched_record(result)
        out["experts"][expert] = {**_recognition(strided, result), "demo_steps": len(records[expert]["x"]),
                                  "dropped_steps": records[expert].get("dropped", 0)}
    out["watch_s"] = time.perf_counter() - t0
    out["learning"] = learn_from(records, settings)
    return out


# ------------------------------------------------------------------ the whole sweep


__all__ = ["AXES", "SweepSettings", "degradation_of", "learn_from"]
