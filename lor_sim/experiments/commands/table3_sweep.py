"""``lor-sim reproduce table3-sweep``: Table 3 over demonstration length x alpha, computed, written, drawn."""

from __future__ import annotations

from pathlib import Path

from lor_sim.experiments.core.runner import checkpoint_path, remove_checkpoint
from lor_sim.experiments.reports.table3_sweep import heatmap_png, sweep_finding, sweep_markdown
from lor_sim.experiments.tables.table3_sweep import table3_sweep
from lor_sim.io import atomic_write_json, prepare_folder

DEFAULT_OUT = Path("renders/table3_sweep")


def run_table3_sweep(*, out=None, json: Path | None = None, resume: bool = False, **settings) -> dict:
    """:func:`~lor_sim.experiments.tables.table3_sweep.table3_sweep` with ``settings``, its
    ``finding`` and ``markdown``, the heatmap ``OUT/table3_sweep.png`` (``heatmap``: its
    path) and, with ``json``, the result written there.  Partial results go to
    ``OUT/table3_sweep.partial.json`` while it runs (``resume`` continues from them) and
    are removed once the result is safe."""
    folder = Path(out or DEFAULT_OUT)
    prepare_folder(folder)
    heatmap, checkpoint = folder / "table3_sweep.png", checkpoint_path(folder / "table3_sweep")
    data = table3_sweep(checkpoint=str(checkpoint), resume=resume, **settings)
    data["finding"] = sweep_finding(data)
    data["markdown"] = sweep_markdown(data)
    data["heatmap"] = str(heatmap_png(data, heatmap))
    if json is not None:
        atomic_write_json(json, data)
    remove_checkpoint(checkpoint)
    return data
