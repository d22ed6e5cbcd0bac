"""``lor-sim perception-eval`` and ``perception-sweep``: the evaluations run, their figures drawn
and their reports written (:mod:`lor_sim.experiments.perception.eval`, ``.sweep`` compute;
:mod:`lor_sim.experiments.reports.perception` writes)."""

from __future__ import annotations

import time
from functools import partial
from pathlib import Path

from lor_sim.experiments.perception.eval import EVAL_FPS, EVAL_STEPS, EvalSettings, episode_unit, summarise
from lor_sim.experiments.perception.scoring import plain
from lor_sim.experiments.perception.watching import check_camera
from lor_sim.experiments.perception.sweep import (AXES, BASE_FPS, SweepSettings, _level_key, _truth_record, film_unit,
                                                  learn_from, level_unit, pure_rl)
from lor_sim.io import prepare_folder


def _prepare(camera: str, executor: str, workers: int, ray_address, json_path, out, figure: str):
    """Before any work: the camera and the executor checked, the outputs writable, the folder
    made.  Returns ``(json file or None, out folder, figure path)``."""
    from lor_sim.experiments.core import executors
    from lor_sim.io import check_writable

    check_camera(camera)
    executors.start(executor, workers, ray_address)
    json_file = check_writable(json_path) if json_path else None
    out_dir = Path(out)
    prepare_folder(out_dir)
    return json_file, out_dir, check_writable(out_dir / figure)


def perception_eval(*, episodes: int = 50, steps: int = EVAL_STEPS, seed: int = 0, camera: str = "front",
                    fps: float = EVAL_FPS, probes: int = 3, workers: int = 1, out: str = "renders/perception",
                    json_path: str | None = None, resume: bool = False, progress: bool = True,
                    executor: str = "local", ray_address: str | None = None, randomize: bool = True,
                    slots: int = 2) -> dict:
    """``lor-sim perception-eval``: the summary of :func:`summarise`, plus the files written
    (the confusion matrices' figure, :func:`lor_sim.experiments.reports.perception.plot_confusions`);
    ``slots``: the robot's table filmed."""
    from lor_sim.experiments.core.runner import checkpoint_path, remove_checkpoint, run_units
    from lor_sim.experiments.reports.perception import plot_confusions
    from lor_sim.io import atomic_write_json
    from lor_sim.sim.build import scene_hash

    settings = EvalSettings(episodes=episodes, steps=steps, seed=seed, camera=camera, fps=fps, probes=probes,
                            randomize=randomize, slots=slots)
    json_file, out_dir, png = _prepare(camera, executor, workers, ray_address, json_path, out,
                                       "perception_confusion.png")
    t0 = time.perf_counter()
    signature = {"stage": "perception-eval", **settings.to_dict(), "model_hash": scene_hash(slots)}
    checkpoint = checkpoint_path(out_dir / "perception_eval")
    units = run_units([f"episode/{i}" for i in range(episodes)],
                      partial(episode_unit, settings.to_dict(), str(out_dir / "worst")), workers=workers,
                      checkpoint=checkpoint, signature=signature, resume=resume,
                      progress=progress, description="perception-eval", executor=executor, ray_address=ray_address)
    summary = summarise(settings, units, time.perf_counter() - t0)
    summary["confusion_png"] = str(plot_confusions(summary, png))
    summary["episodes"] = list(units.values())
    summary = plain(summary)
    if json_file is not None:
        atomic_write_json(json_file, summary)
        summary["json"] = str(json_file)
    remove_checkpoint(checkpoint)
    return summary


def perception_sweep(*, seed: int = 0, steps: int = 150, fps: float = BASE_FPS, runs: int = 1000,
                     birl_steps: int = 20_000, camera: str = "front", axes: tuple[str, ...] = tuple(AXES),
                     workers: int = 1, out: str = "renders/perception_sweep", json_path: str | None = None,
                     resume: bool = False, progress: bool = True, executor: str = "local",
                     ray_address: str | None = None) -> dict:
    """``lor-sim perception-sweep``: the numbers of the module docstring, with the finding and the
    figure written from them (:mod:`lor_sim.experiments.reports.perception`); writes the figure and JSON."""
    from lor_sim.experiments.core.runner import checkpoint_path, remove_checkpoint, run_units
    from lor_sim.experiments.reports.perception import finding, plot_sweep
    from lor_sim.io import atomic_write_json
    from lor_sim.sim import asset_hash

    settings = SweepSettings(seed=seed, steps=steps, fps=fps, runs=runs, birl_steps=birl_steps, camera=camera,
                             axes=tuple(axes))
    json_file, out_dir, png = _prepare(camera, executor, workers, ray_address, json_path, out,
                                       "perception_sweep.png")
    t0 = time.perf_counter()
    base = {"stage": "perception-sweep", **settings.to_dict(), "model_hash": asset_hash()}
    checkpoints = [checkpoint_path(out_dir / name) for name in ("sweep_films", "sweep_levels")]
    films = run_units([f"film/{e}" for e in ("optimal", "suboptimal")], partial(film_unit, (settings.to_dict(),
                      str(out_dir))), workers=workers, checkpoint=checkpoints[0],
                      signature={**base, "stage": "perception-sweep films"}, resume=resume, progress=progress,
                      description="filming", executor=executor, ray_address=ray_address)
    films = {k.split("/")[1]: v for k, v in films.items()}
    keys = [_level_key(a, v) for a in settings.axes for v in AXES[a]]
    levels = run_units(keys, partial(level_unit, (settings.to_dict(), films)), workers=workers,
                       checkpoint=checkpoints[1], signature=base, resume=resume,
                       progress=progress, description="perception-sweep", executor=executor, ray_address=ray_address)
    truth = {"learning": learn_from({e: _truth_record(f) for e, f in films.items()}, settings),
             "pure_rl": pure_rl(settings)}
    summary = {"settings": settings.to_dict(), "films": films, "truth": truth, "levels": levels}
    summary["finding"] = finding(levels, truth["learning"], truth["pure_rl"])
    summary["figure"] = str(plot_sweep(summary, png))
    summary["wall_s"] = time.perf_counter() - t0
    summary = plain(summary)
    if json_file is not None:
        atomic_write_json(json_file, summary)
        summary["json"] = str(json_file)
    for checkpoint in checkpoints:
        remove_checkpoint(checkpoint)
    return summary
