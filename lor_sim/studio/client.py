"""A script's side of the studio: the page's messages, sent from Python (a notebook, a test).

    from lor_sim.studio.client import StudioClient

    with StudioClient("ws://127.0.0.1:8765/ws") as studio:
        studio.new_game("(c, b)")
        studio.act("GL")                      # waits for the primitive's end: its step
        studio.save("transitions", name="mine")
        studio.learn("4.2.2")
        studio.imitate(["4.2.1", "4.2.2"])

Each call sends one message of :mod:`lor_sim.studio.protocol` and waits for the event that
ends it; a ``refused`` or ``error`` answer raises :class:`StudioRequestError`.  Every
event received is kept in ``messages``, the latest camera frame in ``last_frame``.
"""

from __future__ import annotations

import json
import time


class StudioRequestError(RuntimeError):
    """The studio refused a request or could not carry it out."""


ENDS = {"new_game": "new_game", "act": "primitive_done", "save": "saved", "learn": "learnt",
        "imitate": "imitation_done", "watch": "watched", "status": "status", "undo": "undone", "clear": "cleared",
        "files": "files", "open": "opened", "replay": "replay_done", "camera": "camera"}
"""The event that ends each request."""


class StudioClient:
    def __init__(self, url: str = "ws://127.0.0.1:8765/ws", timeout: float = 30.0):
        from websockets.sync.client import connect

        self._connecting = connect(url, open_timeout=timeout, max_size=2 ** 22)
        self.connection = self._connecting.__enter__()
        self.messages: list[dict] = []
        self.last_frame: bytes | None = None
        self.frames = 0
        self.welcome = self.wait_for("welcome", timeout)
        self.tab, self.role = self.welcome["tab"], self.welcome["role"]

    def __enter__(self) -> "StudioClient":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._connecting.__exit__(None, None, None)

    def send(self, message_type: str, /, **fields) -> None:
        self.connection.send(json.dumps({"type": message_type, **fields}))

    def receive(self, timeout: float = 30.0) -> dict:
        """The next event; the camera frames (binary messages) in between are kept as ``last_frame``
        (JPEG bytes) and counted in ``frames``."""
        end = time.monotonic() + timeout
        while True:
            data = self.connection.recv(timeout=max(0.0, end - time.monotonic()))
            if isinstance(data, str):
                break
            self.last_frame, self.frames = data, self.frames + 1
        message = json.loads(data)
        self.messages.append(message)
        if message["type"] == "role":
            self.role = message["role"]
        return message

    def wait_for(self, kind: str, timeout: float = 60.0, request: str | None = None) -> dict:
        """The next message of type ``kind``; ``StudioRequestError`` on a refusal or error of
        ``request`` (any request when ``None``) before it."""
        end = time.monotonic() + timeout
        while True:
            left = end - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"no {kind!r} message within {timeout:g} s")
            message = self.receive(left)
            if message["type"] == kind:
                return message
            if message["type"] in ("refused", "error") and (request is None or message.get("request") in
                                                             (request, None)) and message.get("tab", self.tab) == self.tab:
                raise StudioRequestError(f"{message.get('request') or 'message'}: "
                                         f"{message.get('reason') or message.get('message')}")

    def request(self, message_type: str, timeout: float = 120.0, /, **fields) -> dict:
        """Sends a request (``None`` fields left out) and waits for the event that ends it."""
        self.send(message_type, **{k: v for k, v in fields.items() if v is not None})
        return self.wait_for(ENDS[message_type], timeout, request=message_type)

    def new_game(self, state: str | None = None) -> dict:
        return self.request("new_game", state=state)

    def act(self, action: str, timeout: float = 120.0) -> dict:
        return self.request("act", timeout, action=action)

    def save(self, kind: str = "transitions", name: str | None = None, video: bool = False) -> dict:
        return self.request("save", 600.0, kind=kind, name=name, video=video)

    def learn(self, method: str, source: str = "person", alpha: float | None = None,
              reward: str | None = None) -> dict:
        return self.request("learn", 600.0, method=method, source=source, alpha=alpha, reward=reward)

    def imitate(self, methods: list[str] | None = None, start: str | None = None, mode: str = "play",
                timeout: float = 600.0) -> dict:
        return self.request("imitate", timeout, methods=methods, start=start, mode=mode)

    def watch(self) -> dict:
        return self.request("watch", 600.0)

    def status(self) -> dict:
        return self.request("status")

    def undo(self) -> dict:
        return self.request("undo")

    def clear(self) -> dict:
        return self.request("clear")

    def files(self) -> list[dict]:
        return self.request("files")["files"]

    def open(self, name: str) -> dict:
        return self.request("open", 120.0, name=name)

    def replay(self, mode: str = "play", timeout: float = 600.0) -> dict:
        return self.request("replay", timeout, mode=mode)

    def camera(self, camera: str) -> dict:
        return self.request("camera", camera=camera)


__all__ = ["ENDS", "StudioClient", "StudioRequestError"]
