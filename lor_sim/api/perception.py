"""The API of learning from what the camera sees: ``watch``, ``perception-eval`` and
``perception-sweep``."""

from __future__ import annotations

from lor_sim.api.common import Report, finish, writable
from lor_sim.experiments.perception.eval import EVAL_FPS, EVAL_STEPS
from lor_sim.experiments.perception.sweep import AXES, BASE_FPS
from lor_sim.lor.methods import BIRL_DEFAULTS
from lor_sim.options import TABLE1_RUNS, takes


@takes("watch")
def watch(video, *, kind="transitions", out, json=None, camera="front", width=640, height=480, slots=None,
          progress=True) -> Report:
    """The demonstration a video of the demonstrator shows (the paper's Fig. 1): states and
    actions recognised from the pixels with the scene camera ``camera``'s calibration for
    ``width`` x ``height`` frames, written to ``out`` as a standard demonstration of
    ``kind`` (``"perception": "camera"``, per-step ``"confidences"``); the report lists
    the steps found, the unknowns and the timings (:mod:`lor_sim.experiments.perception.watching`).
    ``slots=None`` reads the table's size from the film (:func:`~lor_sim.experiments.perception.watching.read_table_size`);
    a size given is the one the film is read at, and refused with a hint when it does not fit."""
    from lor_sim.experiments.perception.watching import read_table_size, watch_video

    target = writable(json)
    writable(out)  # before the film is read
    read = slots is None
    if read:  # the table's size, read from the film; a size given is then a check
        slots = read_table_size(str(video), camera, width, height)
    report = watch_video(str(video), kind=kind, out=str(out), json_path=None, camera=camera, width=width,
                         height=height, progress=progress, slots=slots)
    t = report["timings"]
    lines = [f"note: {report['message']}"] if report["message"] else []
    lines += [f"the table of {slots} slots" + (" (read from the film)" if read else "")]
    lines += [f"watched {report['video']['frames']} frames ({t['video_duration_s']:.1f} s of video) in "
              f"{t['wall_s']:.1f} s: {t['frames_per_s']:.0f} frames/s, {t['real_time_factor']:.1f}x real time",
              f"{report['steps_found']} primitives seen; unknown: {report['unknown_states']} states, "
              f"{report['unknown_actions']} actions; wrote {out}: {report['steps_written']} steps of a "
              f"{report['kind_written']} demonstration"]
    return finish(report, "\n".join(lines), target)


@takes("perception-eval")
def perception_eval(*, episodes=50, steps=EVAL_STEPS, seed=0, camera="front", fps=EVAL_FPS, probes=3, randomize=True,
                    slots=2, workers=1, out="renders/perception", json=None, resume=False, executor="local",
                    ray_address=None, progress=True) -> Report:
    """State and action recognition against the physics' ground truth over ``episodes``
    filmed episodes of ``steps`` primitives under randomised viewing (lights, camera moved
    by up to 2 cm / 2 degrees, colours, H.264, placement jitter, the arm held in front of
    the objects in ``probes`` extra frames each) and, with ``randomize``, randomised
    physics (object sizes within 5 %, masses, frictions, gains): accuracies, confusion
    matrices (JSON and ``out/perception_confusion.png``), worst cases as images in
    ``out/worst`` (:mod:`lor_sim.experiments.perception.eval`)."""
    from lor_sim.experiments.commands.perception import perception_eval as run_eval
    from lor_sim.experiments.reports.perception import summary_markdown

    target = writable(json)
    summary = run_eval(episodes=episodes, steps=steps, seed=seed, camera=camera, fps=fps, probes=probes,
                       workers=workers, out=str(out), json_path=None, resume=resume, progress=progress,
                       executor=executor, ray_address=ray_address, randomize=randomize, slots=slots)
    text = summary_markdown(summary) + f"\nwrote {summary['confusion_png']}"
    return finish(summary, text, target)


@takes("perception-sweep")
def perception_sweep(*, axes=tuple(AXES), steps=150, fps=BASE_FPS, runs=TABLE1_RUNS,
                     chain_steps=BIRL_DEFAULTS["n_steps"], seed=0, camera="front", workers=1,
                     out="renders/perception_sweep", json=None, resume=False, executor="local", ray_address=None,
                     progress=True) -> Report:
    """The camera degraded step by step along ``axes`` (§6, partial observability):
    recognition, and Methods 4.1.1-4.2.2 learnt from the degraded demonstrations (Table 1
    goal fraction over ``runs`` runs, Tables 2-3 non-optimal states), with a figure and a
    finding written from the numbers (:mod:`lor_sim.experiments.perception.sweep`)."""
    from lor_sim.experiments.commands.perception import perception_sweep as run_sweep
    from lor_sim.experiments.reports.perception import sweep_markdown

    target = writable(json)
    summary = run_sweep(seed=seed, steps=steps, fps=fps, runs=runs, birl_steps=chain_steps, camera=camera,
                        axes=tuple(axes), workers=workers, out=str(out), json_path=None, resume=resume,
                        progress=progress, executor=executor, ray_address=ray_address)
    return finish(summary, sweep_markdown(summary) + f"\nwrote {summary['figure']}", target)
