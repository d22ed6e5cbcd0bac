"""``lor-sim reproduce tasks``: the methods on tasks lor_sim did not write, computed, written, drawn."""

from __future__ import annotations

from pathlib import Path

from lor_sim.experiments.core.runner import checkpoint_path, finish_study
from lor_sim.experiments.reports.tasks import tasks_finding, tasks_markdown, tasks_png
from lor_sim.experiments.tables.tasks import check_tasks, tasks_study
from lor_sim.io import prepare_folder

DEFAULT_OUT = Path("renders/tasks")


def run_tasks(*, out=None, json: Path | None = None, resume: bool = False, **settings) -> dict:
    """:func:`~lor_sim.experiments.tables.tasks.tasks_study` with ``settings``, with its ``finding``
    and ``markdown``, the figure ``OUT/tasks.png`` (``figure``: its path) and, with ``json``, the
    result written there.  Partial results go to ``OUT/tasks.partial.json`` while it runs
    (``resume`` continues from them) and are removed once the result is safe; tasks that do not
    parse are refused before anything is written."""
    check_tasks(settings.get("tasks", ()) or ("recycling",))
    folder = Path(out or DEFAULT_OUT)
    prepare_folder(folder)
    checkpoint = checkpoint_path(folder / "tasks")
    data = tasks_study(checkpoint=str(checkpoint), resume=resume, **settings)
    return finish_study(data, folder=folder, name="tasks", json=json, checkpoint=checkpoint, finding=tasks_finding,
                        markdown=tasks_markdown, figure=tasks_png)
