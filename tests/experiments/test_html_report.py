"""``index.html``: the report's Markdown as one page -- the converter, and ``reproduce all``'s page."""

from __future__ import annotations

import functools
import json
import re
from html.parser import HTMLParser

import lor_sim
from lor_sim.experiments.reports.html import markdown_html, report_page

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}


class Page(HTMLParser):
    """Reads a page back: tags must nest and close; the tables' cells, the headings, the
    images, the videos and the links, each as the text a reader sees."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.errors, self.decl = [], [], None
        self.tables, self.headings, self.images, self.videos, self.links = [], [], [], [], []
        self.title, self.charset, self._text = "", None, None

    def handle_decl(self, decl):
        self.decl = decl

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag not in VOID:
            self.stack.append(tag)
        if tag == "meta" and "charset" in attrs:
            self.charset = attrs["charset"]
        elif tag == "img":
            self.images.append(attrs["src"])
        elif tag == "video":
            self.videos.append((attrs["src"], "controls" in attrs))
        elif tag == "a":
            self.links.append(attrs.get("href"))
        elif tag == "table":
            self.tables.append({"caption": "", "rows": []})
        elif tag == "tr":
            self.tables[-1]["rows"].append([])
        elif tag in ("td", "th", "caption", "title") or re.fullmatch("h[1-6]", tag):
            self._text = [tag, attrs.get("id"), ""]

    def handle_endtag(self, tag):
        if tag in VOID or not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes {self.stack[-1:] or 'nothing'}")
            return
        self.stack.pop()
        if self._text is None or self._text[0] != tag:
            return
        text = self._text[2].strip()
        if tag in ("td", "th"):
            self.tables[-1]["rows"][-1].append(text)
        elif tag == "caption":
            self.tables[-1]["caption"] = text
        elif tag == "title":
            self.title = text
        else:
            self.headings.append((int(tag[1]), self._text[1], text))
        self._text = None

    def handle_data(self, data):
        if self._text is not None:
            self._text[2] += data


def read_page(page: str) -> Page:
    parser = Page()
    parser.feed(page)
    parser.close()
    assert not parser.errors and not parser.stack, (parser.errors, parser.stack)
    return parser


def markdown_tables(markdown: str) -> list[list[list[str]]]:
    """The report's pipe tables read independently of the converter (the reports escape no
    pipe in a cell): rows of cells, the rule dropped, bold and code marks removed."""
    tables, current = [], None
    for line in markdown.splitlines():
        if not line.startswith("|"):
            current = None
            continue
        cells = [c.strip().replace("**", "").replace("`", "") for c in line.strip()[1:-1].split("|")]
        if all(re.fullmatch(":?-+:?", c) for c in cells):
            continue
        if current is None:
            current = []
            tables.append(current)
        current.append(cells)
    return tables


def test_a_table_with_special_characters_gives_the_right_cells_escaped():
    markdown = "\n".join([
        "Costs < 5 & more",
        "",
        "| name | value \\| pipe | code |",
        "|---|:---:|---:|",
        "| a < b | x & y | `p <r>` |",
        "| **B** | 1 | `&amp;` |",
    ])
    html, _ = markdown_html(markdown)
    assert "<p>Costs &lt; 5 &amp; more</p>" in html and '<div class="table-wrap"><table>' in html
    assert "<td>a &lt; b</td>" in html and '<td style="text-align: center;">x &amp; y</td>' in html
    assert '<td style="text-align: right;"><code>p &lt;r&gt;</code></td>' in html
    assert "<code>&amp;amp;</code>" in html and "<td><strong>B</strong></td>" in html
    table = read_page(html).tables[0]
    assert table["rows"] == [["name", "value | pipe", "code"], ["a < b", "x & y", "p <r>"], ["B", "1", "&amp;"]]


def test_figures_code_and_the_page_around_the_report():
    html, toc = markdown_html("# Top <1>\n\n## A\n\n* one\n* **two**\n\n![Fig. 1: a & b](f.png)\n\n"
                              "```\n<x> & y\n```")
    assert "Top &lt;1&gt;</h1>" in html and [t["id"] for t in toc] == ["a"]
    assert "<ul>\n<li>one</li>\n<li><strong>two</strong></li>\n</ul>" in html
    assert ('<figure><img src="f.png" alt="Fig. 1: a &amp; b"><figcaption>Fig. 1: a &amp; b</figcaption>'
            "</figure>") in html
    assert "<pre><code>&lt;x&gt; &amp; y\n</code></pre>" in html
    page = read_page(report_page("# T\n\n## A & B\n\n### a\n\n## A & B", media=["v.mp4", "f.png"]))
    assert page.decl == "DOCTYPE html" and page.charset == "utf-8" and page.title == "T"
    assert [h[1] for h in page.headings] == ["t", "a-b", "a", "a-b_1", "videos", "other-figures-in-this-folder"]
    assert {"#a-b", "#a", "#a-b_1", "#videos"} <= set(page.links) and page.videos == [("v.mp4", True)]
    assert page.images == ["f.png"]


def test_reproduce_all_writes_the_report_as_a_page(tmp_path, monkeypatch):
    """The symbolic ``reproduce all`` in a small configuration (few runs, one game size, a short
    alpha sweep and Table 4): ``index.html`` holds every heading and table of ``report.md``,
    cell for cell, its figures and the folder's videos."""
    from lor_sim.experiments.commands import compare as compare_command
    from lor_sim.experiments.commands import symbolic
    from lor_sim.experiments.tables import alpha_sweep

    monkeypatch.setattr(symbolic, "report_all", functools.partial(symbolic.report_all, scaling_slots=(1,),
                                                                  report_tasks=("recycling",)))
    monkeypatch.setattr(alpha_sweep, "sweep_alpha", functools.partial(alpha_sweep.sweep_alpha, n_steps=2000, chains=1))
    monkeypatch.setattr(compare_command, "compare", functools.partial(compare_command.compare, seeds=2, workers=1))
    out = tmp_path / "report"
    out.mkdir()
    (out / "demo.mp4").write_bytes(b"\0" * 16)  # a video another command left in the folder
    (out / ".demo.mp4.tmp-x1.mp4").write_bytes(b"\0")  # a killed writer's leftover: not shown
    report = lor_sim.reproduce("all", seeds=20, out=str(out), json=str(tmp_path / "all.json"), progress=False)

    index = out / "index.html"
    assert report["index_html"] == str(index)
    assert json.loads((tmp_path / "all.json").read_text())["index_html"] == str(index)
    text = index.read_text(encoding="utf-8")
    markdown, page = (out / "report.md").read_text(), read_page(text)
    assert page.decl == "DOCTYPE html" and page.charset == "utf-8" and page.title.startswith("lor_sim: the paper's")

    headings = [re.sub(r"^#+\s*", "", line).replace("**", "") for line in markdown.splitlines() if line.startswith("#")]
    assert [h[2] for h in page.headings][:len(headings)] == headings
    assert {"Table 1: known task (Methods 4.1.1-4.1.4)", "Table 2: Method 4.2.1", "Table 3: Method 4.2.2",
            "Taxonomy (§4.3, §6)", "Videos"} <= {h[2] for h in page.headings}
    assert {f"#{h[1]}" for h in page.headings if h[0] in (2, 3)} <= set(page.links)  # the table of contents

    ours = markdown_tables(markdown)
    assert [t["rows"] for t in page.tables] == ours and len(ours) >= 8
    table1 = page.tables[0]
    assert text.index("Table 1: % of the 200 learning steps") < text.index("<table>")  # its legend above it
    assert table1["rows"][0] == ["", "optimal", "paper", "suboptimal", "paper"]
    numbers = [re.findall(r"-?\d+\.\d+", " ".join(row)) for row in table1["rows"][1:]]
    assert numbers == [re.findall(r"-?\d+\.\d+", " ".join(row)) for row in ours[0][1:]] and all(numbers)
    assert "34.6 %" in table1["rows"][1]  # the paper's pure RL, beside ours

    assert len(page.images) == 7 and all((out / src).is_file() for src in page.images)
    assert sorted(page.images) == sorted(p.name for p in out.glob("*.png"))
    assert page.videos == [("demo.mp4", True)]
