"""The studio's server driven by a script with the page's messages: roles, the queue, refusals,
a tab that leaves mid-primitive, the files it serves, a port in use, the view's copy."""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import socket
import subprocess
import sys
import threading
import urllib.error
import urllib.request

import pytest

from lor_sim.lor.demonstration import load_demonstration
from lor_sim.studio.client import StudioClient, StudioRequestError
from lor_sim.studio.server import MAX_QUEUED, StudioServer
from lor_sim.studio.session import StudioSession


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextlib.contextmanager
def running(tmp_path, speed: float = 2.0, results=None, files: bool = False):
    """A studio server on a free port (with ``files``, its file server beside it, as ``lor-sim studio``
    starts them)."""
    from lor_sim.studio.files import FileServer

    session = StudioSession(seed=0, out=tmp_path / "saved", speed=speed)
    port = free_port()
    file_server = FileServer(session.out, "127.0.0.1", 0).start() if files else None
    server = StudioServer(session, "127.0.0.1", port, results=results,
                          files_port=None if file_server is None else file_server.port)
    ready = threading.Event()
    thread = threading.Thread(target=lambda: asyncio.run(server.serve(ready.set)), daemon=True)
    thread.start()
    assert ready.wait(30)
    try:
        yield server, f"ws://127.0.0.1:{port}/ws", f"http://127.0.0.1:{port}"
    finally:
        server.shutdown()
        thread.join(30)
        if file_server is not None:
            file_server.close()


def until(client, predicate, timeout=60.0):
    """The first message ``predicate`` accepts."""
    import time

    end = time.monotonic() + timeout
    while True:
        message = client.receive(max(0.01, end - time.monotonic()))
        if predicate(message):
            return message


def test_one_tab_controls_the_others_watch_and_take_over_when_it_leaves(tmp_path):
    with running(tmp_path) as (server, url, _):
        first, second = StudioClient(url), StudioClient(url)
        assert (first.role, second.role) == ("controller", "watcher")
        assert second.welcome["actions"] == ["TL", "TR", "KL", "KR", "GL", "GR"]
        with pytest.raises(StudioRequestError, match=f"tab {first.tab} controls the robot; this tab watches"):
            second.act("GL")
        first.new_game("(c, b)")
        first.act("GL")
        seen = until(second, lambda m: m["type"] == "primitive_done")  # the watcher sees the controller's robot
        assert (seen["x"], seen["a"], seen["y"]) == ("(c, b)", "GL", "(0, b)")
        first.close()
        until(second, lambda m: m["type"] == "role")
        assert second.role == "controller"
        assert second.act("KR")["y"] == "(0, 0)"
        second.close()


def test_malformed_messages_are_refused_with_a_log_line_and_the_server_goes_on(tmp_path, caplog):
    caplog.set_level(logging.INFO, logger="lor_sim.studio")
    with running(tmp_path) as (server, url, _), StudioClient(url) as client:
        for text in ("{oops", json.dumps({"type": "act", "action": "JUMP"}), json.dumps([1]),
                     json.dumps({"type": "learn", "method": "4.2.2", "alpha": 1e9})):
            client.connection.send(text)
            refused = until(client, lambda m: m["type"] == "refused")
            assert refused["reason"]
        client.connection.send(b"\x00binary")
        assert "binary" in until(client, lambda m: m["type"] == "refused")["reason"]
        client.new_game("(0, b)")
        assert client.act("KR")["y"] == "(0, 0)"
    lines = [r.getMessage() for r in caplog.records if "refused a message" in r.getMessage()]
    assert len(lines) == 5 and "not JSON" in lines[0] and "'JUMP'" in lines[1]


def test_keys_pressed_during_a_primitive_are_queued_never_interleaved(tmp_path):
    with running(tmp_path) as (server, url, _), StudioClient(url) as client:
        client.new_game("(c, b)")
        for action in ("GL", "KR", "TL"):
            client.send("act", action=action)
        events = []
        while sum(m["type"] == "primitive_done" for m in events) < 3:
            events.append(client.receive(60))
        queued = [m for m in events if m["type"] == "queued"]
        assert [m["action"] for m in queued] == ["GL", "KR", "TL"]
        motion = [(m["type"], m.get("action") or m.get("a")) for m in events
                  if m["type"] in ("primitive_started", "primitive_done")]
        assert motion == [("primitive_started", "GL"), ("primitive_done", "GL"), ("primitive_started", "KR"),
                          ("primitive_done", "KR"), ("primitive_started", "TL"), ("primitive_done", "TL")]
        steps = client.status()["demonstration"]
        assert [s["x"] for s in steps[1:]] == [s["y"] for s in steps[:-1]]  # one chain: nothing interleaved


def test_a_full_queue_is_refused_visibly(tmp_path):
    with running(tmp_path) as (server, url, _), StudioClient(url) as client:
        client.new_game("(B, B)")
        for _ in range(MAX_QUEUED + 3):
            client.send("act", action="TR")
        answers = [until(client, lambda m: m["type"] in ("queued", "refused")) for _ in range(MAX_QUEUED + 3)]
        refused = [m for m in answers if m["type"] == "refused"]
        assert refused and all("waiting already" in m["reason"] for m in refused)
        assert sum(m["type"] == "queued" for m in answers) <= MAX_QUEUED + 1


def test_a_tab_that_leaves_mid_primitive_leaves_the_demonstration_whole(tmp_path):
    from lor_sim.experiments.episodes.replay import replay

    with running(tmp_path, speed=1.0) as (server, url, _):
        leaving = StudioClient(url)
        leaving.new_game("(c, b)")
        leaving.send("act", action="GL")
        until(leaving, lambda m: m["type"] == "primitive_started")
        leaving.close()  # the browser is gone while the arm moves
        with StudioClient(url) as staying:
            status = until(staying, lambda m: m["type"] == "status" and not m["running"] and m["demonstration"])
            assert [(s["x"], s["a"], s["y"]) for s in status["demonstration"]] == [("(c, b)", "GL", "(0, b)")]
            saved = staying.save("transitions", name="after-leaving")
    demo = load_demonstration(saved["files"]["demonstration"])
    assert len(demo) == 1
    assert replay(saved["files"]["recording"]).states == ["(0, b)"]


def test_the_page_its_files_and_nothing_outside_them_are_served(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    (results / "index.html").write_text("<!doctype html><title>results</title>")
    (tmp_path / "secret.txt").write_text("no")
    with running(tmp_path, results=results) as (server, url, http):
        page = urllib.request.urlopen(http + "/").read().decode()
        assert "<title>lor_sim studio</title>" in page and "/static/studio.js" in page
        with urllib.request.urlopen(http + "/static/studio.js") as script:
            assert "javascript" in script.headers["Content-Type"] and b"new WebSocket" in script.read()
        assert "<title>results</title>" in urllib.request.urlopen(http + "/results/").read().decode()
        with StudioClient(url) as client:
            assert client.welcome["results"] is True
        for path in ("/files/../secret.txt", "/files/%2e%2e/secret.txt", "/static/../../secret.txt", "/nothing",
                     "/results/../secret.txt"):
            with pytest.raises(urllib.error.HTTPError) as caught:
                urllib.request.urlopen(http + path)
            caught.value.close()  # an HTTPError holds the connection open until closed
            assert caught.value.code == 404, path


def test_a_port_in_use_is_one_error_line(tmp_path):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        done = subprocess.run([sys.executable, "-m", "lor_sim.cli", "studio", "--port", str(port), "--out",
                               str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert done.returncode != 0
    assert done.stderr.strip().splitlines()[-1].startswith(f"error: port {port} on 127.0.0.1 is in use")
    assert len([line for line in done.stderr.splitlines() if line.startswith("error:")]) == 1
    assert list(tmp_path.iterdir()) == []


def test_the_live_view_serves_the_robot_and_only_a_copy_of_the_physics_reaches_it():
    import numpy as np

    from lor_sim.studio.view import LiveView
    from lor_sim.sim.scene import RecyclingScene

    scene = RecyclingScene(seed=0)
    world = scene.world
    view = LiveView(world.model, free_port())
    try:
        page = urllib.request.urlopen(f"http://127.0.0.1:{view.port}/", timeout=10).read()
        assert b"<html" in page.lower()
        before = world.get_state().copy()
        view.data.qpos[:] += 0.5  # what a browser's drag or reset would do to the view
        view.model.opt.gravity[:] = 0.0
        view.push(world.model, world.data, force=True)
        assert np.array_equal(world.get_state(), before)
        assert world.model.opt.gravity[2] < 0
        assert np.allclose(view.data.qpos, world.data.qpos)
    finally:
        view.close()


def test_an_imitation_in_step_mode_waits_for_each_step_then_plays_on(tmp_path):
    with running(tmp_path) as (server, url, _), StudioClient(url) as client:
        client.new_game("(c, b)")
        client.act("GL")
        client.act("KR")
        client.learn("4.2.1")
        client.send("step")
        assert "not imitating" in until(client, lambda m: m["type"] == "refused")["reason"]
        client.send("imitate", methods=["4.2.1"], start="(c, b)", mode="step")
        until(client, lambda m: m["type"] == "imitation_started")
        with pytest.raises(TimeoutError):
            until(client, lambda m: m["type"] == "imitation_step", timeout=2.0)  # paused: nothing moves
        client.send("act", action="TL")
        assert "imitating" in until(client, lambda m: m["type"] == "refused")["reason"]
        client.send("step")
        first = until(client, lambda m: m["type"] == "imitation_step")
        assert (first["x"], first["a"], first["index"]) == ("(c, b)", "GL", 1)
        with pytest.raises(TimeoutError):
            until(client, lambda m: m["type"] == "imitation_step", timeout=2.0)
        client.send("play")
        done = until(client, lambda m: m["type"] == "imitation_done")
        assert [s["a"] for s in done["runs"][0]["steps"]] == ["GL", "KR"] and done["runs"][0]["cleared"]


def test_a_script_lists_opens_and_replays_a_demonstration_and_the_watched_frames_are_served(tmp_path):
    with running(tmp_path, speed=0) as (server, url, http):
        with StudioClient(url) as client:
            client.new_game("(c, b)")
            client.act("GL")
            client.act("KR")
            client.save("transitions", name="two")
            assert [f["name"] for f in client.files()] == ["two.json"]
            with pytest.raises(StudioRequestError, match="must be a file name ending .json"):
                client.open("../two.json")
            opened = client.open("two.json")
            assert (opened["steps"], opened["replayable"]) == (2, True)
            done = client.replay()
            assert done["reproduced"] == done["primitives"] == 2
            assert client.camera("side")["camera"] == "side"
            with pytest.raises(urllib.error.HTTPError) as caught:
                urllib.request.urlopen(http + "/watch/0.jpg")  # nothing watched yet
            caught.value.close()  # an HTTPError holds the connection open until closed
            assert caught.value.code == 404
            server.session.watch_frames = [b"\xff\xd8jpeg"]
            with urllib.request.urlopen(http + "/watch/0.jpg") as frame:
                assert frame.headers["Content-Type"] == "image/jpeg" and frame.read() == b"\xff\xd8jpeg"
