import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from lor_sim.cli import main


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
        (["learn", "--method", "9.9", "--demo", "x.json"], "unknown method '9.9'"),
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
        (["reproduce", "table3-sweep", "--jitter", "0.01"], "unrecognized arguments: --jitter"),
        (["reproduce", "table1", "--lengths", "10"], "unrecognized arguments: --lengths"),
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


def test_the_jitter_the_help_shows_is_the_scenes(capsys):
    """The parser imports no MuJoCo: the scene's default and largest jitter live in
    ``lor_sim.placement``, which the scene places with and the help shows."""
    from lor_sim import placement
    from lor_sim.sim.scene import JITTER, MAX_JITTER, RecyclingScene

    assert (JITTER, MAX_JITTER) == (placement.JITTER, placement.MAX_JITTER)
    assert RecyclingScene(seed=0).geometry.slot_radius == pytest.approx(MAX_JITTER)
    with pytest.raises(SystemExit):
        main(["estimate-model", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert f"at most {MAX_JITTER:g} (the slot radius) (default: {JITTER:g})" in help_text


def test_the_parser_and_every_help_need_no_mujoco():
    code = """
import contextlib, io, sys
sys.modules["mujoco"] = None
sys.modules["dm_control"] = None
from lor_sim.cli import main
from lor_sim.options import COMMANDS
for name in COMMANDS:
    with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):
        main([*name.split(), "--help"])
print("ok")
"""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and result.stdout.strip() == "ok", result.stderr


@pytest.mark.parametrize("message, command, line", [
    ("leave out `jitter` and `randomize`", "demo", "leave out --jitter and --randomize"),
    ("use it with `world='physics'`", "reproduce table1", "use it with --world physics"),
    ("give `json=PATH` or `checkpoint=PATH`", "estimate-model", "give --json PATH or --checkpoint PATH"),
    ("`randomize=True` and `progress` are switches", "record-demo", "--randomize and --no-progress are switches"),
    ("leave out `randomize`", "perception-eval", "leave out --nominal-physics"),  # the option of that name there
    ("`video` is a positional", "watch", "VIDEO is a positional"),
    ("`video` is a file to write", "record-demo", "--video is a file to write"),
    ("`jitter` from any command", None, "--jitter from any command"),
    ("start `ray start --head`; install the `peer` extra", "reproduce table1",
     "start `ray start --head`; install the `peer` extra"),
])
def test_the_error_line_writes_the_api_parameters_as_the_commands_flags(message, command, line):
    from lor_sim.cli import on_command_line

    assert on_command_line(message, command) == line


def test_no_help_or_docstring_shows_argparse_percent_escape(capsys):
    """Help texts are plain text (``90 %``), escaped for argparse in the parser only: no ``%%`` in
    what ``--help`` prints, in any source file but the CLI's, or in any API docstring."""
    from lor_sim import api
    from lor_sim.options import COMMANDS, GROUPS

    for name in [[], *([g] for g in GROUPS), *(n.split() for n in COMMANDS)]:
        with pytest.raises(SystemExit):
            main([*name, "--help"])
        assert "%%" not in capsys.readouterr().out, f"lor-sim {' '.join(name)} --help"
    package = Path(api.__file__).parents[1]
    assert [str(p) for p in package.rglob("*.py") if p.name != "cli.py" and "%%" in p.read_text()] == []
    assert [name for name in api.__all__ if "%%" in (getattr(api, name).__doc__ or "")] == []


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


SMALL_SWEEP = ["--seeds", "1", "--lengths", "10", "--alphas", "1", "--chain-steps", "200", "--no-probes",
               "--workers", "1"]
WRITES = {
    "model": ["model", "--json", "{out}/m.json"],
    "record-demo": ["record-demo", "--out", "{out}/d.json"],
    "learn": ["learn", "--method", "4.1.1", "--demo", "demo.json", "--steps", "20", "--json", "{out}/l.json"],
    "methods": ["methods", "--json", "{out}/t.json"],
    "sweep-alpha": ["sweep-alpha", "--demo", "demo.json", "--alphas", "1", "--chains", "1", "--chain-steps", "200",
                    "--json", "{out}/s.json"],
    "reproduce table1": ["reproduce", "table1", "--seeds", "5", "--json", "{out}/t1.json"],
    "reproduce table2": ["reproduce", "table2", "--json", "{out}/t2.json"],
    "reproduce figures": ["reproduce", "figures", "--seeds", "5", "--out", "{out}/figures"],
    "reproduce table3-sweep": ["reproduce", "table3-sweep", *SMALL_SWEEP, "--out", "{out}/sweep",
                               "--json", "{out}/sweep.json"],
    "compare": ["compare", "--experts", "optimal-right-first", "--methods", "4.2.1", "--seeds", "1", "--held-out",
                "2", "--workers", "1", "--json", "{out}/t4.json"],
    "demo --symbolic": ["demo", "--symbolic", "--out", "{out}/demo"],
    "export-minari": ["export-minari", "--episodes", "1", "--steps", "3", "--dataset-id", "lor_sim/x-v0",
                      "--out", "{out}/datasets", "--json", "{out}/x.json", "--no-progress"],
}
"""A cheap command line of each command that writes a file or a folder, ``{out}`` where it
writes (the robot's commands check and write their paths the same way, through ``lor_sim.io``)."""


@pytest.mark.parametrize("where", ["relative", "absolute"])
@pytest.mark.parametrize("command", list(WRITES))
def test_outputs_go_where_they_are_asked_to_relative_or_absolute(tmp_path, monkeypatch, capsys, command, where):
    if command == "export-minari":
        pytest.importorskip("minari", reason='export-minari needs the "minari" extra: pip install -e ".[minari]"')
        pytest.importorskip("h5py", reason='export-minari needs the "minari" extra: pip install -e ".[minari]"')
    monkeypatch.chdir(tmp_path)
    assert main(["record-demo", "--seed", "1", "--out", "demo.json"]) == 0
    (tmp_path / "results").mkdir()
    out = "results" if where == "relative" else str(tmp_path / "results")
    argv = [a.format(out=out) for a in WRITES[command]]
    assert main(argv) == 0, capsys.readouterr().err
    for i, arg in enumerate(argv[:-1]):
        if arg in ("--json", "--out"):
            target = tmp_path / "results" / argv[i + 1].split("results/", 1)[1]
            assert target.exists(), f"{arg} {argv[i + 1]}: nothing at {target}"
            if target.suffix == ".json":
                assert json.loads(target.read_text())
    written = {p.relative_to(tmp_path).parts[0] for p in tmp_path.rglob("*") if p.is_file()}
    assert written == {"demo.json", "results"}, "wrote outside the folder asked for"
    assert not [p for p in tmp_path.rglob("*") if ".tmp" in p.name]
