"""The ``lor-sim`` command line: argparse subcommands over the package's functions.

Bad input (a malformed file, an unknown method, a negative count, an output
folder that does not exist) prints one line beginning ``error:`` on stderr and
exits with status 2, with no traceback and no output file written.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

EXIT_BAD_INPUT = 2


class CLIError(Exception):
    """A user error: printed as ``error: <message>``, exit status 2."""


class _Parser(argparse.ArgumentParser):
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


# ------------------------------------------------------------------- helpers


def _writable(path: str | None) -> Path | None:
    """Check an output path before any work is done."""
    if path is None:
        return None
    from lor_sim.io import check_writable

    return check_writable(path)


def _emit_json(data: Any, path: Path | None, quiet_stdout: bool = False) -> None:
    from lor_sim.io import atomic_write_json

    if path is not None:
        atomic_write_json(path, data)
        print(f"wrote {path}")
    elif not quiet_stdout:
        print(json.dumps(data, indent=1))


def _policy_table(policy: dict[str, str]) -> str:
    return "\n".join(f"  {label:7s} {action}" for label, action in policy.items())


def _load_demo(path: str):
    from lor_sim.lor.demonstration import load_demonstration

    return load_demonstration(path)


# ------------------------------------------------------------------ commands


def cmd_model(args: argparse.Namespace) -> None:
    from lor_sim.game import ACTIONS, STATES, reward_vector, transition_matrix

    out = _writable(args.json)
    data = {
        "states": list(STATES),
        "actions": list(ACTIONS),
        "P": transition_matrix().tolist(),
        "r": reward_vector().tolist(),
        "gamma": args.gamma,
    }
    _emit_json(data, out)


def cmd_record_demo(args: argparse.Namespace) -> None:
    from lor_sim.lor.demonstration import save_demonstration

    out = _writable(args.out)
    trajectory = _writable(args.trajectory)
    if args.world == "symbolic":
        if trajectory is not None:
            raise CLIError("--trajectory records the physics; use it with --world physics")
        from lor_sim.lor.experts import record_demonstration

        demo = record_demonstration(args.expert, args.kind, args.seed, args.steps, suboptimal_prob=args.suboptimal_prob)
    else:
        from lor_sim.experiments.demo import record_physics_demonstration

        demo = record_physics_demonstration(
            args.expert, args.kind, args.seed, args.steps, args.suboptimal_prob, trajectory_path=trajectory
        )
    save_demonstration(demo, out)
    print(f"wrote {out}: {len(demo)} steps of a {demo.kind} demonstration by the {demo.expert} expert ({demo.world})")


def cmd_learn(args: argparse.Namespace) -> None:
    from lor_sim.experiments import learn as L

    out = _writable(args.json)
    if args.method not in L.ALL_METHODS:
        raise CLIError(f"unknown method {args.method!r}; expected one of {', '.join(L.ALL_METHODS)}")
    demo = None if args.demo is None else _load_demo(args.demo)
    if demo is None and args.method != "pure-rl":
        raise CLIError(f"method {args.method} needs --demo FILE")
    if args.method in L.UNKNOWN_TASK_METHODS:
        if args.method == "4.2.1":
            report = L.learn_goal(demo, args.seed, solver=args.solver)
        else:
            report = L.learn_birl(demo, args.seed, alpha=args.alpha, model=args.model, n_steps=args.chain_steps)
    else:
        report = L.learn_known_task(args.method, demo, args.seed, steps=args.steps)
    data = report.to_json()
    if out is not None:
        _emit_json(data, out)
    print(f"method {data['method']}")
    for key in ("goal_fraction", "total_reward", "goal", "log_likelihood", "acceptance_rate"):
        if key in data:
            print(f"  {key}: {data[key]}")
    if "reward" in data:
        print("  reward: " + " ".join(f"{v:g}" for v in data["reward"]))
    print("policy:")
    print(_policy_table(data["policy"]))
    print(f"non-optimal for the true task: {', '.join(data['non_optimal_states']) or 'none'}")


def cmd_methods(args: argparse.Namespace) -> None:
    from lor_sim.lor.taxonomy import taxonomy_json, taxonomy_markdown

    out = _writable(args.json)
    if out is not None:
        _emit_json(taxonomy_json(), out)
    print(taxonomy_markdown())


def cmd_reproduce(args: argparse.Namespace) -> None:
    from lor_sim.experiments import reproduce as R

    what = args.what
    if args.resume and args.world != "physics":
        raise CLIError("--resume continues an interrupted --world physics run; the symbolic tables take seconds "
                       "and keep no checkpoint")
    if (args.executor != "local" or args.ray_address is not None) and args.world != "physics":
        raise CLIError("--executor/--ray-address spread the units of --world physics; the symbolic tables are "
                       "vectorised in one process")
    if args.world == "physics":
        from lor_sim.experiments.physics_tables import reproduce_physics

        reproduce_physics(args)
        return
    if what == "figures":
        out_dir = Path(args.out or "renders/figures")
        out_dir.mkdir(parents=True, exist_ok=True)
        paths = R.figures(out_dir, seeds=args.seeds, seed=args.seed, steps=args.steps)
        for p in paths:
            print(f"wrote {p}")
        return
    if what == "all":
        out_dir = Path(args.out or "renders/report")
        out_dir.mkdir(parents=True, exist_ok=True)
        report = R.report_all(out_dir, seeds=args.seeds, seed=args.seed, steps=args.steps)
        print(f"wrote {report}")
        return
    out = _writable(args.json)
    if what == "table1":
        data, markdown = R.table1(seeds=args.seeds, seed=args.seed, steps=args.steps)
    elif what == "table2":
        data, markdown = R.table2(seed=args.seed)
    else:
        data, markdown = R.table3(seed=args.seed)
    print(markdown)
    if out is not None:
        _emit_json(data, out)


def cmd_sweep_alpha(args: argparse.Namespace) -> None:
    from lor_sim.experiments.learn import sweep_alpha

    out = _writable(args.json)
    demo = _load_demo(args.demo)
    data, markdown = sweep_alpha(demo, args.alphas, seed=args.seed, model=args.model, n_steps=args.chain_steps,
                                 chains=args.chains)
    print(markdown)
    if out is not None:
        _emit_json(data, out)


def cmd_demo(args: argparse.Namespace) -> None:
    from lor_sim.experiments.demo import run_demo

    run_demo(args)


def cmd_estimate_model(args: argparse.Namespace) -> None:
    from lor_sim.experiments.estimate_model import estimate_model

    out = _writable(args.json)
    checkpoint = args.checkpoint or (None if out is None else f"{out}.partial.json")
    if args.resume and checkpoint is None:
        raise CLIError("--resume needs the checkpoint of the interrupted run: give --json PATH or --checkpoint PATH")
    checkpoint = _writable(checkpoint)
    data = estimate_model(rollouts=args.rollouts, seed=args.seed, workers=args.workers,
                          progress=not args.no_progress, checkpoint=checkpoint, resume=args.resume,
                          executor=args.executor, ray_address=args.ray_address)
    agreement = data["agreement"]
    print(
        f"{agreement['mode_matches']}/{agreement['pairs']} pairs match the game; "
        f"success rate {agreement['success_rate']:.3f}"
    )
    for action, rate in data["per_action_success"].items():
        print(f"  {action}: {rate:.3f}")
    if out is not None:
        _emit_json(data, out)
    if checkpoint is not None:
        checkpoint.unlink(missing_ok=True)  # the result is safe: the partial results go


def cmd_export_minari(args: argparse.Namespace) -> None:
    from lor_sim.experiments.minari_export import export_minari

    out = _writable(args.json)
    data = export_minari(expert=args.expert, episodes=args.episodes, seed=args.seed, dataset_id=args.dataset_id,
                         out=args.out, steps=args.steps, suboptimal_prob=args.suboptimal_prob, jitter=args.jitter,
                         trajectories=not args.no_trajectories, progress=not args.no_progress)
    print(f"wrote {data['path']}: {data['episodes']} episodes, {data['total_steps']} steps "
          f"(MINARI_DATASETS_PATH={args.out}, minari.load_dataset({data['dataset_id']!r}))")
    if out is not None:
        _emit_json(data, out)


def cmd_render(args: argparse.Namespace) -> None:
    from lor_sim.experiments.demo import render_policy

    render_policy(args)


def cmd_replay(args: argparse.Namespace) -> None:
    from lor_sim.experiments.demo import replay_trajectory

    replay_trajectory(args)


# -------------------------------------------------------------------- parser


def build_parser() -> argparse.ArgumentParser:
    from lor_sim.lor.demonstration import KINDS
    from lor_sim.lor.experts import DEFAULT_DEMO_STEPS, DEFAULT_SUBOPTIMAL_PROB, EXPERTS

    parser = _Parser(prog="lor-sim", description="Learning by observation and reinforcement on the recycling game.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def add_executor(p: argparse.ArgumentParser) -> None:
        from lor_sim.experiments.executors import EXECUTORS

        p.add_argument("--executor", choices=EXECUTORS, default="local",
                       help="where the units run: local processes, or Ray (the [ray] extra); same results "
                            "(default: %(default)s)")
        p.add_argument("--ray-address", metavar="ADDR", default=None,
                       help="(--executor ray) 'auto' or HOST:PORT joins a running cluster; without it a local "
                            "Ray instance of --workers CPUs is started")

    def add(name: str, handler: Callable, help_text: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(handler=handler)
        return p

    p = add("model", cmd_model, "print or save the game's model (P, r, gamma) as JSON")
    p.add_argument("--json", metavar="PATH")
    p.add_argument("--gamma", type=discount, default=0.9)

    p = add("record-demo", cmd_record_demo, "record an expert's demonstration to a JSON file")
    p.add_argument("--expert", choices=EXPERTS, default="optimal")
    p.add_argument("--kind", choices=KINDS, default="transition-rewards")
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--steps", type=positive_int, default=DEFAULT_DEMO_STEPS,
                   help="actions the expert takes before the cut at its last goal visit")
    p.add_argument("--suboptimal-prob", type=probability, default=DEFAULT_SUBOPTIMAL_PROB)
    p.add_argument("--world", choices=("symbolic", "physics"), default="symbolic")
    p.add_argument("--trajectory", metavar="FILE", help="(physics) also save the continuous recording (.npz)")
    p.add_argument("--out", metavar="FILE", required=True)

    p = add("learn", cmd_learn, "learn from a demonstration with one method")
    p.add_argument("--method", required=True)
    p.add_argument("--demo", metavar="FILE")
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--steps", type=positive_int, default=200, help="Q-learning steps (methods 4.1.x)")
    p.add_argument("--solver", choices=("value-iteration", "q-learning"), default="value-iteration",
                   help="(4.2.1) how to solve the built reward")
    p.add_argument("--model", choices=("known", "estimated"), default="known", help="(4.2.2) the transition model")
    p.add_argument("--alpha", type=positive_float, default=None, help="(4.2.2) confidence in the demonstration")
    p.add_argument("--chain-steps", type=positive_int, default=None, help="(4.2.2) PolicyWalk steps")
    p.add_argument("--json", metavar="PATH")

    p = add("methods", cmd_methods, "print the taxonomy of imitation-like behaviours (§4.3, §6)")
    p.add_argument("--json", metavar="PATH")

    p = add("reproduce", cmd_reproduce, "reproduce the paper's tables and figures")
    p.add_argument("what", choices=("table1", "table2", "table3", "figures", "all"))
    p.add_argument("--seeds", type=positive_int, default=1000)
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--steps", type=positive_int, default=200)
    p.add_argument("--json", metavar="PATH")
    p.add_argument("--out", metavar="DIR")
    p.add_argument("--world", choices=("symbolic", "physics"), default="symbolic")
    p.add_argument("--physics-seeds", type=non_negative_int, default=20)
    p.add_argument("--workers", type=positive_int, default=None)
    p.add_argument("--model", metavar="PATH", help="(physics) cached physics-estimated model")
    p.add_argument("--model-rollouts", type=positive_int, default=20,
                   help="(physics) rollouts per state and action behind the estimated model")
    p.add_argument("--resume", action="store_true", help="continue an interrupted run from its partial results")
    add_executor(p)

    p = add("sweep-alpha", cmd_sweep_alpha, "Method 4.2.2 over confidence values alpha (§4.4)")
    p.add_argument("--demo", metavar="FILE", required=True)
    p.add_argument("--alphas", type=positive_float, nargs="+", default=[0.1, 0.3, 1.0, 3.0, 10.0])
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--model", choices=("known", "estimated"), default="known")
    p.add_argument("--chain-steps", type=positive_int, default=None)
    p.add_argument("--chains", type=positive_int, default=3, help="PolicyWalk chains (seeds) per alpha")
    p.add_argument("--json", metavar="PATH")

    p = add("demo", cmd_demo, "the main job: the robot demonstrates, learns and imitates, on video")
    p.add_argument("--out", metavar="DIR", default="renders")
    p.add_argument("--method", default="4.2.1")
    p.add_argument("--expert", choices=EXPERTS, default="optimal")
    p.add_argument("--games", type=positive_int, default=3)
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--width", type=positive_int, default=640)
    p.add_argument("--height", type=positive_int, default=480)
    p.add_argument("--camera", default="front")
    p.add_argument("--symbolic", action="store_true", help="run the symbolic experiment only (no physics, no video)")

    p = add("estimate-model", cmd_estimate_model, "estimate P from physics rollouts of every state and action")
    p.add_argument("--rollouts", type=positive_int, default=20)
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--workers", type=positive_int, default=1)
    p.add_argument("--json", metavar="PATH")
    p.add_argument("--checkpoint", metavar="PATH",
                   help="partial results, rewritten after every state-action pair (default: PATH.partial.json "
                        "beside --json; removed when the run completes)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted run from its checkpoint (same rollouts and seed)")
    p.add_argument("--no-progress", action="store_true")
    add_executor(p)

    p = add("export-minari", cmd_export_minari,
            "write expert episodes on the robot (lor_sim/RecyclingPhysics-v0) as a Minari dataset")
    p.add_argument("--expert", choices=EXPERTS, default="optimal", help="who acts (default: %(default)s)")
    p.add_argument("--episodes", type=positive_int, default=10, help="episodes to record (default: %(default)s)")
    p.add_argument("--steps", type=positive_int, default=200,
                   help="primitives per episode, the env's time limit (default: %(default)s)")
    p.add_argument("--seed", type=non_negative_int, default=0,
                   help="seed of the episodes' resets and of the expert's choices (default: %(default)s)")
    p.add_argument("--suboptimal-prob", type=probability, default=DEFAULT_SUBOPTIMAL_PROB,
                   help="(suboptimal expert) probability of a random other action (default: %(default)s)")
    p.add_argument("--jitter", type=non_negative_float, default=None, metavar="M",
                   help="placement jitter of the objects in metres, stored in the dataset's env spec "
                        "(default: the env's, 0.006)")
    p.add_argument("--dataset-id", required=True, metavar="ID",
                   help="Minari dataset id, (namespace/)name-vN, e.g. lor_sim/recycling-optimal-v0; must be new")
    p.add_argument("--out", metavar="DIR", required=True,
                   help="the datasets folder (MINARI_DATASETS_PATH when loading); created if missing")
    p.add_argument("--no-trajectories", action="store_true",
                   help="leave out the continuous .npz recording of each episode (about 45 kB per primitive)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", metavar="PATH", help="also write the summary as JSON")

    p = add("render", cmd_render, "render the robot following a policy to an MP4")
    p.add_argument("--policy", metavar="FILE.json")
    p.add_argument("--method")
    p.add_argument("--demo", metavar="FILE")
    p.add_argument("--games", type=positive_int, default=2)
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--width", type=positive_int, default=640)
    p.add_argument("--height", type=positive_int, default=480)
    p.add_argument("--camera", default="front")
    p.add_argument("--out", metavar="FILE.mp4", required=True)

    p = add("replay", cmd_replay, "re-render a recorded trajectory and check it reproduces its states")
    p.add_argument("trajectory", metavar="TRAJECTORY")
    p.add_argument("--out", metavar="FILE.mp4")
    p.add_argument("--width", type=positive_int, default=640)
    p.add_argument("--height", type=positive_int, default=480)
    p.add_argument("--camera", default="front")
    return parser


def _user_errors() -> tuple[type[BaseException], ...]:
    from lor_sim.io import OutputPathError
    from lor_sim.lor.demonstration import DemonstrationError

    return (CLIError, DemonstrationError, OutputPathError, ValueError, KeyError, FileNotFoundError)


def main(argv: Sequence[str] | None = None) -> int:
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        args.handler(args)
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
