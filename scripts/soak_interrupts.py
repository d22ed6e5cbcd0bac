"""Ctrl-C at several moments of commands that spread their work over processes (``soak.py --interrupts``).

Each command runs in a process group of its own, as a shell runs a foreground job; SIGINT goes to
the whole group, as the terminal's Ctrl-C does, ``after`` seconds after its first worker processes
appear (0: as soon as they do, while they start).  Measured per run: the exit status (130 wanted),
the lines on stderr (one, ``error: interrupted``, wanted), tracebacks, a hang (no exit within
``--hang-after`` seconds), processes of the group still alive 3 s after the exit, and what the
output folder holds besides checkpoints (``*.partial.json``, kept for ``--resume``).  Then the
same command with ``--resume`` must finish.
"""

from __future__ import annotations

import json
import os
import shlex
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

COMMANDS = (
    "reproduce all --world physics --physics-seeds 2 --seeds 100",
    "reproduce combined --slots 2 3",
)
MOMENTS = (0.5, 2.0, 10.0)


def _group(pid: int) -> list[int]:
    out = subprocess.run(["pgrep", "-g", str(pid)], capture_output=True, text=True).stdout.split()
    return [int(p) for p in out if int(p) != pid]


def _workers(pid: int) -> list[int]:
    found = []
    for child in _group(pid):
        try:
            cmdline = Path(f"/proc/{child}/cmdline").read_text()
        except OSError:
            continue
        if "multiprocessing" in cmdline:
            found.append(child)
    return found


def interrupt(command: str, after: float, folder: Path, hang_after: float = 60.0) -> dict:
    """One run of ``lor-sim COMMAND --out FOLDER`` interrupted ``after`` s after its workers appear."""
    argv = [sys.executable, "-m", "lor_sim.cli", *shlex.split(command), "--out", str(folder), "--no-progress"]
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                               start_new_session=True)
    t0 = time.perf_counter()
    while process.poll() is None and not _workers(process.pid) and time.perf_counter() - t0 < 600:
        time.sleep(0.05)
    started = time.perf_counter() - t0
    time.sleep(after)
    sent = time.perf_counter()
    finished_first = process.poll() is not None
    if not finished_first:
        os.killpg(process.pid, signal.SIGINT)
    try:
        _, err = process.communicate(timeout=hang_after)
        hang = False
    except subprocess.TimeoutExpired:
        hang = True
        os.killpg(process.pid, signal.SIGKILL)
        _, err = process.communicate()
    exited = time.perf_counter() - sent
    time.sleep(3.0)
    left = _group(process.pid)
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    lines = err.strip().splitlines()
    outputs = sorted(str(p.relative_to(folder)) for p in folder.rglob("*")
                     if p.is_file() and not p.name.endswith(".partial.json")) if folder.exists() else []
    return {"command": command, "after_s": after, "workers_at_s": round(started, 2),
            "finished_before_the_interrupt": finished_first, "exit": process.returncode,
            "exit_s": round(exited, 2), "hang": hang, "stderr_lines": len(lines),
            "tracebacks": sum("Traceback" in line for line in lines), "orphans": len(left),
            "outputs": outputs, "clean": (not hang and process.returncode == 130 and lines == ["error: interrupted"]
                                          and not left) or finished_first}


def resume(command: str, folder: Path) -> bool:
    argv = [sys.executable, "-m", "lor_sim.cli", *shlex.split(command), "--out", str(folder), "--no-progress",
            "--resume"]
    return subprocess.run(argv, capture_output=True, text=True).returncode == 0


def soak_interrupts(commands=COMMANDS, moments=MOMENTS, json_path: str | None = None) -> int:
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for c, command in enumerate(commands):
            for m, after in enumerate(moments):
                folder = Path(tmp) / f"run{c}_{m}"
                result = interrupt(command, after, folder)
                if m == len(moments) - 1:
                    result["resumed"] = resume(command, folder)
                    result["clean"] = result["clean"] and result["resumed"]
                runs.append(result)
                print(f"{command} | SIGINT {after:g} s after the workers (at {result['workers_at_s']} s): exit "
                      f"{result['exit']} in {result['exit_s']} s, {result['stderr_lines']} stderr line(s), "
                      f"{result['tracebacks']} tracebacks, {result['orphans']} orphans, hang {result['hang']}"
                      + (f", resumed {result['resumed']}" if "resumed" in result else "")
                      + ("" if result["clean"] else "  <-- NOT CLEAN"), flush=True)
    bad = [r for r in runs if not r["clean"]]
    print(f"{len(runs) - len(bad)} of {len(runs)} interrupts clean")
    if json_path:
        Path(json_path).write_text(json.dumps({"runs": runs}, indent=1) + "\n")
    return 1 if bad else 0
