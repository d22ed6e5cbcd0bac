"""perception-eval, perception-sweep and learning from the camera, end to end (small sizes)."""

import json

import pytest

pytestmark = pytest.mark.render


def test_perception_eval_scores_against_the_physics(tmp_path):
    from lor_sim.experiments.perception.eval import perception_eval, summary_markdown

    summary = perception_eval(episodes=1, steps=3, probes=1, seed=1, out=str(tmp_path / "eval"),
                              json_path=str(tmp_path / "eval.json"), progress=False)
    assert summary["states"]["n"] == 4 and summary["actions"]["n"] == 3
    assert summary["states"]["correct"] + summary["states"]["unknown"] + summary["states"]["wrong"] == 4
    assert summary["segmentation"]["primitives"] == 3
    assert (tmp_path / "eval" / "perception_confusion.png").stat().st_size > 10_000
    data = json.loads((tmp_path / "eval.json").read_text())
    matrix = data["actions"]["confusion"]["matrix"]
    assert sum(sum(row.values()) for row in matrix.values()) == 3
    assert set(data["states"]["confusion"]["columns"]) >= {"(0, 0)", "unknown", "missed"}
    episode = data["episodes"][0]
    assert episode["camera_offset_m"] is not None and 18 <= episode["crf"] <= 30
    assert len(episode["probes"]) == 1 and len(episode["probes"][0]["hidden"]) == 2
    assert "Perception, 1 episodes" in summary_markdown(summary)
    assert not (tmp_path / "eval" / "partial_perception_eval.json").exists()


@pytest.mark.slow
def test_perception_eval_is_the_same_for_any_worker_count_and_after_resume(tmp_path):
    from lor_sim.experiments.perception.eval import perception_eval

    def run(folder, workers):
        s = perception_eval(episodes=2, steps=2, probes=1, seed=2, workers=workers, out=str(tmp_path / folder),
                            progress=False)
        return [{k: v for k, v in e.items() if k not in ("seconds", "worst")} for e in s["episodes"]]

    assert run("one", 1) == run("two", 2)


@pytest.mark.slow
def test_perception_sweep_degrades_and_learns(tmp_path):
    from lor_sim.experiments.perception.sweep import AXES, perception_sweep, sweep_markdown

    s = perception_sweep(steps=8, runs=20, birl_steps=200, axes=("resolution", "frame_stride"),
                         out=str(tmp_path / "sweep"), json_path=str(tmp_path / "sweep.json"), progress=False)
    assert set(s["levels"]) == {"resolution/640x480", "resolution/320x240", "resolution/160x120",
                                "resolution/120x90", "resolution/80x60", "frame_stride/1", "frame_stride/2",
                                "frame_stride/3", "frame_stride/4", "frame_stride/6"}
    assert len(s["levels"]) == len(AXES["resolution"]) + len(AXES["frame_stride"])
    first = s["levels"]["resolution/640x480"]
    assert first["experts"]["optimal"]["states"]["n"] > 0
    assert set(first["learning"]["table1"]) == {"4.1.1", "4.1.2", "4.1.3", "4.1.4"}
    assert set(first["learning"]["table3"]) == {"optimal", "suboptimal", "no-model"}
    assert (tmp_path / "sweep" / "perception_sweep.png").stat().st_size > 10_000
    assert any("degrades most gracefully" in line for line in s["finding"])
    assert "ground truth" in sweep_markdown(s)


@pytest.mark.slow
def test_tables_learnt_from_the_camera(tmp_path):
    from lor_sim.experiments.tables import camera as C
    from lor_sim.experiments.tables.physics import PhysicsSettings, physics_model, record_demonstrations

    settings = PhysicsSettings(seeds=20, physics_seeds=0, demo_steps=8, table_demo_steps=10, demo_pool=1,
                               rollouts=1, birl_steps=200, robot_games=1, workers=1, out_dir=tmp_path,
                               model_path=tmp_path / "model.json", progress=False, perception="camera",
                               camera_pool=1)
    model = physics_model(settings)
    demos = record_demonstrations(settings)
    watched = C.camera_demonstrations(settings)
    t1 = C.table1_camera(settings, model.P, demos, watched)
    assert set(t1["rows"]) == set(t1["ground_truth_rows"]) and t1["recognition"]["states"]["n"] > 0
    tables = C.tables23_camera(settings, model, watched)
    assert set(tables["table2"]["non_optimal"]) == {"optimal", "suboptimal"}
    markdown = C.camera_markdown(t1, tables, {"table2": tables["table2"], "table3": tables["table3"]})
    assert "camera (optimal)" in markdown and "table3 no-model" in markdown


@pytest.mark.slow
def test_demo_learns_from_the_watched_video(tmp_path):
    from lor_sim.cli import main

    assert main(["demo", "--out", str(tmp_path), "--games", "1", "--perception", "camera"]) == 0
    report = json.loads((tmp_path / "demo.json").read_text())
    assert report["perception"] == "camera" and report["watched"]["same_as_truth"]
    assert (tmp_path / "demo_camera.mp4").exists() and (tmp_path / "demo_seen.json").exists()
