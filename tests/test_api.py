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
from lor_sim.game.spec import KINDS as OBJECT_KINDS
from lor_sim.options import COMMANDS, NO_DEFAULT, takes

ROOT = Path(__file__).resolve().parents[1]


def subcommands() -> dict[str, argparse.ArgumentParser]:
    """Every command's parser by its name on the command line (``"reproduce table1"``)."""
    def walk(parser, prefix):
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    if sub.get_default("handler"):
                        yield f"{prefix}{name}", sub
                    yield from walk(sub, f"{prefix}{name} ")

    return dict(walk(build_parser(), ""))


def test_every_command_is_an_api_function_whose_keywords_are_its_options_with_its_defaults():
    commands = subcommands()
    assert set(commands) == set(COMMANDS) and len(commands) == 26
    for name, sub in commands.items():
        handler = sub.get_default("handler")
        function = getattr(api, handler)
        assert getattr(lor_sim, handler) is function, f"lor_sim.{handler} is not exported"
        params = inspect.signature(function).parameters
        actions = [a for a in sub._actions if not isinstance(a, argparse._HelpAction)]
        fixed = {key for key in ("what",) if sub.get_default(key) is not None}
        assert {a.dest for a in actions} | fixed == set(params), f"{name}: options and api.{handler} differ"
        for action in actions:
            default = params[action.dest].default
            where = f"{name} {'/'.join(action.option_strings) or action.dest}"
            if action.required or not action.option_strings:
                assert default in (inspect.Parameter.empty, None), f"{where}: the API defaults a required option"
                continue
            want = list(default) if isinstance(default, tuple) else default
            assert action.default == want and type(action.default) is type(want), \
                f"{where}: CLI default {action.default!r}, API default {default!r}"


def test_the_package_exports_the_api_without_loading_it_on_import():
    assert set(lor_sim.API) == set(api.__all__)
    result = subprocess.run([sys.executable, "-c", "import sys, lor_sim; print(sorted(m for m in sys.modules "
                             "if m.startswith('lor_sim')))"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and "lor_sim.api" not in result.stdout and "lor_sim.lor" not in result.stdout


API_FILES = sorted(Path(api.__file__).parent.glob("*.py"))


def test_every_import_inside_the_api_resolves():
    """The API imports each experiment when it runs: a renamed module or function fails here."""
    import importlib.util

    for path in API_FILES:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module.startswith("lor_sim"):
                module = importlib.import_module(node.module)
                for alias in node.names:
                    assert hasattr(module, alias.name) or importlib.util.find_spec(f"{node.module}.{alias.name}"), \
                        f"{path.name} line {node.lineno}: {node.module} has no {alias.name}"


def test_an_api_function_must_take_its_commands_options():
    with pytest.raises(TypeError, match="--json|json"):
        @takes("methods")
        def methods(*, jsn):
            pass


@pytest.mark.parametrize("define, needle", [
    (lambda: takes("methods")(lambda *, combinations=False, json="out.json": None),
     "parameter json defaults to 'out.json', but methods --json defaults to None"),
    (lambda: takes("methods")(lambda *, combinations, json=None: None),
     "parameter combinations has no default, but methods --combinations defaults to False"),
    (lambda: takes("model")(lambda *, gamma=None, json=None, slots=2.0, kinds=OBJECT_KINDS, task=None: None),
     "parameter slots defaults to 2.0, but model --slots defaults to 2"),
    (lambda: takes("task describe")(lambda *, task="gym:Taxi-v3", json=None: None),
     "parameter task defaults to 'gym:Taxi-v3', but task describe --task has no default"),
])
def test_takes_refuses_a_default_that_is_not_the_options(define, needle):
    """The default a signature shows is the command line's: a mismatch (a value, a type, one side
    without a default) is a ``TypeError`` naming the function, the parameter and both defaults."""
    with pytest.raises(TypeError) as refused:
        define()
    assert str(refused.value) == f"<lambda>: {needle}"


def test_every_api_function_writes_its_options_defaults_in_its_signature():
    """Each default is in the source (the AST has it; nothing sets it later) and equals the option's,
    type and all; an option with no default (``learn --method``, a positional) has none there."""
    written = {}
    for path in API_FILES:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef):
                written[node.name] = {arg.arg: default is not None
                                      for arg, default in zip(node.args.kwonlyargs, node.args.kw_defaults)}
    for name, command in COMMANDS.items():
        function = getattr(api, command.handler)
        params = inspect.signature(function).parameters
        for option in command.options:
            default = params[option.name].default
            where = f"api.{command.handler}({option.name}=...), {name} {option.flag}"
            if option.default is NO_DEFAULT:
                assert default is inspect.Parameter.empty, f"{where}: a default the command line lacks"
                continue
            assert written[command.handler][option.name], f"{where}: no default in the source"
            assert default == option.default and type(default) is type(option.default), \
                f"{where}: {default!r} in the signature, {option.default!r} on the command line"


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
    (lambda: lor_sim.learn(method="4.1.1"), "needs `demo=FILE`"),
    (lambda: lor_sim.reproduce("table9"), "unknown experiment"),
    (lambda: lor_sim.reproduce("table1", world="moon"), "unknown world"),
    (lambda: lor_sim.record_demo(steps=0), "positive"),
    (lambda: lor_sim.record_demo(expert="nobody"), "unknown expert"),
    (lambda: lor_sim.model(gamma=1.5), "gamma"),
])
def test_bad_keywords_raise_clear_value_errors(call, needle):
    with pytest.raises(ValueError, match=needle):
        call()


@pytest.mark.parametrize("call, argv, api_says, cli_says", [
    (lambda out: lor_sim.demo(compare=True, randomize=True, out=out), ["demo", "--compare", "--randomize"],
     "leave out `jitter` and `randomize`", "leave out --jitter and --randomize"),
    (lambda out: lor_sim.reproduce("table1", resume=True), ["reproduce", "table1", "--resume"],
     "`resume` continues an interrupted `world='physics'` run",
     "--resume continues an interrupted --world physics run"),
    (lambda out: lor_sim.model(task="gym:FrozenLake-v1", slots=3),
     ["model", "--task", "gym:FrozenLake-v1", "--slots", "3"],
     "give `task` or `slots`/`kinds`, not both (`task='recycling:slots=N'` poses the game)",
     "give --task or --slots/--kinds, not both (--task recycling:slots=N poses the game)"),
    (lambda out: lor_sim.learn(method="4.1.1"), ["learn", "--method", "4.1.1"], "needs `demo=FILE`",
     "needs --demo FILE"),
    (lambda out: lor_sim.reproduce_tasks(tasks=["gym:"], out=str(out)), ["reproduce", "tasks", "--tasks", "gym:"],
     "`tasks` 'gym:': `task` 'gym:': no env id", "--tasks 'gym:': --task 'gym:': no env id"),
    (lambda out: lor_sim.reproduce_scaling(slots=[2], rollouts=3, out=str(out)),
     ["reproduce", "scaling", "--slots", "2", "--rollouts", "3"], "give `world='physics'`",
     "give --world physics"),
    (lambda out: lor_sim.render_policy(method="4.1.1", out=out / "v.mp4"),
     ["render", "--method", "4.1.1", "--out", "v.mp4"], "`method='4.1.1'` needs `demo=FILE`",
     "--method 4.1.1 needs --demo FILE"),
])
def test_an_api_error_names_the_parameter_and_the_cli_the_flag(tmp_path, monkeypatch, capsys, call, argv, api_says,
                                                               cli_says):
    with pytest.raises(ValueError) as refused:
        call(tmp_path)
    assert api_says in str(refused.value) and "--" not in str(refused.value)
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and cli_says in err and "`" not in err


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


def test_the_defaults_an_experiment_owns_are_its_own():
    from lor_sim.experiments.tables import table3_sweep as T3, table4 as T4
    from lor_sim.experiments.tables.physics import PhysicsSettings

    def defaults(function):
        return {k: p.default for k, p in inspect.signature(function).parameters.items()}

    compare, sweep, paper = defaults(lor_sim.compare), defaults(lor_sim.reproduce_table3_sweep), \
        defaults(lor_sim.reproduce)
    assert (compare["experts"], compare["methods"], compare["demo_steps"]) == (
        T4.DEFAULT_EXPERTS, T4.DEFAULT_METHODS, T4.DEFAULT_DEMO_STEPS)
    assert (sweep["lengths"], sweep["alphas"], sweep["chain_steps"], sweep["seeds"]) == (
        T3.DEFAULT_LENGTHS, T3.DEFAULT_ALPHAS, T3.DEFAULT_CHAIN_STEPS, T3.DEFAULT_SEEDS)
    settings = PhysicsSettings()
    assert (paper["seeds"], paper["physics_seeds"], paper["camera_pool"], paper["perception_fps"],
            paper["model_rollouts"]) == (settings.seeds, settings.physics_seeds, settings.camera_pool,
                                         settings.perception_fps, settings.rollouts)


def test_table3_sweep_has_a_function_of_its_own():
    with pytest.raises(ValueError, match="reproduce_table3_sweep"):
        lor_sim.reproduce("table3-sweep")
    with pytest.raises(TypeError):
        lor_sim.reproduce("table1", lengths=[10])


def test_the_physics_report_can_leave_out_the_randomised_table1(monkeypatch):
    """``--no-randomized-table1`` reaches the physics settings (the report then runs the nominal
    robot only); by default the randomised Table 1 is part of ``reproduce all --world physics``."""
    import lor_sim.experiments.commands.physics as T
    from lor_sim.cli import main

    seen = []
    monkeypatch.setattr(T, "reproduce_physics", lambda what, settings: (seen.append(settings) or {}, "ok"))
    assert main(["reproduce", "all", "--world", "physics", "--no-randomized-table1", "--no-progress"]) == 0
    assert main(["reproduce", "all", "--world", "physics", "--no-progress"]) == 0
    assert [s.randomized_table1 for s in seen] == [False, True]
