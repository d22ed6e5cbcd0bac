#!/usr/bin/env python3
"""How well the watcher finds a bumped camera: registration against the camera's true pose.

    python scripts/registration_check.py [--draws 30] [--seed 0] [--crf 30] [--json out.json]

Each draw is what one ``perception-eval`` episode does to the camera: a randomised scene
(objects placed within 0-20 mm, masses, frictions, sizes), viewing conditions from
:func:`lor_sim.sim.appearance.sample_conditions` (lights moved, dimmed and tinted; object
colours; the ``front`` camera moved by up to 2 cm and turned by up to 2 degrees), one frame
of the table at rest, x264-compressed at ``--crf`` and decoded.  The watcher's
:func:`~lor_sim.perception.registration.register_table` is given the frame and the *nominal*
calibration; the truth is the moved camera's calibration, read from the simulator here and
nowhere else.  The error is where the two slot centres project, in pixels at 640x480:
with the nominal calibration (how far the bump moved them) and with the registered one.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))


def one_draw(seed: int, draw: int, crf: int) -> dict:
    import mujoco
    import numpy as np

    from lor_sim.experiments.episodes.camera import CAMERA_RENDER
    from lor_sim.experiments.perception.watching import scene_view
    from lor_sim.perception.registration import register_table
    from lor_sim.perception.frames import read_frames
    from lor_sim.render.camera import OffscreenRenderer
    from lor_sim.render.video import VideoWriter
    from lor_sim.sim import RecyclingScene
    from lor_sim.sim.appearance import applied, sample_conditions
    from lor_sim.sim.calibration import camera_calibration

    scene_ss, look_ss = np.random.SeedSequence([seed, draw, 13]).spawn(2)
    look = np.random.default_rng(look_ss)
    scene = RecyclingScene(seed=np.random.default_rng(scene_ss), jitter=float(look.uniform(0.0, 0.020)),
                           randomize=True, appearance=None)
    scene.arrange(scene.random_state_label())
    calibration, table = scene_view("front", 640, 480)
    conditions = sample_conditions(scene.physics.model.ptr, look)
    physics = scene.physics
    with applied(physics.model.ptr, conditions, physics.data.ptr):
        mujoco.mj_forward(physics.model.ptr, physics.data.ptr)
        truth = camera_calibration(physics, "front", 640, 480)
        with OffscreenRenderer(physics, 640, 480, camera="front", **CAMERA_RENDER) as renderer:
            frame = renderer.render(physics)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "frame.mp4"
        with VideoWriter(path, 4.0, crf=crf) as writer:
            for _ in range(2):
                writer.append(frame)
        frame = next(iter(read_frames(path)))
    registration = register_table(frame, calibration, table)
    slots = np.vstack([table.slots["left"], table.slots["right"]])

    def error(cal) -> float:
        return float(np.linalg.norm(cal.project(slots) - truth.project(slots), axis=1).max())

    return {"draw": draw, "nominal_px": error(calibration), "registered_px": error(registration.calibration),
            **registration.to_dict()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--draws", type=int, default=30, help="camera bumps drawn")
    parser.add_argument("--seed", type=int, default=0, help="seed of the draws")
    parser.add_argument("--crf", type=int, default=30, help="x264 quality of the frame (the evaluation's worst)")
    parser.add_argument("--json", type=Path, help="write the draws and the summary here")
    args = parser.parse_args(argv)
    if args.draws < 1:
        parser.error("--draws must be positive")
    import numpy as np
    from tqdm import tqdm

    from lor_sim.io import atomic_write_text

    rows = [one_draw(args.seed, d, args.crf) for d in tqdm(range(args.draws), desc="registration", unit="draw")]
    nominal = np.array([r["nominal_px"] for r in rows])
    registered = np.array([r["registered_px"] for r in rows])
    summary = {"draws": args.draws, "seed": args.seed, "crf": args.crf,
               "corrected": int(sum(r["corrected"] for r in rows)),
               "nominal_px": {"median": float(np.median(nominal)), "max": float(nominal.max())},
               "registered_px": {"median": float(np.median(registered)), "p90": float(np.percentile(registered, 90)),
                                 "max": float(registered.max())},
               "inlier_fraction": {"min": min(r["inlier_fraction"] for r in rows),
                                   "median": float(np.median([r["inlier_fraction"] for r in rows]))}}
    print(f"{summary['corrected']}/{args.draws} corrected; slot centres off by {summary['nominal_px']['median']:.1f} px "
          f"(median; {summary['nominal_px']['max']:.1f} at most) with the nominal calibration, "
          f"{summary['registered_px']['median']:.2f} px (90 %: {summary['registered_px']['p90']:.2f}, "
          f"at most {summary['registered_px']['max']:.2f}) registered; outline fitted "
          f"{summary['inlier_fraction']['min']:.0%}-{max(r['inlier_fraction'] for r in rows):.0%}")
    if args.json:
        atomic_write_text(args.json, json.dumps({"summary": summary, "draws": rows}, indent=1) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
