"""The ``lor-sim`` command line: argparse subcommands over :mod:`lor_sim.api`.

The CLI only parses: each subcommand's options are the keyword arguments of the
API function of the same name (``record-demo`` -> ``lor_sim.api.record_demo``),
which does the work and returns the dict ``--json`` writes, with the summary
printed here.  Bad input (a malformed file, an unknown method, a negative count,
an output folder that does not exist, a GL backend that does not load) prints
one line beginning ``error:`` on stderr and exits with status 2, with no
traceback and no output file written.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

EXIT_BAD_INPUT = 2


class CLIError(Exception):
    """A user error: printed as ``error: <message>``, exit status 2."""


class _HelpFormatter(argparse.HelpFormatter):
    """Every option's help ends with its default, where it has one worth showing."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if ("%(default)" in text or default is None or default is argparse.SUPPRESS or action.nargs == 0
                or not action.option_strings):
            return text
        shown = " ".join(map(str, default)) if isinstance(default, (list, tuple)) else default
        return f"{text} (default: {shown})"


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # one line, no usage dump
        raise CLIError(f"{self.prog}: {message}")


# --------------------------------------------------------------- argument types


def non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {value}")
    return value


def positive_int(text: str) -> int:
    value = non_negative_int(text)
    if value == 0:
        raise argparse.ArgumentTypeError("expected a positive integer, got 0")
    return value


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not value > 0 or value != value or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive finite number, got {text}")
    return value


def non_negative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a non-negative number, got {text!r}") from None
    if not 0.0 <= value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a finite non-negative number, got {text}")
    return value


def discount(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a discount factor in [0, 1), got {text!r}") from None
    if not 0.0 <= value < 1.0:
        raise argparse.ArgumentTypeError(f"expected a discount factor in [0, 1), got {text}")
    return value


def probability(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a probability in [0, 1], got {text!r}") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a probability in [0, 1], got {text}")
    return value


def expert_spec(text: str) -> str:
    """An expert name or ``policy:FILE`` (the file is read when the command runs)."""
    from lor_sim.lor.experts import EXPERT_NAMES
    from lor_sim.lor.policy_file import POLICY_PREFIX

    if text in EXPERT_NAMES or (text.startswith(POLICY_PREFIX) and len(text) > len(POLICY_PREFIX)):
        return text
    raise argparse.ArgumentTypeError(
        f"unknown expert {text!r}; expected one of {', '.join(EXPERT_NAMES)} or {POLICY_PREFIX}FILE"
    )


# -------------------------------------------------------------------- parser


def _add_progress(p: argparse.ArgumentParser) -> None:
    p.add_argument("--no-progress", dest="progress", action="store_false",
                   help="do not draw progress bars (on stderr)")


def metres(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a length in metres, got {text!r}") from None


JITTER, MAX_JITTER = 0.006, 0.040
"""``lor_sim.sim.scene``'s default and largest jitter, repeated so that the parser
imports no MuJoCo (a test keeps the two in step)."""


def _add_world(p: argparse.ArgumentParser, physics_only: str = "") -> None:
    """``--jitter`` and ``--randomize``: where objects are placed, and per-game physics."""
    p.add_argument("--jitter", type=metres, default=None, metavar="M",
                   help=f"{physics_only}half-width in metres of the uniform x/y offset of every placed object "
                        f"from its slot centre, at most {MAX_JITTER:g} (the slot radius) (default: {JITTER:g})")
    p.add_argument("--randomize", action="store_true",
                   help=f"{physics_only}every game draws its own object masses and frictions (+-20%%), sizes "
                        "(+-5%%) and actuator gains (+-10%%); the scene's lights, camera poses (+-2 cm, +-2 deg) "
                        "and object colours are drawn once")


def _add_executor(p: argparse.ArgumentParser) -> None:
    from lor_sim.experiments.core.executors import EXECUTORS

    p.add_argument("--executor", choices=EXECUTORS, default="local",
                   help="where the units run: local processes, or Ray (the [ray] extra); the same results")
    p.add_argument("--ray-address", metavar="ADDR", default=None,
                   help="(--executor ray) 'auto' or HOST:PORT joins a running cluster; without it a local Ray "
                        "instance of --workers CPUs is started")


def _add_video(p: argparse.ArgumentParser, width: int = 640, height: int = 480) -> None:
    p.add_argument("--width", type=positive_int, default=width, help="video frame width in pixels (at least 640)")
    p.add_argument("--height", type=positive_int, default=height, help="video frame height in pixels (at least 480)")
    p.add_argument("--camera", default="front", help="the scene camera to film from: front, top, side or behind")


def build_parser() -> argparse.ArgumentParser:
    """The ``lor-sim`` parser; each subcommand's ``handler`` names its :mod:`lor_sim.api` function."""
    from lor_sim import api
    from lor_sim.api import DEFAULT_ALPHAS, REPRODUCIBLE, WORLDS
    from lor_sim.experiments.tables import table4 as C
    from lor_sim.lor.methods import BIRL_REWARDS
    from lor_sim.lor.registry import LEARNERS, METHOD_IDS
    from lor_sim.lor.demonstration import KINDS
    from lor_sim.lor.experts import (
        DEFAULT_DEMO_STEPS,
        DEFAULT_SUBOPTIMAL_PROB,
        EXPERT_NAMES,
        MAX_DEMO_STEPS,
    )

    experts_help = f"{', '.join(EXPERT_NAMES)} or policy:FILE (a policy file, the JSON of learn)"

    parser = _Parser(prog="lor-sim", description="Learning by observation and reinforcement on the recycling game.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def add(name: str, help_text: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(handler=name.replace("-", "_") if name != "render" else "render_policy")
        return p

    p = add("model", "print or save the game's model (P, r, gamma) as JSON")
    p.add_argument("--json", metavar="PATH", help="write the model to this file instead of printing it")
    p.add_argument("--gamma", type=discount, default=0.9, help="discount factor recorded with the model")

    p = add("record-demo", "record an expert's demonstration to a JSON file")
    p.add_argument("--expert", type=expert_spec, default="optimal", help=f"who demonstrates: {experts_help}")
    p.add_argument("--kind", choices=KINDS, default="transition-rewards",
                   help="what the learner observes (§4.1): states, state-action pairs, transitions, or "
                        "transitions with rewards")
    p.add_argument("--seed", type=non_negative_int, default=0, help="random seed (start state, expert's choices, "
                   "physics jitter)")
    p.add_argument("--steps", type=positive_int, default=DEFAULT_DEMO_STEPS,
                   help=f"actions the expert takes before the cut at its last goal visit (at most "
                        f"{MAX_DEMO_STEPS['symbolic']} symbolic, {MAX_DEMO_STEPS['physics']} on the robot)")
    p.add_argument("--suboptimal-prob", type=probability, default=DEFAULT_SUBOPTIMAL_PROB,
                   help="(suboptimal expert) probability of a uniformly random non-optimal action")
    p.add_argument("--world", choices=WORLDS, default="symbolic", help="the game's rules, or the MuJoCo robot")
    p.add_argument("--trajectory", metavar="FILE", help="(physics) also save the continuous recording (.npz)")
    p.add_argument("--video", metavar="FILE.mp4",
                   help="(physics) also write the camera's raw video of exactly the demonstration's steps "
                        "(H.264, real time, no captions)")
    p.add_argument("--camera", default="front", help="(with --video) the scene camera to film from")
    p.add_argument("--width", type=positive_int, default=640, help="(with --video) frame width in pixels")
    p.add_argument("--height", type=positive_int, default=480, help="(with --video) frame height in pixels")
    p.add_argument("--out", metavar="FILE", required=True, help="the demonstration file to write (JSON)")
    _add_world(p, "(physics) ")
    _add_progress(p)

    p = add("watch", "watch a video of the demonstrator and write the demonstration it shows")
    p.add_argument("video", metavar="VIDEO", help="an MP4 of the demonstrator (e.g. from record-demo --video)")
    p.add_argument("--kind", choices=("states", "state-actions", "transitions"), default="transitions",
                   help="the demonstration to write (steps whose state or action is unknown are left out)")
    p.add_argument("--out", metavar="FILE", required=True, help="the demonstration file to write (JSON)")
    p.add_argument("--json", metavar="PATH", help="also write the report (steps, unknowns, timings)")
    p.add_argument("--camera", default="front", help="the scene camera the video was filmed with")
    p.add_argument("--width", type=positive_int, default=640, help="frame width the calibration is for")
    p.add_argument("--height", type=positive_int, default=480, help="frame height the calibration is for")
    _add_progress(p)

    from lor_sim.experiments.perception.eval import EVAL_FPS, EVAL_STEPS

    p = add("perception-eval", "measure state and action recognition against the physics' ground truth over "
                               "varied viewing")
    p.add_argument("--episodes", type=positive_int, default=50, help="filmed episodes")
    p.add_argument("--steps", type=positive_int, default=EVAL_STEPS, help="primitives per episode")
    p.add_argument("--seed", type=non_negative_int, default=0, help="seed of every episode's draws")
    p.add_argument("--camera", default="front", help="the scene camera")
    p.add_argument("--fps", type=positive_float, default=EVAL_FPS,
                   help="frames per second the episodes are filmed at (record-demo films at 25)")
    p.add_argument("--probes", type=non_negative_int, default=3,
                   help="frames per episode with the arm held partly in front of the objects")
    p.add_argument("--nominal-physics", dest="randomize", action="store_false",
                   help="every game with the nominal masses, frictions, sizes and gains (default: randomised, as "
                        "--randomize draws them)")
    p.add_argument("--workers", type=positive_int, default=1, help="worker processes")
    p.add_argument("--out", metavar="DIR", default="renders/perception",
                   help="folder for the confusion PNG, the worst cases and the checkpoint")
    p.add_argument("--json", metavar="PATH", help="write the full report here")
    p.add_argument("--resume", action="store_true", help="continue an interrupted run from its checkpoint")
    _add_executor(p)
    _add_progress(p)

    from lor_sim.experiments.perception.sweep import AXES, BASE_FPS

    p = add("perception-sweep", "degrade the camera step by step; measure recognition and what Methods "
                                "4.1.1-4.2.2 learn (§6)")
    p.add_argument("--axes", nargs="+", choices=tuple(AXES), default=list(AXES), help="what to degrade")
    p.add_argument("--steps", type=positive_int, default=150, help="primitives each expert plays on film")
    p.add_argument("--fps", type=positive_float, default=BASE_FPS, help="frames per second of the undegraded film")
    p.add_argument("--runs", type=positive_int, default=1000, help="Q-learning runs per Table 1 cell")
    p.add_argument("--chain-steps", type=positive_int, default=20_000, help="PolicyWalk steps of Method 4.2.2")
    p.add_argument("--seed", type=non_negative_int, default=0, help="seed of the films and learners")
    p.add_argument("--camera", default="front", help="the scene camera")
    p.add_argument("--workers", type=positive_int, default=1, help="worker processes")
    p.add_argument("--out", metavar="DIR", default="renders/perception_sweep",
                   help="folder for the films, the figure and the checkpoints")
    p.add_argument("--json", metavar="PATH", help="write the full report here")
    p.add_argument("--resume", action="store_true", help="continue an interrupted run from its checkpoints")
    _add_executor(p)
    _add_progress(p)

    p = add("learn", "learn from a demonstration with one method")
    p.add_argument("--method", required=True, choices=LEARNERS, help="the learner")
    p.add_argument("--demo", metavar="FILE", help="the demonstration file (needed by every method but pure-rl)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="random seed of the learner")
    p.add_argument("--steps", type=positive_int, default=200, help="(4.1.x, pure-rl) Q-learning steps")
    p.add_argument("--solver", choices=("value-iteration", "q-learning"), default="value-iteration",
                   help="(4.2.1) how to solve the goal reward")
    p.add_argument("--model", choices=("known", "estimated"), default="known",
                   help="(4.2.2) the game's transition model, or one estimated from the demonstration")
    p.add_argument("--alpha", type=positive_float, default=None,
                   help="(4.2.2) confidence in the demonstration (default 1)")
    p.add_argument("--chain-steps", type=positive_int, default=None,
                   help="(4.2.2) PolicyWalk steps (default 20000)")
    p.add_argument("--reward", choices=BIRL_REWARDS, default="state",
                   help="(4.2.2) what the inferred reward depends on: the state r(x) (the paper's) or the state "
                        "and action r(x, a) (§6's action level)")
    p.add_argument("--json", metavar="PATH", help="write the result (policy, metrics) to this file")

    p = add("methods", "print the taxonomy of imitation-like behaviours (§4.3, §6)")
    p.add_argument("--json", metavar="PATH", help="also write the taxonomy as JSON")

    p = add("reproduce", "reproduce the paper's tables and figures")
    p.add_argument("what", choices=REPRODUCIBLE,
                   help="which table or figures, all of them in one report, or table3-sweep (Table 3 over "
                        "demonstration length x alpha)")
    p.add_argument("--seeds", type=positive_int, default=None,
                   help="runs per Table 1 cell (default 1000), or per table3-sweep cell (default 100)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="master random seed")
    p.add_argument("--steps", type=positive_int, default=200, help="learning steps per Table 1 run")
    p.add_argument("--json", metavar="PATH", help="write the table's data to this file")
    p.add_argument("--out", metavar="DIR",
                   help="folder for figures and reports (default renders/figures, renders/report, or "
                        "renders/physics with --world physics)")
    p.add_argument("--world", choices=WORLDS, default="symbolic",
                   help="the game's rules, or the MuJoCo robot as the world")
    p.add_argument("--physics-seeds", type=non_negative_int, default=20,
                   help="(physics) Table 1 runs per cell learning directly on the robot; 0 skips them")
    p.add_argument("--workers", type=positive_int, default=None,
                   help="(physics, table3-sweep) worker processes (default: the machine's cores)")
    p.add_argument("--model", metavar="PATH",
                   help="(physics) the cached physics-estimated model (default "
                        "renders/physics/model_K<rollouts>_seed<seed>.json)")
    p.add_argument("--model-rollouts", type=positive_int, default=20,
                   help="(physics) rollouts per state and action behind the estimated model")
    p.add_argument("--resume", action="store_true",
                   help="(physics, table3-sweep) continue an interrupted run from its partial results")
    p.add_argument("--perception", choices=("ground-truth", "camera"), default="ground-truth",
                   help="(physics) learn from the demonstrations as the physics reads them, or also as the camera "
                        "sees them (filmed and watched), side by side")
    p.add_argument("--camera-pool", type=positive_int, default=4,
                   help="(--perception camera) Table 1 demonstrations per expert filmed and watched")
    p.add_argument("--perception-fps", type=positive_float, default=4.0,
                   help="(--perception camera) frames per second the demonstrations are filmed at")
    p.add_argument("--no-randomized-table1", dest="randomized_table1", action="store_false",
                   help="(physics, all) leave out Table 1 on the randomised robot beside the nominal one (about "
                        "half the run's time)")
    p.add_argument("--lengths", type=positive_int, nargs="+", default=list(api.SWEEP_LENGTHS),
                   help="(table3-sweep) demonstration lengths")
    p.add_argument("--alphas", type=positive_float, nargs="+", default=list(api.SWEEP_ALPHAS),
                   help="(table3-sweep) confidence values alpha")
    p.add_argument("--chain-steps", type=positive_int, default=api.SWEEP_CHAIN_STEPS,
                   help="(table3-sweep) PolicyWalk steps per chain (Table 3 uses 20000)")
    p.add_argument("--no-probes", dest="probes", action="store_false",
                   help="(table3-sweep) leave out the probes of what would reach the paper's numbers")
    _add_executor(p)
    _add_world(p, "(physics) ")
    _add_progress(p)

    p = add("compare", "Table 4: what each method copies from demonstrators of different style (§4.3, §6)")
    p.add_argument("--experts", type=expert_spec, nargs="+", default=list(api.COMPARE_EXPERTS),
                   help=f"the demonstrators: {experts_help}")
    p.add_argument("--methods", nargs="+", default=list(METHOD_IDS),
                   help=f"the learners, any of {', '.join(METHOD_IDS)} (4.2.2:state-action: 4.2.2 with r(x, a))")
    p.add_argument("--world", choices=WORLDS, default="symbolic",
                   help="where the demonstrations and the held-out games are played")
    p.add_argument("--seed", type=non_negative_int, default=0, help="seed of the first run")
    p.add_argument("--seeds", type=positive_int, default=None,
                   help=f"runs per row (default {C.DEFAULT_SEEDS['symbolic']} symbolic, "
                        f"{C.DEFAULT_SEEDS['physics']} physics)")
    p.add_argument("--demo-steps", type=positive_int, default=C.DEFAULT_DEMO_STEPS,
                   help="expert steps per demonstration")
    p.add_argument("--held-out", type=positive_int, default=None,
                   help=f"held-out games per row (default {C.DEFAULT_HELD_OUT['symbolic']} symbolic, "
                        f"{C.DEFAULT_HELD_OUT['physics']} physics)")
    p.add_argument("--video", metavar="FILE.mp4",
                   help="also film the demonstrators and learners side by side on the robot")
    p.add_argument("--tile-width", type=positive_int, default=320, help="(video) tile width in pixels")
    p.add_argument("--tile-height", type=positive_int, default=240, help="(video) tile height in pixels")
    p.add_argument("--camera", default="front", help="(video) the scene camera: front, top, side or behind")
    p.add_argument("--workers", type=positive_int, default=None, help="worker processes (default: the cores)")
    p.add_argument("--json", metavar="PATH", help="write the rows, the finding and Table 4 to this file")
    _add_progress(p)

    p = add("sweep-alpha", "Method 4.2.2 over confidence values alpha (§4.4)")
    p.add_argument("--demo", metavar="FILE", required=True, help="the demonstration file (transitions)")
    p.add_argument("--alphas", type=positive_float, nargs="+", default=list(DEFAULT_ALPHAS),
                   help="the confidence values to try")
    p.add_argument("--seed", type=non_negative_int, default=0, help="seed of the first PolicyWalk chain")
    p.add_argument("--model", choices=("known", "estimated"), default="known",
                   help="the game's transition model, or one estimated from the demonstration")
    p.add_argument("--chain-steps", type=positive_int, default=None, help="PolicyWalk steps per chain "
                   "(default 20000)")
    p.add_argument("--chains", type=positive_int, default=3, help="PolicyWalk chains (seeds) per alpha")
    p.add_argument("--json", metavar="PATH", help="write the sweep's data to this file")

    p = add("demo", "the main job: the robot demonstrates, learns and imitates, on video")
    p.add_argument("--out", metavar="DIR", default="renders", help="folder for demo.mp4, demo_filmstrip.png, demo.json")
    p.add_argument("--method", default="4.2.1", choices=METHOD_IDS,
                   help="the method that learns from the demonstration")
    p.add_argument("--expert", type=expert_spec, default="optimal",
                   help=f"who demonstrates on the robot: {experts_help}")
    p.add_argument("--games", type=positive_int, default=3, help="games demonstrated, then games imitated")
    p.add_argument("--seed", type=non_negative_int, default=0, help="random seed (starts, jitter, learner)")
    _add_video(p)
    p.add_argument("--symbolic", action="store_true", help="run the symbolic experiment only (no physics, no video)")
    p.add_argument("--perception", choices=("ground-truth", "camera"), default="ground-truth",
                   help="learn from the demonstration as the physics reads it, or as the camera sees it (its raw "
                        "video demo_camera.mp4 is watched)")
    p.add_argument("--compare", action="store_true",
                   help="the comparison video instead: a right-first demonstrator, emulation (4.2.1) and true "
                        "imitation (4.2.2 with r(x) and r(x, a)) side by side on the robot (OUT/compare.mp4, "
                        "OUT/compare.json; tiles 320x240)")
    _add_world(p)
    _add_progress(p)

    p = add("estimate-model", "estimate P from physics rollouts of every state and action")
    p.add_argument("--rollouts", type=positive_int, default=20, help="rollouts per state and action")
    p.add_argument("--seed", type=non_negative_int, default=0, help="seed of the rollouts' jitter")
    p.add_argument("--workers", type=positive_int, default=1, help="worker processes")
    p.add_argument("--json", metavar="PATH", help="write the model (P, counts, agreement) to this file")
    p.add_argument("--checkpoint", metavar="PATH",
                   help="partial results, rewritten after every state-action pair (default: PATH.partial.json "
                        "beside --json; removed when the run completes)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted run from its checkpoint (same rollouts, seed and world)")
    _add_executor(p)
    _add_world(p)
    _add_progress(p)

    p = add("export-minari", "write expert episodes on the robot (lor_sim/RecyclingPhysics-v0) as a Minari dataset")
    p.add_argument("--expert", type=expert_spec, default="optimal", help=f"who acts: {experts_help}")
    p.add_argument("--episodes", type=positive_int, default=10, help="episodes to record")
    p.add_argument("--steps", type=positive_int, default=200, help="primitives per episode (the env's time limit)")
    p.add_argument("--seed", type=non_negative_int, default=0,
                   help="seed of the episodes' resets and of the expert's choices")
    p.add_argument("--suboptimal-prob", type=probability, default=DEFAULT_SUBOPTIMAL_PROB,
                   help="(suboptimal expert) probability of a uniformly random non-optimal action")
    _add_world(p, "stored in the dataset's env spec: ")
    p.add_argument("--dataset-id", required=True, metavar="ID",
                   help="a new Minari dataset id, (namespace/)name-vN, e.g. lor_sim/recycling-optimal-v0")
    p.add_argument("--out", metavar="DIR", required=True,
                   help="the datasets folder (MINARI_DATASETS_PATH when loading); created if missing")
    p.add_argument("--no-trajectories", dest="trajectories", action="store_false",
                   help="leave out the continuous .npz recording of each episode (about 50 kB per primitive)")
    p.add_argument("--json", metavar="PATH", help="also write the summary as JSON")
    _add_progress(p)

    p = add("render", "render the robot following a policy to an MP4")
    p.add_argument("--policy", metavar="FILE.json", help="a policy file (the JSON of learn)")
    p.add_argument("--method", help="learn the policy with this method instead (needs --demo)")
    p.add_argument("--demo", metavar="FILE", help="the demonstration --method learns from")
    p.add_argument("--games", type=positive_int, default=2, help="games the robot plays")
    p.add_argument("--seed", type=non_negative_int, default=0, help="random seed (starts, jitter, learner)")
    _add_video(p)
    p.add_argument("--out", metavar="FILE.mp4", required=True, help="the video to write")
    _add_world(p)
    _add_progress(p)

    p = add("replay", "re-render a recorded trajectory and check it reproduces its states")
    p.add_argument("trajectory", metavar="TRAJECTORY", help="a recording (.npz) from record-demo --trajectory")
    p.add_argument("--out", metavar="FILE.mp4", help="also film the replay to this video")
    _add_video(p)
    return parser


def _user_errors() -> tuple[type[BaseException], ...]:
    from lor_sim.io import OutputPathError
    from lor_sim.lor.demonstration import DemonstrationError
    from lor_sim.render.backend import GLBackendUnavailable

    return (CLIError, DemonstrationError, OutputPathError, GLBackendUnavailable, ValueError, KeyError,
            FileNotFoundError)


def main(argv: Sequence[str] | None = None) -> int:
    try:
        parser = build_parser()
        args = vars(parser.parse_args(argv))
        handler = args.pop("handler")
        args.pop("command")
        from lor_sim import api

        report = getattr(api, handler)(**args)
        if report.text:
            print(report.text)
    except _user_errors() as err:
        message = err.args[0] if isinstance(err, KeyError) and err.args else str(err)
        print(f"error: {' '.join(str(message).split())}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
