"""The results and benchmark tables of README.md and the site, written from the JSON they come from.

A page marks a generated table with a pair of comments; this script writes what lies between them
from a JSON file under ``docs/results/``, with a line saying which file, which command, which commit
and which machine the numbers come from:

    <!-- figure table1 -->
    ... written here ...
    <!-- /figure -->

    python scripts/docs_figures.py measure [NAME ...]  # run the commands, keep their JSON and its stamp
    python scripts/docs_figures.py write               # rewrite every marked table from the JSON
    python scripts/docs_figures.py check               # exit 1 where a page's table is not its JSON's

``measure`` runs ``lor-sim reproduce all`` (Tables 1-4, the alpha sweep), ``reproduce scaling``,
``reproduce tasks``, ``reproduce combined`` and ``scripts/bench.py`` with their defaults, keeps their
JSON (and the figures the pages show) under ``docs/``, and records in
``docs/results/stamps.json`` the commit (``-dirty`` when the tree had changes), the machine's cores
and CPU model and the date of each.  The tests run ``check``, so a table edited by hand, or a JSON
measured again without ``write``, fails them.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
RESULTS = DOCS / "results"
STAMPS = RESULTS / "stamps.json"
PAGES = (ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")))
SUBSECTION = 2
"""A report's own headings go this many levels down, under the section of the page that shows it."""
MARKED = re.compile(r"(<!-- figure (?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /figure -->)", re.S)


def _markdown_of(part: str | None) -> Callable[[dict], str]:
    """The Markdown a study wrote into its own JSON (``part``: where it sits in a bigger report)."""
    return lambda report: (report if part is None else report[part])["markdown"]


def _paper(name: str):
    from lor_sim.experiments.reports import paper

    return getattr(paper, name)


def _bench_table(results: dict) -> str:
    sys.path.insert(0, str(ROOT / "scripts"))
    import bench

    return bench.markdown_table(results)


@dataclass(frozen=True)
class Source:
    """A JSON file under ``docs/`` and the command that writes it (run from the repository's root,
    ``{tmp}`` a scratch folder it writes in); ``copied`` maps what it writes in ``{tmp}`` to where
    under ``docs/`` the pages show it, the JSON first."""

    command: tuple[str, ...]
    copied: tuple[tuple[str, str], ...]

    @property
    def file(self) -> str:
        return self.copied[0][1]


BENCH_SECTIONS = ("table1", "birl", "sparse", "game", "physics", "render", "demo", "compare", "solvers", "scale",
                  "perception", "studio")
"""The sections of ``scripts/bench.py`` whose figures its table shows (the peer IRL's section, which
the table leaves out, runs the peer for minutes on Taxi: ``scripts/bench_irl.py``)."""

SOURCES = {
    "reproduce-all": Source(("lor-sim", "reproduce", "all", "--out", "{tmp}", "--no-progress"),
                            (("report.json", "results/reproduce_all.json"),
                             ("figure4_method_4_1_2.png", "figure4_method_4_1_2.png"))),
    "scaling": Source(("lor-sim", "reproduce", "scaling", "--out", "{tmp}", "--json", "{tmp}/scaling.json"),
                      (("scaling.json", "results/scaling.json"), ("scaling.png", "scaling.png"))),
    "scaling-physics": Source(("lor-sim", "reproduce", "scaling", "--world", "physics", "--slots", "2", "3", "--out",
                               "{tmp}", "--json", "{tmp}/scaling_physics.json"),
                              (("scaling_physics.json", "results/scaling_physics.json"),)),
    "tasks": Source(("lor-sim", "reproduce", "tasks", "--out", "{tmp}", "--json", "{tmp}/tasks.json", "--no-progress"),
                    (("tasks.json", "tasks.json"), ("tasks.png", "tasks.png"))),
    "combined": Source(("lor-sim", "reproduce", "combined", "--out", "{tmp}", "--json", "{tmp}/combined.json",
                        "--no-progress"), (("combined.json", "combined.json"), ("combined.png", "combined.png"))),
    "bench": Source((sys.executable, "scripts/bench.py", "--json", "{tmp}/bench.json", "--only", *BENCH_SECTIONS),
                    (("bench.json", "results/bench.json"),)),
}
"""What the tables are written from.  ``reproduce all`` also writes the scaling, tasks and
combination studies, smaller; the pages show those commands' own runs with their defaults."""


FIGURES: dict[str, tuple[str, Callable[[dict], str]]] = {
    "table1": ("reproduce-all", lambda r: _paper("table1_markdown")(r["table1"])),
    "table2": ("reproduce-all", lambda r: _paper("table2_markdown")(r["table2"])),
    "table3": ("reproduce-all", lambda r: _paper("table3_markdown")(r["table3"])),
    "alpha": ("reproduce-all", lambda r: _paper("alpha_sweep_markdown")(r["sweep_alpha"])),
    "table4": ("reproduce-all", _markdown_of("table4")),
    "scaling": ("scaling", _markdown_of(None)),
    "scaling-physics": ("scaling-physics", _markdown_of(None)),
    "tasks": ("tasks", _markdown_of(None)),
    "combined": ("combined", _markdown_of(None)),
    "bench": ("bench", _bench_table),
}
"""Each marked table: the source it is written from and how."""


def machine() -> str:
    """``"2 cores, Intel(R) Xeon(R) ..."``: what a figure was measured on."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{os.cpu_count()} cores, {model}"


CODE = ("lor_sim", "scripts", "assets", "pyproject.toml")
"""What a measurement runs: a change here that is not committed marks its stamp ``-dirty``."""


def commit() -> str:
    """The short commit of the code that runs, ``-dirty`` when it has uncommitted changes."""
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", *CODE], cwd=ROOT,
                           capture_output=True, text=True)
    return head.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def stamps() -> dict:
    return json.loads(STAMPS.read_text()) if STAMPS.exists() else {}


def block(name: str) -> str:
    """What the page holds between the markers of figure ``name``."""
    source_name, render = FIGURES[name]
    source = SOURCES[source_name]
    data = json.loads((DOCS / source.file).read_text())
    stamp = stamps().get(source_name)
    if stamp is None:
        raise SystemExit(f"error: {STAMPS.name} has no stamp for {source_name}; run `measure {source_name}`")
    shown = " ".join("python" if word == sys.executable else word for word in source.command
                     if "{tmp}" not in word and word not in ("--out", "--json", "--no-progress"))
    table = re.sub(r"^(#+) ", lambda m: "#" * min(6, len(m[1]) + SUBSECTION) + " ", render(data).strip(), flags=re.M)
    return (f"{table}\n\n*Written by `scripts/docs_figures.py` from `docs/{source.file}` "
            f"(`{shown}`), measured at commit {stamp['commit']} on {stamp['machine']}, {stamp['date']}.*\n")


def rendered(text: str) -> str:
    """``text`` with every marked table written from its JSON."""
    def fill(match: re.Match) -> str:
        name = match.group("name")
        if name not in FIGURES:
            raise SystemExit(f"error: unknown figure {name!r}; known: {', '.join(FIGURES)}")
        return match.group(1) + block(name) + match.group(4)

    return MARKED.sub(fill, text)


def stale_pages() -> list[str]:
    """The pages whose marked tables are not what their JSON gives."""
    return [str(page.relative_to(ROOT)) for page in PAGES
            if MARKED.search(page.read_text()) and rendered(page.read_text()) != page.read_text()]


def write() -> list[Path]:
    from lor_sim.io import atomic_write_text

    changed = []
    for page in PAGES:
        text = page.read_text()
        new = rendered(text)
        if new != text:
            atomic_write_text(page, new)
            changed.append(page)
    return changed


def measure(names: list[str]) -> None:
    from lor_sim.io import atomic_write_json

    RESULTS.mkdir(parents=True, exist_ok=True)
    for name in names:
        source = SOURCES[name]
        measured_at = commit()
        with tempfile.TemporaryDirectory() as tmp:
            command = [word.replace("{tmp}", tmp) for word in source.command]
            print("running", " ".join(command), flush=True)
            subprocess.run(command, cwd=ROOT, check=True)
            for produced, shown in source.copied:
                shutil.copyfile(Path(tmp) / produced, DOCS / shown)
        record = stamps()
        record[name] = {"commit": measured_at, "machine": machine(), "date": datetime.date.today().isoformat()}
        atomic_write_json(STAMPS, record)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="verb", required=True)
    p = sub.add_parser("measure", help="run the commands and keep their JSON under docs/results/")
    p.add_argument("names", nargs="*", metavar="NAME", help=f"the sources to measure: {', '.join(SOURCES)} (default: all)")
    sub.add_parser("write", help="rewrite every marked table from its JSON")
    sub.add_parser("check", help="exit 1 where a page's table is not its JSON's")
    args = parser.parse_args(argv)
    if args.verb == "measure":
        unknown = [name for name in args.names if name not in SOURCES]
        if unknown:
            parser.error(f"unknown source {unknown[0]!r}; expected one of {', '.join(SOURCES)}")
        measure(args.names or list(SOURCES))
        args.verb = "write"
    if args.verb == "write":
        for page in write():
            print(f"wrote {page.relative_to(ROOT)}")
        return 0
    stale = stale_pages()
    for page in stale:
        print(f"{page}: a marked table differs from its JSON (run `python scripts/docs_figures.py write`)")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
