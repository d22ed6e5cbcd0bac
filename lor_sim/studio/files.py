"""The studio's saved files served by a server of their own, so that no download stalls the page.

The page's server (:mod:`lor_sim.studio.server`) runs every socket of the studio on one asyncio
loop -- the camera stream and the keys included.  A whole file handed to that loop as one
response is copied into the loop's write buffer and trickled out from there, the buffer moved
along in memory at every send, on the loop's own thread: a 50 MB video downloaded over and over
held the loop for tens of milliseconds at a time.  So ``/files/...`` on the page's port answers
with a redirect (307) here: a :class:`FileServer` on the port after the 3D view's (``--port`` +
2), one thread per request (the standard library's ``ThreadingHTTPServer``), that hands each
file to the kernel in pieces (``socket.sendfile``: no copy through Python, the GIL released) and
answers a ``Range`` request with that part (206; 416 past the end) so that a video seeks.
All downloads together are held to :data:`RATE` bytes a second (a 50 MB video in half a second,
faster than any network the studio is reached over): on a machine of two cores an unpaced
download over the loopback, at over a gigabyte a second, took the CPU the robot's physics,
its camera and the browser need.

Only files inside the output folder are served (no way out with ``..`` or links); a request for
anything else is a 404.
"""

from __future__ import annotations

import mimetypes
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import unquote, urlsplit

def inside(root: Path, rest: str) -> Path | None:
    """``root / rest`` if it is a file inside ``root`` (no way out with ``..`` or links)."""
    root = Path(root).resolve()
    try:
        target = (root / rest).resolve()
    except (OSError, ValueError):
        return None
    if root not in target.parents or not target.is_file():
        return None
    return target


PIECE = 1 << 20
"""Bytes handed to the kernel at a time."""
RATE = 100 * 1024 * 1024
"""Bytes a second all downloads together are held to (module docstring)."""


class Pace:
    """Holds the bytes sent through it, from any thread, to ``rate`` a second."""

    def __init__(self, rate: float = RATE):
        self.rate, self._lock, self._free = float(rate), threading.Lock(), time.monotonic()

    def wait(self, n: int) -> None:
        """Blocks until ``n`` more bytes may go."""
        with self._lock:
            now = time.monotonic()
            self._free = max(self._free, now) + n / self.rate
            due = self._free - n / self.rate
        if due > now:
            time.sleep(due - now)


RANGE_CHUNK = 4 * 1024 * 1024
"""Bytes an open-ended ``Range`` (``bytes=N-``) gets at most; the browser asks again for the rest."""


def byte_range(header: str | None, size: int) -> tuple[int, int] | None | str:
    """``(first, last)`` of one ``Range: bytes=...`` header over ``size`` bytes (``last`` included,
    an open end cut to :data:`RANGE_CHUNK`); ``None`` without a header (or one this does not serve:
    several ranges, another unit -- the whole file then); ``"unsatisfiable"`` past the end."""
    if not header or not header.startswith("bytes=") or "," in header:
        return None
    first, sep, last = header[len("bytes="):].strip().partition("-")
    if not sep or not (first.isdigit() or last.isdigit()) or (first and not first.isdigit()) \
            or (last and not last.isdigit()):
        return None
    if not first:  # the last N bytes
        n = int(last)
        return "unsatisfiable" if n == 0 or size == 0 else (max(0, size - n), size - 1)
    start = int(first)
    if start >= size:
        return "unsatisfiable"
    end = min(size - 1, int(last) if last else start + RANGE_CHUNK - 1)
    return "unsatisfiable" if end < start else (start, end)


def content_type(path: Path) -> str:
    kind = mimetypes.guess_type(path.name)[0] or "application/octet-stream"
    if kind.startswith("text/") or kind in ("application/javascript", "application/json"):
        kind += "; charset=utf-8"
    return kind


class _Handler(BaseHTTPRequestHandler):
    server_version = "lor_sim-studio-files"
    protocol_version = "HTTP/1.1"

    def do_HEAD(self) -> None:  # noqa: N802 - the standard library's name
        self._serve(body=False)

    def do_GET(self) -> None:  # noqa: N802
        self._serve(body=True)

    def _serve(self, body: bool) -> None:
        path = unquote(urlsplit(self.path).path)
        target = inside(self.server.root, path[len("/files/"):]) if path.startswith("/files/") else None
        if target is None:
            self._plain(404, "not found", body)
            return
        size = target.stat().st_size
        part = byte_range(self.headers.get("Range"), size)
        if part == "unsatisfiable":
            self._plain(416, "range not satisfiable", body, [("Content-Range", f"bytes */{size}")])
            return
        first, last = (0, size - 1) if part is None else part
        self.send_response(200 if part is None else 206)
        self.send_header("Content-Type", content_type(target))
        self.send_header("Content-Length", str(last - first + 1 if size else 0))
        self.send_header("Accept-Ranges", "bytes")
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        if part is not None:
            self.send_header("Content-Range", f"bytes {first}-{last}/{size}")
        self.end_headers()
        if body and size:
            with open(target, "rb") as handle:
                try:
                    offset = first
                    while offset <= last:
                        n = min(PIECE, last - offset + 1)
                        self.server.pace.wait(n)
                        self.connection.sendfile(handle, offset=offset, count=n)
                        offset += n
                except (BrokenPipeError, ConnectionResetError):
                    self.close_connection = True  # the client left mid-file

    def _plain(self, status: int, text: str, body: bool, extra=()) -> None:
        data = text.encode()
        self.send_response(status)
        self.send_header("Content-Type", "text/plain; charset=utf-8")
        self.send_header("Content-Length", str(len(data)))
        for key, value in extra:
            self.send_header(key, value)
        self.end_headers()
        if body:
            self.wfile.write(data)

    def log_message(self, format, *args) -> None:  # noqa: A002 - the standard library's signature
        pass  # a download is not news; refusals are answered to the client


class FileServer:
    """Serves the files under ``root`` at ``/files/...`` on ``host:port`` from threads of its own."""

    def __init__(self, root: Path, host: str = "127.0.0.1", port: int = 8767, rate: float = RATE):
        self.root = Path(root)
        self.httpd = ThreadingHTTPServer((host, int(port)), _Handler)
        self.httpd.daemon_threads = True
        self.httpd.root = self.root
        self.httpd.pace = Pace(rate)
        self.port = self.httpd.server_address[1]
        self.thread = threading.Thread(target=self.httpd.serve_forever, name="studio-files", daemon=True)

    def start(self) -> "FileServer":
        self.thread.start()
        return self

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


__all__ = ["FileServer", "PIECE", "Pace", "RATE", "RANGE_CHUNK", "byte_range", "content_type", "inside"]
