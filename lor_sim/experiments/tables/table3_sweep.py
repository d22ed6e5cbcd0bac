"""Table 3 as a distribution (``reproduce table3-sweep``): Method 4.2.2's non-optimal states
over demonstration length x confidence alpha, with 95% intervals over many seeds.

The paper reports one run of Table 3: 12 non-optimal states learnt from a suboptimal
demonstration (known model) and 9 from an optimal one without a model; one run of
ours gives 0 and 0 (:func:`lor_sim.experiments.tables.policies.table3`).  This sweep asks
where in (length, alpha) the paper's numbers fall.

Columns: ``suboptimal`` (the suboptimal expert, known model) and ``no-model`` (the
optimal expert, model estimated from the demonstration, Table 3's third column).
Cell (column, length, alpha): over ``seeds`` runs, the mean number of states where
the MAP policy is not optimal for the true task and its 95% interval.  Run ``r``'s
demonstration is ``length`` expert steps from ``SeedSequence([seed, SWEEP_STREAM,
r])`` cut at the last visit to the empty table (the same stream for every length,
so a shorter one is a prefix of a longer one, and for both experts), and its
PolicyWalk chain is seeded ``[seed, SWEEP_STREAM, r, 1]`` for every alpha: the cells
differ by length and alpha only (common random numbers).

*Probes* measure, where no cell reaches the paper's number, what would: shorter
demonstrations (no-model) and a demonstrator that errs more often (suboptimal,
probability ``p`` of a non-optimal action), at alpha = 1.

Each (column, length, run) -- or (probe, run) -- is one unit of
:func:`~lor_sim.experiments.core.runner.run_units` (key ``"<column>/<length>/<run>"``, all
alphas inside), so ``workers``, checkpoints and ``resume`` apply.
"""

from __future__ import annotations

import time
from functools import partial
from pathlib import Path

import numpy as np

from lor_sim.game.rules import GAMMA, transition_matrix
from lor_sim.lor.methods import BIRL_DEFAULTS, infer_reward, non_optimal_states
from lor_sim.lor.demonstration import DemonstrationError
from lor_sim.lor.experts import DEFAULT_SUBOPTIMAL_PROB, record_demonstration
from lor_sim.experiments.core.stats import mean_ci95

SWEEP_STREAM = 5
COLUMNS = {"suboptimal": ("suboptimal", "known"), "no-model": ("optimal", "estimated")}
PAPER = {"suboptimal": 12, "no-model": 9}
"""The paper's Table 3: non-optimal states in its suboptimal and no-model columns."""
DEFAULT_LENGTHS = (10, 30, 100, 300)
DEFAULT_ALPHAS = (0.01, 0.1, 1.0, 10.0)
DEFAULT_SEEDS = 100
DEFAULT_CHAIN_STEPS = 5_000
"""PolicyWalk steps per chain in the default sweep (Table 3 uses 20 000; the README
gives the difference measured at full length)."""
PROBE_ALPHA = 1.0
PROBES = {"no-model": {"length": (3, 5)}, "suboptimal": {"suboptimal_prob": (0.5, 0.7, 0.9)}}
PROBE_LENGTH = 300
"""Demonstration length of the suboptimal probes (the grid's longest by default)."""


def _non_optimal(column: str, length: int, run: int, alphas: tuple, seed: int, chain_steps: int,
                 suboptimal_prob: float) -> dict:
    expert, model = COLUMNS[column]
    try:
        demo = record_demonstration(expert, "transitions", None, length, GAMMA, suboptimal_prob,
                                    rng=np.random.default_rng([seed, SWEEP_STREAM, run]))
    except DemonstrationError:  # the expert never reached the goal in `length` steps
        return {"demo_steps": 0, "states_visited": 0, "non_optimal": None}
    out = {}
    for alpha in alphas:
        result = infer_reward(demo.x, demo.a, demo.y, np.random.default_rng([seed, SWEEP_STREAM, run, 1]),
                              P=transition_matrix() if model == "known" else None, alpha=float(alpha),
                              n_steps=chain_steps)
        out[f"{alpha:g}"] = len(non_optimal_states(result.map_policy, GAMMA))
    visited = {int(x) for x in demo.x} | {int(demo.y[-1])}
    return {"demo_steps": len(demo), "states_visited": len(visited), "non_optimal": out}


def sweep_unit(key: str, *, alphas: tuple, seed: int, chain_steps: int) -> dict:
    """Unit ``<column>/<length>/<run>`` (grid) or ``probe/<column>/<length>/<p>/<run>``."""
    parts = key.split("/")
    if parts[0] == "probe":
        _, column, length, prob, run = parts
        return _non_optimal(column, int(length), int(run), (PROBE_ALPHA,), seed, chain_steps, float(prob))
    column, length, run = parts
    return _non_optimal(column, int(length), int(run), alphas, seed, chain_steps, DEFAULT_SUBOPTIMAL_PROB)


def _cell(units: list[dict], alpha: str, paper: int) -> dict:
    """Mean [95% CI] of the non-optimal states over the runs that had a demonstration, the
    largest single run, and the share of runs at or above the paper's number."""
    values = [u["non_optimal"][alpha] for u in units if u["non_optimal"] is not None]
    if not values:
        raise ValueError("no run of this cell produced a demonstration that reaches the goal; use longer ones")
    mean, lo, hi = mean_ci95(np.asarray(values, dtype=float))
    return {"mean": float(mean), "ci95": [float(lo), float(hi)], "runs": len(values),
            "max": int(max(values)), "share_at_least_paper": float(np.mean(np.asarray(values) >= paper)),
            "no_demonstration": len(units) - len(values),
            "demo_steps": float(np.mean([u["demo_steps"] for u in units])),
            "states_visited": float(np.mean([u["states_visited"] for u in units if u["non_optimal"] is not None]))}


def table3_sweep(
    *,
    lengths=DEFAULT_LENGTHS,
    alphas=DEFAULT_ALPHAS,
    seeds: int = DEFAULT_SEEDS,
    seed: int = 0,
    chain_steps: int = DEFAULT_CHAIN_STEPS,
    probes: bool = True,
    workers: int | None = None,
    checkpoint: str | None = None,
    resume: bool = False,
    progress: bool = True,
    executor: str = "local",
    ray_address: str | None = None,
) -> dict:
    """The sweep (module docstring); returns the JSON-ready result with ``cells``,
    ``probes`` and ``paper`` (the finding, the Markdown and the heatmap come from
    :mod:`lor_sim.experiments.reports.table3_sweep`).  ``executor``/``ray_address`` choose
    where the units run (local processes or Ray), with the same results."""
    from lor_sim.experiments.core.runner import check_positive_integers, default_workers, run_units

    lengths, alphas = [int(n) for n in lengths], [float(a) for a in alphas]
    if not lengths or not alphas:
        raise ValueError("give at least one demonstration length and one alpha")
    if min(lengths) < 1 or not all(np.isfinite(a) and a > 0 for a in alphas):
        raise ValueError(f"lengths must be positive integers and alphas positive numbers, got {lengths}, {alphas}")
    check_positive_integers(seeds=seeds, chain_steps=chain_steps)
    t0 = time.perf_counter()
    keys = [f"{c}/{n}/{r}" for c in COLUMNS for n in lengths for r in range(seeds)]
    probe_keys = _probe_keys(seeds) if probes else []
    signature = {"lengths": lengths, "alphas": alphas, "seeds": seeds, "seed": seed,
                 "chain_steps": chain_steps, "probes": probes}
    work = partial(sweep_unit, alphas=tuple(alphas), seed=seed, chain_steps=chain_steps)
    units = run_units(keys + probe_keys, work, workers=workers or default_workers(),
                      checkpoint=None if checkpoint is None else Path(checkpoint), signature=signature,
                      resume=resume, progress=progress, description="table3-sweep", checkpoint_every=25,
                      executor=executor, ray_address=ray_address)
    cells = {c: {str(n): {f"{a:g}": _cell([units[f"{c}/{n}/{r}"] for r in range(seeds)], f"{a:g}", PAPER[c])
                          for a in alphas} for n in lengths} for c in COLUMNS}
    data = {"lengths": lengths, "alphas": alphas, "seeds": seeds, "seed": seed, "chain_steps": chain_steps,
            "settings": {"gamma": GAMMA, "r_max": BIRL_DEFAULTS["r_max"], "delta": BIRL_DEFAULTS["delta"],
                         "suboptimal_prob": DEFAULT_SUBOPTIMAL_PROB},
            "paper": PAPER, "cells": cells,
            "probes": _probe_cells(units, seeds) if probes else {}}
    data["wall_s"] = time.perf_counter() - t0
    return data


def _probe_keys(seeds: int) -> list[str]:
    keys = [f"probe/no-model/{n}/{DEFAULT_SUBOPTIMAL_PROB:g}/{r}" for n in PROBES["no-model"]["length"]
            for r in range(seeds)]
    keys += [f"probe/suboptimal/{PROBE_LENGTH}/{p:g}/{r}" for p in PROBES["suboptimal"]["suboptimal_prob"]
             for r in range(seeds)]
    return keys


def _probe_cells(units: dict, seeds: int) -> dict:
    alpha = f"{PROBE_ALPHA:g}"
    out = {"alpha": PROBE_ALPHA, "no-model": {}, "suboptimal": {}}
    for n in PROBES["no-model"]["length"]:
        runs = [units[f"probe/no-model/{n}/{DEFAULT_SUBOPTIMAL_PROB:g}/{r}"] for r in range(seeds)]
        out["no-model"][f"length {n}"] = _cell(runs, alpha, PAPER["no-model"])
    for p in PROBES["suboptimal"]["suboptimal_prob"]:
        runs = [units[f"probe/suboptimal/{PROBE_LENGTH}/{p:g}/{r}"] for r in range(seeds)]
        out["suboptimal"][f"p = {p:g}, length {PROBE_LENGTH}"] = _cell(runs, alpha, PAPER["suboptimal"])
    return out
