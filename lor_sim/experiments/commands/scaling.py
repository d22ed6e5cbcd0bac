"""``lor-sim reproduce scaling``: the methods over the game's size, computed, written, drawn."""

from __future__ import annotations

from pathlib import Path

from lor_sim.experiments.core.runner import checkpoint_path, finish_study
from lor_sim.experiments.reports.scaling import scaling_finding, scaling_markdown, scaling_png
from lor_sim.experiments.tables.scaling import scaling
from lor_sim.io import prepare_folder

DEFAULT_OUT = Path("renders/scaling")


def run_scaling(*, out=None, json: Path | None = None, resume: bool = False, world=None, rollouts: int | None = None,
                physics_seeds: int | None = None, **settings) -> dict:
    """:func:`~lor_sim.experiments.tables.scaling.scaling` with ``settings`` -- or, in a physics
    ``world`` (a :class:`~lor_sim.experiments.core.world.WorldSpec`), its Table 1 block on the robot
    (:func:`~lor_sim.experiments.tables.scaling_physics.scaling_physics`, ``rollouts`` per pair and
    ``physics_seeds`` pool demonstrations per expert) -- with its ``finding`` and ``markdown``, the
    figure ``OUT/scaling.png`` (``figure``: its path) and, with ``json``, the result written there.
    Partial results go to ``OUT/scaling.partial.json`` while it runs (``resume`` continues from
    them) and are removed once the result is safe; bad settings are refused before anything is
    written."""
    folder = Path(out or DEFAULT_OUT)
    checkpoint = checkpoint_path(folder / "scaling")
    if world is not None and world.kind == "physics":
        from lor_sim.experiments.tables.scaling_physics import scaling_physics

        data = scaling_physics(out=folder, resume=resume, world=world, rollouts=rollouts, physics_seeds=physics_seeds,
                               **settings)
    else:
        if rollouts is not None or physics_seeds is not None:
            raise ValueError("`rollouts` and `physics_seeds` set up the robot's part of reproduce scaling; give "
                             "`world='physics'`, or leave them out in the symbolic game")
        prepare_folder(folder)
        data = scaling(checkpoint=str(checkpoint), resume=resume, **settings)
    return finish_study(data, folder=folder, name="scaling", json=json, checkpoint=checkpoint, finding=scaling_finding,
                        markdown=scaling_markdown, figure=scaling_png)
