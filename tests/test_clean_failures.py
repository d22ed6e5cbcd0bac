"""Every failure a clean one: an output folder that cannot be made is refused before any work, a
command that fails leaves no folder behind, a demonstration of another game is refused at the
player's boundary, and the API runs from a plain script (no ``__main__`` guard)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from lor_sim.cli import main
from lor_sim.io import OutputPathError, check_folder, output_folder

FOLDER_COMMANDS = [
    ["reproduce", "figures", "--seeds", "5"],
    ["reproduce", "all", "--seeds", "5"],
    ["reproduce", "table3-sweep", "--seeds", "1"],
    ["reproduce", "scaling", "--slots", "1"],
    ["reproduce", "tasks", "--tasks", "recycling"],
    ["reproduce", "combined", "--slots", "2"],
    ["demo", "--symbolic"],
    ["perception-eval", "--episodes", "1"],
    ["perception-sweep"],
    ["export-minari", "--dataset-id", "lor_sim/x-v0"],
]


def _refused(capsys, argv, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and needle in err[0], err


@pytest.mark.parametrize("argv", FOLDER_COMMANDS, ids=lambda a: " ".join(a[:2]))
def test_an_output_folder_that_is_a_file_or_below_one_is_refused_before_any_work(argv, tmp_path, capsys,
                                                                                 monkeypatch):
    monkeypatch.chdir(tmp_path)
    afile = tmp_path / "afile"
    afile.write_text("kept")
    _refused(capsys, argv + ["--out", "afile"], "afile: is a file, not a folder")
    _refused(capsys, argv + ["--out", "afile/sub"], "the folder cannot be made, afile is a file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"] and afile.read_text() == "kept"


def test_a_folder_below_one_that_cannot_be_written_is_refused(tmp_path, monkeypatch):
    """A read-only file system (or a folder without write permission) answers ``access`` with no."""
    real = os.access
    monkeypatch.setattr(os, "access", lambda path, mode: False if Path(path) == tmp_path else real(path, mode))
    with pytest.raises(OutputPathError, match="cannot be made, .* is not writable"):
        check_folder(tmp_path / "figs")
    with pytest.raises(OutputPathError, match="the folder is not writable"):
        check_folder(tmp_path)


def test_a_command_that_fails_leaves_no_folder_it_made(tmp_path):
    with pytest.raises(RuntimeError):
        with output_folder(tmp_path / "a" / "b") as folder:
            assert folder.is_dir()
            raise RuntimeError("failed before writing")
    assert not (tmp_path / "a").exists()
    with pytest.raises(RuntimeError):
        with output_folder(tmp_path / "kept") as folder:
            (folder / "result.json").write_text("{}")
            raise RuntimeError("failed after writing")
    assert (tmp_path / "kept" / "result.json").exists()  # what was written stays


def test_a_failed_command_leaves_no_out_folder(tmp_path, capsys):
    out = tmp_path / "new" / "figs"
    _refused(capsys, ["reproduce", "scaling", "--slots", "9", "--out", str(out)], "slots")
    assert not (tmp_path / "new").exists()


def test_render_refuses_a_demonstration_or_policy_of_another_table(tmp_path, capsys):
    demo, policy, video = tmp_path / "d3.json", tmp_path / "p3.json", tmp_path / "r3.mp4"
    assert main(["record-demo", "--slots", "3", "--out", str(demo)]) == 0
    assert main(["learn", "--method", "4.2.1", "--demo", str(demo), "--json", str(policy)]) == 0
    capsys.readouterr()
    _refused(capsys, ["render", "--method", "4.2.1", "--demo", str(demo), "--games", "1", "--out", str(video)],
             "the demonstration is of the game of 3 slots")
    _refused(capsys, ["render", "--policy", str(policy), "--games", "1", "--out", str(video)],
             "the policy is of the game of 3 slots")
    assert not video.exists()


def test_a_picture_given_as_a_demonstration_is_named_as_not_json(tmp_path, capsys):
    picture = tmp_path / "pic.png"
    picture.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)))
    _refused(capsys, ["learn", "--method", "4.1.1", "--demo", str(picture)], "pic.png: not a JSON file")


def test_a_file_that_is_not_a_video_is_one_line_with_nothing_from_ffmpeg(tmp_path):
    fake, out = tmp_path / "fake.mp4", tmp_path / "seen.json"
    fake.write_text("not a video")
    run = subprocess.run([sys.executable, "-m", "lor_sim.cli", "watch", str(fake), "--out", str(out)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and run.stderr.strip().splitlines() == [
        f"error: {fake}: not a video (OpenCV's FFmpeg reader cannot open it)"]
    assert not out.exists()


def test_the_api_runs_from_a_plain_script_without_a_main_guard(tmp_path):
    """Spawned workers run the parent's ``__main__`` again; the script must run once, not once per worker."""
    script = tmp_path / "script.py"
    script.write_text(
        "import lor_sim\n"
        "print('the script ran', flush=True)\n"
        "report = lor_sim.reproduce_combined(slots=[2], runs=2, seeds=1, workers=2, out='out', json='c.json',\n"
        "                                    progress=False)\n"
        "print('done', report['worlds'][0]['world'])\n")
    run = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.splitlines() == ["the script ran", "done slots=2"]
    assert json.loads((tmp_path / "c.json").read_text())["runs"] == 2


@pytest.mark.slow
def test_ctrl_c_while_workers_run_stops_them_all_and_resume_finishes_the_same(tmp_path):
    """SIGINT to the whole process group (the terminal's Ctrl-C) once the first units are in the
    checkpoint: exit 130, one line, no process of the group left, no result written; ``--resume``
    then gives the uninterrupted result.  (``scripts/soak.py --interrupts`` tries more moments.)"""
    import signal
    import time

    from lor_sim.experiments.tables.combined import combined_study

    out, result = tmp_path / "out", tmp_path / "r.json"
    argv = [sys.executable, "-m", "lor_sim.cli", "reproduce", "combined", "--slots", "2", "3", "--runs", "3",
            "--seeds", "2", "--workers", "2", "--out", str(out), "--json", str(result), "--no-progress"]
    process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    checkpoint = out / "combined.partial.json"
    deadline = time.monotonic() + 120
    while not checkpoint.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert process.poll() is None, "the run ended before it could be interrupted"
    os.killpg(process.pid, signal.SIGINT)
    _, err = process.communicate(timeout=60)
    time.sleep(3)
    left = subprocess.run(["pgrep", "-g", str(process.pid)], capture_output=True, text=True).stdout.split()
    assert process.returncode == 130 and err.strip().splitlines() == ["error: interrupted"], err[-2000:]
    assert left == [] and not result.exists() and checkpoint.exists()
    assert subprocess.run(argv + ["--resume"], capture_output=True, text=True, timeout=300).returncode == 0
    fresh = combined_study(slots=[2, 3], runs=3, seeds=2, workers=1, progress=False)
    assert json.loads(result.read_text())["worlds"] == json.loads(json.dumps(fresh["worlds"]))


def _sleeping_unit(key: str) -> str:
    """A unit that outlasts the test unless its worker is stopped (the workers import it from here)."""
    import time

    time.sleep(60)
    return key


def test_ctrl_c_reaches_the_parent_only_and_stops_busy_and_idle_workers_at_once(tmp_path):
    """The executor's own guarantee, whatever the units: SIGINT to the group, workers asleep in their
    units (two) and waiting for one (none idle here, the queue holds more): the parent stops within
    seconds, not when the units end, and no worker prints a traceback."""
    import signal
    import time

    repo = Path(__file__).resolve().parents[1]
    script = tmp_path / "pool.py"
    script.write_text(
        "import sys\n"
        f"sys.path.insert(0, {str(repo)!r})\n"
        "from lor_sim.experiments.core import executors\n"
        "from tests.test_clean_failures import _sleeping_unit\n"
        "try:\n"
        "    for key, value in executors.run('local', _sleeping_unit, list('abcdef'), workers=2):\n"
        "        print(key, flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(130)\n")
    process = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, start_new_session=True)
    time.sleep(3)  # the workers started and sleep in their units
    assert process.poll() is None
    sent = time.monotonic()
    os.killpg(process.pid, signal.SIGINT)
    out, err = process.communicate(timeout=30)
    took = time.monotonic() - sent
    time.sleep(2)
    left = subprocess.run(["pgrep", "-g", str(process.pid)], capture_output=True, text=True).stdout.split()
    assert process.returncode == 130 and out.splitlines() == ["interrupted"] and err == "", err[-2000:]
    assert took < 15 and left == []
