"""The paper's Table 1 with the physics robot as the world (``reproduce --world physics``), and
what every physics table shares: the settings, the stages, the model and the demonstrations.

The symbolic experiments (:mod:`lor_sim.experiments.tables.table1`,
:mod:`lor_sim.experiments.tables.policies`) run again with three things taken from the
robot instead of the game's rules:

* **demonstrations** are played by the expert on the robot
  (:func:`lor_sim.experiments.episodes.play.play`), every action a primitive;
* **the model**, wherever a method assumes it is known (4.1.1's ``Q0``, the world of
  the model-based learner, 4.2.1 with value iteration, 4.2.2's "optimal" and
  "suboptimal" columns), is ``P[a, x, y]`` estimated from physics rollouts
  (:mod:`lor_sim.experiments.tables.model`, cached); the reward is the game's true
  ``r(x)`` (the known task of §4.1);
* **learning and execution** happen on the robot itself: Table 1's direct learners
  run Q-learning against the physics, and Tables 2-3's policies are played there
  (:mod:`lor_sim.experiments.tables.physics_policies`).

Table 1 runs each learner two ways:

* *physics model* -- ``seeds`` runs (default 1000) of vectorised Q-learning on the
  physics-estimated ``P``.  Recording 2 x 1000 physics demonstrations would take an
  hour, so a *pool* of ``K`` physics demonstrations per expert is recorded (``K`` =
  ``--physics-seeds``, or 20 when that is 0) and run ``i`` learns from demonstration
  ``i mod K``.  Run ``i``'s learner stream is the symbolic table's
  ``SeedSequence([seed, i]).spawn(2)[1]``.
* *physics direct* -- ``physics_seeds`` runs per cell (default 20), each 200
  primitives on a fresh :class:`~lor_sim.sim.RecyclingScene`: ``Q0`` from pool
  demonstration ``i``, then :func:`~lor_sim.mdp.qlearning.q_learning_env` with
  ``step(a)`` = execute the primitive, return (next state, ``r(x)`` of the state
  acted in).  The learner uses the same stream as model run ``i`` (same start state,
  same exploration coins: common random numbers across the two worlds).  A physics
  fault restarts the scene; the learner sees the restarted state as the next state,
  and the fault is counted.
* *agreement*: per cell, whether the two 95% intervals overlap and whether the
  interval of the difference of means (normal approximation, unequal variances)
  contains 0 -- the latter is the verdict reported as "agree".

Pure RL sees no demonstration: as in the symbolic table, one set of runs serves both
columns.

Random streams (all from ``--seed``): pool demonstration ``i`` -- scene and expert
from ``SeedSequence([seed, i, 1]).spawn(2)`` (the same for both experts); direct
run ``i`` -- scene ``SeedSequence([seed, i, 2])``; Tables 2-3's demonstrations -- those
of ``lor-sim record-demo --world physics --seed seed+k --steps 300`` (``k`` = 0
optimal, 1 suboptimal).

Every piece of physics work is one unit of :func:`lor_sim.experiments.core.runner.run_units`
(keys ``pool/<expert>/<i>``, ``table/<expert>``, ``<method>/<expert>/<i>``), seeded from
its key only, so the results are the same for any ``--workers`` and an interrupted run
continues with ``--resume`` from each stage's checkpoint in the output folder
(``<stage>.partial.json``, :func:`~lor_sim.experiments.core.runner.checkpoint_path`),
kept after the run so that another table of the same settings reuses its units.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import time
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

import numpy as np

from lor_sim.experiments.core.paper import TABLE_DEMO_SEED, TABLE_DEMO_STEPS
from lor_sim.experiments.core.runner import checkpoint_path, default_workers, remove_checkpoint, run_units
from lor_sim.experiments.core.stats import mean_ci95
from lor_sim.experiments.core.world import WorldSpec
from lor_sim.experiments.tables.model import DEFAULT_CACHE_DIR, DEFAULT_ROLLOUTS, PhysicsModel, default_model_path, \
    estimate_model, load_or_estimate_model
from lor_sim.experiments.tables.table1 import KnownTaskResults, goal_fraction_ceiling, learn_batch, run_known_task, \
    run_streams
from lor_sim.game.labels import ACTIONS, EMPTY_INDEX, N_ACTIONS, N_STATES, STATES, state_index
from lor_sim.game.rules import GAMMA, reward_vector
from lor_sim.game.spec import PAPER_GAME, Game
from lor_sim.lor.demonstration import Demonstration, from_transitions
from lor_sim.lor.experts import DEFAULT_DEMO_STEPS, DEFAULT_SUBOPTIMAL_PROB, EXPERTS, Rollouts, draw_starts, \
    expert_policy
from lor_sim.lor.initial_q import initial_q_batch
from lor_sim.lor.methods import BIRL_DEFAULTS
from lor_sim.lor.registry import KNOWN_TASK_METHODS, REGISTRY
from lor_sim.mdp.qlearning import QLearningConfig, q_learning_env
from lor_sim.mdp.solvers import greedy_policy, optimal_actions, policy_matrix, stationary_distribution, value_iteration
from lor_sim.io import prepare_folder

DEFAULT_DEMO_POOL = 20
"""Pool size when ``--physics-seeds 0`` leaves the direct runs out."""
ROBOT_GAMES = 20
"""Games each learnt policy (and the expert) plays on the robot for Tables 2-3."""
MAX_GAME_STEPS = 10
"""Primitives a game may take on the robot before it counts as not cleared (the
optimal expert needs at most 3)."""
DEMO_STREAM, DIRECT_SCENE_STREAM = 1, 2
PERCEPTIONS = ("ground-truth", "camera")
"""How the learner sees the demonstrations: as the physics abstraction reads them, or through
the camera (:mod:`lor_sim.experiments.perception.camera_tables`)."""
RANDOMIZED_JITTER = 0.015
"""Placement jitter (m) of the randomised robot of the report's second Table 1."""


@dataclass(frozen=True)
class PhysicsSettings:
    """Everything a physics reproduction depends on (see the module docstring).

    ``seeds``: model-based Table 1 runs; ``physics_seeds``: direct runs per cell (0
    skips them); ``demo_pool``: physics demonstrations per expert for Table 1
    (default ``physics_seeds``, or 20); ``rollouts``: physics rollouts per pair of the
    model; ``workers``: processes (default: the cores); ``out_dir``: checkpoints and
    reports; ``model_path``: the model cache (default under ``renders/physics``, one
    file per world); ``executor``: ``"local"`` or ``"ray"``, with ``ray_address``
    (``None``: a local Ray instance of ``workers`` CPUs; ``"auto"`` or ``HOST:PORT``: a
    cluster) -- the same results either way (:mod:`lor_sim.experiments.core.executors`).
    ``world`` (a physics :class:`~lor_sim.experiments.core.world.WorldSpec`: jitter, default
    the scene's 6 mm, and randomisation) is the robot's for every physics part: model,
    demonstrations, direct learning and robot games.
    """

    seeds: int = 1000
    physics_seeds: int = 20
    seed: int = 0
    steps: int = 200
    demo_steps: int = DEFAULT_DEMO_STEPS
    demo_pool: int | None = None
    table_demo_steps: int = TABLE_DEMO_STEPS
    robot_games: int = ROBOT_GAMES
    max_game_steps: int = MAX_GAME_STEPS
    rollouts: int = DEFAULT_ROLLOUTS
    birl_steps: int = BIRL_DEFAULTS["n_steps"]
    workers: int | None = None
    out_dir: Path = Path("renders/physics")
    model_path: Path | None = None
    resume: bool = False
    progress: bool = True
    executor: str = "local"
    ray_address: str | None = None
    perception: str = "ground-truth"
    camera_pool: int = 4
    perception_fps: float = 4.0
    camera: str = "front"
    world: WorldSpec = WorldSpec("physics")
    randomized_table1: bool = True

    def __post_init__(self) -> None:
        from lor_sim.experiments.core.executors import check_executor

        check_executor(self.executor, self.ray_address)
        if not isinstance(self.world, WorldSpec) or self.world.kind != "physics":
            raise ValueError(f"world must be a physics WorldSpec, got {self.world!r}")
        if self.perception not in PERCEPTIONS:
            raise ValueError(f"perception must be one of {', '.join(PERCEPTIONS)}, got {self.perception!r}")
        if self.camera_pool < 1 or not self.perception_fps > 0:
            raise ValueError("camera_pool must be positive and perception_fps above 0")
        for name in ("seeds", "steps", "demo_steps", "table_demo_steps", "robot_games", "max_game_steps",
                     "rollouts", "birl_steps"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be a positive integer, got {getattr(self, name)!r}")
        if self.physics_seeds < 0:
            raise ValueError(f"physics_seeds must be 0 or more, got {self.physics_seeds!r}")

    @property
    def pool_size(self) -> int:
        return self.demo_pool or self.physics_seeds or DEFAULT_DEMO_POOL

    @property
    def n_workers(self) -> int:
        return default_workers() if self.workers is None else self.workers

    @property
    def config(self) -> QLearningConfig:
        return QLearningConfig(steps=self.steps, gamma=GAMMA)

    def describe(self) -> dict:
        """The settings that shape the results (not workers, paths or progress)."""
        keep = ("seeds", "physics_seeds", "seed", "steps", "demo_steps", "table_demo_steps", "robot_games",
                "max_game_steps", "rollouts", "birl_steps")
        world = {k: v for k, v in self.world.signature().items() if k != "model_hash"}
        return {**{k: getattr(self, k) for k in keep}, "demo_pool": self.pool_size, **world}


@dataclass
class Timings:
    """Wall seconds per part of a run, in the order the parts ran."""

    seconds: dict[str, float] = field(default_factory=dict)

    @contextlib.contextmanager
    def part(self, name: str):
        start = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[name] = self.seconds.get(name, 0.0) + time.perf_counter() - start


def randomized_settings(settings: PhysicsSettings) -> PhysicsSettings:
    """The same run on the randomised robot: per-game masses, frictions, sizes and gains,
    objects within ``RANDOMIZED_JITTER`` (or the run's own jitter, if larger) of the
    slot centres; its own checkpoints (``out_dir/randomized``) and model cache (beside
    the run's, named for its world by ``default_model_path``)."""
    world = WorldSpec("physics", max(settings.world.placement_jitter, RANDOMIZED_JITTER), True)
    folder = DEFAULT_CACHE_DIR if settings.model_path is None else Path(settings.model_path).parent
    return dataclasses.replace(settings, world=world, out_dir=Path(settings.out_dir) / "randomized",
                               model_path=default_model_path(settings.rollouts, settings.seed, folder, world),
                               randomized_table1=False)


def _digest(obj) -> str:
    """A short hash of a JSON-able input, for checkpoint signatures."""
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:16]


def run_stage(settings: PhysicsSettings, keys: list[str], work, stage: str, signature: dict,
              description: str) -> dict:
    """:func:`~lor_sim.experiments.core.runner.run_units` with the settings' workers, executor,
    progress and resume, checkpointed at ``out_dir/<stage>.partial.json``."""
    prepare_folder(settings.out_dir)
    return run_units(keys, work, workers=settings.n_workers, checkpoint=checkpoint_path(settings.out_dir / stage),
                     signature=signature, resume=settings.resume, progress=settings.progress,
                     description=description, executor=settings.executor, ray_address=settings.ray_address)


def physics_model(settings: PhysicsSettings) -> PhysicsModel:
    """The cached physics-estimated model of ``settings.rollouts`` rollouts from ``settings.seed``;
    an estimate in progress is checkpointed at ``out_dir/model.partial.json`` (``resume``
    continues it), removed once the cache is written."""
    checkpoint = checkpoint_path(settings.out_dir / "model")
    prepare_folder(settings.out_dir)
    model = load_or_estimate_model(settings.model_path, settings.rollouts, settings.seed, settings.n_workers,
                                   settings.progress, partial(estimate_model, checkpoint=checkpoint,
                                                              resume=settings.resume),
                                   world=settings.world, executor=settings.executor, ray_address=settings.ray_address)
    remove_checkpoint(checkpoint)
    return model


def physics_optimal_mask(P: np.ndarray) -> np.ndarray:
    """``[x, a]``: actions optimal for the true reward under the model ``P``."""
    _, Q = value_iteration(P, reward_vector(), GAMMA)
    return optimal_actions(Q, atol=1e-6)


def physics_ceiling(P, game: Game = PAPER_GAME) -> float:
    """Long-run share of steps at the empty table of ``game`` of the policy optimal under ``P``
    (dense, or a :class:`~lor_sim.mdp.sparse.SparseModel`)."""
    _, Q = value_iteration(P, game.reward_vector(), GAMMA)
    chain = policy_matrix(P, greedy_policy(Q))
    chain = chain if isinstance(chain, np.ndarray) else chain.toarray()
    return float(stationary_distribution(chain)[game.empty_index])


# ------------------------------------------------------------------ the robot as a Q-learning environment


class RobotQEnv:
    """The robot as the environment of :func:`~lor_sim.mdp.qlearning.q_learning_env`.

    ``env(a) -> (y, r(x))``: the primitive ``a`` runs from the current state ``x``
    and the state read off the physics after it is ``y``.  On a physics fault the
    scene restarts cleanly (:meth:`~lor_sim.sim.scene.RecyclingScene.step_or_restart`);
    ``y`` is then the restarted state and the faults are appended to ``faults``.
    """

    def __init__(self, scene, reward: np.ndarray):
        self.scene, self.reward, self.faults = scene, reward, []

    def start(self, label: str) -> int:
        label, faults = self.scene.arrange_or_restart(label)
        self.faults += faults
        return state_index(label)

    def __call__(self, action: int) -> tuple[int, float]:
        x = state_index(self.scene.label)
        label, faults = self.scene.step_or_restart(int(action))
        self.faults += faults
        return state_index(label), float(self.reward[x])


# ------------------------------------------------------------------ demonstrations


def game_step_cap(game: Game) -> int:
    """Primitives a game may take on the robot before it is abandoned: ``MAX_GAME_STEPS`` per two
    slots (the paper's table: 10)."""
    return MAX_GAME_STEPS * game.slots // 2


def _record(expert: str, scene_seed, rng: np.random.Generator, steps: int, world: WorldSpec) -> dict:
    """``steps`` primitives of the expert on a fresh scene of ``world``'s table, cut at the last clear."""
    from lor_sim.experiments.episodes.play import episode_demonstration, play

    game = world.table_game
    episode = play(world.scene(scene_seed), expert_policy(expert, GAMMA, task=game), rng, steps=steps,
                   max_steps_per_game=game_step_cap(game))
    demo = episode_demonstration(episode, "transition-rewards", expert, None)
    physics_faults = sum(1 for f in episode.faults if "type" in f)
    return {"x": demo.x.tolist(), "a": demo.a.tolist(), "r": demo.r.tolist(), "y": demo.y.tolist(),
            "faults": physics_faults, "abandoned_games": len(episode.faults) - physics_faults}


def _demo_unit(params: tuple, key: str) -> dict:
    """``pool/<expert>/<i>`` (Table 1's pool) or ``table/<expert>`` (Tables 2-3)."""
    seed, demo_steps, table_demo_steps, world = params
    parts = key.split("/")
    if parts[0] == "pool":
        expert, run = parts[1], int(parts[2])
        scene_ss, policy_ss = np.random.SeedSequence([seed, run, DEMO_STREAM]).spawn(2)
        return _record(expert, scene_ss, np.random.default_rng(policy_ss), demo_steps, world)
    expert = parts[1]
    demo_seed = seed + TABLE_DEMO_SEED[expert]  # as ``lor-sim record-demo --world physics``
    return _record(expert, np.random.SeedSequence([demo_seed, 0]), np.random.default_rng([demo_seed, 1]),
                   table_demo_steps, world)


def record_demonstrations(settings: PhysicsSettings, pool: bool = True, tables: bool = True) -> dict[str, dict]:
    """Physics demonstrations: Table 1's pool and/or Tables 2-3's, keyed as the units."""
    keys = []
    if pool:
        keys += [f"pool/{e}/{i}" for e in EXPERTS for i in range(settings.pool_size)]
    if tables:
        keys += [f"table/{e}" for e in EXPERTS]
    signature = {"stage": "demonstrations", "seed": settings.seed, "demo_steps": settings.demo_steps,
                 "table_demo_steps": settings.table_demo_steps, **settings.world.signature()}
    work = partial(_demo_unit, (settings.seed, settings.demo_steps, settings.table_demo_steps, settings.world))
    return run_stage(settings, keys, work, "demonstrations", signature, "physics demonstrations")


def model_and_demos(settings: PhysicsSettings, model, demos, timings: Timings, **which):
    """``model`` and ``demos`` as given, or the physics model and the demonstrations
    (:func:`record_demonstrations` with ``which``) made now, each timed in ``timings``."""
    if model is None:
        with timings.part("model"):
            model = physics_model(settings)
    if demos is None:
        with timings.part("demonstrations"):
            demos = record_demonstrations(settings, **which)
    return model, demos


def demo_pool(demos: dict[str, dict], settings: PhysicsSettings) -> dict[str, list[dict]]:
    return {e: [demos[f"pool/{e}/{i}"] for i in range(settings.pool_size)] for e in EXPERTS}


def as_demonstration(record: dict, kind: str, expert: str, seed: int | None = None) -> Demonstration:
    return from_transitions(kind, np.array(record["x"]), np.array(record["a"]), np.array(record["r"]),
                            np.array(record["y"]), expert, "physics", seed)


def pool_rollouts(pool: list[dict], runs: int) -> Rollouts:
    """Padded batch of ``runs`` demonstrations, run ``i`` taking pool entry ``i mod K``."""
    chosen = [pool[i % len(pool)] for i in range(runs)]
    width = max(len(d["x"]) for d in chosen)
    arrays = {k: np.zeros((runs, width), dtype=float if k == "r" else int) for k in "xary"}
    for i, d in enumerate(chosen):
        for k in "xary":
            arrays[k][i, : len(d[k])] = d[k]
    length = np.array([len(d["x"]) for d in chosen])
    return Rollouts(arrays["x"], arrays["a"], arrays["r"], arrays["y"], length)


def pool_summary(pool: dict[str, list[dict]]) -> dict:
    return {e: {"size": len(p), "mean_length": float(np.mean([len(d["x"]) for d in p])),
                "faults": int(sum(d["faults"] for d in p))} for e, p in pool.items()}


# ------------------------------------------------------------------ Table 1


def _cells() -> list[tuple[str, str]]:
    """Cells that need their own runs: pure RL once (it sees no demonstration)."""
    return [(m, e) for m in KNOWN_TASK_METHODS for e in EXPERTS if not (m == "pure-rl" and e != EXPERTS[0])]


def _results(settings: PhysicsSettings, runs: int, fractions: dict, curves: dict, ceiling: float) -> KnownTaskResults:
    for e in EXPERTS[1:]:
        fractions[("pure-rl", e)] = fractions[("pure-rl", EXPERTS[0])]
        curves[("pure-rl", e)] = curves[("pure-rl", EXPERTS[0])]
    return KnownTaskResults(seeds=runs, steps=settings.steps, demo_steps=settings.demo_steps, config=settings.config,
                            suboptimal_prob=DEFAULT_SUBOPTIMAL_PROB, ceiling=ceiling, goal_fraction=fractions,
                            total_reward=curves)


def model_runs(settings: PhysicsSettings, P, pool: dict[str, list[dict]]):
    """``((method, expert), run)`` per cell of :func:`_cells`: ``settings.seeds`` vectorised
    Q-learning runs on the physics-estimated ``P`` of the world's table, run ``i`` from pool
    demonstration ``i mod K``."""
    game = settings.world.table_game
    streams = run_streams(settings.seed, range(settings.seeds), settings.steps, 1, game)
    r = game.reward_vector()
    for method, expert in _cells():
        demos = pool_rollouts(pool[expert], settings.seeds) if REGISTRY[method].demo_kind else None
        yield (method, expert), learn_batch(method, demos, streams, settings.config, P=P, r=r, task=game)


def run_model_table1(settings: PhysicsSettings, P: np.ndarray, pool: dict[str, list[dict]]) -> KnownTaskResults:
    """Table 1 on the physics-estimated model: ``settings.seeds`` vectorised runs per cell."""
    fractions, curves = {}, {}
    for (method, expert), run in model_runs(settings, P, pool):
        fractions[(method, expert)] = run.goal_visits / settings.steps
        curves[(method, expert)] = run.total_reward
    return _results(settings, settings.seeds, fractions, curves, physics_ceiling(P))


@dataclass(frozen=True)
class DirectInputs:
    """What every direct-learning unit reads (sent to the workers once per unit)."""

    seed: int
    config: QLearningConfig
    P: list
    pool: dict[str, list[dict]]
    world: WorldSpec


def _direct_unit(inputs: DirectInputs, key: str) -> dict:
    """``<method>/<expert>/<i>``: 200 steps of Q-learning on the robot (module docstring)."""
    method, expert, run = key.split("/")
    run = int(run)
    r = reward_vector()
    P = np.asarray(inputs.P)
    if REGISTRY[method].demo_kind is None:
        Q0 = np.zeros((N_STATES, N_ACTIONS))
    else:
        d = inputs.pool[expert][run % len(inputs.pool[expert])]
        x, a, rw, y = (np.asarray(d[k])[None] for k in "xary")
        Q0 = initial_q_batch(method, x, a, rw, y, np.ones(x.shape, bool), P, r, inputs.config)[0]
    learn_rng = np.random.default_rng(np.random.SeedSequence([inputs.seed, run]).spawn(2)[1])
    start = STATES[int(draw_starts([learn_rng])[0])]
    env = RobotQEnv(inputs.world.scene(np.random.SeedSequence([inputs.seed, run, DIRECT_SCENE_STREAM])), r)
    x0 = env.start(start)
    result = q_learning_env(env, x0, Q0, learn_rng, inputs.config, goal_state=EMPTY_INDEX)
    return {"goal_visits": int(result.goal_visits), "rewards": [int(v) for v in result.rewards],
            "faults": len(env.faults), "policy": [ACTIONS[a] for a in greedy_policy(result.Q)]}


def run_direct_table1(settings: PhysicsSettings, P: np.ndarray, pool: dict[str, list[dict]]):
    """Table 1 learnt on the robot: ``physics_seeds`` runs per cell; ``(results, faults)``."""
    n = settings.physics_seeds
    keys = [f"{m}/{e}/{i}" for m, e in _cells() for i in range(n)]
    inputs = DirectInputs(settings.seed, settings.config, P.tolist(), pool, settings.world)
    signature = {"stage": "table1-direct", **settings.describe(), "inputs": _digest([P.tolist(), pool])}
    done = run_stage(settings, keys, partial(_direct_unit, inputs), "table1", signature, "table1 on the robot")
    fractions, curves, faults = {}, {}, {}
    for m, e in _cells():
        units = [done[f"{m}/{e}/{i}"] for i in range(n)]
        fractions[(m, e)] = np.array([u["goal_visits"] / settings.steps for u in units])
        curves[(m, e)] = np.cumsum(np.array([u["rewards"] for u in units], dtype=float), axis=1)
        faults[f"{m}/{e}"] = int(sum(u["faults"] for u in units))
    return _results(settings, n, fractions, curves, physics_ceiling(P)), faults


def compare_cells(model: np.ndarray, direct: np.ndarray) -> dict:
    """Two samples of goal fractions: intervals, overlap, and the difference's 95% interval."""
    m_mean, m_lo, m_hi = mean_ci95(model)
    d_mean, d_lo, d_hi = mean_ci95(direct)
    out = {"model": [float(m_lo), float(m_hi)], "direct": [float(d_lo), float(d_hi)],
           "difference": float(d_mean - m_mean)}
    if len(model) < 2 or len(direct) < 2:
        return {**out, "overlap": None, "difference_ci95": None, "agree": None}
    half = 1.96 * np.sqrt(model.var(ddof=1) / len(model) + direct.var(ddof=1) / len(direct))
    lo, hi = d_mean - m_mean - half, d_mean - m_mean + half
    return {**out, "overlap": bool(m_lo <= d_hi and d_lo <= m_hi), "difference_ci95": [float(lo), float(hi)],
            "agree": bool(lo <= 0.0 <= hi)}


def table_rows(results: KnownTaskResults) -> dict:
    """``rows[method][expert] = {"mean", "ci95"}``, the symbolic table's shape."""
    return results.table()["rows"]


def table1_physics(settings: PhysicsSettings, model: PhysicsModel | None = None, demos: dict | None = None,
                   timings: Timings | None = None):
    """Table 1 on the physics model and on the robot; returns ``(data, model_results,
    direct_results, symbolic_results)`` (``direct_results`` ``None`` without direct runs).

    ``data`` has the symbolic table's fields (``seeds``, ``steps``, ``ceiling``,
    ``rows``, ``paper``, ``settings``) for the model-based runs, plus ``world``,
    ``physics_direct`` (same ``rows`` shape), ``agreement``, ``symbolic`` and ``model``.
    """
    timings = Timings() if timings is None else timings
    model, demos = model_and_demos(settings, model, demos, timings, tables=False)
    pool = demo_pool(demos, settings)
    with timings.part("table1_model"):
        model_results = run_model_table1(settings, model.P, pool)
    data = model_results.table()
    data.update({"world": "physics", "model": model.summary(), "demo_pool": pool_summary(pool),
                 "symbolic_ceiling": goal_fraction_ceiling(GAMMA)})
    data["settings"]["physics"] = settings.describe()
    with timings.part("table1_symbolic"):
        symbolic = run_known_task(seeds=settings.seeds, seed=settings.seed, steps=settings.steps)
    data["symbolic"] = {"seeds": symbolic.seeds, "rows": table_rows(symbolic), "ceiling": symbolic.ceiling}
    direct_results = None
    if settings.physics_seeds:
        with timings.part("table1_direct"):
            direct_results, faults = run_direct_table1(settings, model.P, pool)
        data["physics_direct"] = {"seeds": settings.physics_seeds, "rows": table_rows(direct_results),
                                  "faults": faults}
        data["agreement"] = {
            m: {e: compare_cells(model_results.goal_fraction[(m, e)], direct_results.goal_fraction[(m, e)])
                for e in EXPERTS} for m in KNOWN_TASK_METHODS}
    data["timings"] = dict(timings.seconds)
    return data, model_results, direct_results, symbolic


def table1_randomized(settings: PhysicsSettings, timings: Timings | None = None) -> dict | None:
    """Table 1 (model and direct) on the randomised robot of :func:`randomized_settings`,
    for the report; ``None`` when ``settings`` turn it off or are randomised already.

    Returns its settings, ``rows`` (model), ``ceiling``, ``physics_direct``,
    ``agreement``, ``model`` and ``demo_pool``; its parts' wall seconds go into
    ``timings`` as ``randomized_<part>``."""
    if not settings.randomized_table1 or settings.world.randomize:
        return None
    randomized = randomized_settings(settings)
    parts = Timings()
    data, *_ = table1_physics(randomized, timings=parts)
    if timings is not None:
        for name, seconds in parts.seconds.items():
            timings.seconds[f"randomized_{name}"] = seconds
    keep = ("seeds", "rows", "ceiling", "physics_direct", "agreement", "model", "demo_pool")
    return {"settings": randomized.describe(), **{k: data[k] for k in keep if k in data}}
