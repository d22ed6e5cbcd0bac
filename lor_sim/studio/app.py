"""``lor-sim studio``: the scene, the live view, the session, the file server and the server, started
together on three ports: the page's (``--port``), the 3D view's (+1) and the saved files' (+2)."""

from __future__ import annotations

import asyncio
import logging
import sys
import time
from pathlib import Path

from lor_sim.studio.view import LOCAL_HOSTS


def exposure_note(host: str) -> str:
    """What listening on ``host`` means, in one sentence."""
    if host in LOCAL_HOSTS:
        return "listening on this machine only (--host 0.0.0.0 would let other machines connect)"
    return (f"listening on {host} (the 3D view on every interface): anyone who can reach these ports can drive "
            "the robot, save files into the output folder and read them; there is no login and no encryption")


def run_studio(*, host: str = "127.0.0.1", port: int = 8765, seed: int = 0, jitter: float | None = None,
               randomize: bool = False, slots: int = 2, out="studio", results="results", speed: float = 1.0,
               open_file=None, started: float | None = None, say=print) -> dict:
    """Serves the studio until interrupted (Ctrl+C) or the server is shut down, with the demonstration
    file ``open_file`` open if given (refused before anything listens if it cannot be opened); a summary."""
    from lor_sim.studio.files import FileServer
    from lor_sim.studio.server import StudioServer
    from lor_sim.studio.session import StudioSession
    from lor_sim.studio.view import CameraStream, LiveView, check_port

    started = time.perf_counter() if started is None else started
    check_port(host, port)
    check_port(host, port + 1)
    check_port(host, port + 2)
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    session = StudioSession(seed=seed, jitter=jitter, randomize=randomize, slots=slots, out=out, speed=speed)
    if open_file is not None:
        session.open(open_file)
    files = FileServer(session.out, host, port + 2).start()
    try:
        view = LiveView(session.scene.world.model, port + 1, host)
    except BaseException:
        files.close()
        raise
    session.view = view
    server = StudioServer(session, host, port, view_port=port + 1, results=Path(results), files_port=port + 2)
    session.stream = CameraStream(session.scene.world.model, server.frame)
    shown = "127.0.0.1" if host in ("0.0.0.0", "::") else host
    url = f"http://{shown}:{port}/"

    def ready():
        say(f"lor-sim studio: open {url}  (an interactive 3D view, MuJoCo Studio's: http://{shown}:{port + 1}/; "
            f"the saved files: http://{shown}:{port + 2}/files/)")
        say(f"ready in {time.perf_counter() - started:.1f} s; {exposure_note(host)}; Ctrl+C stops")

    interrupted = False
    try:
        asyncio.run(server.serve(ready))
    except KeyboardInterrupt:
        interrupted = True
    finally:
        server.stopped.set()
        session.stop()
        if server.worker.is_alive():
            server.worker.join(timeout=60)
        view.close()
        files.close()
    return {"url": url, "interrupted": interrupted, "games": session.games, "saved": session.saved,
            "learnt": sorted(session.learnt), "imitations": session.imitations, "pace": session.pacer.stats.to_dict(),
            "stream": session.stream.stats.to_dict()}


__all__ = ["exposure_note", "run_studio"]
