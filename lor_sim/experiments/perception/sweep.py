"""``lor-sim perception-sweep``: learning from a camera that gets worse (the paper's §6, partial observability).

The paper leaves "partially observable environments" to future work (§6).  Here the
demonstrations reach the learner through the camera, and the camera is degraded step by
step along one axis at a time: resolution (down to 160x120), sensor noise, blur, an occluder
in front of the table, and fewer frames per primitive.  At every level:

1. each expert's filmed demonstration (filmed once, nominal viewing, :func:`film_units`) is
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
report holds every number, two figures (recognition against degradation; Table 1 goal
fraction and Table 3 non-optimal states against degradation) and a finding written from the
numbers (:func:`finding`).
"""

from __future__ import annotations

import dataclasses
import zlib
import json
import time
from functools import partial
from pathlib import Path

import numpy as np

from lor_sim.game.rules import GAMMA
from lor_sim.game.labels import EMPTY_INDEX, N_ACTIONS, N_STATES, action_index, state_index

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
    from lor_sim.experiments.tables.table1 import learn_batch, mean_ci95, run_streams
    from lor_sim.lor.methods import BIRL_DEFAULTS, non_optimal_states
    from lor_sim.experiments.tables.physics import pool_rollouts
    from lor_sim.game.rules import reward_vector, transition_matrix
    from lor_sim.lor.demonstration import from_transitions
    from lor_sim.lor.unknown_task import learn_goal_state
    from lor_sim.mdp.birl import birl_from_transitions
    from lor_sim.mdp.qlearning import QLearningConfig

    P, r = transition_matrix(), reward_vector()
    config = QLearningConfig(steps=200, gamma=GAMMA)
    streams = run_streams(settings.seed, range(settings.runs), config.steps, 1)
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
        result = birl_from_transitions(np.array(record["x"]), np.array(record["a"]), np.array(record["y"]), GAMMA,
                                       BIRL_DEFAULTS["alpha"], np.random.default_rng(settings.seed),
                                       P=P if model == "known" else None, n_states=N_STATES, n_actions=N_ACTIONS,
                                       n_steps=settings.birl_steps, r_max=BIRL_DEFAULTS["r_max"],
                                       delta=BIRL_DEFAULTS["delta"])
        table3[column] = len(non_optimal_states(result.map_policy, GAMMA))
    return {"table1": table1, "table2": table2, "table3": table3}


def pure_rl(settings: SweepSettings) -> float:
    """Table 1's pure RL (no demonstration) on the same runs: what every method falls back to."""
    from lor_sim.experiments.tables.table1 import learn_batch, run_streams
    from lor_sim.mdp.qlearning import QLearningConfig

    config = QLearningConfig(steps=200, gamma=GAMMA)
    run = learn_batch("pure-rl", None, run_streams(settings.seed, range(settings.runs), config.steps, 1), config)
    return float(np.mean(run.goal_visits / config.steps))


def _recognition(film: dict, result) -> dict:
    from lor_sim.experiments.perception.eval import _score

    scored = _score(film, result)
    out = {}
    for name in ("states", "actions"):
        records = scored[name]
        n = len(records)
        correct = sum(r["seen"] == r["truth"] for r in records)
        unknown = sum(r["seen"] in ("unknown", "missed") for r in records)
        out[name] = {"n": n, "correct": correct, "unknown": unknown, "wrong": n - correct - unknown,
                     "accuracy": correct / n if n else None}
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


def _mean_accuracy(level: dict, name: str) -> float | None:
    values = [e[name]["correct"] for e in level["experts"].values() if name in e]
    totals = [e[name]["n"] for e in level["experts"].values() if name in e]
    return sum(values) / sum(totals) if sum(totals) else None


def _correlation(a: list[float], b: list[float]) -> float | None:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 3 or a.std() == 0 or b.std() == 0:
        return None
    return float(np.corrcoef(a, b)[0, 1])


def _losses(level: dict) -> dict[str, float]:
    """What the camera took from the demonstrations at one level, as shares (0..1)."""
    experts = [e for e in level["experts"].values() if "states" in e]
    if not experts:
        return {"states": 1.0, "actions": 1.0, "steps": 1.0, "wrong": 0.0}
    share = lambda name: 1 - sum(e[name]["correct"] for e in experts) / max(1, sum(e[name]["n"] for e in experts))
    steps = 1 - sum(e["demo_steps"] for e in experts) / max(1, sum(e["states"]["n"] - 1 for e in experts))
    wrong = sum(e[n]["wrong"] for e in experts for n in ("states", "actions"))
    readings = sum(e[n]["n"] for e in experts for n in ("states", "actions"))
    return {"states": share("states"), "actions": share("actions"), "steps": max(0.0, steps),
            "wrong": wrong / max(1, readings)}


READS = {"4.1.1": "the path of states only", "4.1.2": "which action was taken in which state",
         "4.1.3": "the transitions, as a model", "4.1.4": "the transitions with their rewards, replayed in order"}
"""What each known-task method reads of a demonstration (§4.1)."""


def finding(levels: dict[str, dict], truth: dict, pure: float) -> list[str]:
    """Sentences comparing each method's result at every level with its result from the
    ground-truth demonstrations, with pure RL's ``pure`` (no demonstration), and with what the
    camera lost at that level (all from numbers)."""
    sentences = []
    count = lambda field: sum(e[n][field] for lv in levels.values() for e in lv["experts"].values() if "states" in e
                              for n in ("states", "actions"))
    wrong, unknown, seen = count("wrong"), count("unknown"), count("n")
    sentences.append(f"Over all levels the watcher gave {wrong} wrong labels ({100 * wrong / max(1, seen):.1f} %) and "
                     f"{unknown} unknowns ({100 * unknown / max(1, seen):.1f} %) in {seen} readings; unknown steps are "
                     "left out, so "
                     + ("a worse camera mostly gives a shorter demonstration rather than a false one."
                        if wrong * 5 < unknown else "a worse camera gives a demonstration both shorter and partly false."))
    for axis in dict.fromkeys(k.split("/")[0] for k in levels):
        keys = [k for k in levels if k.startswith(axis + "/")]
        broken = next((k for k in keys if _losses(levels[k])["states"] > 0.05 or _losses(levels[k])["actions"] > 0.05),
                      None)
        sentences.append(f"{axis}: recognition holds (at most 5 % lost) up to {keys[-1].split('/', 1)[1]}" if broken
                         is None else f"{axis}: recognition first loses more than 5 % at {broken.split('/', 1)[1]} "
                         f"({100 * (1 - _losses(levels[broken])['states']):.0f} % of states and "
                         f"{100 * (1 - _losses(levels[broken])['actions']):.0f} % of actions right).")
    t1 = truth["table1"]
    drops = {m: [] for m in TABLE1_METHODS}
    losses = {k: _losses(level) for k, level in levels.items()}
    for key, level in levels.items():
        for m in TABLE1_METHODS:
            cells = level["learning"]["table1"][m]
            drops[m].append(np.mean([t1[m][e]["mean"] - cells[e]["mean"] for e in cells]))
    mean_drop = {m: float(np.mean(d)) for m, d in drops.items()}
    for m in TABLE1_METHODS:
        worst = int(np.argmax(drops[m]))
        r = {name: _correlation(drops[m], [losses[k][name] for k in levels])
             for name in ("states", "actions", "steps", "wrong")}
        best = max((n for n in r if r[n] is not None), key=lambda n: r[n], default=None)
        what = {"states": "states lost", "actions": "actions lost", "steps": "steps left out",
                "wrong": "wrong labels"}
        why = (f"; its losses follow the {what[best]} most closely (r = {r[best]:.2f} across levels; states lost "
               f"{_r(r['states'])}, actions lost {_r(r['actions'])}, steps left out {_r(r['steps'])}, wrong labels "
               f"{_r(r['wrong'])})" if best else "")
        sentences.append(f"Method {m} reads {READS[m]}: {100 * mean_drop[m]:.1f} points of Table 1's goal fraction "
                         f"lost on average over the levels, at most {100 * drops[m][worst]:.1f} (at "
                         f"{list(levels)[worst]}){why}.")
    order = sorted(TABLE1_METHODS, key=lambda m: mean_drop[m])
    below = {m: [k for k, lv in levels.items() if np.mean([c["mean"] for c in lv["learning"]["table1"][m].values()])
                 < pure - 0.005] for m in TABLE1_METHODS}
    lowest = {m: min(b, key=lambda k: np.mean([c["mean"] for c in levels[k]["learning"]["table1"][m].values()]))
              for m, b in below.items() if b}
    text = (f"Of the known-task methods {order[0]} degrades most gracefully and {order[-1]} least.  With no "
            f"demonstration left every one of them falls back to pure RL ({100 * pure:.1f} %)")
    if lowest:
        text += ("; " + "; ".join(f"{m} falls below it at {len(below[m])} level{'s' if len(below[m]) > 1 else ''} "
                                  f"(lowest at {k})" for m, k in lowest.items())
                 + ": a step left out costs a method only part of its head start, a misread step is believed and "
                   "can cost more than no demonstration at all.")
    else:
        text += ", and none falls below it."
    sentences.append(text)
    for name, table in (("Method 4.2.1 (Table 2)", "table2"), ("Method 4.2.2 (Table 3)", "table3")):
        base = truth[table]
        empty = sum(1 for lv in levels.values() for v in lv["learning"][table].values() if v is None)
        worse = [(v - base[c], k, c, v) for k, lv in levels.items() for c, v in lv["learning"][table].items()
                 if v is not None and base.get(c) is not None and v > base[c]]
        cells = sum(len(lv["learning"][table]) for lv in levels.values())
        if not worse:
            sentences.append(f"{name} learns a policy as good as from the truth in every cell where a demonstration "
                             f"is left ({empty} of {cells} cells have none).")
            continue
        delta, key, column, value = max(worse)
        sa, aa = 1 - losses[key]["states"], 1 - losses[key]["actions"]
        sentences.append(f"{name} is worse than from the truth in {len(worse)} of {cells} cells ({empty} have no "
                         f"demonstration left); worst at {key} ({column}: {value} non-optimal states against "
                         f"{base[column]}), where {100 * sa:.0f} % of states and {100 * aa:.0f} % of actions are "
                         f"recognised and {100 * losses[key]['steps']:.0f} % of the steps are left out.")
    return sentences


def _r(value) -> str:
    return "-" if value is None else f"{value:.2f}"


def _fmt_pct(value) -> str:
    return "-" if value is None else f"{100 * value:.0f} %"


def plot_sweep(summary: dict, path: Path) -> Path:
    """Recognition, Table 1 goal fraction and Table 3 non-optimal states against each axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lor_sim.io import atomic_path

    axes = summary["settings"]["axes"]
    fig, grid = plt.subplots(3, len(axes), figsize=(4 * len(axes), 10), squeeze=False)
    truth = summary["truth"]["learning"]
    for col, axis in enumerate(axes):
        keys = [k for k in summary["levels"] if k.startswith(axis + "/")]
        labels = [k.split("/", 1)[1] for k in keys]
        xs = np.arange(len(keys))
        top, mid, low = grid[0, col], grid[1, col], grid[2, col]
        for name in ("states", "actions"):
            top.plot(xs, [100 * (_mean_accuracy(summary["levels"][k], name) or 0) for k in keys], "o-", label=name)
        top.set_ylim(0, 102)
        top.set_title(axis)
        top.set_ylabel("recognised correctly (%)" if col == 0 else "")
        for method in TABLE1_METHODS:
            line = mid.plot(xs, [100 * summary["levels"][k]["learning"]["table1"][method]["optimal"]["mean"]
                                 for k in keys], "o-", label=method)[0]
            mid.axhline(100 * truth["table1"][method]["optimal"]["mean"], color=line.get_color(), ls=":", lw=0.8)
        mid.set_ylabel("Table 1 goal fraction (%),\noptimal demonstration" if col == 0 else "")
        for column in TABLE3_COLUMNS:
            values = [summary["levels"][k]["learning"]["table3"][column] for k in keys]
            low.plot(xs, [np.nan if v is None else v for v in values], "o-", label=column)
        low.set_ylim(-0.5, 16.5)
        low.set_ylabel("Table 3 non-optimal states\n(Method 4.2.2)" if col == 0 else "")
        for ax in (top, mid, low):
            ax.set_xticks(xs, labels, rotation=30, fontsize=8)
        if col == 0:
            for ax in (top, mid, low):
                ax.legend(fontsize=7)
    fig.suptitle("Learning from a degraded camera (dotted: from the ground-truth demonstration)")
    fig.tight_layout()
    with atomic_path(path) as temp:
        fig.savefig(temp, format="png", dpi=100)
    plt.close(fig)
    return path


def perception_sweep(*, seed: int = 0, steps: int = 150, fps: float = BASE_FPS, runs: int = 1000,
                     birl_steps: int = 20_000, camera: str = "front", axes: tuple[str, ...] = tuple(AXES),
                     workers: int = 1, out: str = "renders/perception_sweep", json_path: str | None = None,
                     resume: bool = False, progress: bool = True, executor: str = "local",
                     ray_address: str | None = None) -> dict:
    """``lor-sim perception-sweep``: the report of the module docstring; writes the figure and JSON."""
    from lor_sim.experiments.perception.eval import _json_default, check_camera
    from lor_sim.experiments.core.runner import run_units
    from lor_sim.io import atomic_write_json, check_writable
    from lor_sim.sim.world import asset_hash

    from lor_sim.experiments.core import executors

    settings = SweepSettings(seed=seed, steps=steps, fps=fps, runs=runs, birl_steps=birl_steps, camera=camera,
                             axes=tuple(axes))
    check_camera(camera)
    executors.start(executor, workers, ray_address)
    json_file = check_writable(json_path) if json_path else None
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    png = check_writable(out_dir / "perception_sweep.png")
    t0 = time.perf_counter()
    base = {"stage": "perception-sweep", **settings.to_dict(), "model_hash": asset_hash()}
    films = run_units([f"film/{e}" for e in ("optimal", "suboptimal")], partial(film_unit, (settings.to_dict(),
                      str(out_dir))), workers=workers, checkpoint=out_dir / "partial_sweep_films.json",
                      signature={**base, "stage": "perception-sweep films"}, resume=resume, progress=progress,
                      description="filming", executor=executor, ray_address=ray_address)
    films = {k.split("/")[1]: v for k, v in films.items()}
    keys = [_level_key(a, v) for a in settings.axes for v in AXES[a]]
    levels = run_units(keys, partial(level_unit, (settings.to_dict(), films)), workers=workers,
                       checkpoint=out_dir / "partial_sweep_levels.json", signature=base, resume=resume,
                       progress=progress, description="perception-sweep", executor=executor, ray_address=ray_address)
    truth = {"learning": learn_from({e: _truth_record(f) for e, f in films.items()}, settings),
             "pure_rl": pure_rl(settings)}
    summary = {"settings": settings.to_dict(), "films": films, "truth": truth, "levels": levels}
    summary["finding"] = finding(levels, truth["learning"], truth["pure_rl"])
    summary["figure"] = str(plot_sweep(summary, png))
    summary["wall_s"] = time.perf_counter() - t0
    summary = json.loads(json.dumps(summary, default=_json_default))
    if json_file is not None:
        atomic_write_json(json_file, summary)
        summary["json"] = str(json_file)
    for name in ("partial_sweep_films.json", "partial_sweep_levels.json"):
        (out_dir / name).unlink(missing_ok=True)
    return summary


def sweep_markdown(summary: dict) -> str:
    """Per level: recognition and what the methods learn, as a Markdown table, then the finding."""
    t = summary["truth"]["learning"]
    head = ("| level | states | actions | 4.1.1 | 4.1.2 | 4.1.3 | 4.1.4 | 4.2.1 non-opt. (opt/sub) | "
            "4.2.2 non-opt. (opt/sub/no-model) |")
    lines = [head, "|" + "---|" * 9]

    def row(name, learning, states, actions):
        cells = [f"{100 * learning['table1'][m]['optimal']['mean']:.1f}" for m in TABLE1_METHODS]
        t2 = "/".join("-" if learning["table2"][e] is None else str(learning["table2"][e]) for e in ("optimal", "suboptimal"))
        t3 = "/".join("-" if learning["table3"][c] is None else str(learning["table3"][c]) for c in TABLE3_COLUMNS)
        return f"| {name} | {states} | {actions} | " + " | ".join(cells) + f" | {t2} | {t3} |"

    lines.append(row("ground truth", t, "-", "-"))
    for key, level in summary["levels"].items():
        lines.append(row(key, level["learning"], _fmt_pct(_mean_accuracy(level, "states")),
                         _fmt_pct(_mean_accuracy(level, "actions"))))
    return "\n".join(lines + ["", "Table 1 columns: % of the 200 steps at the goal from the optimal demonstration."]
                     + [""] + summary["finding"])


__all__ = ["AXES", "SweepSettings", "degradation_of", "finding", "learn_from", "perception_sweep", "plot_sweep",
           "sweep_markdown"]
