"""The studio soaked (``soak.py --studio``): primitives from two tabs and a script, fuzz between them.

``lor-sim studio`` runs as a user starts it, in a process of its own (its camera stream on, the
physics as fast as it goes: ``--speed 1000``).  Three actors -- two that play the page's part and one the
script's (:class:`~lor_sim.studio.client.StudioClient` all three; the protocol is the page's) --
take turns at the robot: the one in control presses up to eight keys at once (queued behind the
running primitive), waits for them, now and then undoes the last, and after every ``--batch``
primitives saves the demonstration and clears it; then it leaves, the next tab takes over (as a
tab that closes hands over), and it comes back as a new tab.  Meanwhile a fuzzer, a tab that only
watches, sends malformed messages (random bytes as binary frames, text that is not JSON, JSON that
is not an object, unknown types and fields, fields of the wrong type, NaN, strings of up to
40 000 characters -- over the message limit the server closes its connection and it comes back --,
requests a watcher may not send) and reads what comes back.

Measured: server errors (``error`` events, and tracebacks, ``Task exception`` or ``ERROR`` lines
in the server's log), primitives lost (a key with no ``primitive_done``) or interleaved (a
primitive started before the one before it was done, or done out of order), the saved files
(each demonstration holds exactly the keys its actor pressed, less the ones undone, and its
recording replays every primitive to the state recorded), refusals (every fuzzed message is
refused, or closes its connection over the size limit), the server's resident memory after each
save (its floor's rise, in MB per 1000 primitives, after a warm-up of a fifth of the batches:
below :data:`MAX_SLOPE_MB`) and whether the server is still up.  At ``--speed 1000`` the camera stream draws one
frame per primitive (a frame due while the physics is ahead of the wall clock is skipped).
"""

from __future__ import annotations

import json
import random
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

KEYS_AT_ONCE = 8
MAX_SLOPE_MB = 5.0
"""MB per 1000 primitives the memory's floor may rise (a recording kept after each save of 50 would
add some 300 MB per 1000)."""


def _rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def fuzzed(rng: random.Random) -> str | bytes:
    """One malformed message (or a request a watching tab may not send), as a careless script might send:
    each is refused, or, over the size limit, closes the connection."""
    kinds = ("new_game", "act", "save", "learn", "imitate", "step", "play", "pause", "watch", "undo", "clear",
             "open", "replay", "camera")
    choice = rng.randrange(12)
    if choice == 0:
        return bytes(rng.getrandbits(8) for _ in range(rng.randrange(1, 200)))
    if choice == 1:
        return "".join(chr(rng.randrange(32, 0x2FFF)) for _ in range(rng.randrange(1, 80)))
    if choice == 2:
        return json.dumps(rng.choice([[1, 2], 3, "act", None, True, [{"type": "act"}]]))
    if choice == 3:
        return json.dumps({"type": "".join(rng.choice("abcxyz_") for _ in range(rng.randrange(1, 30)))})
    if choice == 4:
        return json.dumps({"type": rng.choice(kinds), "surprise": rng.random()})
    if choice == 5:
        return json.dumps({"type": "act", "action": rng.choice([3, None, [], {}, "KX", "gl", ""])})
    if choice == 6:
        return '{"type": "learn", "method": "4.2.2", "alpha": NaN}'
    if choice == 7:
        return json.dumps({"type": rng.choice(kinds), "state": "x" * rng.randrange(1, 40_000)})  # a third over
    if choice == 8:
        return json.dumps({"type": "open", "name": rng.choice(["../x.json", "/etc/passwd", "a/b.json", "x" * 300])})
    if choice == 9:
        return json.dumps({"type": rng.choice(kinds), "action": "GL", "kind": "transitions", "method": "4.2.1",
                           "name": "fuzz", "camera": "top", "mode": "step"})  # a watcher's control request
    if choice == 10:
        return json.dumps({"type": "camera", "camera": rng.choice(["ceiling", 7, None])})
    return "[" * rng.randrange(1, 5000) + "]" * rng.randrange(0, 5000)  # nested too deep, or not closed


class Fuzzer(threading.Thread):
    """A watching tab that sends ``count`` fuzzed messages and counts the refusals; each connection's
    answers are all in before it closes (an oversized message, which the server answers by closing,
    waits for them too), so that every message is accounted for."""

    def __init__(self, url: str, count: int, seed: int):
        super().__init__(daemon=True)
        self.url, self.count, self.rng = url, count, random.Random(seed)
        self.sent = self.refused = self.closed_by_limit = self.controlled = self.unanswered = 0
        self.stop = threading.Event()
        self.connected = threading.Event()
        self.lock = threading.Lock()
        self._connection, self._pending = None, 0
        self.when_controlled: list[dict] = []
        self._answered = threading.Condition()

    def reconnect(self) -> None:
        """Comes back as a new tab (so that it is always the last in line to take control)."""
        with self.lock:
            self._close()
            self._connect()

    def _connect(self) -> None:
        from websockets.sync.client import connect

        self._connection = connect(self.url, max_size=2 ** 23).__enter__()
        self._reader = threading.Thread(target=self._read, args=(self._connection,), daemon=True)
        self._reader.start()
        self.connected.set()

    def _settle(self, timeout: float = 10.0) -> None:
        with self._answered:
            self._answered.wait_for(lambda: self._pending <= 0, timeout)
            self.unanswered += max(0, self._pending)
            self._pending = 0

    def _close(self) -> None:
        if self._connection is not None:
            self._settle()
            self._connection.close()
            self._connection = None

    def _read(self, connection) -> None:
        from websockets.exceptions import ConnectionClosed

        try:
            for data in connection:
                if isinstance(data, bytes):
                    continue
                message = json.loads(data)
                if message["type"] == "refused":
                    with self._answered:
                        self.refused += 1
                        self._pending -= 1
                        self._answered.notify_all()
                elif message["type"] == "role" and message.get("role") == "controller":
                    # handed the robot when the controlling tab left (the server's rule: the lowest
                    # tab takes over); reported, not a fault: the actors' primitives are checked
                    self.controlled += 1
                    self.when_controlled.append({"sent": self.sent, "tab": message.get("tab")})
        except ConnectionClosed:
            pass

    def run(self) -> None:
        from websockets.exceptions import ConnectionClosed

        from lor_sim.studio.protocol import MAX_MESSAGE_BYTES

        with self.lock:
            self._connect()
        while self.sent < self.count and not self.stop.is_set():
            message = fuzzed(self.rng)
            over = len(message if isinstance(message, bytes) else message.encode()) > MAX_MESSAGE_BYTES
            with self.lock:
                try:
                    if over:
                        self._settle()
                    with self._answered:
                        self._pending += not over
                    self._connection.send(message)
                    if over:  # the server closes the connection: wait for it, then come back
                        self._reader.join(timeout=10)
                except (ConnectionClosed, OSError, TimeoutError):
                    pass
                self.sent += 1
                if over:
                    self.closed_by_limit += 1
                    self._connection = None
                    self._connect()
            time.sleep(0.002)
        with self.lock:
            self._close()


class _Actor:
    """A tab or the script: a :class:`StudioClient` that, while it waits for its turn, reads what the
    server sends (as a browser tab does; one that did not would stop answering the keep-alive pings)."""

    def __init__(self, url: str):
        from lor_sim.studio.client import StudioClient

        self.client = StudioClient(url, timeout=60)
        self._idle = threading.Event()
        self._thread = None
        self.lost: str | None = None
        self.idle()

    def idle(self) -> None:
        self._idle.set()
        self._thread = threading.Thread(target=self._drain, daemon=True)
        self._thread.start()

    def _drain(self) -> None:
        while self._idle.is_set():
            try:
                self.client.receive(0.2)
            except TimeoutError:
                continue
            except Exception as err:  # noqa: BLE001 - closed: nothing more to read, and measured
                self.lost = f"tab {self.client.tab}: {type(err).__name__}: {err}"
                return

    def turn(self):
        """The client, for this actor's turn (the reading stops)."""
        self._idle.clear()
        self._thread.join()
        return self.client

    def close(self) -> None:
        self._idle.clear()
        if self._thread is not None:
            self._thread.join()
        self.client.close()


def _actor(url: str) -> _Actor:
    return _Actor(url)


def _press(actor, actions: list[str], problems: list[str]) -> list[dict]:
    """Sends every key at once and reads until each is done; the steps, in order."""
    for action in actions:
        actor.send("act", action=action)
    done, started, index = [], 0, 0
    while len(done) < len(actions):
        message = actor.receive(300)
        if message["type"] == "primitive_started" and message["by"] == "person":
            if started != len(done):
                problems.append(f"interleaved: primitive {started + 1} started before {started} was done")
            started += 1
        elif message["type"] == "primitive_done":
            if message["a"] != actions[index]:
                problems.append(f"out of order: {message['a']} done where {actions[index]} was pressed")
            done.append(message)
            index += 1
        elif message["type"] in ("error", "refused") and message.get("request") == "act":
            problems.append(f"lost: a key answered {message['type']}: {message.get('reason') or message.get('message')}")
            index += 1
            done.append(None)
    return [d for d in done if d is not None]


def soak_studio(primitives: int = 1000, fuzz: int = 10_000, batch: int = 50, seed: int = 0,
                progress: bool = True) -> dict:
    from tqdm import tqdm

    from lor_sim.studio.browser import free_port_pair

    out = Path(tempfile.mkdtemp(prefix="soak-studio-"))
    port = free_port_pair()
    command = [sys.executable, "-m", "lor_sim.cli", "studio", "--port", str(port), "--out", str(out / "saved"),
               "--speed", "1000", "--seed", str(seed), "--results", str(out / "none")]
    server = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    log: list[str] = []
    threading.Thread(target=lambda: log.extend(server.stderr), daemon=True).start()
    assert "lor-sim studio: open" in server.stdout.readline()
    url = f"ws://127.0.0.1:{port}/ws"
    rng = random.Random(seed)
    problems: list[str] = []
    actors = [_actor(url) for _ in range(3)]  # two tabs and a script; the first controls
    fuzzer = Fuzzer(url, fuzz, seed)
    fuzzer.start()
    fuzzer.connected.wait(30)
    files, rss, pressed, undone, t0 = [], [], 0, 0, time.perf_counter()
    errors = 0
    bar = tqdm(total=primitives, desc="studio soak", unit="primitive", disable=not progress)
    try:
        turn = 0
        while pressed < primitives:
            actor = actors[0].turn()
            if actor.role != "controller":
                actor.wait_for("role", 60)
            expected: list[str] = []
            while len(expected) < batch and pressed < primitives:
                keys = [rng.choice(("TL", "TR", "KL", "KR", "GL", "GR"))
                        for _ in range(min(KEYS_AT_ONCE, batch - len(expected), primitives - pressed))]
                steps = _press(actor, keys, problems)
                expected += [s["a"] for s in steps if s["fault"] is None]
                pressed += len(keys)
                bar.update(len(keys))
                if rng.random() < 0.3 and steps and steps[-1]["fault"] is None and steps[-1]["x"] != "(0, 0)":
                    try:
                        actor.undo()
                        expected.pop()
                        undone += 1
                    except Exception as err:  # noqa: BLE001 - a refusal here is measured, not fatal
                        if "no primitive to undo" not in str(err):
                            problems.append(f"undo: {err}")
            name = f"soak-{turn:03d}"
            try:
                saved = actor.save("transitions", name=name)
                files.append({"json": saved["files"]["demonstration"], "npz": saved["files"].get("recording"),
                              "expected": expected})
                actor.clear()
            except Exception as err:  # noqa: BLE001
                problems.append(f"save {name}: {err}")
            rss.append((pressed, _rss_mb(server.pid)))
            errors += sum(m["type"] == "error" for m in actor.messages)
            if any(a.lost for a in actors):
                problems += [f"an actor's connection ended: {a.lost}" for a in actors if a.lost]
            actors[0].close()  # the next tab takes over; this one comes back as a new tab, then the fuzzer
            actors = actors[1:] + [_actor(url)]
            fuzzer.reconnect()
            turn += 1
        fuzzer.join(timeout=max(60.0, fuzz * 0.01))
        fuzzer.stop.set()
    finally:
        bar.close()
        for actor in actors:
            actor.close()
        alive = server.poll() is None
        server.terminate()
        server.wait(30)
    wall = time.perf_counter() - t0
    replays = _check_files(files, problems)
    tracebacks = sum(("Traceback" in line or "Task exception" in line or "ERROR" in line) for line in log)
    slope = _slope(rss)
    result = {
        "primitives": pressed, "undone": undone, "batches": len(files), "wall_s": round(wall, 1),
        "fuzzed": {"sent": fuzzer.sent, "refused": fuzzer.refused, "closed_over_the_limit": fuzzer.closed_by_limit,
                   "unanswered": fuzzer.unanswered, "took_control": fuzzer.controlled,
                   "when_it_took_control": fuzzer.when_controlled, "tabs": [a.client.tab for a in actors]},
        "server_errors": errors, "log_tracebacks": tracebacks, "server_up_at_end": alive,
        "problems": problems[:50], "problem_count": len(problems), "files": replays,
        "rss_mb": [round(m, 1) for _, m in rss], "rss_slope_mb_per_1000": None if slope is None else round(slope, 2),
    }
    result["ok"] = (not problems and errors == 0 and tracebacks == 0 and alive
                    and all(f["replayed"] for f in replays)
                    and fuzzer.refused + fuzzer.closed_by_limit == fuzzer.sent and fuzzer.sent == fuzz
                    and (slope is None or slope < MAX_SLOPE_MB))
    return result


def _check_files(files: list[dict], problems: list[str]) -> list[dict]:
    """Each saved demonstration holds the keys pressed (less those undone); its recording replays."""
    from lor_sim.experiments.episodes.replay import replay
    from lor_sim.lor.demonstration import load_demonstration

    checked = []
    for f in files:
        demo = load_demonstration(f["json"])
        actions = [demo.game.actions[a] for a in demo.a]
        if actions != f["expected"]:
            problems.append(f"{f['json']}: holds {len(actions)} actions, {len(f['expected'])} were pressed and kept")
        result = replay(f["npz"])
        ok = result.diverged_at is None
        if not ok:
            problems.append(f"{f['npz']}: {result.diverged_at}")
        checked.append({"file": Path(f["json"]).name, "steps": len(demo), "games": len(demo.game_spans()),
                        "primitives_replayed": result.primitives, "replayed": ok})
    return checked


def _slope(rss: list[tuple[int, float]]) -> float | None:
    """MB per 1000 primitives the memory's floor rises: after the warm-up the samples fall in four
    windows, and a line is fitted to each window's least (a save copies the recording, and the
    allocator gives tens of MB back some batches later: a transient the floor does not see)."""
    import numpy as np

    kept = rss[max(1, len(rss) // 5):]
    if len(kept) < 8:
        return None
    windows = np.array_split(np.arange(len(kept)), 4)
    x = np.array([np.mean([kept[i][0] for i in w]) for w in windows])
    y = np.array([min(kept[i][1] for i in w) for w in windows])
    return float(np.polyfit(x, y, 1)[0] * 1000)


def summary_lines(result: dict) -> list[str]:
    f = result["fuzzed"]
    lines = [f"{result['primitives']} primitives ({result['undone']} undone) in {result['batches']} saved batches, "
             f"{result['wall_s']} s; {f['sent']} fuzzed messages: {f['refused']} refused, "
             f"{f['closed_over_the_limit']} over the size limit (connection closed, came back), "
             f"{f['unanswered']} unanswered",
             f"server errors {result['server_errors']}, tracebacks in its log {result['log_tracebacks']}, "
             f"up at the end: {result['server_up_at_end']}; lost or interleaved: {result['problem_count']}",
             f"saved files replayed: {sum(x['replayed'] for x in result['files'])} of {len(result['files'])}",
             f"resident memory {result['rss_mb'][:1]} .. {result['rss_mb'][-1:]} MB, "
             f"slope {result['rss_slope_mb_per_1000']} MB per 1000 primitives"]
    lines += [f"  {p}" for p in result["problems"][:10]]
    lines.append("studio soak: OK" if result["ok"] else "studio soak: FAILED")
    return lines


__all__ = ["fuzzed", "soak_studio", "summary_lines"]
