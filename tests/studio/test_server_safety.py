"""The studio's server made safe by construction: a pause that holds what is queued, a shutdown that
is not lost, files read off the loop and served by range, no traceback from a tab that left, a
refused message cut short, and the page's messages the protocol's own."""

from __future__ import annotations

import json
import logging
import re
import urllib.error
import urllib.request
from pathlib import Path

import pytest
from websockets.sync.client import connect

from lor_sim.studio import protocol
from lor_sim.studio.client import StudioClient
from lor_sim.studio.protocol import Event, RequestType
from lor_sim.studio.files import RANGE_CHUNK, byte_range
from lor_sim.studio.server import LOGGED
from lor_sim.studio.session import StudioError, StudioSession

from tests.studio.test_server import running, until

STATIC = Path(__file__).resolve().parents[2] / "lor_sim" / "studio" / "static"


def test_the_page_sends_and_handles_only_the_protocols_messages():
    script = (STATIC / "studio.js").read_text()
    sent = set(re.findall(r"type:\s*\"([a-z_]+)\"", script))
    handled = set(re.findall(r"case\s+\"([a-z_]+)\"", script))
    assert sent and sent <= {t.value for t in RequestType}, sent - {t.value for t in RequestType}
    assert handled == {e.value for e in Event}  # every event the server sends has its case, and no other
    assert set(protocol.FIELDS) == {t.value for t in RequestType}


def test_the_server_sends_only_its_events():
    with pytest.raises(ValueError, match="not a message the server sends"):
        protocol.encode("primitve_done", x="(c, b)")
    assert json.loads(protocol.encode(Event.ROLE, role=protocol.Role.CONTROLLER)) == {"type": "role",
                                                                                      "role": "controller"}


def test_a_refused_value_is_shown_cut_short():
    with pytest.raises(protocol.ProtocolError) as refused:
        protocol.parse(json.dumps({"type": "x" * 10_000}), actions=(), states=(), kinds=(), methods=(), sources=())
    assert len(str(refused.value)) < 400 and "10002 characters" in str(refused.value)


@pytest.mark.parametrize("header, size, part", [
    (None, 100, None), ("bytes=0-9", 100, (0, 9)), ("bytes=90-", 100, (90, 99)), ("bytes=-10", 100, (90, 99)),
    ("bytes=0-1000", 100, (0, 99)), ("bytes=100-", 100, "unsatisfiable"), ("bytes=5-2", 100, "unsatisfiable"),
    ("bytes=0-1,5-6", 100, None), ("items=0-1", 100, None), ("bytes=x-1", 100, None),
    ("bytes=0-", 10 * RANGE_CHUNK, (0, RANGE_CHUNK - 1)),
])
def test_a_range_header_is_read_as_one_range_or_the_whole_file(header, size, part):
    assert byte_range(header, size) == part


@pytest.mark.parametrize("files", [False, True], ids=["by-the-page-server", "by-the-file-server"])
def test_a_file_is_served_whole_or_by_range_so_that_a_video_can_seek(tmp_path, files):
    saved = tmp_path / "saved"
    saved.mkdir()
    data = bytes(range(256)) * 40_000  # 10 MB: several pieces
    (saved / "film.mp4").write_bytes(data)
    (tmp_path / "secret.txt").write_text("no")
    with running(tmp_path, files=files) as (server, url, http):
        with urllib.request.urlopen(http + "/files/film.mp4") as whole:  # redirected to the file server
            assert whole.status == 200 and whole.headers["Accept-Ranges"] == "bytes" and whole.read() == data
            assert (whole.url != http + "/files/film.mp4") == files
        for path in ("/files/../secret.txt", "/files/%2e%2e/secret.txt", "/files/nothing.json"):
            with pytest.raises(urllib.error.HTTPError) as outside:
                urllib.request.urlopen(http + path)
            outside.value.close()  # an HTTPError holds the connection open until closed
            assert outside.value.code == 404, path
        request = urllib.request.Request(http + "/files/film.mp4", headers={"Range": "bytes=1000-1099"})
        with urllib.request.urlopen(request) as part:
            assert part.status == 206 and part.headers["Content-Range"] == f"bytes 1000-1099/{len(data)}"
            assert part.read() == data[1000:1100]
        request = urllib.request.Request(http + "/files/film.mp4", headers={"Range": f"bytes={len(data)}-"})
        with pytest.raises(urllib.error.HTTPError) as past:
            urllib.request.urlopen(request)
        past.value.close()
        assert past.value.code == 416 and past.value.headers["Content-Range"] == f"bytes */{len(data)}"


def test_a_tab_that_leaves_at_once_leaves_no_traceback_and_the_server_goes_on(tmp_path, caplog):
    caplog.set_level(logging.INFO)
    with running(tmp_path) as (server, url, _):
        for n in range(20):
            with connect(url) as tab:
                tab.send(json.dumps({"type": "x" * 5000, "n": n}))  # its refusal is sent to a tab that left
        with StudioClient(url) as client:
            assert client.status()["tabs"] >= 1
    assert not [r for r in caplog.records if r.levelno >= logging.ERROR], [r.getMessage() for r in caplog.records
                                                                           if r.levelno >= logging.ERROR]
    assert not any("never retrieved" in r.getMessage() for r in caplog.records)
    refused = [r.getMessage() for r in caplog.records if "refused a message" in r.getMessage()]
    assert refused and max(map(len, refused)) < LOGGED + 100


def test_a_pause_sent_while_the_imitation_waits_its_turn_holds_when_it_starts(tmp_path):
    with running(tmp_path) as (server, url, _), StudioClient(url) as client:
        client.new_game("(c, b)")
        client.act("GL")
        client.act("KR")
        client.learn("4.2.1")
        client.new_game("(c, b)")
        client.send("act", action="TL")  # runs for a while: the imitation waits behind it
        client.send("imitate", methods=["4.2.1"], start="(c, b)")
        client.send("pause")
        until(client, lambda m: m["type"] == "imitation_started")
        with pytest.raises(TimeoutError):
            until(client, lambda m: m["type"] == "imitation_step", timeout=2.0)  # the pause held
        assert client.status()["paused"] is True
        client.send("play")
        done = until(client, lambda m: m["type"] == "imitation_done")
        assert done["runs"][0]["cleared"]


def test_a_shutdown_just_before_an_imitation_is_kept_and_ending_one_is_not_a_shutdown(tmp_path):
    session = StudioSession(seed=0, out=tmp_path / "saved", speed=0)
    session.new_game("(c, b)")
    for action in ("GL", "KR"):
        session.act(action)
    session.learn("4.2.1")
    session.end_imitation()  # the end of an imitation that is over: the next one plays
    assert session.imitate(["4.2.1"], "(c, b)")["runs"][0]["cleared"]
    session.stop()
    with pytest.raises(StudioError, match="shutting down"):
        session.imitate(["4.2.1"], "(c, b)")
    session.close()
