"""The manual: README.md a front door, the site's pages listed in its navigation, the command-line
reference generated from the options, the tables written from their JSON, the site built and looked
at in headless Chromium."""

from __future__ import annotations

import functools
import http.server
import re
import shutil
import subprocess
import sys
import threading

import pytest

from lor_sim.options import COMMANDS, GROUPS
from scripts import docs_cli, docs_figures
from tests.documents import DOCS, MKDOCS, README, ROOT, site_pages

HISTORY = re.compile(
    r"\b(in an earlier run|in (?:a|two|three) (?:quieter |later )?runs? earlier|the previous change"
    r"|before (?:this|the last) change|\d[\d.]* ?\w* earlier\)|x[\d.]+ earlier\)|issue \d+(?:'s)?\b"
    r"|its first run found|bit for bit as before|as it was before|no longer (?:the|a) default|the last session)",
    re.I)
"""Sentences about earlier runs or changes, which belong in the changelog."""


def test_the_readme_is_a_front_door():
    text = README.read_text()
    assert len(text.splitlines()) <= 250
    assert 'pip install -e . && lor-sim demo' in text  # the two set-up commands, as they were
    assert 'pip install -e ".[test]" && python -m pytest' in text
    for page in re.findall(r"\]\(docs/([\w-]+\.md)", text):
        assert (DOCS / page).is_file(), page


def test_every_page_is_in_the_navigation_and_every_entry_is_a_page():
    listed = site_pages()
    assert len(listed) == len(set(listed))
    assert sorted(p.name for p in listed) == sorted(p.name for p in DOCS.glob("*.md"))


def test_the_command_line_reference_is_the_one_the_options_give():
    page = (DOCS / "cli.md").read_text()
    assert page == docs_cli.reference(), "docs/cli.md is stale: run python scripts/docs_cli.py"
    for name, command in COMMANDS.items():
        assert f"`lor-sim {name}`" in page, name
        section = page.split(f"`lor-sim {name}`\n", 1)[1].split("\n#", 1)[0]
        for option in command.options:
            shown = option.flag if not option.positional else option.metavar or option.flag
            assert f"| `{shown}` |" in section, (name, option.flag)
    for group in GROUPS:
        assert f"`lor-sim {group}`" in page


def test_every_marked_table_is_its_json(tmp_path, monkeypatch):
    assert docs_figures.stale_pages() == [], "run python scripts/docs_figures.py write"
    marked = [p for p in docs_figures.PAGES if docs_figures.MARKED.search(p.read_text())]
    assert README in marked and DOCS / "results.md" in marked and DOCS / "benchmarks.md" in marked
    names = {m.group("name") for p in marked for m in docs_figures.MARKED.finditer(p.read_text())}
    assert names == set(docs_figures.FIGURES)
    for name in docs_figures.SOURCES:
        stamp = docs_figures.stamps()[name]
        assert re.fullmatch(r"[0-9a-f]{7,}(-dirty)?", stamp["commit"]) and "cores" in stamp["machine"]

    # the check can fail: a number changed in the JSON shows as a stale page
    docs = tmp_path / "docs"
    shutil.copytree(docs_figures.RESULTS, docs / "results")
    for source in docs_figures.SOURCES.values():
        shutil.copyfile(docs_figures.DOCS / source.file, docs / source.file)
    report = docs / "results" / "reproduce_all.json"
    report.write_text(report.read_text().replace('"mean": 0.', '"mean": 0.9', 1))
    monkeypatch.setattr(docs_figures, "DOCS", docs)
    monkeypatch.setattr(docs_figures, "RESULTS", docs / "results")
    monkeypatch.setattr(docs_figures, "STAMPS", docs / "results" / "stamps.json")
    assert "README.md" in docs_figures.stale_pages()


def test_no_page_but_the_changelog_speaks_of_earlier_runs_or_changes():
    pages = [README, *(p for p in site_pages() if p.name != "changelog.md")]
    found = [(p.name, m.group(0)) for p in pages for m in HISTORY.finditer(p.read_text())]
    assert found == []
    code = [(str(p.relative_to(ROOT)), m.group(0)) for p in (ROOT / "lor_sim").rglob("*.py")
            for m in HISTORY.finditer(p.read_text())]
    assert code == []


def _mkdocs():
    pytest.importorskip("mkdocs", reason='the site is built with the "docs" extra: pip install -e ".[docs]"')
    pytest.importorskip("material", reason='the site\'s theme comes with the "docs" extra: pip install -e ".[docs]"')
    pytest.importorskip("mkdocstrings", reason='the API reference comes with the "docs" extra: pip install -e ".[docs]"')


@pytest.fixture(scope="module")
def built_site(tmp_path_factory):
    """``mkdocs build --strict`` into a scratch folder: a warning (a broken link, a page left out of
    the navigation, a docstring mkdocstrings cannot read) fails it."""
    _mkdocs()
    site = tmp_path_factory.mktemp("site")
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site),
                          "--config-file", str(MKDOCS)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-4000:]
    return site


@pytest.mark.slow
def test_the_site_builds_strictly_with_every_page(built_site):
    for page in site_pages():
        name = "" if page.stem == "index" else page.stem + "/"
        assert (built_site / name / "index.html").is_file(), page.name
    api = (built_site / "api" / "index.html").read_text()
    assert "policy_walk" in api and "reproduce" in api  # the docstrings are in it


@pytest.mark.slow
def test_the_site_is_looked_at_in_headless_chromium(built_site):
    from lor_sim.studio.browser import browser_missing, chromium

    if browser_missing() is not None:
        pytest.skip(f"browser tests: {browser_missing()}")

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):  # the test's output stays the test's
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(Quiet, directory=str(built_site)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    driver = chromium()
    try:
        from selenium.webdriver.common.by import By
        from selenium.webdriver.support.ui import WebDriverWait

        loaded = "return Array.from(document.querySelectorAll('article img')).every(i => i.complete)"
        url = f"http://127.0.0.1:{server.server_address[1]}"
        driver.get(url + "/")
        WebDriverWait(driver, 30).until(lambda d: d.execute_script(loaded))
        links = [a.text for a in driver.find_elements(By.CSS_SELECTOR, "nav.md-nav--primary a")]
        assert any("The studio" in text for text in links) and any("Changelog" in text for text in links), links
        figure = driver.find_element(By.CSS_SELECTOR, "article img")
        assert driver.execute_script("return arguments[0].complete && arguments[0].naturalWidth", figure) > 100
        driver.get(url + "/results/")
        WebDriverWait(driver, 30).until(lambda d: d.execute_script(loaded))
        assert "Table 1" in driver.find_element(By.CSS_SELECTOR, "article h1, article h2").text + \
            driver.find_element(By.CSS_SELECTOR, "article").text
        images = driver.find_elements(By.CSS_SELECTOR, "article img")
        widths = {i.get_attribute("src").rsplit("/", 1)[-1]: driver.execute_script("return arguments[0].naturalWidth", i)
                  for i in images}
        assert len(widths) >= 5 and all(w > 100 for w in widths.values()), widths
        assert driver.find_elements(By.CSS_SELECTOR, "article table")
    finally:
        driver.quit()
        server.shutdown()
