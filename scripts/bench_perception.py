"""Perception speed: ``watch`` against raw decoding of the same video, and the cost of ``perception-eval``.

    python scripts/bench_perception.py [--quick] [--json PATH]

or from ``scripts/bench.py`` (section ``perception``):

* a demonstration is recorded with its camera video (``record-demo --video``: 25 frames/s,
  640x480, H.264); the *baseline* is decoding that video's frames alone (OpenCV's FFmpeg
  reader, RGB), the *figure* the watcher on the same frames (decoding included): frames per
  second, the ratio, and the real-time factor (the video's own duration over the watching);
* the same for a demonstration on the robot's tables of 3 and 4 slots (``tables``: the rail, the
  wider view, the watcher's almost-home test);
* one ``perception-eval`` episode (filmed at the evaluation's rate, watched, scored), its
  seconds per primitive split into filming (rendering, physics) and watching, projected to
  the 500 primitives the issue asks for.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def watch_speed(steps: int, slots: int = 2) -> dict:
    """A camera demonstration of ``steps`` primitives on the table of ``slots``, decoded alone and
    watched: frames per second of both, and the watcher's real-time factor."""
    from lor_sim.experiments.core.world import WorldSpec
    from lor_sim.experiments.episodes.camera import record_camera_demonstration
    from lor_sim.experiments.perception.watching import scene_view
    from lor_sim.perception.frames import open_video, read_frames
    from lor_sim.perception.watch import watch_frames

    with tempfile.TemporaryDirectory() as folder:
        video = Path(folder) / "demo.mp4"
        t0 = time.perf_counter()
        demo, info = record_camera_demonstration("optimal", "transitions", 0, steps, 0.3, video, progress=False,
                                                 world=WorldSpec("physics", slots=slots))
        record_s = time.perf_counter() - t0
        meta = open_video(video)
        calibration, table = scene_view("front", meta.width, meta.height, slots)
        t0 = time.perf_counter()
        frames = sum(1 for _ in read_frames(video))
        decode_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        result = watch_frames(read_frames(video), calibration, table, meta.fps)
        watch_s = time.perf_counter() - t0
    return {"video_frames": frames, "video_fps": meta.fps, "video_duration_s": frames / meta.fps,
            "demo_steps": len(demo), "motions_seen": len(result.motions), "record_s": record_s,
            "decode_fps": frames / decode_s, "watch_fps": frames / watch_s, "watch_vs_decode": decode_s / watch_s,
            "real_time_factor": frames / meta.fps / watch_s, "watch_seconds": result.seconds}


def run(quick: bool = False) -> dict:
    from lor_sim.experiments.perception.eval import EVAL_FPS, EvalSettings, episode_unit

    steps = 8 if quick else 20
    out = watch_speed(steps)
    primitives = 3 if quick else 10
    unit = episode_unit(EvalSettings(steps=primitives, probes=1).to_dict(), None, "episode/0")
    seconds = unit["seconds"]
    per_step = (seconds["film"] + seconds["watch"]) / primitives
    return {
        **out, "tables": {str(n): watch_speed(4 if quick else 10, n) for n in (3, 4)},
        "eval_fps": EVAL_FPS, "eval_primitives": primitives, "eval_frames": unit["frames"],
        "eval_s_per_primitive": per_step, "eval_render_share": seconds["render"] / (seconds["film"] + seconds["watch"]),
        "eval_projected_500_s": 500 * per_step,
        "targets": "watch >= 100 frames/s on 2 cores (at 2, 3 and 4 slots); perception-eval of 500 steps in "
                   "under 5 minutes",
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="smaller sizes, for a smoke run")
    parser.add_argument("--json", metavar="PATH", help="write the figures here")
    args = parser.parse_args(argv)
    from lor_sim.render.backend import select_gl_backend

    select_gl_backend()
    result = run(args.quick)
    print(json.dumps(result, indent=1, default=float))
    if args.json:
        from lor_sim.io import atomic_write_json

        atomic_write_json(args.json, json.loads(json.dumps(result, default=float)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
