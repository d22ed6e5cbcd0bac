"""Record the JSON outputs of a fixed set of ``lor-sim`` commands, and compare two recordings.

A refactoring must not change what the commands compute.  This script runs every learner, Tables
1-4, the alpha sweep, symbolic and physics demonstrations (nominal and randomised), the estimated
model, the camera's watch, the Minari export and the taxonomy, each with small settings so that the
whole set runs in a few minutes, and keeps each command's JSON with timings, paths and versions
taken out.  Run it before and after a change and compare:

    python scripts/golden_outputs.py record /tmp/before
    ... change the code ...
    python scripts/golden_outputs.py record /tmp/after
    python scripts/golden_outputs.py compare /tmp/before /tmp/after

``compare`` prints each output that differs (with the first differing key path) and exits 1 if
any does.  ``record --only NAME ...`` reruns some of the commands.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

VOLATILE = {"wall", "s", "time", "timing", "timings", "seconds", "path", "paths", "video", "file", "report",
            "figure", "figures", "png", "checkpoint", "created", "version", "host", "python", "platform",
            "filmstrip", "trajectory", "directory", "dir", "out", "speed", "ms", "confusion"}
"""Words (of a key split at ``_``) whose values depend on where and when a command ran, not on what
it computed: ``wall_s``, ``timings``, ``video_path``, ``frames_per_s``."""

SYMBOLIC_DEMOS = {
    "demo-optimal": ["--expert", "optimal", "--kind", "transition-rewards", "--seed", "0"],
    "demo-suboptimal": ["--expert", "suboptimal", "--kind", "transitions", "--seed", "1"],
    "demo-left-first": ["--expert", "optimal-left-first", "--kind", "state-actions", "--seed", "2"],
    "demo-right-first": ["--expert", "optimal-right-first", "--kind", "states", "--seed", "3"],
    "demo-long": ["--expert", "optimal", "--kind", "transitions", "--steps", "300", "--seed", "0"],
}

LEARNERS = {
    "learn-pure-rl": ["--method", "pure-rl"],
    "learn-4.1.1": ["--method", "4.1.1", "--demo", "demo-optimal"],
    "learn-4.1.2": ["--method", "4.1.2", "--demo", "demo-left-first"],
    "learn-4.1.3": ["--method", "4.1.3", "--demo", "demo-suboptimal"],
    "learn-4.1.4": ["--method", "4.1.4", "--demo", "demo-optimal"],
    "learn-4.2.1": ["--method", "4.2.1", "--demo", "demo-right-first"],
    "learn-4.2.1-q": ["--method", "4.2.1", "--demo", "demo-optimal", "--solver", "q-learning"],
    "learn-4.2.2": ["--method", "4.2.2", "--demo", "demo-optimal", "--chain-steps", "3000"],
    "learn-4.2.2-estimated": ["--method", "4.2.2", "--demo", "demo-suboptimal", "--model", "estimated",
                              "--chain-steps", "3000", "--alpha", "0.3"],
    "learn-4.2.2-sa": ["--method", "4.2.2", "--demo", "demo-long", "--reward", "state-action",
                       "--chain-steps", "3000"],
}

OTHERS = {
    "model": ["model"],
    "methods": ["methods"],
    "table1": ["reproduce", "table1", "--seeds", "40"],
    "table2": ["reproduce", "table2"],
    "table3": ["reproduce", "table3"],
    "table3-sweep": ["reproduce", "table3-sweep", "--seeds", "2", "--lengths", "10", "100", "--alphas", "0.1",
                     "1", "--chain-steps", "1000", "--no-probes", "--workers", "1", "--out", "{tmp}/sweep"],
    "table4": ["compare", "--seeds", "3", "--held-out", "20", "--workers", "1"],
    "sweep-alpha": ["sweep-alpha", "--demo", "demo-long", "--alphas", "0.1", "1", "--chain-steps", "2000",
                    "--chains", "2"],
    "demo-symbolic": ["demo", "--symbolic", "--out", "{tmp}/demo-symbolic"],  # writes demo.json there
    "physics-demo": ["record-demo", "--world", "physics", "--steps", "8", "--seed", "4", "--out", "{out}"],
    "physics-demo-randomized": ["record-demo", "--world", "physics", "--steps", "8", "--seed", "5",
                                "--randomize", "--jitter", "0.02", "--expert", "suboptimal", "--out", "{out}"],
    "estimate-model": ["estimate-model", "--rollouts", "1", "--seed", "2", "--jitter", "0.015"],
    "table4-physics": ["compare", "--world", "physics", "--seeds", "1", "--held-out", "2", "--experts",
                       "optimal-right-first", "--methods", "4.2.1", "4.2.2", "--demo-steps", "12",
                       "--workers", "1"],
    "camera-demo": ["record-demo", "--world", "physics", "--steps", "4", "--seed", "6", "--randomize",
                    "--jitter", "0.01", "--video", "{tmp}/camera.mp4", "--out", "{out}"],
    "watch": ["watch", "{tmp}/camera.mp4", "--out", "{tmp}/seen.json"],
    "minari": ["export-minari", "--episodes", "1", "--steps", "4", "--seed", "1", "--dataset-id",
               "lor_sim/golden-v0", "--no-trajectories", "--out", "{tmp}/datasets"],
}

ORDER = [*SYMBOLIC_DEMOS, *LEARNERS, *OTHERS]
NEEDS = {"watch": "camera-demo"}


def command(name: str, tmp: Path, out: Path) -> list[str]:
    """The ``lor-sim`` argument list of output ``name`` (its JSON goes to ``out``; a ``--demo``
    names a demonstration recorded before it, read as written from ``tmp``)."""
    if name in SYMBOLIC_DEMOS:
        return ["record-demo", *SYMBOLIC_DEMOS[name], "--out", str(out)]
    args = list(LEARNERS[name]) if name in LEARNERS else [a.format(tmp=tmp, out=out) for a in OTHERS[name]]
    if "--demo" in args:
        i = args.index("--demo") + 1
        args[i] = str(tmp / f"{args[i]}.json")
    if name in LEARNERS:
        return ["learn", *args, "--json", str(out)]
    if "{out}" not in " ".join(OTHERS[name]) and name != "demo-symbolic":
        args += ["--json", str(out)]
    return args


def volatile(key: str) -> bool:
    return any(word in VOLATILE for word in key.lower().split("_"))


def normalise(value):
    """``value`` without the volatile keys; floats rounded to 10 significant digits."""
    if isinstance(value, dict):
        return {k: normalise(v) for k, v in value.items() if not volatile(k)}
    if isinstance(value, list):
        return [normalise(v) for v in value]
    if isinstance(value, float):
        return value if not math.isfinite(value) else float(f"{value:.10g}")
    if isinstance(value, str) and (os.sep in value or value.endswith((".mp4", ".png", ".json", ".npz"))):
        return "<path>"
    return value


def record(folder: Path, only: list[str] | None) -> int:
    folder.mkdir(parents=True, exist_ok=True)
    wanted = set(only or ORDER)
    for name in list(wanted):  # what an output reads is recorded first
        args = LEARNERS.get(name) or OTHERS.get(name, [])
        wanted |= {args[args.index("--demo") + 1]} if "--demo" in args else set()
        wanted |= {NEEDS[name]} if name in NEEDS else set()
    names = [n for n in ORDER if n in wanted]
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            out = folder / f"{name}.json"
            args = command(name, Path(tmp), out)
            run = subprocess.run([sys.executable, "-m", "lor_sim.cli", *args, "--no-progress"]
                                 if _takes_progress(args[0]) else [sys.executable, "-m", "lor_sim.cli", *args],
                                 capture_output=True, text=True, env=env)
            if run.returncode != 0:
                failed += 1
                out.unlink(missing_ok=True)
                print(f"{name}: FAILED ({run.returncode}): {run.stderr.strip()[-400:]}")
                continue
            written = Path(tmp) / "demo-symbolic" / "demo_symbolic.json" if name == "demo-symbolic" else out
            raw = Path(tmp) / f"{name}.json"
            raw.write_text(written.read_text())  # the demonstrations, as written, for the learners
            data = normalise(json.loads(raw.read_text()))
            out.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
            print(f"{name}: ok")
    return 1 if failed else 0


def _takes_progress(subcommand: str) -> bool:
    return subcommand in {"record-demo", "reproduce", "compare", "demo", "estimate-model", "export-minari",
                          "watch", "render", "perception-eval", "perception-sweep"}


def first_difference(a, b, where: str = "") -> str | None:
    if type(a) is not type(b):
        return f"{where or '.'}: {type(a).__name__} vs {type(b).__name__}"
    if isinstance(a, dict):
        for key in sorted(set(a) | set(b)):
            if key not in a or key not in b:
                return f"{where}.{key}: only in {'after' if key not in a else 'before'}"
            found = first_difference(a[key], b[key], f"{where}.{key}")
            if found:
                return found
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{where}: {len(a)} vs {len(b)} items"
        for i, (x, y) in enumerate(zip(a, b)):
            found = first_difference(x, y, f"{where}[{i}]")
            if found:
                return found
        return None
    return None if a == b else f"{where}: {a!r} vs {b!r}"


def compare(before: Path, after: Path) -> int:
    differing = 0
    for name in ORDER:
        a, b = before / f"{name}.json", after / f"{name}.json"
        if not a.exists() or not b.exists():
            print(f"{name}: missing in {'before' if not a.exists() else 'after'}")
            differing += 1
            continue
        found = first_difference(json.loads(a.read_text()), json.loads(b.read_text()))
        print(f"{name}: {'same' if found is None else 'DIFFERS at ' + found}")
        differing += found is not None
    print(f"{len(ORDER) - differing}/{len(ORDER)} outputs the same")
    return 1 if differing else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="verb", required=True)
    p = sub.add_parser("record", help="run the commands and keep their normalised JSON in FOLDER")
    p.add_argument("folder", type=Path)
    p.add_argument("--only", nargs="+", choices=ORDER, help="rerun only these outputs")
    p = sub.add_parser("compare", help="compare two recordings")
    p.add_argument("before", type=Path)
    p.add_argument("after", type=Path)
    args = parser.parse_args(argv)
    if args.verb == "record":
        return record(args.folder, args.only)
    return compare(args.before, args.after)


if __name__ == "__main__":
    sys.exit(main())
