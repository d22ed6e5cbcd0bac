"""The Python API under the CLI: functions named like the commands, keyword arguments named
like the options, each returning the dict its ``--json`` writes."""

import argparse
import ast
import inspect
import json
import subprocess
import sys
from pathlib import Path

import pytest

import lor_sim
from lor_sim import api
from lor_sim.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]


def subcommands():
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices


def test_every_command_is_an_api_function_whose_keywords_are_its_options():
    for name, sub in subcommands().items():
        handler = sub.get_default("handler")
        function = getattr(api, handler)
        assert getattr(lor_sim, handler) is function, f"lor_sim.{handler} is not exported"
        params = inspect.signature(function).parameters
        dests = {a.dest for a in sub._actions if not isinstance(a, argparse._HelpAction)}
        missing = dests - set(params)
        assert not missing, f"{name}: options {missing} are not keywords of api.{handler}"
        for action in sub._actions:
            if action.dest in params and action.option_strings and action.dest not in ("progress",):
                default = params[action.dest].default
                if default is not inspect.Parameter.empty and action.default is not None:
                    want = list(default) if isinstance(default, tuple) else default
                    assert action.default == want, f"{name} {action.option_strings}: CLI default {action.default!r}, " \
                                                   f"API default {default!r}"


def test_every_option_has_a_help_text_and_shows_its_default():
    for name, sub in subcommands().items():
        for action in sub._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help, f"{name} {action.option_strings or action.dest} has no help text"
            if action.option_strings and action.nargs != 0 and action.default is not None:
                shown = " ".join(map(str, action.default)) if isinstance(action.default, list) else str(action.default)
                help_line = sub._get_formatter()._get_help_string(action)
                assert f"(default: {shown})" in help_line, f"{name} {action.option_strings}: default not shown"
                assert help_line.split("(default:")[0].strip(), f"{name} {action.option_strings}: no description"


def test_estimate_model_help_lists_its_options_with_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["estimate-model", "--help"])
    out = capsys.readouterr().out
    for option, default in (("--rollouts", "20"), ("--seed", "0"), ("--workers", "1")):
        line = next(line for line in out.splitlines() if line.strip().startswith(option))
        assert len(line.split()) > 2, f"{option} has no description"
        assert f"(default: {default})" in out


def test_nothing_below_the_cli_takes_an_argparse_namespace():
    for path in (ROOT / "lor_sim").rglob("*.py"):
        if path.name == "cli.py":
            continue
        tree = ast.parse(path.read_text())
        imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
        assert "argparse" not in imported, f"{path.relative_to(ROOT)} imports argparse"
        assert "Namespace" not in path.read_text(), f"{path.relative_to(ROOT)} mentions an argparse Namespace"


def test_learn_returns_the_dict_its_json_writes(tmp_path):
    demo = lor_sim.record_demo(expert="optimal", kind="transition-rewards", seed=3)
    assert demo["format"] == "lor-demonstration" and demo["steps"]
    out = tmp_path / "learn.json"
    report = lor_sim.learn(method="4.1.3", demo=demo, seed=1, json=out)
    assert isinstance(report, dict) and json.loads(out.read_text()) == json.loads(json.dumps(report))
    assert report["method"] == "4.1.3" and "policy:" in report.text and f"wrote {out}" in report.text


def test_api_and_cli_give_the_same_json(tmp_path):
    demo_file = tmp_path / "demo.json"
    lor_sim.record_demo(out=demo_file, expert="suboptimal", kind="transitions", seed=5)
    cli_json = tmp_path / "cli.json"
    assert main(["learn", "--method", "4.2.2", "--demo", str(demo_file), "--seed", "2", "--chain-steps", "2000",
                 "--json", str(cli_json)]) == 0
    report = lor_sim.learn(method="4.2.2", demo=str(demo_file), seed=2, chain_steps=2000)
    assert json.loads(cli_json.read_text()) == json.loads(json.dumps(report))


def test_reproduce_table1_returns_its_json_and_markdown(tmp_path):
    out = tmp_path / "t1.json"
    report = lor_sim.reproduce("table1", seeds=40, json=out)
    assert json.loads(out.read_text()) == json.loads(json.dumps(report))
    assert report["seeds"] == 40 and "| Method 4.1.1 |" in report.text


def test_model_and_methods_return_dicts():
    model = lor_sim.model(gamma=0.5)
    assert model["gamma"] == 0.5 and len(model["P"]) == 6 and json.loads(model.text) == dict(model)
    taxonomy = lor_sim.methods()
    assert [m["method"] for m in taxonomy["methods"]][-1] == "4.2.2" and "4.2.2" in taxonomy.text


@pytest.mark.parametrize("call, needle", [
    (lambda: lor_sim.learn(method="9.9"), "unknown method"),
    (lambda: lor_sim.learn(method="4.1.1"), "needs --demo"),
    (lambda: lor_sim.reproduce("table9"), "unknown experiment"),
    (lambda: lor_sim.reproduce("table1", world="moon"), "unknown world"),
    (lambda: lor_sim.record_demo(steps=0), "positive"),
    (lambda: lor_sim.record_demo(expert="nobody"), "unknown expert"),
    (lambda: lor_sim.model(gamma=1.5), "gamma"),
])
def test_bad_keywords_raise_clear_value_errors(call, needle):
    with pytest.raises(ValueError, match=needle):
        call()


@pytest.mark.parametrize("world, limit", [("symbolic", 1_000_000), ("physics", 20_000)])
def test_record_demo_steps_are_bounded_before_any_work(tmp_path, capsys, world, limit):
    out = tmp_path / "d.json"
    assert main(["record-demo", "--world", world, "--steps", str(limit + 1), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and str(limit) in err[0]
    assert not any(tmp_path.iterdir())


def test_the_example_runs():
    result = subprocess.run([sys.executable, str(ROOT / "examples" / "quickstart.py")], capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "4.2.2" in result.stdout and "Table 1" in result.stdout


def test_the_api_defaults_of_compare_and_the_sweep_are_the_experiments():
    from lor_sim import api
    from lor_sim.experiments.tables import table4 as C
    from lor_sim.experiments.tables import table3_sweep as T3

    assert api.COMPARE_EXPERTS == C.DEFAULT_EXPERTS
    assert (api.SWEEP_LENGTHS, api.SWEEP_ALPHAS, api.SWEEP_CHAIN_STEPS) == (
        T3.DEFAULT_LENGTHS, T3.DEFAULT_ALPHAS, T3.DEFAULT_CHAIN_STEPS)


def test_the_physics_report_can_leave_out_the_randomised_table1(monkeypatch):
    """``--no-randomized-table1`` reaches the physics settings (the report then runs the nominal
    robot only); by default the randomised Table 1 is part of ``reproduce all --world physics``."""
    import lor_sim.experiments.tables.physics as T
    from lor_sim.cli import main

    seen = []
    monkeypatch.setattr(T, "reproduce_physics", lambda what, settings: (seen.append(settings) or {}, "ok"))
    assert main(["reproduce", "all", "--world", "physics", "--no-randomized-table1", "--no-progress"]) == 0
    assert main(["reproduce", "all", "--world", "physics", "--no-progress"]) == 0
    assert [s.randomized_table1 for s in seen] == [False, True]
