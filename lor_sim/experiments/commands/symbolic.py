"""``lor-sim reproduce`` in the symbolic world: the paper's Tables 1-3, Figures 3-6 and the
whole report, beside its numbers (``--world physics``: :mod:`lor_sim.experiments.commands.physics`)."""

from __future__ import annotations

from pathlib import Path

from lor_sim.experiments.reports.figures import FIGURE_OF_METHOD, write_figures
from lor_sim.experiments.reports.html import IMAGE_SUFFIXES, VIDEO_SUFFIXES, report_page
from lor_sim.experiments.reports.paper import differences, table1_markdown, table2_markdown, table3_markdown
from lor_sim.experiments.tables import policies
from lor_sim.experiments.tables.table1 import KnownTaskResults, run_known_task, unseen_rule_effect
from lor_sim.io import TEMP_MARKER, atomic_write_text, prepare_folder


def table1(seeds: int = 1000, seed: int = 0, steps: int = 200, results: KnownTaskResults | None = None,
           task=None, starts: str = "task"):
    """Table 1's data and Markdown (``results``: runs already made), on the paper's game or ``task``."""
    if results is None:
        results = run_known_task(seeds=seeds, seed=seed, steps=steps, task=task, starts=starts)
    data = results.table()
    return data, table1_markdown(data)


def table2(seed: int = 0) -> tuple[dict, str]:
    data = policies.table2(seed)
    return data, table2_markdown(data)


def table3(seed: int = 0, n_steps: int | None = None) -> tuple[dict, str]:
    data = policies.table3(seed, n_steps=n_steps)
    return data, table3_markdown(data)


def figures(out_dir: Path, seeds: int = 1000, seed: int = 0, steps: int = 200, results=None) -> list[Path]:
    results = run_known_task(seeds=seeds, seed=seed, steps=steps) if results is None else results
    return write_figures(results, out_dir)


def write_report(out_dir: Path, sections: list[str]) -> Path:
    """``report.md`` of ``sections`` and its page ``index.html`` (:func:`write_index_html`)."""
    path = Path(out_dir) / "report.md"
    markdown = "\n\n".join(sections) + "\n"
    atomic_write_text(path, markdown)
    write_index_html(out_dir, markdown)
    return path


def write_index_html(out_dir: Path, markdown: str) -> Path:
    """``out_dir/index.html``: the report's ``markdown`` as a page, with the videos and any
    figures in ``out_dir`` it does not show (:func:`lor_sim.experiments.reports.html.report_page`)."""
    out_dir = Path(out_dir)
    media = [p.name for p in out_dir.iterdir() if p.is_file() and not p.name.startswith(".")
             and TEMP_MARKER not in p.name and p.suffix.lower() in IMAGE_SUFFIXES + VIDEO_SUFFIXES]
    return atomic_write_text(out_dir / "index.html", report_page(markdown, media))



REPORT_SCALING = {"slots": (1, 2, 3, 4), "runs": 2}
"""The game sizes (and demonstrations per imitation row) of ``reproduce all``'s scaling section;
its Table 1 cells have ``min(seeds, 200)`` runs.  ``reproduce scaling`` has the full defaults."""


REPORT_TASKS = {"tasks": ("recycling", "frozenlake4", "frozenlake8", "taxi"), "runs": 2}
"""The tasks (and demonstrations per row and length) of ``reproduce all``'s section on other tasks;
its Table 1 cells have ``min(seeds, 200)`` runs.  ``reproduce tasks`` has the full defaults."""


REPORT_COMBINED = {"slots": (2, 3), "runs": 4, "seeds": 4}
"""The game sizes, demonstrations per cell and learners per demonstration of ``reproduce all``'s
section on methods in combination.  ``reproduce combined`` has the full defaults."""


def report_all(out_dir: Path, seeds: int = 1000, seed: int = 0, steps: int = 200,
               progress: bool = True, scaling_slots=REPORT_SCALING["slots"],
               report_tasks=REPORT_TASKS["tasks"]) -> tuple[Path, dict]:
    """Tables 1-3, Figures 3-6, the taxonomy, an alpha sweep, Table 4 (the behaviour classes
    told apart, :func:`lor_sim.experiments.tables.table4.compare`), the methods over the
    game's size (:mod:`lor_sim.experiments.tables.scaling`, ``scaling_slots``) and on other tasks
    (:mod:`lor_sim.experiments.tables.tasks`, ``report_tasks``) and methods in combination
    (:mod:`lor_sim.experiments.tables.combined`, :data:`REPORT_COMBINED`) in ``out_dir/report.md``, the same
    as a page in ``out_dir/index.html`` (and their data in ``report.json``); returns the report's
    path and the data, with ``index_html``: the page's path."""
    from tqdm import tqdm

    from lor_sim.experiments.commands.combined import run_combined
    from lor_sim.experiments.commands.compare import compare
    from lor_sim.experiments.commands.scaling import run_scaling
    from lor_sim.experiments.commands.tasks import run_tasks
    from lor_sim.experiments.tables.scaling import DEFAULT_SEEDS as SCALING_SEEDS
    from lor_sim.experiments.reports.paper import alpha_sweep_markdown
    from lor_sim.experiments.tables.alpha_sweep import sweep_alpha
    from lor_sim.io import atomic_write_json
    from lor_sim.lor.registry import taxonomy_json, taxonomy_markdown

    out_dir = Path(out_dir)
    prepare_folder(out_dir)
    bar = tqdm(total=9, desc="reproduce all", unit="part", disable=not progress)
    results = run_known_task(seeds=seeds, seed=seed, steps=steps)
    data1, md1 = table1(results=results)
    bar.update()
    paths = figures(out_dir, results=results)
    bar.update()
    data2, md2 = table2(seed=seed)
    bar.update()
    data3, md3 = table3(seed=seed)
    bar.update()
    sweep_demo = policies.table_demonstration("optimal", seed, "transitions")
    data_sweep = sweep_alpha(sweep_demo, [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0], seed=seed)
    md_sweep = alpha_sweep_markdown(data_sweep)
    bar.update()
    data4 = compare(seed=seed, progress=False)
    bar.update()
    data_scaling = run_scaling(out=out_dir, slots=scaling_slots, seeds=min(seeds, SCALING_SEEDS),
                               runs=REPORT_SCALING["runs"], seed=seed, progress=False)
    bar.update()
    data_tasks = run_tasks(out=out_dir, tasks=list(report_tasks), seeds=min(seeds, SCALING_SEEDS),
                           runs=REPORT_TASKS["runs"], seed=seed, progress=False)
    bar.update()
    data_combined = run_combined(out=out_dir, slots=REPORT_COMBINED["slots"], runs=REPORT_COMBINED["runs"],
                                 seeds=REPORT_COMBINED["seeds"], seed=seed, progress=False)
    bar.update()
    bar.close()
    figure_md = "\n".join(f"![Fig. {n}: Method {m} against pure RL, total reward during learning (mean and 95% CI "
                          f"over {results.seeds} runs)]({p.name})"
                          for (m, n), p in zip(FIGURE_OF_METHOD.items(), paths))
    sections = [
        "# lor_sim: the paper's experiments, reproduced (symbolic world)",
        "## Table 1: known task (Methods 4.1.1-4.1.4)\n\n" + md1,
        "## Figures 3-6: total reward during learning, optimal demonstration\n\n" + figure_md,
        "## Table 2: Method 4.2.1\n\n" + md2,
        "## Table 3: Method 4.2.2\n\n" + md3,
        "## Imitation metric (§4.4): the confidence parameter alpha\n\n" + md_sweep,
        "## Taxonomy (§4.3, §6)\n\n" + taxonomy_markdown(),
        "## Table 4 (beyond the paper): emulation and imitation told apart\n\n" + data4["markdown"],
        "## The game over its size (beyond the paper, its §6)\n\n" + data_scaling["markdown"]
        + "\n\n![The game over its size: each method's speed-up over pure RL, and Method 4.2.2's share of "
          f"non-optimal states per demonstration length]({Path(data_scaling['figure']).name})",
        data_tasks["markdown"]
        + "\n\n![The methods on other tasks: Table 1 per task, and Method 4.2.2 beside maximum causal entropy IRL "
          f"against the demonstration's length]({Path(data_tasks['figure']).name})",
        data_combined["markdown"]
        + "\n\n![Methods in combination: each combination, its parts alone and the learners that know the task, "
          f"per game size]({Path(data_combined['figure']).name})",
        differences(data1, data2, data3, unseen_rule_effect(seeds=seeds, seed=seed, steps=steps)),
    ]
    data = {"table1": data1, "table2": data2, "table3": data3, "sweep_alpha": data_sweep,
            "methods": taxonomy_json(), "table4": data4, "scaling": data_scaling, "tasks": data_tasks,
            "combined": data_combined,
            "figures": [str(p) for p in paths] + [data_scaling["figure"], data_tasks["figure"], data_combined["figure"]]}
    atomic_write_json(out_dir / "report.json", data)
    path = write_report(out_dir, sections)
    return path, {**data, "index_html": str(out_dir / "index.html")}
