"""``lor-sim demo``: the main job."""

from __future__ import annotations

import argparse
from pathlib import Path

from lor_sim.io import atomic_write_json


def run_symbolic_demo(args: argparse.Namespace) -> dict:
    """The symbolic experiment: Table 1 (1000 runs), Table 2 and Figures 3-6."""
    from lor_sim.experiments import reproduce as R
    from lor_sim.experiments.known_task import run_known_task

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results = run_known_task(seeds=1000, seed=args.seed)
    data1, md1 = R.table1(results=results)
    data2, md2 = R.table2(seed=args.seed)
    figures = R.figures(out / "figures", results=results)
    print(md1)
    print()
    print(md2)
    summary = {"world": "symbolic", "table1": data1, "table2": data2, "figures": [str(p) for p in figures]}
    atomic_write_json(out / "demo.json", summary)
    print(f"\nwrote {out / 'demo.json'} and {len(figures)} figures in {out / 'figures'}")
    return summary


def run_demo(args: argparse.Namespace) -> dict:
    return run_symbolic_demo(args)


def render_policy(args: argparse.Namespace) -> None:
    raise NotImplementedError("render needs the physics scene")


def replay_trajectory(args: argparse.Namespace) -> None:
    raise NotImplementedError("replay needs the physics scene")
