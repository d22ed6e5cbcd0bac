"""``lor-sim reproduce combined``: methods in combination, neither the reward nor the model known."""

from __future__ import annotations

from pathlib import Path

from lor_sim.experiments.core.runner import checkpoint_path, finish_study
from lor_sim.experiments.reports.combined import combined_finding, combined_markdown, combined_png
from lor_sim.experiments.tables.combined import DEFAULT_SLOTS, check_worlds, combined_study
from lor_sim.io import prepare_folder

DEFAULT_OUT = Path("renders/combined")


def run_combined(*, out=None, json: Path | None = None, resume: bool = False, **settings) -> dict:
    """:func:`~lor_sim.experiments.tables.combined.combined_study` with ``settings``, with its
    ``finding`` and ``markdown``, the figure ``OUT/combined.png`` (``figure``: its path) and, with
    ``json``, the result written there.  Partial results go to ``OUT/combined.partial.json`` while
    it runs (``resume`` continues from them) and are removed once the result is safe; sizes and
    tasks that do not parse are refused before anything is written."""
    check_worlds(settings.get("slots", DEFAULT_SLOTS), settings.get("tasks", ()))
    folder = Path(out or DEFAULT_OUT)
    prepare_folder(folder)
    checkpoint = checkpoint_path(folder / "combined")
    data = combined_study(checkpoint=str(checkpoint), resume=resume, **settings)
    return finish_study(data, folder=folder, name="combined", json=json, checkpoint=checkpoint, finding=combined_finding,
                        markdown=combined_markdown, figure=combined_png)
