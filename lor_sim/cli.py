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
            report = L.learn_birl(demo, args.seed, alpha=args.alpha, model=args.model, n_steps=args.chain_steps,
                                  reward=args.reward)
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
        rows = data["reward"] if isinstance(data["reward"][0], list) else [data["reward"]]
        print("  reward: " + " | ".join(" ".join(f"{v:g}" for v in row) for row in rows))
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
    if what == "table3-sweep":
        cmd_table3_sweep(args)
        return
    if args.seeds is None:
        args.seeds = 1000
    if args.resume and args.world != "physics":
        raise CLIError("--resume continues an interrupted --world physics run; the symbolic tables take seconds "
                       "and keep no checkpoint")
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


def cmd_table3_sweep(args: argparse.Namespace) -> None:
    from lor_sim.experiments.table3_sweep import DEFAULT_SEEDS, table3_sweep

    if args.world != "symbolic":
        raise CLIError("table3-sweep runs in the symbolic world only")
    out = _writable(args.json)
    folder = Path(args.out or "renders/table3_sweep")
    folder.mkdir(parents=True, exist_ok=True)
    heatmap = _writable(str(folder / "table3_sweep.png"))
    checkpoint = _writable(str(folder / "table3_sweep.partial.json"))
    data = table3_sweep(lengths=args.lengths, alphas=args.alphas, seeds=args.seeds or DEFAULT_SEEDS, seed=args.seed,
                        chain_steps=args.chain_steps, probes=not args.no_probes, workers=args.workers,
                        checkpoint=str(checkpoint), resume=args.resume, heatmap=str(heatmap))
    print(data["markdown"])
    print(f"wrote {heatmap}")
    _emit_json(data, out, quiet_stdout=True)
    checkpoint.unlink(missing_ok=True)


def cmd_compare(args: argparse.Namespace) -> None:
    from lor_sim.experiments.compare import compare

    out = _writable(args.json)
    _writable(args.video)
    data = compare(experts=args.experts, methods=args.methods, world=args.world, seed=args.seed, seeds=args.seeds,
                   demo_steps=args.demo_steps, held_out=args.held_out, video=args.video,
                   video_width=args.tile_width, video_height=args.tile_height, camera=args.camera,
                   workers=args.workers)
    print(data["markdown"])
    if args.video:
        print(f"wrote {args.video} ({data['video']['frames']} frames, {data['video']['timings']['wall_s']:.0f} s)")
    print(f"compare took {data['wall_s']:.1f} s")
    _emit_json(data, out, quiet_stdout=True)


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
    if args.compare:
        from lor_sim.experiments.compare import compare_demo

        if args.symbolic:
            raise CLIError("--compare films the robot; leave out --symbolic")
        data = compare_demo(out=args.out, seed=args.seed, camera=args.camera)
        print(data["markdown"])
        print(f"wrote {data['video']['path']} ({data['video']['frames']} frames) and {data['report']}; "
              f"took {data['wall_s']:.0f} s")
        return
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
                          progress=not args.no_progress, checkpoint=checkpoint, resume=args.resume)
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


def cmd_render(args: argparse.Namespace) -> None:
    from lor_sim.experiments.demo import render_policy

    render_policy(args)


def cmd_replay(args: argparse.Namespace) -> None:
    from lor_sim.experiments.demo import replay_trajectory

    replay_trajectory(args)


# -------------------------------------------------------------------- parser


def build_parser() -> argparse.ArgumentParser:
    from lor_sim.lor.demonstration import KINDS
    from lor_sim.experiments import compare as C
    from lor_sim.experiments import table3_sweep as T3
    from lor_sim.experiments.learn import BIRL_REWARDS, METHOD_SPECS
    from lor_sim.lor.experts import DEFAULT_DEMO_STEPS, DEFAULT_SUBOPTIMAL_PROB, EXPERT_NAMES

    expert_help = f"the demonstrator: {', '.join(EXPERT_NAMES)} or policy:FILE (a policy file, the JSON of learn)"

    parser = _Parser(prog="lor-sim", description="Learning by observation and reinforcement on the recycling game.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def add(name: str, handler: Callable, help_text: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(handler=handler)
        return p

    p = add("model", cmd_model, "print or save the game's model (P, r, gamma) as JSON")
    p.add_argument("--json", metavar="PATH")
    p.add_argument("--gamma", type=discount, default=0.9)

    p = add("record-demo", cmd_record_demo, "record an expert's demonstration to a JSON file")
    p.add_argument("--expert", type=expert_spec, default="optimal", help=expert_help + " (default: optimal)")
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
    p.add_argument("--reward", choices=BIRL_REWARDS, default="state",
                   help="(4.2.2) what the inferred reward depends on: r(x) (the paper's) or r(x, a) (default: state)")
    p.add_argument("--json", metavar="PATH")

    p = add("methods", cmd_methods, "print the taxonomy of imitation-like behaviours (§4.3, §6)")
    p.add_argument("--json", metavar="PATH")

    p = add("reproduce", cmd_reproduce, "reproduce the paper's tables and figures")
    p.add_argument("what", choices=("table1", "table2", "table3", "figures", "all", "table3-sweep"))
    p.add_argument("--seeds", type=positive_int, default=None,
                   help="runs per cell (default: 1000; table3-sweep: 100)")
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
    p.add_argument("--lengths", type=positive_int, nargs="+", default=list(T3.DEFAULT_LENGTHS),
                   help=f"(table3-sweep) demonstration lengths (default: {' '.join(map(str, T3.DEFAULT_LENGTHS))})")
    p.add_argument("--alphas", type=positive_float, nargs="+", default=list(T3.DEFAULT_ALPHAS),
                   help=f"(table3-sweep) confidence values (default: {' '.join(f'{a:g}' for a in T3.DEFAULT_ALPHAS)})")
    p.add_argument("--chain-steps", type=positive_int, default=T3.DEFAULT_CHAIN_STEPS,
                   help=f"(table3-sweep) PolicyWalk steps per chain (default: {T3.DEFAULT_CHAIN_STEPS}; Table 3 uses 20000)")
    p.add_argument("--no-probes", action="store_true",
                   help="(table3-sweep) leave out the probes of what would reach the paper's numbers")

    p = add("sweep-alpha", cmd_sweep_alpha, "Method 4.2.2 over confidence values alpha (§4.4)")
    p.add_argument("--demo", metavar="FILE", required=True)
    p.add_argument("--alphas", type=positive_float, nargs="+", default=[0.1, 0.3, 1.0, 3.0, 10.0])
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--model", choices=("known", "estimated"), default="known")
    p.add_argument("--chain-steps", type=positive_int, default=None)
    p.add_argument("--chains", type=positive_int, default=3, help="PolicyWalk chains (seeds) per alpha")
    p.add_argument("--json", metavar="PATH")

    p = add("compare", cmd_compare, "Table 4: what each method copies from demonstrators of different style")
    p.add_argument("--experts", type=expert_spec, nargs="+", default=list(C.DEFAULT_EXPERTS),
                   help=f"demonstrators: {', '.join(EXPERT_NAMES)} or policy:FILE "
                        f"(default: {' '.join(C.DEFAULT_EXPERTS)})")
    p.add_argument("--methods", nargs="+", default=list(C.DEFAULT_METHODS),
                   help=f"learners, any of {', '.join(METHOD_SPECS)} (default: all)")
    p.add_argument("--world", choices=C.WORLDS, default="symbolic",
                   help="where the demonstrations and the held-out games are played (default: symbolic)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="first seed (default: 0)")
    p.add_argument("--seeds", type=positive_int, default=None,
                   help=f"runs per row (default: {C.DEFAULT_SEEDS['symbolic']} symbolic, {C.DEFAULT_SEEDS['physics']} physics)")
    p.add_argument("--demo-steps", type=positive_int, default=C.DEFAULT_DEMO_STEPS,
                   help=f"expert steps per demonstration (default: {C.DEFAULT_DEMO_STEPS})")
    p.add_argument("--held-out", type=positive_int, default=None,
                   help=f"held-out games per row (default: {C.DEFAULT_HELD_OUT['symbolic']} symbolic, "
                        f"{C.DEFAULT_HELD_OUT['physics']} physics)")
    p.add_argument("--video", metavar="FILE.mp4", help="also film the demonstrator and the learners side by side on the robot")
    p.add_argument("--tile-width", type=positive_int, default=320, help="(video) tile width in pixels (default: 320)")
    p.add_argument("--tile-height", type=positive_int, default=240, help="(video) tile height in pixels (default: 240)")
    p.add_argument("--camera", default="front", help="(video) camera (default: front)")
    p.add_argument("--workers", type=positive_int, default=None, help="processes (default: the cores)")
    p.add_argument("--json", metavar="PATH", help="write the result (rows, finding, Table 4) as JSON")

    p = add("demo", cmd_demo, "the main job: the robot demonstrates, learns and imitates, on video")
    p.add_argument("--out", metavar="DIR", default="renders")
    p.add_argument("--method", default="4.2.1")
    p.add_argument("--expert", type=expert_spec, default="optimal", help=expert_help + " (default: optimal)")
    p.add_argument("--games", type=positive_int, default=3)
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--width", type=positive_int, default=640)
    p.add_argument("--height", type=positive_int, default=480)
    p.add_argument("--camera", default="front")
    p.add_argument("--symbolic", action="store_true", help="run the symbolic experiment only (no physics, no video)")
    p.add_argument("--compare", action="store_true",
                   help="the comparison instead: a right-first demonstrator, emulation (4.2.1) and true imitation "
                        "(4.2.2, r(x) and r(x, a)) side by side on the robot (OUT/compare.mp4, OUT/compare.json)")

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
