#!/usr/bin/env python3
"""``lor-sim studio`` as a person uses it, in headless Chromium (the ``browser`` extra and the
system's Chromium): how soon the page is ready, how soon a primitive starts after its key,
the frames per second the page shows while the robot moves, and whether the physics keeps to
the wall clock while it does; then the same while another client downloads a 50 MB video from
``/files`` over and over (the files are read off the server's event loop: the view and the keys
should not notice).

    python scripts/bench_studio.py [--quick] [--json PATH]

Baselines, measured in the same run: a process that imports lor_sim and answers a command
(``lor-sim methods``) for the start-up; the 20 ms control step for the key latency; the
stream's nominal rate for the frames shown; the same primitives run unpaced
(``StudioSession(speed=0)``) for the physics' headroom.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

START = "(B, c)"
DOWNLOAD_MB = 50


def _downloading(url: str, stop: threading.Event, done: list) -> None:
    """Downloads ``url`` whole, again and again, until ``stop``; the bytes read go to ``done``."""
    while not stop.is_set():
        with urllib.request.urlopen(url) as response:
            while chunk := response.read(1 << 20):
                done.append(len(chunk))


def _command() -> list[str]:
    import shutil

    found = shutil.which("lor-sim")
    return [found] if found else [sys.executable, "-m", "lor_sim.cli"]


def _unpaced(actions: list[str]) -> float:
    from lor_sim.studio.session import StudioSession

    session = StudioSession(seed=0, out=tempfile.mkdtemp(), speed=0)
    session.new_game(START)
    t0 = time.perf_counter()
    for action in actions:
        session.act(action)
    return time.perf_counter() - t0


def run(quick: bool = False) -> dict:
    from lor_sim.studio.browser import browser_missing, chromium, frame_rate, free_port_pair

    reason = browser_missing()
    if reason is not None:
        return {"skipped": reason}
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select, WebDriverWait

    from lor_sim.game.spec import PAPER_GAME as game
    from lor_sim.lor.experts import optimal_policy
    from lor_sim.studio.view import STREAM_FPS

    primitives = 4 if quick else 10
    t0 = time.perf_counter()
    subprocess.run(_command() + ["methods"], capture_output=True, check=True)
    baseline_start = time.perf_counter() - t0

    out = Path(tempfile.mkdtemp())
    (out / "big.mp4").write_bytes(os.urandom(DOWNLOAD_MB * 1024 * 1024))
    port = free_port_pair()
    driver = chromium()
    t0 = time.perf_counter()
    server = subprocess.Popen(_command() + ["studio", "--port", str(port), "--out", str(out)],
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        server.stdout.readline()
        listening = time.perf_counter() - t0
        driver.get(f"http://127.0.0.1:{port}/")
        WebDriverWait(driver, 60, 0.02).until(lambda d: d.execute_script(
            "return window.studio.welcome !== null && (window.studio.framesShown || 0) > 0"))
        ready = time.perf_counter() - t0
        Select(driver.find_element(By.ID, "start")).select_by_value(START)
        driver.find_element(By.ID, "new-game").click()
        WebDriverWait(driver, 60).until(lambda d: d.find_element(By.ID, "state").text == START)
        policy, state, fps, actions = optimal_policy(), START, [], []
        body = driver.find_element(By.TAG_NAME, "body")
        stop, downloaded, download = threading.Event(), [], None
        for i in range(2 * primitives):
            if i == primitives:  # the second half: another client downloads the big file meanwhile
                download = threading.Thread(target=_downloading, daemon=True,
                                            args=(f"http://127.0.0.1:{port}/files/big.mp4", stop, downloaded))
                download.start()
                t_download = time.perf_counter()  # noqa: F841 - read after the loop
            action = game.actions[int(policy[game.state_index(state)])]
            actions.append(action)
            body.send_keys(str(game.actions.index(action) + 1))
            time.sleep(0.2)
            fps.append(frame_rate(driver, 1.0))
            WebDriverWait(driver, 60, 0.05).until(lambda d: len(d.find_elements(
                By.CSS_SELECTOR, "#demo-table tbody tr:not(.game)")) == i + 1 and d.execute_script(
                "return window.studio.status.running") is None)
            state = driver.find_element(By.ID, "state").text
        download_s = time.perf_counter() - t_download
        stop.set()
        latencies = driver.execute_script("return window.studio.latencies")
        pace = driver.execute_script("return window.studio.status.pace")
    finally:
        driver.quit()
        server.terminate()
        server.wait(30)
    unpaced = _unpaced(actions)
    quiet, busy = latencies[:primitives], latencies[primitives:]
    idle = [entry["ms"] for entry in quiet if entry["idle"]]
    idle_busy = [entry["ms"] for entry in busy if entry["idle"]]
    fps, fps_busy = fps[:primitives], fps[primitives:]
    return {
        "primitives": primitives, "start_state": START, "actions": actions,
        "listening_s": listening, "page_ready_s": ready, "baseline_command_s": baseline_start,
        "ready_vs_command": ready / baseline_start,
        "key_to_start_ms_median": statistics.median(idle) if idle else None,
        "key_to_start_ms_max": max(idle) if idle else None,
        "key_to_start_server_ms_median": statistics.median(e["server_ms"] for e in latencies) if latencies else None,
        "view_fps_median": statistics.median(fps), "view_fps_min": min(fps), "stream_fps_nominal": STREAM_FPS,
        "view_vs_nominal": statistics.median(fps) / STREAM_FPS,
        "real_time_factor": pace["real_time_factor"], "late_steps": pace["late_steps"],
        "control_steps": pace["control_steps"], "worst_lag_s": pace["worst_lag_s"], "sim_s": pace["sim_s"],
        "unpaced_s": unpaced, "headroom": pace["sim_s"] / unpaced,
        "download": {"file_mb": DOWNLOAD_MB, "mb_per_s": sum(downloaded) / 2 ** 20 / download_s,
                     "downloaded_mb": sum(downloaded) / 2 ** 20,
                     "view_fps_median": statistics.median(fps_busy), "view_fps_min": min(fps_busy),
                     "key_to_start_ms_median": statistics.median(idle_busy) if idle_busy else None,
                     "key_to_start_ms_max": max(idle_busy) if idle_busy else None,
                     "view_fps_vs_quiet": statistics.median(fps_busy) / statistics.median(fps)},
    }


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args(argv)
    from lor_sim.render.backend import select_gl_backend

    select_gl_backend()
    result = run(args.quick)
    print(json.dumps(result, indent=2))
    if args.json:
        from lor_sim.io import atomic_write_json

        atomic_write_json(args.json, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
