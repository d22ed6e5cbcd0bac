"""``lor-sim reproduce scaling``: the methods over the game's size, computed, written, drawn."""

from __future__ import annotations

from pathlib import Path

from lor_sim.experiments.core.runner import checkpoint_path, remove_checkpoint
from lor_sim.experiments.reports.scaling import scaling_finding, scaling_markdown, scaling_png
from lor_sim.experiments.tables.scaling import scaling
from lor_sim.io import atomic_write_json

DEFAULT_OUT = Path("renders/scaling")


def run_scaling(*, out=None, json: Path | None = None, resume: bool = False, **settings) -> dict:
    """:func:`~lor_sim.experiments.tables.scaling.scaling` with ``settings``, its ``finding`` and
    ``markdown``, the figure ``OUT/scaling.png`` (``figure``: its path) and, with ``json``, the
    result written there.  Partial results go to ``OUT/scaling.partial.json`` while it runs
    (``resume`` continues from them) and are removed once the result is safe."""
    folder = Path(out or DEFAULT_OUT)
    folder.mkdir(parents=True, exist_ok=True)
    checkpoint = checkpoint_path(folder / "scaling")
    data = scaling(checkpoint=str(checkpoint), resume=resume, **settings)
    data["finding"] = scaling_finding(data)
    data["markdown"] = scaling_markdown(data)
    data["figure"] = str(scaling_png(data, folder / "scaling.png"))
    if json is not None:
        atomic_write_json(json, data)
    remove_checkpoint(checkpoint)
    return data
