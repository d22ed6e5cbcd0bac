"""The studio in a real browser: headless Chromium (the system's package) driven by Selenium.

A scripted person opens the page, sees the robot, demonstrates through the page's keys and
buttons from a fixed start, saves, learns and imitates; (marked slow) demonstrates five games,
undoes a wrong key, saves, opens the file in a new studio and compares the emulator with the
imitators from every start; and 20 primitives learnt with every method, imitated and watched
frame by frame.  Skipped, saying what is missing,
where Chromium, ChromeDriver or Selenium (the ``browser`` extra) is not installed."""

from __future__ import annotations

import json
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from lor_sim.studio.browser import browser_missing, free_port_pair

pytestmark = pytest.mark.skipif(browser_missing() is not None, reason=f"browser tests: {browser_missing()}")

from lor_sim.game.spec import PAPER_GAME  # noqa: E402
from lor_sim.lor.experts import optimal_policy  # noqa: E402
from lor_sim.lor.registry import METHOD_IDS  # noqa: E402
from lor_sim.studio.client import StudioClient, StudioRequestError  # noqa: E402

OPTIMAL = optimal_policy()
KEYS = {a: str(i + 1) for i, a in enumerate(PAPER_GAME.actions)}


class Studio:
    """``lor-sim studio`` as a user starts it, in its own process."""

    def __init__(self, out: Path, speed: float = 1.0):
        self.port, self.out = free_port_pair(), out
        self.process = subprocess.Popen([sys.executable, "-m", "lor_sim.cli", "studio", "--port", str(self.port),
                                         "--out", str(out), "--speed", str(speed), "--results", str(out / "none")],
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.lines: list[str] = []
        threading.Thread(target=self._drain, args=(self.process.stderr,), daemon=True).start()
        ready = self.process.stdout.readline()
        assert "lor-sim studio: open" in ready, ready + "".join(self.lines)
        self.url = f"http://127.0.0.1:{self.port}/"

    def _drain(self, stream):
        for line in stream:
            self.lines.append(line)

    def close(self):
        self.process.terminate()
        self.process.wait(30)


@pytest.fixture
def browser():
    from lor_sim.studio.browser import chromium

    driver = chromium()
    yield driver
    driver.quit()


def wait(driver, predicate, timeout=120, what="the page"):
    """``predicate(driver)`` once it holds; an element the page redrew meanwhile is looked for again."""
    from selenium.common.exceptions import StaleElementReferenceException
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout, poll_frequency=0.1, ignored_exceptions=(StaleElementReferenceException,)
                         ).until(lambda d: predicate(d), message=f"waiting for {what}")


def open_page(driver, url: str) -> None:
    """Opens the studio's page and waits for its welcome."""
    driver.get(url)
    wait(driver, lambda d: js(d, "window.studio.welcome !== null"), 30, "the welcome")


def js(driver, script):
    return driver.execute_script(f"return {script};")


def robot_pixels(driver) -> int:
    """Pixels of the robot's orange joint covers in the page's view of the robot (a screenshot of the page)."""
    import cv2

    from selenium.webdriver.common.by import By

    rect = driver.find_element(By.ID, "view").rect
    image = cv2.imdecode(np.frombuffer(driver.get_screenshot_as_png(), np.uint8), cv2.IMREAD_COLOR)
    ratio = image.shape[1] / js(driver, "window.innerWidth")
    x0, y0 = int(rect["x"] * ratio), int(rect["y"] * ratio)
    view = image[y0:y0 + int(rect["height"] * ratio), x0:x0 + int(rect["width"] * ratio)]
    hsv = cv2.cvtColor(view, cv2.COLOR_BGR2HSV)
    return int(((hsv[..., 0] >= 5) & (hsv[..., 0] <= 22) & (hsv[..., 1] > 150) & (hsv[..., 2] > 120)).sum())


def demonstrate(driver, action: str, rows: int) -> str:
    """Presses ``action``'s key and waits for the robot to finish it; the state the page shows."""
    from selenium.webdriver.common.by import By

    driver.find_element(By.TAG_NAME, "body").send_keys(KEYS[action])
    wait(driver, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#demo-table tbody tr:not(.game)")) == rows + 1
         and js(d, "window.studio.status.running") is None, what=f"{action} to finish")
    return driver.find_element(By.ID, "state").text


def start_game(driver, state: str) -> None:
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    Select(driver.find_element(By.ID, "start")).select_by_value(state)
    driver.find_element(By.ID, "new-game").click()
    wait(driver, lambda d: any("new game" in line and state in line for line in js(d, "window.studio.log")),
         what="the new game")


def open_panel(driver, name: str) -> None:
    from selenium.webdriver.common.by import By

    driver.find_element(By.CSS_SELECTOR, f'.tab[data-panel="{name}"]').click()


def person_plays(driver, steps: int, start: str) -> list[tuple[str, str, str]]:
    """The scripted person: from ``start``, the optimal action of the state the page shows, by key."""
    done = []
    state = start
    for i in range(steps):
        action = PAPER_GAME.actions[int(OPTIMAL[PAPER_GAME.state_index(state)])]
        after = demonstrate(driver, action, i)
        want = PAPER_GAME.outcome(PAPER_GAME.state_index(state), PAPER_GAME.action_index(action))
        if want is not None:  # the states shown follow the game (from the empty table: a new game)
            assert after == PAPER_GAME.states[want], (state, action, after)
        done.append((state, action, after))
        state = after
    return done


def table_rows(driver, table: str) -> list[list[str]]:
    """The rows of a table's body (the demonstration's steps without its games' header rows), read in one
    go (the page redraws its tables on every status)."""
    return js(driver, f"[...document.querySelectorAll('#{table} tbody tr:not(.game)')]"
                      ".map((tr) => [...tr.cells].map((td) => td.textContent))")


def game_heads(driver) -> list[str]:
    return js(driver, "[...document.querySelectorAll('#demo-table tr.game')].map((tr) => tr.textContent)")


def saved_steps(data: dict) -> list[tuple[str, str, str]]:
    """``(x, a, y)`` of a saved demonstration, game after game (a version 1 file is one game)."""
    steps = data["steps"] if "steps" in data else [s for g in data["games"] for s in g["steps"]]
    return [(s["x"], s["a"], s["y"]) for s in steps]


def test_a_person_demonstrates_saves_learns_and_imitates_from_the_page(tmp_path, browser):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    studio = Studio(tmp_path)
    try:
        open_page(browser, studio.url)
        assert "you control the robot" in browser.find_element(By.ID, "role").text
        wait(browser, lambda d: robot_pixels(d) > 300, 60, "the robot in the page's view")
        script = StudioClient(f"ws://127.0.0.1:{studio.port}/ws")  # a script watching, with the page's messages
        assert script.role == "watcher"

        start_game(browser, "(c, b)")
        done = person_plays(browser, 5, "(c, b)")
        assert [d[1] for d in done[:2]] == ["GL", "KR"]
        shown = table_rows(browser, "demo-table")
        assert [(r[1], r[2], r[4]) for r in shown] == done
        seen = [script.wait_for("primitive_done", 30) for _ in done]
        assert [(m["x"], m["a"], m["y"]) for m in seen] == done and script.frames > 0
        with pytest.raises(StudioRequestError, match="controls the robot; this tab watches"):
            script.act("GL")
        script.close()

        Select(browser.find_element(By.ID, "save-kind")).select_by_value("transitions")
        browser.find_element(By.ID, "save-name").send_keys("from-the-page")
        browser.find_element(By.ID, "save").click()
        wait(browser, lambda d: d.find_elements(By.CSS_SELECTOR, "#saved li"), 60, "the save")
        saved = json.loads((tmp_path / "from-the-page.json").read_text())
        assert saved["expert"] == "person" and saved["kind"] == "transitions"
        assert saved_steps(saved) == done  # what the robot did
        assert (tmp_path / "from-the-page.npz").stat().st_size > 0

        open_panel(browser, "learn")
        for method in ("4.2.1", "4.2.2"):
            Select(browser.find_element(By.ID, "method")).select_by_value(method)
            browser.find_element(By.ID, "learn-button").click()
            wait(browser, lambda d: f"learnt {method}" in js(d, "window.studio.log"), 120, f"{method} to learn")
            rows = table_rows(browser, "policy-table")
            assert len(rows) == 16 and rows[PAPER_GAME.state_index("(c, b)")][3] == "GL"

        open_panel(browser, "imitate")
        Select(browser.find_element(By.ID, "imitate-start")).select_by_value("(B, b)")
        browser.find_element(By.ID, "emulate-vs-imitate").click()
        wait(browser, lambda d: "imitation done" in js(d, "window.studio.log"), 180, "the imitations")
        boxes = browser.find_elements(By.CSS_SELECTOR, ".imitation")
        assert [b.get_attribute("data-method") for b in boxes] == ["4.2.1", "4.2.2", "4.2.2:state-action"]
        assert all(b.find_element(By.TAG_NAME, "h3").text.endswith("from (B, b)") for b in boxes)
        assert all(b.find_elements(By.CSS_SELECTOR, "ol li") for b in boxes)
        assert all("cleared" in b.find_element(By.CLASS_NAME, "summary").text for b in boxes)
    finally:
        studio.close()


@pytest.mark.slow
def test_twenty_primitives_saved_learnt_with_every_method_imitated_and_watched_in_one_sitting(tmp_path, browser):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    studio = Studio(tmp_path, speed=2.0)
    try:
        open_page(browser, studio.url)
        first = browser.current_window_handle
        browser.switch_to.new_window("tab")  # a second tab watches
        browser.get(studio.url)
        wait(browser, lambda d: js(d, "window.studio.welcome !== null"), 30, "the second tab")
        assert "watching" in browser.find_element(By.ID, "role").text
        assert browser.find_element(By.ID, "new-game").get_attribute("disabled") is not None
        browser.switch_to.window(first)

        start_game(browser, "(B, c)")
        done = person_plays(browser, 20, "(B, c)")
        browser.find_element(By.ID, "save-name").send_keys("twenty")
        browser.find_element(By.ID, "save").click()
        wait(browser, lambda d: d.find_elements(By.CSS_SELECTOR, "#saved li"), 60, "the save")
        saved = json.loads((tmp_path / "twenty.json").read_text())
        assert saved_steps(saved) == done

        open_panel(browser, "learn")
        for method in METHOD_IDS:
            Select(browser.find_element(By.ID, "method")).select_by_value(method)
            browser.find_element(By.ID, "learn-button").click()
            wait(browser, lambda d: f"learnt {method}" in js(d, "window.studio.log"), 300, f"{method} to learn")
        open_panel(browser, "imitate")
        Select(browser.find_element(By.ID, "imitate-start")).select_by_value("(c, b)")
        wait(browser, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#learnt-methods input:checked"))
             == len(METHOD_IDS), 30, "every learnt method listed")
        browser.find_element(By.ID, "imitate-button").click()
        wait(browser, lambda d: "imitation done" in js(d, "window.studio.log"), 600, "the imitations")
        boxes = browser.find_elements(By.CSS_SELECTOR, ".imitation")
        assert sorted(b.get_attribute("data-method") for b in boxes) == sorted(METHOD_IDS)

        browser.switch_to.window(browser.window_handles[1])  # the watching tab saw it all
        wait(browser, lambda d: "imitation done" in js(d, "window.studio.log"), 30, "the watcher's log")
        browser.switch_to.window(first)

        open_panel(browser, "watch")
        browser.find_element(By.ID, "watch-button").click()
        wait(browser, lambda d: "watched" in js(d, "window.studio.log"), 600, "the watcher")
        rows = table_rows(browser, "watch-table")
        assert [r[1] for r in rows[:3]] == [done[0][0], done[1][0], done[2][0]]
        right = sum(r[1] == r[2] for r in rows)
        assert right >= 0.9 * len(rows), rows
        frames = js(browser, "window.studio.watched.frames_kept")  # the film frame by frame
        assert frames > 10
        browser.find_element(By.ID, "frame-next").click()
        wait(browser, lambda d: js(d, "document.getElementById('watch-frame').complete && "
                                      "document.getElementById('watch-frame').naturalWidth") == 640, 30, "frame 1")
        assert browser.find_element(By.ID, "frame-reading").text.startswith("frame 1: state 0 seen")
        Select(browser.find_element(By.ID, "camera")).select_by_value("top")
        wait(browser, lambda d: "camera: top" in js(d, "window.studio.log"), 30, "the top camera")
    finally:
        studio.close()


LAB = (("(c, c)", ("GR", "GL", "TL")), ("(b, c)", ("GR", "KL", "TL")), ("(B, B)", ("TR", "TL")),
       ("(c, c)", ("GR", "GL", "TL")), ("(b, c)", ("GR", "KL", "TL")))
"""Five games, 14 primitives, each tie broken the person's way: the right box first in (c, c), the box
before the small ball in (b, c), the right large ball in (B, B); a restart after each game."""


@pytest.mark.slow
def test_many_games_from_the_keys_saved_opened_in_a_new_studio_and_imitated_from_every_start(tmp_path, browser):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    studio = Studio(tmp_path, speed=4.0)
    try:
        open_page(browser, studio.url)
        pressed = 0
        for start, actions in LAB:
            start_game(browser, start)
            for action in actions:
                demonstrate(browser, action, pressed)
                pressed += 1
            heads = game_heads(browser)
            assert any(h.startswith("game") and f"from {start}" in h for h in heads), heads
        demonstrate(browser, "KR", pressed)  # a wrong key in the last open game ...
        browser.find_element(By.ID, "undo").click()  # ... taken away again
        wait(browser, lambda d: len(table_rows(d, "demo-table")) == pressed, 60, "the undo")
        browser.find_element(By.ID, "save-name").send_keys("lab")
        browser.find_element(By.ID, "save").click()
        wait(browser, lambda d: d.find_elements(By.CSS_SELECTOR, "#saved li"), 60, "the save")
        saved = json.loads((tmp_path / "lab.json").read_text())
        assert [(g["start"], [s["a"] for s in g["steps"]]) for g in saved["games"]] == [(s, list(a)) for s, a in LAB]
        assert pressed == 14 and saved["recording"] == "lab.npz"
    finally:
        studio.close()

    again = Studio(tmp_path, speed=4.0)  # a new studio, the same folder
    try:
        open_page(browser, again.url)
        browser.find_element(By.ID, "list-files").click()
        wait(browser, lambda d: "lab.json" in [o.get_attribute("value") for o in
                                               d.find_elements(By.CSS_SELECTOR, "#open-file option")], 30, "the files")
        Select(browser.find_element(By.ID, "open-file")).select_by_value("lab.json")
        browser.find_element(By.ID, "open").click()
        wait(browser, lambda d: len(table_rows(d, "demo-table")) == 14, 30, "the opened demonstration")
        shown = [(r[1], r[2], r[4]) for r in table_rows(browser, "demo-table")]
        assert shown == saved_steps(saved)  # the same steps ...
        heads = game_heads(browser)
        assert [h.split(" from ")[1].split(":")[0] for h in heads] == [s for s, _ in LAB]  # ... game by game
        assert browser.find_element(By.ID, "replay").get_attribute("disabled") is None

        open_panel(browser, "imitate")
        browser.find_element(By.ID, "emulate-vs-imitate").click()
        wait(browser, lambda d: "imitation done" in js(d, "window.studio.log"), 300, "the imitations")
        result = js(browser, "window.studio.imitation")
        assert result["starts"] == ["(c, c)", "(b, c)", "(B, B)"]
        methods = result["methods"]
        assert methods["4.2.2:state-action"]["copied_tied"] == methods["4.2.2:state-action"]["tied_states"] == 3
        assert methods["4.2.2"]["copied_seen_ties"] == methods["4.2.2"]["seen_ties"] == 2
        assert all(m["cleared"] == m["starts"] == 3 for m in methods.values())  # the emulator: the same goal
        words = browser.find_element(By.ID, "imitation-words").text
        assert "copied your way" in words and "They differ in" in words and words == result["words"]
        rows = table_rows(browser, "imitation-table")
        assert [r[0] for r in rows] == ["(c, c)", "(b, c)", "(B, B)", "tied states"]
        assert rows[0][1].startswith("GL") and rows[0][2].startswith("GR") and rows[0][3].startswith("GR")
    finally:
        again.close()
