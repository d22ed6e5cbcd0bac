"""Every ``lor-sim`` command's options, defined once: flag, default, help, type and choices.

:mod:`lor_sim.cli` builds its parser from :data:`COMMANDS`, and each :mod:`lor_sim.api`
function takes its command's options as keyword arguments, each default written in its
signature and checked equal to the option's when the function is defined (:func:`takes`), so
the command line and the Python API cannot drift apart.  Help texts are plain text (``90 %``);
the parser escapes them for argparse.
Options that several commands share are defined once below, in groups (world, run,
video, output, progress); a command may reword an option's help for what it means there
(:meth:`Option.but`).  A default that an experiment owns is that experiment's constant.

Importing this module imports no MuJoCo: the robot's numbers come from
:mod:`lor_sim.placement`.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import inspect
from typing import Any, Callable

from lor_sim.experiments.commands.combined import DEFAULT_OUT as COMBINED_OUT
from lor_sim.experiments.commands.minari import DEFAULT_STEPS as EPISODE_STEPS
from lor_sim.experiments.commands.scaling import DEFAULT_OUT as SCALING_OUT
from lor_sim.experiments.commands.table3_sweep import DEFAULT_OUT as SWEEP_OUT
from lor_sim.experiments.commands.tasks import DEFAULT_OUT as TASKS_OUT
from lor_sim.experiments.core.executors import EXECUTORS
from lor_sim.experiments.core.world import WORLDS
from lor_sim.experiments.perception.eval import EVAL_FPS, EVAL_STEPS
from lor_sim.experiments.perception.sweep import AXES, BASE_FPS
from lor_sim.experiments.perception.watching import KINDS_WATCHED
from lor_sim.experiments.tables import scaling as SC, scaling_physics as SP, table3_sweep as T3, table4 as T4
from lor_sim.experiments.tables import combined as CB, tasks as TK
from lor_sim.experiments.tables.model import DEFAULT_ROLLOUTS
from lor_sim.experiments.tables.physics import PERCEPTIONS, PhysicsSettings
from lor_sim.game.spec import KINDS as OBJECT_KINDS, MAX_SLOTS, MIN_SLOTS
from lor_sim.lor.demonstration import KINDS
from lor_sim.lor.experts import DEFAULT_DEMO_STEPS, DEFAULT_SUBOPTIMAL_PROB, EXPERT_NAMES, MAX_DEMO_STEPS
from lor_sim.lor.methods import BIRL_DEFAULTS, BIRL_REWARDS, ESTIMATES, MODELS, SOLVERS
from lor_sim.lor.policy_file import POLICY_PREFIX
from lor_sim.lor.registry import METHOD_IDS
from lor_sim.mdp.qlearning import QLearningConfig
from lor_sim.options.values import (  # noqa: F401  (the value types, named here for the commands below)
    discount,
    expert_spec,
    method_id,
    metres,
    non_negative_int,
    object_kind,
    positive_float,
    positive_int,
    probability,
    slot_count,
)
from lor_sim.placement import JITTER as DEFAULT_JITTER, MAX_JITTER, TABLE_SLOTS

REPORT_OUT = "renders/report"
"""Where ``reproduce all`` (symbolic) writes its report and page; the studio links to it."""

NO_DEFAULT = inspect.Parameter.empty
"""The default of an option that every call must give (``learn --method``)."""


# --------------------------------------------------------------- options and commands


@dataclasses.dataclass(frozen=True)
class Option:
    """One option: ``flag`` (``"--seed"``, or a positional's name), its help and default.

    ``switch``: a flag without a value that stores the opposite of ``default``;
    ``required``: the command line must give it (the API may still default it);
    ``noun``: the API refuses a value outside ``choices`` as ``unknown <noun> ...``, as
    the command line does."""

    flag: str
    help: str
    default: Any = None
    type: Callable[[str], Any] | None = None
    choices: tuple | None = None
    nargs: str | None = None
    metavar: str | None = None
    dest: str | None = None
    switch: bool = False
    required: bool = False
    noun: str | None = None

    @property
    def name(self) -> str:
        """The keyword argument (``--suboptimal-prob`` -> ``suboptimal_prob``)."""
        return self.dest or self.flag.lstrip("-").replace("-", "_")

    @property
    def positional(self) -> bool:
        return not self.flag.startswith("-")

    @property
    def output_folder(self) -> bool:
        """``--out DIR``: a folder the command writes in (checked before it runs, made for it, and taken
        away again if the command fails before writing anything there)."""
        return self.flag == "--out" and self.metavar == "DIR"

    def but(self, **changes) -> Option:
        return dataclasses.replace(self, **changes)


@dataclasses.dataclass(frozen=True)
class Command:
    """A command: its help, its options and the :mod:`lor_sim.api` function that runs it;
    ``fixed`` are keyword arguments the command line does not take (``reproduce table1``
    is ``reproduce("table1", ...)``)."""

    help: str
    options: tuple[Option, ...]
    handler: str
    fixed: dict = dataclasses.field(default_factory=dict)


def physics(prefix: str) -> tuple[Option, Option]:
    """``--jitter`` and ``--randomize``, their help opened by ``prefix``."""
    return JITTER.but(help=prefix + JITTER.help), RANDOMIZE.but(help=prefix + RANDOMIZE.help)


EXPERTS_HELP = f"{', '.join(EXPERT_NAMES)} or {POLICY_PREFIX}FILE (a policy file, the JSON of learn)"
Q_STEPS = QLearningConfig.steps
"""Q-learning steps per run: the paper's 200."""
TABLE1_RUNS = PhysicsSettings.seeds
"""Runs per Table 1 cell: the paper's 1000."""

# world
WORLD = Option("--world", "the game's rules, or the MuJoCo robot", "symbolic", choices=WORLDS, noun="world")
JITTER = Option("--jitter", f"half-width in metres of the uniform x/y offset of every placed object from its slot "
                            f"centre, at most {MAX_JITTER:g} (the slot radius) (default: {DEFAULT_JITTER:g})",
                type=metres, metavar="M")
RANDOMIZE = Option("--randomize", "every game draws its own object masses and frictions (+-20%), sizes (+-5%) and "
                                  "actuator gains (+-10%); the scene's lights, camera poses (+-2 cm, +-2 deg) and "
                                  "object colours are drawn once", False, switch=True)
SEED = Option("--seed", "random seed", 0, type=non_negative_int)
SLOTS = Option("--slots", f"slots in the game's row, {MIN_SLOTS} to {MAX_SLOTS} (2: the paper's game)", 2,
               type=slot_count)
KINDS_IN_PLAY = Option("--kinds", "the object kinds in play: B (large ball), c (box), b (small ball)", OBJECT_KINDS,
                       type=object_kind, nargs="+")
TASK = Option("--task", "any finite task instead of the recycling game: gym:ENV_ID[:key=value,...] (a Gymnasium "
                        "toy-text env, e.g. gym:FrozenLake-v1:map_name=8x8,is_slippery=false or gym:Taxi-v4), a task "
                        "file FILE.npz, or recycling[:slots=N] (--slots stays the recycling game's short form)",
              metavar="TASK")
STARTS = Option("--starts", "where the demonstrations start: the task's start distribution, or uniformly over every "
                            "non-terminal state (a task that always starts in one state would show one path only)",
                "task", choices=("task", "uniform"), noun="starts")
# run
WORKERS = Option("--workers", "worker processes", 1, type=positive_int)
EXECUTOR = Option("--executor", "where the units run: local processes, or Ray (the [ray] extra); the same results",
                  "local", choices=EXECUTORS)
RAY_ADDRESS = Option("--ray-address", "(--executor ray) 'auto' or HOST:PORT joins a running cluster; without it a "
                                      "local Ray instance of --workers CPUs is started", metavar="ADDR")
RESUME = Option("--resume", "continue an interrupted run from its checkpoint", False, switch=True)
# video
WIDTH = Option("--width", "video frame width in pixels (at least 640)", 640, type=positive_int)
HEIGHT = Option("--height", "video frame height in pixels (at least 480)", 480, type=positive_int)
CAMERA = Option("--camera", "the scene camera to film from: front, top, side or behind", "front")
VIDEO = (WIDTH, HEIGHT, CAMERA)
# output and progress
JSON = Option("--json", "write the result to this file", metavar="PATH")
OUT = Option("--out", "the file to write", metavar="FILE")
PROGRESS = Option("--no-progress", "do not draw progress bars (on stderr)", True, dest="progress", switch=True)

EXPERT = Option("--expert", f"who demonstrates: {EXPERTS_HELP}", "optimal", type=expert_spec)
SUBOPTIMAL_PROB = Option("--suboptimal-prob", "(suboptimal expert) probability of a uniformly random non-optimal "
                                              "action", DEFAULT_SUBOPTIMAL_PROB, type=probability)
DEMO = Option("--demo", "the demonstration file", metavar="FILE")
PERCEPTION = Option("--perception", "learn from the demonstrations as the physics reads them, or as the camera sees "
                                    "them", "ground-truth", choices=PERCEPTIONS, noun="perception")
CHAIN_STEPS = Option("--chain-steps", f"PolicyWalk steps per chain (default {BIRL_DEFAULTS['n_steps']})",
                     type=positive_int)
BIRL_MODEL = Option("--model", "the game's transition model, or one estimated from the demonstration", "known",
                    choices=MODELS)

PAPER = (
    Option("--seeds", "runs per Table 1 cell", TABLE1_RUNS, type=positive_int),
    SEED.but(help="master random seed"),
    Option("--steps", "learning steps per Table 1 run", Q_STEPS, type=positive_int),
    JSON.but(help="write the table's data to this file"),
    OUT.but(metavar="DIR", help="folder for figures and reports (default renders/figures, renders/report, or "
                                "renders/physics with --world physics)"),
    WORLD.but(help="the game's rules, or the MuJoCo robot as the world"),
    Option("--physics-seeds", "(physics) Table 1 runs per cell learning directly on the robot; 0 skips them",
           PhysicsSettings.physics_seeds, type=non_negative_int),
    WORKERS.but(default=None, help="(physics) worker processes (default: the machine's cores)"),
    Option("--model", "(physics) the cached physics-estimated model (default "
                      "renders/physics/model_K<rollouts>_seed<seed>.json)", metavar="PATH"),
    Option("--model-rollouts", "(physics) rollouts per state and action behind the estimated model",
           DEFAULT_ROLLOUTS, type=positive_int),
    RESUME.but(help="(physics) continue an interrupted run from its partial results"),
    PERCEPTION.but(help="(physics) learn from the demonstrations as the physics reads them, or also as the camera "
                        "sees them (filmed and watched), side by side"),
    Option("--camera-pool", "(--perception camera) Table 1 demonstrations per expert filmed and watched",
           PhysicsSettings.camera_pool, type=positive_int),
    Option("--perception-fps", "(--perception camera) frames per second the demonstrations are filmed at",
           PhysicsSettings.perception_fps, type=positive_float),
    Option("--no-randomized-table1", "(physics, all) leave out Table 1 on the randomised robot beside the nominal "
                                     "one (about half the run's time)", PhysicsSettings.randomized_table1,
           dest="randomized_table1", switch=True),
    EXECUTOR, RAY_ADDRESS, *physics("(physics) "), PROGRESS,
)
"""The options of ``reproduce table1``, ``table2``, ``table3``, ``figures`` and ``all``."""

WHATS = {"table1": "Table 1: what each known-task method learns, with 95% intervals and the paper's column",
         "table2": "Table 2: the policies learnt without the task, non-optimal actions counted",
         "table3": "Table 3: Method 4.2.2's policies from imperfect demonstrations",
         "figures": "Figures 3-6 (PNG)",
         "all": "Tables 1-3, Figures 3-6, the alpha sweep, the taxonomy and Table 4 in one Markdown report "
                "(report.md) and one web page (index.html)"}

def study_options(out) -> tuple[Option, ...]:
    """What every study spread over workers takes besides its own settings: the master seed, the JSON,
    the folder ``out`` (default) for its figure and checkpoint, the workers, the resume, the executor."""
    return (SEED.but(help="master random seed"), JSON.but(help="write the study's data to this file"),
            OUT.but(metavar="DIR", default=str(out), help="folder for the figure and the checkpoint"),
            WORKERS.but(default=None, help="worker processes (default: the machine's cores)"),
            RESUME.but(help="continue an interrupted run from its partial results"), EXECUTOR, RAY_ADDRESS, PROGRESS)


COMMANDS: dict[str, Command] = {
    "model": Command("print or save the game's model (P, r, gamma) as JSON", (
        JSON.but(help="write the model to this file instead of printing it"),
        Option("--gamma", "discount factor recorded with the model (with --task: the task's unless given)",
               type=discount),
        SLOTS, KINDS_IN_PLAY, TASK,
    ), "model"),
    "task describe": Command("describe a task: its sizes, terminal and goal states, the optimal value from its start "
                             "and the share of states with tied optimal actions", (
        TASK.but(default=NO_DEFAULT), JSON.but(help="also write the description as JSON"),
    ), "describe_task"),
    "scene": Command("write the robot's table of N slots, built from the game's size, as one MuJoCo XML file", (
        SLOTS.but(help=f"slots on the table, {TABLE_SLOTS[0]} to {TABLE_SLOTS[1]} (2: the paper's table)"),
        OUT.but(metavar="FILE.xml", default=NO_DEFAULT, help="the scene file to write (opens in MuJoCo's viewer)"),
        JSON.but(help="also write what the scene holds (bodies, geoms, joints, cameras, slot centres) as JSON"),
    ), "scene"),
    "record-demo": Command("record an expert's demonstration to a JSON file", (
        EXPERT,
        Option("--kind", "what the learner observes (§4.1): states, state-action pairs, transitions, or transitions "
                         "with rewards", "transition-rewards", choices=KINDS, noun="demonstration kind"),
        SEED.but(help="random seed (start state, expert's choices, physics jitter)"),
        Option("--steps", f"actions the expert takes before the cut at its last goal visit (at most "
                          f"{MAX_DEMO_STEPS['symbolic']} symbolic, {MAX_DEMO_STEPS['physics']} on the robot)",
               DEFAULT_DEMO_STEPS, type=positive_int),
        SUBOPTIMAL_PROB, WORLD, SLOTS.but(help=SLOTS.help + "; on the robot 2 to 6, all three kinds"), KINDS_IN_PLAY,
        TASK.but(help=TASK.help + "; symbolic only"), STARTS,
        Option("--trajectory", "(physics) also save the continuous recording (.npz)", metavar="FILE"),
        Option("--video", "(physics) also write the camera's raw video of exactly the demonstration's steps (H.264, "
                          "real time, no captions)", metavar="FILE.mp4"),
        CAMERA.but(help="(with --video) the scene camera to film from"),
        WIDTH.but(help="(with --video) frame width in pixels"),
        HEIGHT.but(help="(with --video) frame height in pixels"),
        OUT.but(required=True, help="the demonstration file to write (JSON)"),
        *physics("(physics) "), PROGRESS,
    ), "record_demo"),
    "watch": Command("watch a video of the demonstrator and write the demonstration it shows", (
        Option("video", "an MP4 of the demonstrator (e.g. from record-demo --video)", NO_DEFAULT, metavar="VIDEO"),
        Option("--kind", "the demonstration to write (steps whose state or action is unknown are left out)",
               "transitions", choices=KINDS_WATCHED),
        OUT.but(default=NO_DEFAULT, help="the demonstration file to write (JSON)"),
        JSON.but(help="also write the report (steps, unknowns, timings)"),
        CAMERA.but(help="the scene camera the video was filmed with"),
        WIDTH.but(help="frame width the calibration is for"),
        HEIGHT.but(help="frame height the calibration is for"),
        SLOTS.but(default=None, help=f"slots on the robot's table the video shows, {TABLE_SLOTS[0]} to "
                                     f"{TABLE_SLOTS[1]} (default: read from the film's first frame)"),
        PROGRESS,
    ), "watch"),
    "perception-eval": Command("measure state and action recognition against the physics' ground truth over varied "
                               "viewing", (
        Option("--episodes", "filmed episodes", 50, type=positive_int),
        Option("--steps", "primitives per episode", EVAL_STEPS, type=positive_int),
        SEED.but(help="seed of every episode's draws"),
        CAMERA.but(help="the scene camera"),
        Option("--fps", "frames per second the episodes are filmed at (record-demo films at 25)", EVAL_FPS,
               type=positive_float),
        Option("--probes", "frames per episode with the arm held partly in front of the objects", 3,
               type=non_negative_int),
        Option("--nominal-physics", "every game with the nominal masses, frictions, sizes and gains (default: "
                                    "randomised, as --randomize draws them)", True, dest="randomize", switch=True),
        SLOTS.but(help=f"slots on the robot's table filmed, {TABLE_SLOTS[0]} to {TABLE_SLOTS[1]} (2: the paper's "
                       "table)"),
        WORKERS,
        OUT.but(metavar="DIR", default="renders/perception",
                help="folder for the confusion PNG, the worst cases and the checkpoint"),
        JSON.but(help="write the full report here"),
        RESUME, EXECUTOR, RAY_ADDRESS, PROGRESS,
    ), "perception_eval"),
    "perception-sweep": Command("degrade the camera step by step; measure recognition and what Methods 4.1.1-4.2.2 "
                                "learn (§6)", (
        Option("--axes", "what to degrade", tuple(AXES), choices=tuple(AXES), nargs="+"),
        Option("--steps", "primitives each expert plays on film", 150, type=positive_int),
        Option("--fps", "frames per second of the undegraded film", BASE_FPS, type=positive_float),
        Option("--runs", "Q-learning runs per Table 1 cell", TABLE1_RUNS, type=positive_int),
        CHAIN_STEPS.but(default=BIRL_DEFAULTS["n_steps"], help="PolicyWalk steps of Method 4.2.2"),
        SEED.but(help="seed of the films and learners"),
        CAMERA.but(help="the scene camera"),
        WORKERS,
        OUT.but(metavar="DIR", default="renders/perception_sweep",
                help="folder for the films, the figure and the checkpoints"),
        JSON.but(help="write the full report here"),
        RESUME.but(help="continue an interrupted run from its checkpoints"), EXECUTOR, RAY_ADDRESS, PROGRESS,
    ), "perception_sweep"),
    "learn": Command("learn from a demonstration with one method", (
        Option("--method", f"the learner: {', '.join(m for m in METHOD_IDS if m != '4.2.2:state-action')}, or a "
                           "combination such as 4.2.2+4.1.1 (lor-sim methods lists them)", NO_DEFAULT, type=method_id),
        DEMO.but(help="the demonstration file (needed by every method but pure-rl)"),
        SEED.but(help="random seed of the learner"),
        Option("--steps", "(4.1.x, pure-rl) Q-learning steps", Q_STEPS, type=positive_int),
        Option("--solver", "(4.2.1) how to solve the goal reward", SOLVERS[0], choices=SOLVERS),
        BIRL_MODEL.but(help="(4.2.2) " + BIRL_MODEL.help),
        Option("--alpha", f"(4.2.2) confidence in the demonstration (default {BIRL_DEFAULTS['alpha']:g})",
               type=positive_float),
        CHAIN_STEPS.but(help=f"(4.2.2) PolicyWalk steps (default {BIRL_DEFAULTS['n_steps']})"),
        Option("--reward", "(4.2.2) what the inferred reward depends on: the state r(x) (the paper's) or the state "
                           "and action r(x, a) (§6's action level)", BIRL_REWARDS[0], choices=BIRL_REWARDS,
               noun="reward"),
        Option("--estimate", "(4.2.2) the policy optimal for the MAP reward (the paper's) or for the posterior mean "
                             "of the chain", ESTIMATES[0], choices=ESTIMATES, noun="estimate"),
        JSON.but(help="write the result (policy, metrics) to this file"),
        SLOTS.but(default=None, help="(pure-rl) the game's slots (default: the demonstration's game, else the "
                                     "paper's); with --demo it must be the demonstration's"),
        KINDS_IN_PLAY.but(default=None, help="(pure-rl) the object kinds in play (default: as --slots)"),
        TASK.but(help="(pure-rl) the task (default: the demonstration's); with --demo it must be the "
                      "demonstration's, and a demonstration of a task file needs it"),
    ), "learn"),
    "methods": Command("print the taxonomy of imitation-like behaviours (§4.3, §6)", (
        Option("--combinations", "also list the methods in combination (§6: 4.2.2+4.1.1, ...) and the grammar of "
                                 "their ids", False, switch=True),
        JSON.but(help="also write the taxonomy as JSON"),
    ), "methods"),
    **{f"reproduce {what}": Command(text, PAPER + (TASK.but(help="(table1, symbolic) " + TASK.help),
                                                   STARTS.but(help="(table1, symbolic) " + STARTS.help)),
                                    "reproduce", {"what": what})
       for what, text in WHATS.items()},
    "reproduce table3-sweep": Command("Table 3 as a distribution over demonstration length x alpha", (
        Option("--seeds", "runs per cell", T3.DEFAULT_SEEDS, type=positive_int),
        SEED.but(help="master random seed"),
        JSON.but(help="write the sweep's data to this file"),
        OUT.but(metavar="DIR", default=str(SWEEP_OUT), help="folder for the heatmap and the checkpoint"),
        WORLD.but(help="the sweep runs in the symbolic game only"),
        WORKERS.but(default=None, help="worker processes (default: the machine's cores)"),
        RESUME.but(help="continue an interrupted run from its partial results"),
        Option("--lengths", "demonstration lengths", T3.DEFAULT_LENGTHS, type=positive_int, nargs="+"),
        Option("--alphas", "confidence values alpha", T3.DEFAULT_ALPHAS, type=positive_float, nargs="+"),
        CHAIN_STEPS.but(default=T3.DEFAULT_CHAIN_STEPS, help="PolicyWalk steps per chain (Table 3 uses "
                                                             f"{BIRL_DEFAULTS['n_steps']})"),
        Option("--no-probes", "leave out the probes of what would reach the paper's numbers", True, dest="probes",
               switch=True),
        EXECUTOR, RAY_ADDRESS, PROGRESS,
    ), "reproduce_table3_sweep"),
    "reproduce scaling": Command("the methods over the game's size: Table 1, steps to 90 %, Table 4's emulation "
                                 "and imitation rows and Method 4.2.2 against length, per number of slots (§6)", (
        Option("--slots", f"the game sizes, {MIN_SLOTS} to {SC.STUDY_MAX_SLOTS} slots ({TABLE_SLOTS[0]} to {SC.STUDY_MAX_SLOTS} "
                          "with --world physics)", SC.DEFAULT_SLOTS, type=slot_count, nargs="+"),
        Option("--seeds", "Table 1 runs per cell and size", SC.DEFAULT_SEEDS, type=positive_int),
        Option("--runs", "demonstrations per size behind each emulation and imitation row and each length",
               SC.DEFAULT_IMITATION_RUNS, type=positive_int),
        SEED.but(help="master random seed"),
        JSON.but(help="write the experiment's data to this file"),
        OUT.but(metavar="DIR", default=str(SCALING_OUT), help="folder for the figure and the checkpoints"),
        WORLD.but(help="the game's rules, or the MuJoCo robot: Table 1 and the steps to 90 % from demonstrations "
                       "played on the robot and the model estimated from its rollouts (Table 4's rows and 4.2.2 "
                       "against length stay on the rules)"),
        Option("--rollouts", f"(physics) rollouts per state and action behind each size's estimated model (default "
                             f"{SP.DEFAULT_ROLLOUTS})", type=positive_int),
        Option("--physics-seeds", f"(physics) demonstrations per expert and size played on the robot; Table 1 run i "
                                  f"learns from demonstration i mod K (default {SP.DEFAULT_POOL})", type=positive_int,
               metavar="K"),
        WORKERS.but(default=None, help="worker processes (default: the machine's cores)"),
        RESUME.but(help="continue an interrupted run from its partial results"),
        EXECUTOR, RAY_ADDRESS, *physics("(physics) "), PROGRESS,
    ), "reproduce_scaling"),
    "reproduce tasks": Command("the methods on tasks lor_sim did not write: Table 1, steps to 90 %, Table 4's "
                               "rows and Method 4.2.2 beside the field's IRL (maximum causal entropy) on the same "
                               "demonstrations, per task", (
        Option("--tasks", f"the tasks: {', '.join(TK.DEFAULT_TASKS)} (FrozenLake 4x4 and 8x8 slippery, Taxi), or any "
                          "--task string (gym:ENV_ID[:key=value,...], FILE.npz)", TK.DEFAULT_TASKS, nargs="+"),
        Option("--seeds", "Table 1 runs per cell and task", TK.DEFAULT_SEEDS, type=positive_int),
        Option("--runs", "demonstrations per task behind each Table 4 row and each IRL length", TK.DEFAULT_RUNS,
               type=positive_int),
        *study_options(TASKS_OUT),
    ), "reproduce_tasks"),
    "reproduce combined": Command("methods in combination (§6) with neither the reward nor the model known: each "
                                  "combination against its parts alone and the learners that know the task, per "
                                  "game size (and task)", (
        Option("--slots", f"the game sizes, {MIN_SLOTS} to {SC.STUDY_MAX_SLOTS} slots", CB.DEFAULT_SLOTS, type=slot_count,
               nargs="+"),
        Option("--tasks", "also these tasks: frozenlake4, frozenlake8, taxi, or any --task string "
                          "(gym:ENV_ID[:key=value,...], FILE.npz); default: none", nargs="+"),
        Option("--runs", "demonstrations per size (or task), expert and length", CB.DEFAULT_RUNS, type=positive_int),
        Option("--seeds", "learners per demonstration, one learner stream each", CB.DEFAULT_SEEDS, type=positive_int),
        *study_options(COMBINED_OUT),
    ), "reproduce_combined"),
    "compare": Command("Table 4: what each method copies from demonstrators of different style (§4.3, §6)", (
        Option("--experts", f"the demonstrators: {EXPERTS_HELP}", T4.DEFAULT_EXPERTS, type=expert_spec, nargs="+"),
        Option("--methods", f"the learners, any of {', '.join(METHOD_IDS)} (4.2.2:state-action: 4.2.2 with r(x, a)), "
                            "or combinations such as 4.2.2+4.1.1", T4.DEFAULT_METHODS, nargs="+", type=method_id),
        WORLD.but(help="where the demonstrations and the held-out games are played"),
        SEED.but(help="seed of the first run"),
        Option("--seeds", f"runs per row (default {T4.DEFAULT_SEEDS['symbolic']} symbolic, "
                          f"{T4.DEFAULT_SEEDS['physics']} physics)", type=positive_int),
        Option("--demo-steps", "expert steps per demonstration", T4.DEFAULT_DEMO_STEPS, type=positive_int),
        Option("--held-out", f"held-out games per row (default {T4.DEFAULT_HELD_OUT['symbolic']} symbolic, "
                             f"{T4.DEFAULT_HELD_OUT['physics']} physics)", type=positive_int),
        Option("--video", "also film the demonstrators and learners side by side on the robot", metavar="FILE.mp4"),
        Option("--tile-width", "(video) tile width in pixels", 320, type=positive_int),
        Option("--tile-height", "(video) tile height in pixels", 240, type=positive_int),
        CAMERA.but(help="(video) the scene camera: front, top, side or behind"),
        WORKERS.but(default=None, help="worker processes (default: the cores)"),
        JSON.but(help="write the rows, the finding and Table 4 to this file"),
        TASK.but(help=TASK.help + "; symbolic only"), STARTS,
        PROGRESS,
    ), "compare"),
    "sweep-alpha": Command("Method 4.2.2 over confidence values alpha (§4.4)", (
        DEMO.but(default=NO_DEFAULT, help="the demonstration file (transitions)"),
        Option("--alphas", "the confidence values to try", (0.1, 0.3, 1.0, 3.0, 10.0), type=positive_float,
               nargs="+"),
        SEED.but(help="seed of the first PolicyWalk chain"),
        BIRL_MODEL, CHAIN_STEPS,
        Option("--chains", "PolicyWalk chains (seeds) per alpha", 3, type=positive_int),
        JSON.but(help="write the sweep's data to this file"),
        TASK.but(help="the demonstration's task, needed for a demonstration of a task file (checked otherwise)"),
    ), "sweep_alpha"),
    "demo": Command("the main job: the robot demonstrates, learns and imitates, on video", (
        OUT.but(metavar="DIR", default="renders", help="folder for demo.mp4, demo_filmstrip.png, demo.json"),
        Option("--method", f"the method that learns from the demonstration: {', '.join(METHOD_IDS)}, or a "
                           "combination such as 4.2.1+4.1.1", "4.2.1", type=method_id),
        EXPERT.but(help=f"who demonstrates on the robot: {EXPERTS_HELP}"),
        Option("--games", "games demonstrated, then games imitated", 3, type=positive_int),
        SEED.but(help="random seed (starts, jitter, learner)"),
        *VIDEO,
        Option("--symbolic", "run the symbolic experiment only (no physics, no video)", False, switch=True),
        PERCEPTION.but(help="learn from the demonstration as the physics reads it, or as the camera sees it (its "
                            "raw video demo_camera.mp4 is watched)"),
        Option("--compare", "the comparison video instead: a right-first demonstrator, emulation (4.2.1) and true "
                            "imitation (4.2.2 with r(x) and r(x, a)) side by side on the robot (OUT/compare.mp4, "
                            "OUT/compare.json; tiles 320x240)", False, switch=True),
        SLOTS.but(help=f"slots on the robot's table, {TABLE_SLOTS[0]} to {TABLE_SLOTS[1]} (2: the paper's table); it "
                       "plays the game of that size"),
        *physics(""), PROGRESS,
    ), "demo"),
    "estimate-model": Command("estimate P from physics rollouts of every state and action", (
        Option("--rollouts", "rollouts per state and action", DEFAULT_ROLLOUTS, type=positive_int),
        SEED.but(help="seed of the rollouts' jitter"),
        WORKERS,
        JSON.but(help="write the model (P, counts, agreement) to this file"),
        Option("--checkpoint", "partial results, rewritten after every state-action pair (default: "
                               "PATH.partial.json beside --json; removed when the run completes)", metavar="PATH"),
        RESUME.but(help="continue an interrupted run from its checkpoint (same rollouts, seed and world)"),
        EXECUTOR, RAY_ADDRESS,
        SLOTS.but(help=f"slots on the robot's table, {TABLE_SLOTS[0]} to {TABLE_SLOTS[1]} (2: the paper's table)"),
        Option("--sample", "play a stratified sample of this many states per stratum (per action: the acted slot's "
                           "content, and for a kick whether it is blocked) instead of every pair", None,
               type=positive_int, metavar="K"),
        *physics(""), PROGRESS,
    ), "estimate_model"),
    "export-minari": Command("write expert episodes on the robot (lor_sim/RecyclingPhysics-v0) as a Minari dataset", (
        EXPERT.but(help=f"who acts: {EXPERTS_HELP}"),
        Option("--episodes", "episodes to record", 10, type=positive_int),
        Option("--steps", "primitives per episode (the env's time limit)", EPISODE_STEPS, type=positive_int),
        SEED.but(help="seed of the episodes' resets and of the expert's choices"),
        SUBOPTIMAL_PROB, *physics("stored in the dataset's env spec: "),
        SLOTS.but(help=f"stored in the dataset's env spec: slots on the robot's table, {TABLE_SLOTS[0]} to "
                       f"{TABLE_SLOTS[1]} (2: the paper's table)"),
        Option("--dataset-id", "a new Minari dataset id, (namespace/)name-vN, e.g. lor_sim/recycling-optimal-v0",
               NO_DEFAULT, metavar="ID"),
        OUT.but(metavar="DIR", default=NO_DEFAULT,
                help="the datasets folder (MINARI_DATASETS_PATH when loading); created if missing"),
        Option("--no-trajectories", "leave out the continuous .npz recording of each episode (about 50 kB per "
                                    "primitive)", True, dest="trajectories", switch=True),
        JSON.but(help="also write the summary as JSON"),
        PROGRESS,
    ), "export_minari"),
    "render": Command("render the robot following a policy to an MP4", (
        Option("--policy", "a policy file (the JSON of learn)", metavar="FILE.json"),
        Option("--method", "learn the policy with this method instead (needs --demo)"),
        DEMO.but(help="the demonstration --method learns from"),
        Option("--games", "games the robot plays", 2, type=positive_int),
        SEED.but(help="random seed (starts, jitter, learner)"),
        *VIDEO,
        OUT.but(metavar="FILE.mp4", default=NO_DEFAULT, help="the video to write"),
        *physics(""), PROGRESS,
    ), "render_policy"),
    "studio": Command("demonstrate to the robot, learn and imitate live in the browser", (
        Option("--port", "the page's port; the robot's 3D view uses the next one, the saved files the one after", 8765,
               type=positive_int),
        Option("--host", "the address to listen on (127.0.0.1: this machine only; 0.0.0.0 exposes the studio to "
                         "every machine that can reach it, with no login)", "127.0.0.1"),
        SEED.but(help="random seed (starts, jitter, learners)"),
        *physics(""),
        SLOTS.but(help=f"slots on the robot's table, {TABLE_SLOTS[0]} to {TABLE_SLOTS[1]} (2: the paper's table)"),
        OUT.but(metavar="DIR", default="studio", help="the folder saved demonstrations go to"),
        Option("--results", "the folder of lor-sim reproduce all --out, whose index.html the page links to",
               REPORT_OUT, metavar="DIR"),
        Option("--speed", "physics speed against the wall clock (1: real time)", 1.0, type=positive_float),
        Option("--open", "a demonstration file to open at the start (a person's, a scripted expert's, a watched "
                         "film's): listed, learnt from, imitated and, with its recording, replayed", None,
               metavar="FILE", dest="open_file"),
    ), "serve_studio"),
    "replay": Command("re-render a recorded trajectory and check it reproduces its states", (
        Option("trajectory", "a recording (.npz) from record-demo --trajectory", NO_DEFAULT, metavar="TRAJECTORY"),
        OUT.but(metavar="FILE.mp4", help="also film the replay to this video"),
        *VIDEO,
    ), "replay"),
}
"""Every command by its name on the command line (``"reproduce table1"``: a subcommand)."""

GROUPS = {"reproduce": "reproduce the paper's tables and figures", "task": "finite tasks beyond the recycling game"}
"""Commands that are groups of subcommands, and their help."""

REPRODUCIBLE = tuple(c.fixed["what"] for c in COMMANDS.values() if c.handler == "reproduce")


def check_choice(noun: str, value: Any, choices) -> None:
    if value not in choices:
        raise ValueError(f"unknown {noun} {value!r}; expected one of {', '.join(map(str, choices))}")


def check_defaults(function, command: str, options) -> None:
    """``TypeError`` unless every keyword-only parameter of ``function`` defaults to its option's
    default (and one whose option has none, :data:`NO_DEFAULT`, has none either): the signature
    a reader sees, and ``help()`` shows, is what the command line does."""
    params = inspect.signature(function).parameters

    def shown(value):
        return "has no default" if value is NO_DEFAULT else f"defaults to {value!r}"

    for o in options:
        written = params[o.name].default
        if not (written is o.default or (type(written) is type(o.default) and written == o.default)):
            raise TypeError(f"{function.__name__}: parameter {o.name} {shown(written)}, but {command} {o.flag} "
                            f"{shown(o.default)}")


def takes(command: str):
    """Make the decorated API function take ``command``'s options: its keyword-only
    parameters must be the options' names, each with the option's default written in the
    signature (a ``TypeError`` at import if not, :func:`check_defaults`); values outside an
    option's ``choices`` (where it has a ``noun``) are refused before the function runs, and so
    is an output folder that cannot be written or made (:func:`lor_sim.io.check_folder`); the
    folder is made for the function and taken away again, if it is still empty, when the
    function fails (:func:`lor_sim.io.output_folder`)."""
    spec = COMMANDS[command]
    options = [o for o in spec.options if not o.positional]
    positional = [o.name for o in spec.options if o.positional] + list(spec.fixed)

    def decorate(function):
        params = inspect.signature(function).parameters.values()
        keywords = sorted(p.name for p in params if p.kind is p.KEYWORD_ONLY)
        if keywords != sorted(o.name for o in options) or [p.name for p in params if p.kind is not p.KEYWORD_ONLY] \
                != positional:
            raise TypeError(f"{function.__name__} takes {[p.name for p in params]}; {command} has "
                            f"{positional + [o.name for o in options]}")
        check_defaults(function, command, options)
        checked = [o for o in options if o.noun]
        folders = [o for o in options if o.output_folder]

        @functools.wraps(function)
        def call(*args, **kwargs):
            from lor_sim.io import check_folder, output_folder

            for o in checked:
                if o.name in kwargs or o.default is not NO_DEFAULT:
                    check_choice(o.noun, kwargs.get(o.name, o.default), o.choices)
            given = [kwargs.get(o.name, o.default) for o in folders]
            given = [value for value in given if value is not None and value is not NO_DEFAULT]
            for value in given:
                check_folder(value)
            with contextlib.ExitStack() as stack:
                for value in given:
                    stack.enter_context(output_folder(value))
                return function(*args, **kwargs)

        return call

    return decorate
