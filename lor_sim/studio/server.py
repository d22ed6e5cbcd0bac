"""``lor-sim studio``: the page, its WebSocket and the worker that runs the robot.

One HTTP/WebSocket port (``websockets``' asyncio server) serves the page
(``/``, ``/static/...``), the results page of ``lor-sim reproduce all`` (``/results/...``), the
watched film's frames (``/watch/N.jpg``) and the studio's messages (``/ws``,
:mod:`lor_sim.studio.protocol`); the saved files (``/files/NAME``) are redirected to the file
server's port, whose threads send them (:mod:`lor_sim.studio.files`: a download never holds
this loop).  The robot itself is seen in MuJoCo Studio's web viewer on
the next port (:class:`~lor_sim.studio.view.LiveView`), which the page shows in a frame.

Requests that move the robot or compute run on one worker thread, in the order they came:
a key pressed while a primitive runs is queued behind it (up to :data:`MAX_QUEUED`, then
refused), never interleaved.  The first tab to connect controls the robot; every other tab
watches (it sees every event and the view) and is told so when it sends a control request;
when the controlling tab leaves, the tab that connected next takes over.  A tab that
disconnects in the middle of a primitive does not stop it: the primitive finishes and is
recorded whole.  A malformed message is refused with a log line; the server goes on.
"""

from __future__ import annotations

import asyncio
import itertools
import logging
import queue
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlsplit

from lor_sim.studio import protocol
from lor_sim.studio.files import byte_range, content_type
from lor_sim.studio.files import inside as _inside
from lor_sim.studio.protocol import Event, RequestType, Role
from lor_sim.studio.session import StudioError

STATIC = Path(__file__).resolve().parent / "static"
RUNS = (RequestType.IMITATE, RequestType.REPLAY)
"""Requests that move the robot for a while under ``step``/``play``/``pause``; one at a time."""
RUN_ENDS = (Event.IMITATION_DONE, Event.REPLAY_DONE)
"""The events that end a run.  A tab that reads one may send its next request at once, so the worker
is marked free before the event goes out, not after."""
MAX_QUEUED = 8
"""Requests waiting behind the running one; more are refused."""
LOG = logging.getLogger("lor_sim.studio")


FRAME_BACKLOG = 256 * 1024
"""Bytes waiting to a tab above which a camera frame is not sent to it."""
LOGGED = 400
"""Characters of a refusal's reason that go to the log and back to the tab, at most."""


@dataclass
class Tab:
    id: int
    connection: object
    role: str


async def _send_quietly(connection, message) -> None:
    """Sends to one tab; a tab that left meanwhile misses the message (nothing to tell anyone)."""
    from websockets.exceptions import ConnectionClosed

    try:
        await connection.send(message)
    except ConnectionClosed:
        pass


class StudioServer:
    """Serves ``session`` (a :class:`~lor_sim.studio.session.StudioSession`) on ``host:port``."""

    def __init__(self, session, host: str = "127.0.0.1", port: int = 8765, view_port: int | None = None,
                 results: Path | None = None, files_port: int | None = None):
        self.session, self.host, self.port = session, host, int(port)
        self.view_port, self.files_port = view_port, files_port
        self.results = None if results is None else Path(results)
        self.tabs: dict[object, Tab] = {}
        self._ids = itertools.count(1)
        self.jobs: queue.Queue = queue.Queue()
        self._lock = threading.Lock()
        """Guards what both threads read and write: the job running, whether an imitation is queued or
        running, and the session's status as the worker last published it."""
        self._running: str | None = None
        self._imitating = False
        self._published: dict = {}
        self._tasks: set[asyncio.Task] = set()
        self.loop: asyncio.AbstractEventLoop | None = None
        self.stopped = threading.Event()
        session.emit = self.emit
        from lor_sim.lor.demonstration import KINDS
        from lor_sim.lor.registry import METHOD_IDS

        game = session.game
        # what a request's fields are checked against: the session's game and the registry
        self._context = dict(actions=game.actions, states=game.states, kinds=KINDS, methods=METHOD_IDS,
                             sources=self._sources())
        self.worker = threading.Thread(target=self._work, name="studio-worker", daemon=True)

    @property
    def running(self) -> str | None:
        with self._lock:
            return self._running

    @property
    def imitating(self) -> bool:
        with self._lock:
            return self._imitating

    def _publish(self, running: str | None, imitating: bool | None = None) -> None:
        """On the worker's thread, where the session changes: its status, read whole, and the job."""
        snapshot = self.session.status()
        with self._lock:
            self._published, self._running = snapshot, running
            if imitating is not None:
                self._imitating = imitating

    def _spawn(self, coroutine) -> None:
        """A task on the server's loop that is kept until it ends (a task nobody holds may be collected
        before it runs), its failure logged."""
        task = asyncio.ensure_future(coroutine)
        self._tasks.add(task)
        task.add_done_callback(self._task_done)

    def _task_done(self, task: asyncio.Task) -> None:
        self._tasks.discard(task)
        if not task.cancelled() and task.exception() is not None:
            LOG.error("studio: a send failed", exc_info=task.exception())

    # -- events out -----------------------------------------------------------------------
    def emit(self, message_type: str, /, **fields) -> None:
        """Sends an event to every tab (from any thread; the end of a run from the worker's, which
        is marked free first: :data:`RUN_ENDS`)."""
        if message_type in RUN_ENDS:
            self._publish(None, False)
        text = protocol.encode(message_type, **fields)
        if self.loop is not None and not self.loop.is_closed():
            self.loop.call_soon_threadsafe(self._broadcast, text)

    def _broadcast(self, text: str) -> None:
        from websockets.asyncio.server import broadcast

        broadcast([tab.connection for tab in self.tabs.values()], text)

    def frame(self, jpeg: bytes) -> None:
        """Sends a camera frame to every tab (from any thread); a tab still sending the last
        ones skips it (the newest frame wins)."""
        if self.loop is not None and not self.loop.is_closed():
            self.loop.call_soon_threadsafe(self._send_frame, jpeg)

    def _send_frame(self, jpeg: bytes) -> None:
        for tab in list(self.tabs.values()):
            transport = getattr(tab.connection, "transport", None)
            if transport is not None and transport.get_write_buffer_size() > FRAME_BACKLOG:
                continue
            self._spawn(_send_quietly(tab.connection, jpeg))

    def _status(self) -> dict:
        """The status: the session's as the worker last published it (never read while the worker
        changes it), the queue, and the tabs (this loop's own)."""
        controller = next((t.id for t in self.tabs.values() if t.role == Role.CONTROLLER), None)
        with self._lock:
            published, running, imitating = dict(self._published), self._running, self._imitating
        return {**published, "paused": self.session.paused.is_set(), "running": running,
                "queued": self.jobs.qsize(), "imitating": imitating, "controller": controller, "tabs": len(self.tabs)}

    def _send_status(self) -> None:
        """Sends the status to every tab; it is read on the server's own thread, where the tabs
        change, whichever thread asks."""
        if self.loop is not None and not self.loop.is_closed():
            self.loop.call_soon_threadsafe(lambda: self._broadcast(protocol.encode(Event.STATUS, **self._status())))

    # -- the worker -----------------------------------------------------------------------
    def _work(self) -> None:
        try:
            self.session.refresh()
            self._publish(None)
            self._send_status()
            self._loop_jobs()
        finally:
            self.session.close()

    def _loop_jobs(self) -> None:
        while not self.stopped.is_set():
            try:
                job = self.jobs.get(timeout=0.1)
            except queue.Empty:
                continue
            request, received, tab = job
            self._publish(request.type)
            self._send_status()
            try:
                self._run(request, received)
            except (StudioError, KeyError, ValueError) as err:
                LOG.info("studio: %s from tab %d not done: %s", request.type, tab, err)
                self.emit(Event.ERROR, request=request.type, message=str(err).strip("'\""), tab=tab)
            except Exception as err:  # noqa: BLE001 - the studio stays up; the tab is told
                LOG.exception("studio: %s from tab %d failed", request.type, tab)
                self.emit(Event.ERROR, request=request.type, message=f"{type(err).__name__}: {err}", tab=tab)
            finally:
                self._publish(None, False if request.type in RUNS else None)
                self._send_status()

    def _run(self, request: protocol.Request, received: float) -> None:
        s, get = self.session, request.get
        if request.type == "new_game":
            s.new_game(get("state"))
        elif request.type == "act":
            s.act(request.fields["action"], received)
        elif request.type == "save":
            s.save(request.fields["kind"], get("name"), bool(get("video", False)))
        elif request.type == "learn":
            s.learn(request.fields["method"], get("source", "person"), get("alpha"), get("reward"))
        elif request.type == "imitate":
            s.imitate(get("methods"), get("start"), get("mode", "play"))
        elif request.type == "watch":
            s.watch()
        elif request.type == "undo":
            s.undo()
        elif request.type == "clear":
            s.clear()
        elif request.type == "open":
            s.open(s.out / request.fields["name"])  # a name in the output folder (the protocol allows no path)
        elif request.type == "replay":
            s.replay(get("mode", "play"))
        elif request.type == "camera":
            s.camera(request.fields["camera"])

    # -- requests in ----------------------------------------------------------------------
    async def _handle(self, connection) -> None:
        tab = Tab(next(self._ids), connection, Role.WATCHER)
        if not any(t.role == Role.CONTROLLER for t in self.tabs.values()):
            tab.role = Role.CONTROLLER
        self.tabs[connection] = tab
        LOG.info("studio: tab %d connected (%s)", tab.id, tab.role)
        try:
            await connection.send(protocol.encode(Event.WELCOME, tab=tab.id, role=tab.role, **self._welcome(),
                                                  status=self._status()))
            last = getattr(self.session.stream, "last", None)
            if last is not None:
                await connection.send(last)
        except Exception as err:  # noqa: BLE001 - a tab that left before its welcome
            LOG.info("studio: tab %d left before its welcome: %s", tab.id, err)
            del self.tabs[connection]
            if tab.role == Role.CONTROLLER:
                self._hand_over()
            return
        self._send_status()
        try:
            async for text in connection:
                self._receive(tab, text)
        except Exception as err:  # noqa: BLE001 - a broken connection is a closed tab
            LOG.info("studio: tab %d connection ended: %s", tab.id, err)
        finally:
            del self.tabs[connection]
            LOG.info("studio: tab %d left", tab.id)
            if tab.role == Role.CONTROLLER:
                self._hand_over()
            self._send_status()

    def _hand_over(self) -> None:
        for other in sorted(self.tabs.values(), key=lambda t: t.id):
            other.role = Role.CONTROLLER
            LOG.info("studio: tab %d controls the robot now", other.id)
            self._spawn(_send_quietly(other.connection, protocol.encode(Event.ROLE, role=Role.CONTROLLER,
                                                                        tab=other.id)))
            return

    def _welcome(self) -> dict:
        from lor_sim.lor.demonstration import KINDS
        from lor_sim.lor.registry import METHODS

        game = self.session.game
        return {"actions": list(game.actions), "states": list(game.states),
                "non_empty": [game.states[i] for i in game.non_empty_states], "kinds": list(KINDS),
                "methods": [{"id": m.id, "label": m.label, "behaviour": m.behaviour, "demo_kind": m.demo_kind,
                             "base": m.base} for m in METHODS],
                "sources": list(self._sources()), "view_port": self.view_port,
                "results": self._results_index() is not None, "out": str(self.session.out),
                "cameras": list(protocol.CAMERAS)}

    @staticmethod
    def _sources() -> tuple[str, ...]:
        from lor_sim.lor.experts import EXPERT_NAMES

        return ("person",) + EXPERT_NAMES

    def _receive(self, tab: Tab, text) -> None:
        received = time.perf_counter()
        try:
            request = protocol.parse(text, **self._context)
        except protocol.ProtocolError as err:
            reason = str(err)[:LOGGED]  # the reason shows a refused value cut already; the whole line is capped
            LOG.warning("studio: refused a message from tab %d: %s", tab.id, reason)
            self._reply(tab, Event.REFUSED, request=None, reason=reason)
            return
        kind = request.type
        if kind == RequestType.STATUS:
            self._reply(tab, Event.STATUS, **self._status())
            return
        if kind == RequestType.FILES:
            self._spawn(self._send_files(tab))
            return
        if kind == RequestType.TAKE_CONTROL:
            if any(t.role == Role.CONTROLLER for t in self.tabs.values() if t is not tab):
                self._reply(tab, Event.REFUSED, request=kind, reason="another tab controls the robot; this one watches")
            else:
                tab.role = Role.CONTROLLER
                self._reply(tab, Event.ROLE, role=Role.CONTROLLER, tab=tab.id)
            return
        if kind in protocol.CONTROL and tab.role != Role.CONTROLLER:
            controller = next((t.id for t in self.tabs.values() if t.role == Role.CONTROLLER), None)
            self._reply(tab, Event.REFUSED, request=kind, reason=f"tab {controller} controls the robot; this tab "
                                                                 "watches (it takes over when that tab leaves)")
            return
        if kind in (RequestType.PAUSE, RequestType.PLAY, RequestType.STEP):
            if not self.imitating:  # running, or queued: a pause then holds when it starts
                self._reply(tab, Event.REFUSED, request=kind, reason="the robot is not imitating or replaying")
                return
            getattr(self.session, kind)()
            self._send_status()
            return
        with self._lock:
            busy = self._imitating or self._running in RUNS
            full = self.jobs.qsize() >= MAX_QUEUED
            if not busy and not full and kind in RUNS:
                self._imitating = True
        if busy:
            self._reply(tab, Event.REFUSED, request=kind,
                        reason="the robot is imitating or replaying: pause it or wait for the end")
            return
        if full:
            self._reply(tab, Event.REFUSED, request=kind, reason=f"{self.jobs.qsize()} requests are waiting already; "
                                                                 "wait for the robot")
            return
        position = self.jobs.qsize() + 1
        self.jobs.put((request, received, tab.id))
        self._reply(tab, Event.QUEUED, request=kind, position=position, action=request.fields.get("action"))

    async def _send_files(self, tab: Tab) -> None:
        """The output folder's demonstration files, read on a thread of their own, to ``tab``."""
        try:
            files = await asyncio.to_thread(self.session.files)
        except OSError as err:
            self._reply(tab, Event.ERROR, request=RequestType.FILES, message=str(err), tab=tab.id)
            return
        self._reply(tab, Event.FILES, files=files, out=str(self.session.out))

    def _reply(self, tab: Tab, message_type: Event, /, **fields) -> None:
        self._spawn(_send_quietly(tab.connection, protocol.encode(message_type, **fields)))

    # -- HTTP -----------------------------------------------------------------------------
    def _results_index(self) -> Path | None:
        if self.results is not None and (self.results / "index.html").is_file():
            return self.results / "index.html"
        return None

    async def _process_request(self, connection, request):
        """The HTTP side: files are read on a thread of their own, never on this loop (a video
        download does not stall the sockets, the camera stream's included), a ``Range`` request gets
        that part (206) so a video can seek."""
        path = unquote(urlsplit(request.path).path)
        if path == "/ws":
            return None
        wanted = request.headers.get("Range")
        if path == "/":
            return await asyncio.to_thread(_file_response, STATIC / "index.html", wanted)
        if path.startswith("/static/"):
            return await asyncio.to_thread(_file_response, _inside(STATIC, path[len("/static/"):]), wanted)
        if path.startswith("/watch/"):
            return self._watch_frame(path[len("/watch/"):])
        if path.startswith("/files/"):
            if self.files_port is not None:  # the file server's threads send it (lor_sim.studio.files)
                return _redirect(request, self.files_port)
            return await asyncio.to_thread(_file_response, _inside(self.session.out, path[len("/files/"):]), wanted)
        if path.startswith("/results"):
            if self.results is None:
                return _text_response(404, "no results folder: run lor-sim reproduce all --out DIR and give "
                                           "lor-sim studio --results DIR")
            rest = path[len("/results"):].lstrip("/") or "index.html"
            return await asyncio.to_thread(_file_response, _inside(self.results, rest), wanted)
        return _text_response(404, f"not found: {path}"[:LOGGED])

    def _watch_frame(self, name: str):
        """Frame ``N`` (``N.jpg``) of the film the watcher read last (kept in memory by the session)."""
        frames = self.session.watch_frames  # one list, replaced whole when the next film is read
        index = name.removesuffix(".jpg")
        if not index.isdigit() or int(index) >= len(frames):
            return _text_response(404, f"no frame {name[:40]!r}: the last film has {len(frames)} frames")
        return _response(200, "OK", "image/jpeg", frames[int(index)])

    async def serve(self, ready=None) -> None:
        """Serves until :meth:`shutdown`; ``ready()`` is called once the port listens."""
        from websockets.asyncio.server import serve

        self.loop = asyncio.get_running_loop()
        self._stop = self.loop.create_future()
        self.worker.start()
        async with serve(self._handle, self.host, self.port, process_request=self._process_request,
                         max_size=protocol.MAX_MESSAGE_BYTES, ping_interval=20, ping_timeout=20):
            if ready is not None:
                ready()
            await self._stop
        self.stopped.set()
        self.session.stop()
        self.worker.join(timeout=60)

    def shutdown(self) -> None:
        """Stops serving (from any thread)."""
        if self.loop is not None and not self.loop.is_closed():
            self.loop.call_soon_threadsafe(lambda: self._stop.done() or self._stop.set_result(None))


def _file_response(path: Path | None, wanted: str | None = None):
    """The file (on the caller's thread: the server's is never the one that reads), or the part a
    ``Range`` header asks for."""
    if path is None:
        return _text_response(404, "not found")
    kind = content_type(path)
    size = path.stat().st_size
    part = byte_range(wanted, size)
    if part == "unsatisfiable":
        return _response(416, "Range Not Satisfiable", "text/plain; charset=utf-8", b"range not satisfiable",
                         [("Content-Range", f"bytes */{size}")])
    if part is None:
        return _response(200, "OK", kind, path.read_bytes(), [("Accept-Ranges", "bytes")])
    first, last = part
    with open(path, "rb") as handle:
        handle.seek(first)
        body = handle.read(last - first + 1)
    return _response(206, "Partial Content", kind, body,
                     [("Accept-Ranges", "bytes"), ("Content-Range", f"bytes {first}-{last}/{size}")])


def _redirect(request, port: int):
    """307 to the same path on ``port`` of the host the client asked (a download goes there)."""
    host = (request.headers.get("Host") or "127.0.0.1").strip()
    name = host[:host.rindex("]") + 1] if host.startswith("[") else host.rsplit(":", 1)[0]
    return _response(307, "Temporary Redirect", "text/plain; charset=utf-8", b"",
                     [("Location", f"http://{name}:{port}{request.path}")])


def _text_response(status: int, text: str):
    return _response(status, "Not Found" if status == 404 else "Error", "text/plain; charset=utf-8", text.encode())


def _response(status: int, reason: str, kind: str, body: bytes, extra=()):
    from websockets.datastructures import Headers
    from websockets.http11 import Response

    headers = Headers([("Content-Type", kind), ("Content-Length", str(len(body))), ("Cache-Control", "no-store"),
                       ("X-Content-Type-Options", "nosniff"), *extra])
    return Response(status, reason, headers, body)


__all__ = ["MAX_QUEUED", "STATIC", "StudioServer"]
