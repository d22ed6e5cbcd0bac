"""perception-eval, perception-sweep and learning from the camera, end to end (small sizes)."""

import json

import pytest

pytestmark = pytest.mark.render


def test_perception_eval_reads_a_randomised_evaluation_right(tmp_path):
    """Two episodes of three primitives each, every one with its own randomised viewing (lights,
    colours, the camera moved and turned, H.264 quality), placement jitter and physics: on these
    seeds the watcher reads all 8 states and 6 actions right (at 50 episodes it reads 550/550 and
    500/500, docs/perception.md).  Allowed: at most one honest ``unknown`` of each, never a wrong
    label, so a watcher that misreads a label fails."""
    from lor_sim.experiments.commands.perception import perception_eval
    from lor_sim.experiments.reports.perception import summary_markdown

    summary = perception_eval(episodes=2, steps=3, probes=1, seed=1, out=str(tmp_path / "eval"),
                              json_path=str(tmp_path / "eval.json"), progress=False)
    data = json.loads((tmp_path / "eval.json").read_text())
    records = {name: [r for e in data["episodes"] for r in e[name]] for name in ("states", "actions")}
    assert [len(records["states"]), len(records["actions"])] == [8, 6] == [summary["states"]["n"],
                                                                         summary["actions"]["n"]]
    for name, records in records.items():
        right = sum(r["seen"] == r["truth"] for r in records)
        misread = [r for r in records if r["seen"] not in (r["truth"], "unknown", "missed")]
        assert not misread, misread
        assert right >= len(records) - 1 and right / len(records) >= 0.85
        assert summary[name]["correct"] == right and summary[name]["wrong"] == 0
        matrix = data[name]["confusion"]["matrix"]
        assert sum(matrix[t][t] for t in matrix) == right and sum(map(sum, (r.values() for r in matrix.values()))) \
            == len(records)
    assert summary["segmentation"]["primitives"] == 6 and summary["segmentation"]["spurious"] == 0
    assert summary["registration"]["corrected"] == 2
    assert (tmp_path / "eval" / "perception_confusion.png").stat().st_size > 10_000
    assert set(data["states"]["confusion"]["columns"]) >= {"(0, 0)", "unknown", "missed"}
    episode = data["episodes"][0]
    assert episode["camera_offset_m"] is not None and 18 <= episode["crf"] <= 30
    assert len(episode["probes"]) == 1 and len(episode["probes"][0]["hidden"]) == 2
    assert "Perception, 2 episodes" in summary_markdown(summary)
    assert not (tmp_path / "eval" / "perception_eval.partial.json").exists()


@pytest.mark.slow
def test_perception_eval_is_the_same_for_any_worker_count_and_after_resume(tmp_path, monkeypatch):
    from lor_sim.experiments.commands import perception as E  # the run, and the unit it calls

    def run(folder, workers, resume=False):
        s = E.perception_eval(episodes=2, steps=2, probes=1, seed=2, workers=workers, out=str(tmp_path / folder),
                              resume=resume, progress=False)
        return [{k: v for k, v in e.items() if k not in ("seconds", "worst")} for e in s["episodes"]]

    whole = run("one", 1)
    assert run("two", 2) == whole
    real, ran = E.episode_unit, []

    def interrupted(settings, out_dir, key):
        if key == "episode/1":
            raise RuntimeError("interrupted")
        return real(settings, out_dir, key)

    monkeypatch.setattr(E, "episode_unit", interrupted)
    with pytest.raises(RuntimeError, match="interrupted"):
        run("resumed", 1)
    assert (tmp_path / "resumed" / "perception_eval.partial.json").exists()  # episode 0 is kept
    monkeypatch.setattr(E, "episode_unit", lambda settings, out_dir, key: ran.append(key) or real(settings, out_dir, key))
    assert run("resumed", 1, resume=True) == whole
    assert ran == ["episode/1"]  # episode 0 came from the checkpoint


@pytest.mark.slow
def test_perception_sweep_degrades_and_learns(tmp_path):
    from lor_sim.experiments.commands.perception import perception_sweep
    from lor_sim.experiments.perception.sweep import AXES
    from lor_sim.experiments.reports.perception import sweep_markdown

    s = perception_sweep(steps=8, runs=20, birl_steps=200, axes=("noise", "frame_stride"),
                         out=str(tmp_path / "sweep"), json_path=str(tmp_path / "sweep.json"), progress=False)
    assert list(s["levels"]) == [f"noise/{v}" for v in AXES["noise"]] + [f"frame_stride/{v}" for v in AXES["frame_stride"]]

    def accuracy(level):  # both experts' readings, states and actions
        e = [x[n] for x in level["experts"].values() if "states" in x for n in ("states", "actions")]
        return sum(r["correct"] for r in e) / sum(r["n"] for r in e) if e else 0.0

    for axis in ("noise", "frame_stride"):
        first = s["levels"][f"{axis}/{AXES[axis][0]}"]  # the undegraded camera reads every step right ...
        for expert in first["experts"].values():
            assert expert["states"]["correct"] == expert["states"]["n"] > 0
            assert expert["actions"]["correct"] == expert["actions"]["n"] > 0
        assert first["learning"] == s["truth"]["learning"]  # ... so every method learns what it learns from the truth
        seen = [accuracy(s["levels"][f"{axis}/{v}"]) for v in AXES[axis]]
        # recognition falls as the camera worsens: never up by more than 5 points from one level to the
        # next, and down by more than 30 at the worst level (measured: noise 100, 100, 100, 91, 53 %;
        # frame stride 100, 100, 94, 76, 64 %)
        assert all(b <= a + 0.05 for a, b in zip(seen, seen[1:])), seen
        assert seen[-1] < seen[0] - 0.3, seen
    assert (tmp_path / "sweep" / "perception_sweep.png").stat().st_size > 10_000
    assert any("degrades most gracefully" in line for line in s["finding"])
    assert "ground truth" in sweep_markdown(s)


@pytest.mark.slow
def test_tables_learnt_from_the_camera(tmp_path):
    """Every step of the filmed demonstrations is read right, so the camera's columns are the
    ground truth's, number for number."""
    from lor_sim.experiments.perception import camera_tables as C
    from lor_sim.experiments.tables.physics import PhysicsSettings, physics_model, record_demonstrations
    from lor_sim.experiments.reports.physics import camera_markdown
    from lor_sim.experiments.tables.physics_policies import table2_physics, table3_physics

    settings = PhysicsSettings(seeds=20, physics_seeds=0, demo_steps=8, table_demo_steps=10, demo_pool=1,
                               rollouts=1, birl_steps=200, robot_games=1, workers=1, out_dir=tmp_path,
                               model_path=tmp_path / "model.json", progress=False, perception="camera",
                               camera_pool=1)
    model = physics_model(settings)
    demos = record_demonstrations(settings)
    watched = C.camera_demonstrations(settings)
    for key, w in watched.items():
        assert [w["x"], w["a"], w["y"]] == [demos[key]["x"], demos[key]["a"], demos[key]["y"]], key
    t1 = C.table1_camera(settings, model.P, demos, watched)
    assert t1["rows"] == t1["ground_truth_rows"]
    for name in ("states", "actions"):
        assert t1["recognition"][name]["correct"] == t1["recognition"][name]["n"] > 0
    tables = C.tables23_camera(settings, model, watched)
    truth = {k: v for k, v in demos.items() if k.startswith("table/")}
    truth_tables = {"table2": table2_physics(settings, model, truth), "table3": table3_physics(settings, model, truth)}
    assert tables["table2"] == truth_tables["table2"] and tables["table3"] == truth_tables["table3"]
    markdown = camera_markdown(t1, tables, truth_tables)
    assert "camera (optimal)" in markdown and "table3 no-model" in markdown


@pytest.mark.slow
def test_demo_learns_from_the_watched_video(tmp_path):
    from lor_sim.cli import main

    assert main(["demo", "--out", str(tmp_path), "--games", "1", "--perception", "camera"]) == 0
    report = json.loads((tmp_path / "demo.json").read_text())
    assert report["perception"] == "camera" and report["watched"]["same_as_truth"]
    assert (tmp_path / "demo_camera.mp4").exists() and (tmp_path / "demo_seen.json").exists()
