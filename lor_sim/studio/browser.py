"""The studio's page in a real browser: headless Chromium driven by Selenium (the ``browser`` extra).

Used by the browser tests and ``scripts/bench_studio.py``; usable to script the page itself.
Chromium and ChromeDriver come from the system's packages (Debian: ``apt-get install chromium
chromium-driver``); nothing is downloaded.  The browser starts with no network of its own
(no background connections, no component updates) and a fresh profile.
"""

from __future__ import annotations

import os
import shutil
import tempfile

CHROMIUM = ("/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome")
CHROMEDRIVER = ("/usr/bin/chromedriver", "/usr/lib/chromium/chromedriver")
FLAGS = ("--headless=new", "--no-sandbox", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage", "--mute-audio")
"""Chromium's flags; WebGL renders on the CPU (SwiftShader) in headless mode."""


def _first(paths, env: str) -> str | None:
    chosen = os.environ.get(env)
    if chosen:
        return chosen if os.path.exists(chosen) else None
    return next((p for p in paths if os.path.exists(p)), None) or shutil.which(os.path.basename(paths[0]))


def browser_missing() -> str | None:
    """Why the page cannot be opened in a browser here, or ``None``."""
    need = 'the "browser" extra (pip install -e ".[browser]") and the system\'s Chromium'
    try:
        import selenium  # noqa: F401
    except ImportError:
        return f"needs {need}: Selenium is not installed"
    if _first(CHROMIUM, "LOR_SIM_CHROMIUM") is None:
        return f"needs {need}: no Chromium (Debian: apt-get install chromium chromium-driver; or set LOR_SIM_CHROMIUM)"
    if _first(CHROMEDRIVER, "LOR_SIM_CHROMEDRIVER") is None:
        return f"needs {need}: no ChromeDriver (Debian: apt-get install chromium-driver; or set LOR_SIM_CHROMEDRIVER)"
    return None


def chromium(width: int = 1400, height: int = 900):
    """A headless Chromium WebDriver (``RuntimeError`` saying what is missing)."""
    reason = browser_missing()
    if reason is not None:
        raise RuntimeError(reason)
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = _first(CHROMIUM, "LOR_SIM_CHROMIUM")
    for flag in FLAGS + (f"--window-size={width},{height}", f"--user-data-dir={tempfile.mkdtemp(prefix='lor-sim-')}"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(_first(CHROMEDRIVER, "LOR_SIM_CHROMEDRIVER")), options=options)


def free_port_pair(host: str = "127.0.0.1") -> int:
    """A free port whose next two are free too (the studio's page, its 3D view and its files), for a test
    or a bench."""
    import contextlib
    import socket

    for _ in range(50):
        with socket.socket() as a:
            a.bind((host, 0))
            port = a.getsockname()[1]
        with contextlib.ExitStack() as held:
            try:
                for other in (port + 1, port + 2):
                    held.enter_context(socket.socket()).bind((host, other))
                return port
            except OSError:
                continue
    raise RuntimeError("no three free ports in a row")


def frame_rate(driver, seconds: float = 3.0) -> float:
    """Camera frames per second the page drew (decoded and shown) over the next ``seconds``."""
    driver.set_script_timeout(seconds + 30)
    return float(driver.execute_async_script(
        "const done = arguments[arguments.length - 1]; const n0 = window.studio.framesShown || 0;"
        "const t0 = performance.now(); setTimeout(() => done(((window.studio.framesShown || 0) - n0) * 1000 /"
        f" (performance.now() - t0)), {int(seconds * 1000)});"))


__all__ = ["FLAGS", "browser_missing", "chromium", "frame_rate", "free_port_pair"]
