"""``lor-sim reproduce table1|table2|table3|figures|all --world physics``: compute, report, write.

The experiments are computed by :mod:`lor_sim.experiments.tables.physics` (the model, the
demonstrations, Table 1), :mod:`~lor_sim.experiments.tables.physics_policies` (Tables 2-3
and their robot games) and :mod:`~lor_sim.experiments.perception.camera_tables` (``--perception
camera``), the symbolic tables beside them by :mod:`~lor_sim.experiments.tables.table1` and
:mod:`~lor_sim.experiments.tables.policies`; :mod:`lor_sim.experiments.reports.physics` turns
the results into Markdown and figures; this module runs them in order and writes the files.

``all`` runs every part once -- the model, one batch of physics demonstrations for all
tables, Table 1 two ways, Tables 2-3 with their robot games, Table 1 on the randomised
robot, the camera's tables with ``--perception camera`` -- plus the symbolic tables, and
writes ``report.md``, the same as a page ``index.html``, ``report.json`` and Figs. 3-6 into
the output folder.
"""

from __future__ import annotations

import time
from pathlib import Path

from lor_sim.experiments.commands.symbolic import write_index_html
from lor_sim.experiments.core import executors
from lor_sim.experiments.perception import camera_tables as C
from lor_sim.experiments.reports import physics as report
from lor_sim.experiments.tables import policies
from lor_sim.experiments.tables.physics import (
    PhysicsSettings,
    Timings,
    physics_model,
    record_demonstrations,
    table1_physics,
    table1_randomized,
)
from lor_sim.experiments.tables.physics_policies import tables23_physics
from lor_sim.io import atomic_write_json, atomic_write_text, prepare_folder


def reproduce_physics(what: str, settings: PhysicsSettings) -> tuple[dict, str]:
    """``lor-sim reproduce table1|table2|table3|figures|all --world physics``.

    Returns the data (what ``--json`` writes; for ``all`` with ``index_html``, the page's
    path) and the text to print: the table in Markdown, or the files written."""
    executors.start(settings.executor, settings.n_workers, settings.ray_address)  # before any work or output
    if what == "all":
        path, data = report_physics(settings)
        index = path.parent / "index.html"
        return {**data, "index_html": str(index)}, f"wrote {path}\nwrote {index}"
    camera = settings.perception == "camera"
    if what in ("table1", "figures"):
        demos = record_demonstrations(settings, tables=False)
        data, model_results, direct_results, symbolic = table1_physics(settings, demos=demos)
        if what == "table1":
            text = report.table1_markdown(data)
            if camera:
                watched = C.camera_demonstrations(settings, tables=False)
                data["camera"] = C.table1_camera(settings, physics_model(settings).P, demos, watched)
                text += "\n\n" + report.camera_markdown(table1=data["camera"])
            return data, text
        paths = report.write_physics_figures(settings.out_dir, symbolic, model_results, direct_results)
        return {**data, "figures": [str(p) for p in paths]}, "\n".join(f"wrote {p}" for p in paths)
    data = tables23_physics(settings, which=(what,))[what]
    symbolic = policies.table2(seed=settings.seed) if what == "table2" else policies.table3(seed=settings.seed)
    text = report.policy_markdown(what, data, symbolic)
    if camera:
        watched = C.camera_demonstrations(settings, pool=False)
        both = C.tables23_camera(settings, physics_model(settings), watched)
        data["camera"] = {what: both[what], "recognition": both["recognition"]}
        text += "\n\n" + report.camera_markdown(tables=data["camera"], truth_tables={what: data})
    return data, text


def report_physics(settings: PhysicsSettings) -> tuple[Path, dict]:
    """Everything in ``settings.out_dir``: ``report.md``, its page ``index.html``, ``report.json``
    and Figs. 3-6; returns the report's path and its data."""
    start = time.perf_counter()
    out_dir = Path(settings.out_dir)
    prepare_folder(out_dir)
    timings = Timings()
    with timings.part("model"):
        model = physics_model(settings)
    with timings.part("demonstrations"):
        demos = record_demonstrations(settings)
    data1, model_results, direct_results, symbolic_results = table1_physics(settings, model, demos, timings)
    tables = tables23_physics(settings, model, demos, timings=timings)
    randomized = table1_randomized(settings, timings)
    if randomized is not None:
        data1["randomized"] = randomized
    with timings.part("tables23_symbolic"):
        symbolic2 = policies.table2(seed=settings.seed)
        symbolic3 = policies.table3(seed=settings.seed, n_steps=settings.birl_steps)
    with timings.part("figures"):
        figures = report.write_physics_figures(out_dir, symbolic_results, model_results, direct_results)
    camera = None
    if settings.perception == "camera":
        with timings.part("camera"):
            watched = C.camera_demonstrations(settings)
            camera = {"table1": C.table1_camera(settings, model.P, demos, watched),
                      **C.tables23_camera(settings, model, watched)}
    timings.seconds["total"] = time.perf_counter() - start
    differences = (report.table1_differences(data1, model.P) + report.randomized_differences(data1)
                   + report.policy_differences("table2", tables["table2"], symbolic2)
                   + report.policy_differences("table3", tables["table3"], symbolic3))
    data = {"world": "physics", "settings": settings.describe(), "model": model.summary(), "table1": data1,
            "table2": tables["table2"], "table3": tables["table3"],
            "symbolic": {"table2": symbolic2, "table3": symbolic3}, "differences": differences,
            "figures": [p.name for p in figures], "timings": dict(timings.seconds), "workers": settings.n_workers}
    if camera is not None:
        data["camera"] = camera
    atomic_write_json(out_dir / "report.json", data)
    path, markdown = out_dir / "report.md", report.report_markdown(data, model.rebuilt)
    atomic_write_text(path, markdown)
    write_index_html(out_dir, markdown)
    return path, data


__all__ = ["report_physics", "reproduce_physics"]
