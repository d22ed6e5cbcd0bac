"""Every ``lor-sim`` command line README.md and the site's pages show parses with the command line's
parser, and those commands run as shown (with smaller sizes), one after another in a fresh folder
(README.md first, then the pages in the site's order), so that an example cannot rot: the symbolic
ones here, those on the robot in the slow tests."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from lor_sim.cli import build_parser, main
from lor_sim.options import COMMANDS, GROUPS
from tests.documents import documentation_text, documents, where as where_is
PLACEHOLDERS = {"M": "0.01", "WHAT": "all", "W": "1", "N": "3", "S": "0"}
"""Values for the placeholders the pages write in command lines that the parser checks (``[--jitter M]``)."""
SMALL = {
    "learn": ["--chain-steps", "500"],
    "compare": ["--seeds", "1", "--held-out", "2"],
    "sweep-alpha": ["--chain-steps", "300", "--chains", "1"],
    "reproduce table1": ["--seeds", "20"],
    "reproduce figures": ["--seeds", "20"],
    "reproduce table3-sweep": ["--seeds", "1", "--lengths", "10", "--alphas", "1", "--chain-steps", "200",
                               "--no-probes", "--workers", "1"],
    "estimate-model": ["--rollouts", "1", "--workers", "1"],
    "render": ["--games", "1"],
    "export-minari": ["--episodes", "1", "--steps", "3"],
    "reproduce scaling": ["--slots", "1", "2", "--seeds", "5", "--runs", "1", "--workers", "1"],
    "reproduce tasks": ["--tasks", "recycling", "--seeds", "5", "--runs", "1", "--workers", "1"],
    "reproduce combined": ["--slots", "2", "--runs", "1", "--seeds", "1", "--workers", "1"],
}
"""Options appended to a README command when it runs here (the last value given wins)."""
ON_ROBOT = {**SMALL, "record-demo": ["--steps", "4"]}
ROBOT = {"demo", "render", "replay", "watch", "estimate-model", "export-minari", "perception-eval",
         "perception-sweep", "scene", "studio"}
"""The commands that always run on the robot."""
TOO_LONG = {"demo", "perception-eval", "perception-sweep", "compare", "reproduce", "studio"}
"""Commands on the robot too long to run even small, or that serve until stopped (they have tests of
their own): parsed only."""
OUTPUTS = ("--out", "--json", "--video", "--trajectory")


def readme_commands() -> list[tuple[str, list[str]]]:
    """``(where, argv)`` of every ``lor-sim`` command line in README.md and the site's pages, in
    their order: the lines of their code blocks (comments and line continuations taken out, ``&&``
    chains split) and their inline code, the brackets of optional parts removed."""
    found = []
    for path in documents():
        for match in re.finditer(r"```\w*\n(.*?)```|`(lor-sim [^`]*)`|<code>(lor-sim [^<]*)</code>",
                                 path.read_text(), re.S):
            block, span, html = match.groups()
            if block is None:
                found.append((f"{where_is(path)}, inline code", span or html))
                continue
            for line in block.replace("\\\n", " ").splitlines():
                found += [(f"{where_is(path)}, code block", part) for part in re.split(r"&&|;", line)]
    commands = []
    for where, line in found:
        if not line.strip().startswith("lor-sim "):
            continue
        words = shlex.split(line.replace("[", " ").replace("]", " "), comments=True)
        if "COMMAND" not in words:  # `lor-sim COMMAND --help`
            commands.append((where, [PLACEHOLDERS.get(w, w) for w in words[1:]]))
    return commands


def command_of(argv: list[str]) -> str:
    """The command an argument list runs: ``"record-demo"``, ``"reproduce table1"``."""
    return " ".join(argv[:2]) if argv[0] in GROUPS else argv[0]


def is_a_name(argv: list[str]) -> bool:
    """``lor-sim watch`` in a sentence names a command; it is not a command line to run."""
    return " ".join(argv) in COMMANDS or " ".join(argv) in GROUPS


def test_every_command_line_in_the_readme_parses():
    commands = readme_commands()
    assert len(commands) > 40
    parser = build_parser()
    shown = set()
    for where, argv in commands:
        if not is_a_name(argv):
            parser.parse_args(argv)  # a CLIError says which option of which command does not parse
        shown.add(argv[0])
    assert shown == {name.split()[0] for name in COMMANDS}, "a command the README does not show"


INPUTS = ("--demo", "--policy", "--model", "--task", "--tasks", "--expert")
"""Options whose value names a file a command reads (``--expert policy:FILE``, ``--task FILE.npz``)."""
IMPLIED = {"reproduce all --world physics": {"renders/physics/model_K20_seed0.json"}}
"""Files a command writes without naming them (the robot's model, cached where the README says)."""
SHARED = {"export-minari": "--out"}
"""Outputs many commands write into by design (the Minari datasets root holds every dataset)."""


def _files_read(argv: list[str]) -> list[str]:
    reads = []
    for i, word in enumerate(argv):
        if word in INPUTS:
            for value in argv[i + 1:]:
                if value.startswith("--"):
                    break
                reads.append(value[len("policy:"):] if value.startswith("policy:") else value)
    command = command_of(argv)
    if any(o.positional for o in COMMANDS[command].options):
        reads.append(argv[len(command.split())])
    return [r for r in reads if Path(r).suffix in (".json", ".npz", ".mp4")]


def test_the_readmes_commands_run_top_to_bottom_in_one_folder_without_overwriting():
    """Followed in order in an empty folder, no command overwrites another's output, and every file a
    command reads was made by one before it (or by the README's Python, ``task.save("my_task.npz")``)."""
    text = documentation_text()
    made = set(re.findall(r"\.save\(\"([^\"]+)\"\)", text))
    writer, shown = {}, []
    for where, argv in readme_commands():
        line = " ".join(argv)
        if is_a_name(argv) or line in shown:
            continue
        shown.append(line)
        for path in _files_read(argv):
            assert path in made, f"{where}: lor-sim {line} reads {path}, which no command before it makes"
        command = command_of(argv)
        for i, word in enumerate(argv[:-1]):
            if word in OUTPUTS and SHARED.get(command) != word:
                path = argv[i + 1]
                assert path not in writer, f"lor-sim {line} overwrites {path}, written by lor-sim {writer[path]}"
                writer[path] = line
                made.add(path)
        made |= IMPLIED.get(line, set())


def robot_lines() -> list[tuple[str, list[str], bool]]:
    """``(where, argv, on_robot)`` of the README's command lines in order; a line runs on
    the robot if its command does, with ``--world physics``, or if it reads a file that a
    line on the robot wrote before it (``--demo seen.json``)."""
    lines, written = [], set()
    for where, argv in readme_commands():
        if is_a_name(argv):
            continue
        world = argv[argv.index("--world") + 1] if "--world" in argv else "symbolic"
        outputs = {argv[i + 1] for i, a in enumerate(argv[:-1]) if a in OUTPUTS}
        robot = command_of(argv) in ROBOT or world == "physics" or bool(written & (set(argv) - outputs))
        if robot:
            written |= outputs
        lines.append((where, argv, robot))
    return lines


def run_lines(lines, capsys, small=SMALL) -> list[str]:
    """Runs each command line once (the README shows some twice), smaller; the lines run."""
    ran = []
    for where, argv in lines:
        if " ".join(argv) in ran:
            continue
        command = command_of(argv)
        progress = ["--no-progress"] if any(o.name == "progress" for o in COMMANDS[command].options) else []
        code = main(argv + small.get(command, []) + progress)
        assert code == 0, f"{where}: lor-sim {' '.join(argv)}: {capsys.readouterr().err}"
        ran.append(" ".join(argv))
    return ran


def test_the_readmes_symbolic_commands_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    ran = run_lines([(where, argv) for where, argv, robot in robot_lines() if not robot and
                     command_of(argv) != "reproduce all"], capsys)
    assert {command_of(line.split()) for line in ran} == {
        "model", "record-demo", "learn", "compare", "sweep-alpha", "methods", "reproduce table1",
        "reproduce figures", "reproduce table2", "reproduce table3-sweep", "reproduce scaling", "task describe",
        "reproduce tasks", "reproduce combined"}
    assert "learn --method 4.2.2 --demo demo.json --model estimated --alpha 1" in ran  # reads record-demo's
    for written in ("model.json", "demo.json", "out.json", "t4_styles.json", "methods.json", "t1.json", "t2.json",
                    "sweep.json", "renders/table3_sweep/table3_sweep.png", "scaling.json", "model4.json",
                    "demo3.json", "renders/scaling/scaling.png", "lake.json", "lake_policy.json", "t1_taxi.json",
                    "taxi_model.json", "t4_lake.json",
                    "tasks.json", "renders/tasks/tasks.png", "demo_combo.json", "combo.json", "combo_mean.json",
                    "combo4.json", "combined.json", "renders/combined/combined.png"):
        assert (tmp_path / written).is_file(), written
    assert len(list((tmp_path / "renders" / "figures").glob("*.png"))) == 4


@pytest.mark.slow
@pytest.mark.render
def test_the_readmes_commands_on_the_robot_run(tmp_path, monkeypatch, capsys):
    for extra, modules in (("minari", ("h5py", "minari")), ("ray", ("ray",))):
        for module in modules:
            pytest.importorskip(module, reason=f'the README runs it with the "{extra}" extra: '
                                               f'pip install -e ".[{extra}]"')
    monkeypatch.chdir(tmp_path)
    lines = [(where, argv) for where, argv, robot in robot_lines()
             if robot and command_of(argv).split()[0] not in TOO_LONG]
    ran = run_lines(lines, capsys, ON_ROBOT)
    assert {line.split()[0] for line in ran} == {"record-demo", "watch", "learn", "estimate-model", "render",
                                                 "replay", "export-minari", "scene"}
    for written in ("truth.json", "demo.mp4", "seen.json", "seen_report.json", "robot_model.json", "d.json",
                    "d.npz", "learnt.json", "robot.mp4", "imitation.mp4", "replay.mp4", "datasets/lor_sim/recycling-optimal-v0", "scene4.xml", "d3.json",
                    "d3.npz", "m3.json", "datasets/lor_sim/recycling-3slots-v0"):
        assert (tmp_path / written).exists(), written
