import json
import os
import subprocess
import sys

import pytest

from lor_sim.cli import main


def lor(*args, capsys=None):
    code = main([str(a) for a in args])
    return code


def test_model_json(tmp_path):
    out = tmp_path / "model.json"
    assert main(["model", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["states"][11] == "(c, b)" and data["actions"][4] == "GL"
    assert len(data["P"]) == 6 and len(data["P"][0]) == 16 and len(data["r"]) == 16


def test_record_and_learn_every_known_task_method(tmp_path, capsys):
    demo = tmp_path / "demo.json"
    assert main(["record-demo", "--expert", "optimal", "--kind", "transition-rewards", "--seed", "3",
                 "--out", str(demo)]) == 0
    for method in ("pure-rl", "4.1.1", "4.1.2", "4.1.3", "4.1.4", "4.2.1"):
        out = tmp_path / f"{method}.json"
        assert main(["learn", "--method", method, "--demo", str(demo), "--seed", "1", "--json", str(out)]) == 0
        data = json.loads(out.read_text())
        assert data["method"] == method and len(data["policy"]) == 16
        if method != "4.2.1":
            assert 0 <= data["goal_fraction"] <= 1
    assert "policy:" in capsys.readouterr().out


def test_learn_is_deterministic(tmp_path):
    demo = tmp_path / "demo.json"
    main(["record-demo", "--kind", "state-actions", "--seed", "2", "--out", str(demo)])
    outs = []
    for i in range(2):
        out = tmp_path / f"run{i}.json"
        main(["learn", "--method", "4.1.2", "--demo", str(demo), "--seed", "7", "--json", str(out)])
        outs.append(out.read_text())
    assert outs[0] == outs[1]


def test_methods_json(tmp_path):
    out = tmp_path / "methods.json"
    assert main(["methods", "--json", str(out)]) == 0
    methods = json.loads(out.read_text())["methods"]
    assert [m["method"] for m in methods] == ["4.1.1", "4.1.2", "4.1.3", "4.1.4", "4.2.1", "4.2.2"]
    behaviour = {m["method"]: m["behaviour"] for m in methods}
    assert behaviour["4.1.2"] == "stimulus enhancement" and behaviour["4.2.2"] == "true imitation"
    assert behaviour["4.1.4"] == "contextual learning with response facilitation"


def test_reproduce_table1_json(tmp_path):
    out = tmp_path / "t1.json"
    assert main(["reproduce", "table1", "--seeds", "50", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["seeds"] == 50 and "ceiling" in data and "4.1.4" in data["rows"]


def test_reproduce_figures(tmp_path):
    assert main(["reproduce", "figures", "--seeds", "30", "--out", str(tmp_path)]) == 0
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert len(pngs) == 4 and pngs[0].startswith("figure3")
    assert all((tmp_path / p).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["learn", "--method", "9.9", "--demo", "x.json"], "unknown method"),
        (["learn", "--method", "4.1.1", "--demo", "missing.json"], "no such file"),
        (["record-demo", "--seed", "-3", "--out", "d.json"], "non-negative"),
        (["reproduce", "table1", "--seeds", "0"], "positive"),
        (["record-demo", "--out", "no/such/folder/d.json"], "does not exist"),
        (["sweep-alpha", "--demo", "d.json", "--alphas", "0"], "positive"),
        (["frobnicate"], "invalid choice"),
        (["estimate-model", "--jitter", "-0.01"], "jitter must be between 0 and 0.04"),
        (["estimate-model", "--jitter", "nan"], "jitter must be between 0 and 0.04"),
        (["estimate-model", "--jitter", "0.041", "--json", "m.json"], "the slot radius"),
        (["estimate-model", "--jitter", "2cm"], "expected a length in metres"),
        (["record-demo", "--world", "physics", "--jitter", "inf", "--out", "d.json"], "jitter must be"),
        (["record-demo", "--jitter", "0.01", "--out", "d.json"], "do not apply to the symbolic game"),
        (["record-demo", "--randomize", "--out", "d.json"], "do not apply to the symbolic game"),
        (["reproduce", "table1", "--jitter", "0.01"], "do not apply to the symbolic game"),
        (["reproduce", "all", "--world", "physics", "--jitter", "-1"], "jitter must be"),
        (["demo", "--symbolic", "--randomize"], "do not apply to the symbolic game"),
        (["demo", "--jitter", "0.5"], "jitter must be"),
        (["demo", "--compare", "--randomize"], "leave out --jitter and --randomize"),
        (["reproduce", "table3-sweep", "--jitter", "0.01"], "do not apply to the symbolic game"),
        (["render", "--policy", "p.json", "--jitter", "-0.1", "--out", "v.mp4"], "jitter must be"),
    ],
)
def test_bad_input_is_one_error_line_and_exit_2(tmp_path, capsys, args, needle):
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        assert main(args) == 2
    finally:
        os.chdir(cwd)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and needle in err[0]
    assert not any(tmp_path.iterdir())  # nothing written


def test_world_option_defaults_are_the_scenes():
    """The parser repeats the scene's default and largest jitter (so that it imports no MuJoCo)."""
    from lor_sim import cli
    from lor_sim.sim.scene import JITTER, MAX_JITTER, RecyclingScene

    assert (cli.JITTER, cli.MAX_JITTER) == (JITTER, MAX_JITTER)
    assert RecyclingScene(seed=0).geometry.slot_radius == pytest.approx(MAX_JITTER)


def test_malformed_demo_file_names_the_step(tmp_path, capsys):
    demo = tmp_path / "bad.json"
    demo.write_text(json.dumps({"format": "lor-demonstration", "version": 1, "kind": "transitions",
                                "steps": [{"x": "(c, b)", "a": "GL", "y": "(0, b)"}, {"x": "(c, z)", "a": "GL", "y": "(0, b)"}]}))
    out = tmp_path / "out.json"
    assert main(["learn", "--method", "4.1.3", "--demo", str(demo), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert "bad.json" in err and "step 1" in err and "'x'" in err
    assert not out.exists()


def test_console_script_entry_point(tmp_path):
    result = subprocess.run([sys.executable, "-m", "lor_sim.cli", "learn", "--method", "nope", "--demo", "x"],
                            capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert result.returncode == 2
    assert result.stderr.startswith("error:") and "Traceback" not in result.stderr
