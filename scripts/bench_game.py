"""Benchmark: the game at size (issue "The game grows").

* Table 1 in the four-slot game (256 states, 12 actions), 1000 runs per cell, the scaled horizon
  (3 200 steps) and demonstration (1 600 steps), against the paper's Table 1 (1000 runs, 200
  steps) in the same run;
* ``lor-sim learn --method 4.2.2`` on a four-slot demonstration against the same command on a
  two-slot one, each in a fresh process (demonstrations of the scaled length, 1 600 and 100 steps,
  the default 20 000 PolicyWalk steps);
* ``reproduce scaling`` with its defaults, wall time (``--full`` only: minutes).

    python scripts/bench_game.py [--quick] [--full]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))


def _table1(slots: int, seeds: int) -> float:
    from lor_sim.experiments.tables import scaling as S

    t0 = time.perf_counter()
    for expert in ("optimal", "suboptimal"):
        S.table1_unit(slots, expert, seeds=seeds, seed=0)
    return time.perf_counter() - t0


def _command(args: list[str]) -> float:
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "lor_sim.cli", *args], capture_output=True, text=True,
                          cwd=HERE.parent)
    if done.returncode != 0:
        raise RuntimeError(f"lor-sim {args[0]} exited {done.returncode}: {done.stderr.strip()[-300:]}")
    return time.perf_counter() - t0


def run(quick: bool = False, full: bool = False) -> dict:
    from lor_sim.game.spec import Game
    from lor_sim.experiments.tables.scaling import demo_length

    seeds = 100 if quick else 1000
    out: dict = {"table1_runs_per_cell": seeds}
    out["table1_2_slots_s"] = _table1(2, seeds)
    out["table1_4_slots_s"] = _table1(4, seeds)
    out["table1_4_over_2"] = out["table1_4_slots_s"] / out["table1_2_slots_s"]
    with tempfile.TemporaryDirectory() as tmp:
        times = {}
        for slots in (2, 4):
            demo = Path(tmp) / f"demo{slots}.json"
            _command(["record-demo", "--slots", str(slots), "--kind", "transitions", "--seed", "1",
                      "--steps", str(demo_length(Game(slots))), "--out", str(demo)])
            args = ["learn", "--method", "4.2.2", "--demo", str(demo)] + (["--chain-steps", "5000"] if quick else [])
            times[slots] = min(_command(args) for _ in range(1 if quick else 3))
        out["learn_4.2.2_2_slots_s"], out["learn_4.2.2_4_slots_s"] = times[2], times[4]
        out["learn_4.2.2_4_over_2"] = times[4] / times[2]
        if full:
            out["reproduce_scaling_default_s"] = _command(["reproduce", "scaling", "--out", str(Path(tmp) / "sc"),
                                                           "--no-progress"])
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--full", action="store_true", help="also time reproduce scaling with its defaults")
    args = parser.parse_args(argv)
    print(json.dumps(run(args.quick, args.full), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
