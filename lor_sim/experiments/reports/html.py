"""A report's Markdown as one self-contained HTML page (``index.html`` beside ``report.md``).

Pure: :func:`report_page` takes the Markdown a report wrote and the names of the figures and
videos in its folder, and returns the page's text; the command writes it.  The converter
reads the subset of Markdown the reports write -- ATX headings, paragraphs, pipe tables
(GFM: ``\\|`` is a pipe inside a cell, code spans included), bullet and numbered lists,
fenced code, code spans, ``**bold**``, images and links -- and escapes every piece of text
with :func:`html.escape`, so a ``<`` or ``&`` in a label can never become markup.

On the page a paragraph directly above a table becomes the table's ``<caption>``, a
paragraph of images only becomes one ``<figure>`` per image with its alt text as the
caption, and the level-2 and level-3 headings are listed in a table of contents.  Figures
and videos in the folder that the report does not show are added at the end, each with a
caption (:data:`MEDIA_CAPTIONS` for the files the commands write, else the file name).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from html import escape, unescape

MEDIA_CAPTIONS = {
    "demo.mp4": "lor-sim demo: the expert's games on the robot, then the games the robot plays with the "
                "policy it learnt from them",
    "demo_camera.mp4": "lor-sim demo --perception camera: the camera's raw video of the demonstration",
    "compare.mp4": "lor-sim demo --compare: the demonstrator and the learners side by side on the robot "
                   "(Table 4)",
    "demo_filmstrip.png": "Fig. 7: the robot imitating the learnt task, one tile per primitive of the first "
                          "imitated game",
}
"""Captions of the figures and videos that other commands write into a folder."""

VIDEO_SUFFIXES = (".mp4",)
IMAGE_SUFFIXES = (".png",)

STYLE = """
body { font: 15px/1.5 system-ui, -apple-system, "Segoe UI", sans-serif; color: #1f2328; margin: 0;
       background: #fff; }
main { max-width: 72rem; margin: 0 auto; padding: 1.5rem 2rem 4rem; }
h1 { font-size: 1.7rem; border-bottom: 1px solid #d0d7de; padding-bottom: .3rem; }
h2 { font-size: 1.35rem; margin-top: 2.5rem; border-bottom: 1px solid #eaeef2; padding-bottom: .2rem; }
h3 { font-size: 1.1rem; margin-top: 1.8rem; }
nav { background: #f6f8fa; border: 1px solid #d0d7de; border-radius: 6px; padding: .6rem 1.2rem; }
nav ol { margin: .2rem 0; padding-left: 1.4rem; }
.table-wrap { overflow-x: auto; margin: 1rem 0; }
table { border-collapse: collapse; font-size: .9rem; font-variant-numeric: tabular-nums; }
caption { caption-side: top; text-align: left; padding: 0 0 .4rem; color: #424a53; }
th, td { border: 1px solid #d0d7de; padding: .25rem .55rem; vertical-align: top; }
th { background: #f6f8fa; }
tbody tr:nth-child(even) { background: #fbfcfd; }
code { font: .88em ui-monospace, SFMono-Regular, Menlo, monospace; background: #eff1f3; padding: .05em .3em;
       border-radius: 4px; }
pre { background: #f6f8fa; padding: .8rem; overflow-x: auto; border-radius: 6px; }
pre code { background: none; padding: 0; }
figure { display: inline-block; margin: .8rem 1.2rem .8rem 0; vertical-align: top; }
figure img, figure video { max-width: 100%; border: 1px solid #d0d7de; }
figcaption { font-size: .88rem; color: #424a53; max-width: 40rem; }
""".strip()


# ------------------------------------------------------------------ inline text

_INLINE = re.compile(
    r"(?P<ticks>`+)(?P<code>.+?)(?P=ticks)(?!`)"
    r"|\\(?P<escaped>[!-/:-@\[-`{-~])"
    r"|!\[(?P<alt>[^\]]*)\]\((?P<src>[^()\s]+)\)"
    r"|\[(?P<label>[^\]]+)\]\((?P<href>[^()\s]+)\)"
    r"|\*\*(?P<strong>.+?)\*\*",
    re.S,
)
_IMAGE_LINE = re.compile(r"!\[(?P<alt>[^\]]*)\]\((?P<src>[^()\s]+)\)")
_SCHEME = re.compile(r"^([A-Za-z][A-Za-z0-9+.-]*):")


def _text(text: str) -> str:
    return escape(text, quote=False)


def _url(url: str) -> str:
    """``url`` as an attribute value; a scheme other than http(s) or mailto becomes ``#``."""
    scheme = _SCHEME.match(url)
    return escape("#" if scheme and scheme.group(1).lower() not in ("http", "https", "mailto") else url)


def inline_html(text: str) -> str:
    """One line (or paragraph) of Markdown text as escaped HTML: code spans, backslash
    escapes, images, links and ``**bold**``; everything else is text."""
    out, pos = [], 0
    for m in _INLINE.finditer(text):
        out.append(_text(text[pos:m.start()]))
        pos = m.end()
        if m["ticks"]:
            code = m["code"]
            if len(code) > 2 and code[0] == code[-1] == " " and code.strip():
                code = code[1:-1]
            out.append(f"<code>{_text(code)}</code>")
        elif m["escaped"] is not None:
            out.append(_text(m["escaped"]))
        elif m["src"] is not None:
            out.append(f'<img src="{_url(m["src"])}" alt="{escape(m["alt"])}">')
        elif m["href"] is not None:
            out.append(f'<a href="{_url(m["href"])}">{inline_html(m["label"])}</a>')
        else:
            out.append(f"<strong>{inline_html(m['strong'])}</strong>")
    out.append(_text(text[pos:]))
    return "".join(out)


def plain_text(text: str) -> str:
    """The text a reader sees of a line of Markdown (markup dropped, entities resolved)."""
    return unescape(re.sub(r"<[^>]+>", "", inline_html(text)))


# ------------------------------------------------------------------ blocks

_HEADING = re.compile(r"^(#{1,6})\s+(.*?)(?:\s+#+)?\s*$")
_RULE_CELL = re.compile(r"^:?-+:?$")
_BULLET = re.compile(r"^\s{0,3}[*+-]\s+(.*)$")
_NUMBERED = re.compile(r"^\s{0,3}\d{1,9}[.)]\s+(.*)$")
_FENCE = re.compile(r"^\s{0,3}(```+|~~~+)")


@dataclass
class Block:
    """One block of the Markdown: ``kind`` is heading, paragraph, table, list or code."""

    kind: str
    lines: list[str] = field(default_factory=list)
    level: int = 0


def split_row(line: str) -> list[str]:
    """The cells of a pipe-table row, stripped; ``\\|`` is a pipe inside a cell."""
    line = line.strip()
    if line.startswith("|"):
        line = line[1:]
    if line.endswith("|") and not line.endswith("\\|"):
        line = line[:-1]
    cells, cell, i = [], [], 0
    while i < len(line):
        if line[i] == "\\" and line[i + 1:i + 2] == "|":
            cell.append("|")
            i += 2
            continue
        if line[i] == "|":
            cells.append("".join(cell).strip())
            cell = []
        else:
            cell.append(line[i])
        i += 1
    cells.append("".join(cell).strip())
    return cells


def _is_rule(line: str) -> bool:
    return "-" in line and all(_RULE_CELL.match(c) for c in split_row(line))


def _is_table_start(lines: list[str], i: int) -> bool:
    return lines[i].lstrip().startswith("|") and i + 1 < len(lines) and _is_rule(lines[i + 1])


def _starts_block(lines: list[str], i: int) -> bool:
    line = lines[i]
    return bool(_HEADING.match(line) or _FENCE.match(line) or _BULLET.match(line) or _NUMBERED.match(line)
                or _is_table_start(lines, i))


def parse_blocks(markdown: str) -> list[Block]:
    """The Markdown's blocks in order (see the module docstring for the subset read)."""
    lines, blocks, i = markdown.splitlines(), [], 0
    while i < len(lines):
        line = lines[i]
        if not line.strip():
            i += 1
        elif fence := _FENCE.match(line):
            end = next((j for j in range(i + 1, len(lines)) if lines[j].strip().startswith(fence.group(1))),
                       len(lines))
            blocks.append(Block("code", lines[i + 1:end]))
            i = end + 1
        elif heading := _HEADING.match(line):
            blocks.append(Block("heading", [heading.group(2)], len(heading.group(1))))
            i += 1
        elif _is_table_start(lines, i):
            end = i + 2
            while end < len(lines) and lines[end].lstrip().startswith("|"):
                end += 1
            blocks.append(Block("table", lines[i:end]))
            i = end
        elif _BULLET.match(line) or _NUMBERED.match(line):
            i = _parse_list(lines, i, blocks)
        else:
            end = i + 1
            while end < len(lines) and lines[end].strip() and not _starts_block(lines, end):
                end += 1
            blocks.append(Block("paragraph", [s.strip() for s in lines[i:end]]))
            i = end
    return blocks


def _parse_list(lines: list[str], i: int, blocks: list[Block]) -> int:
    """One list from line ``i`` into ``blocks`` (level 1: numbered); returns the next line.
    An item runs on over its continuation lines; a blank line ends the list unless an item
    of the same kind follows."""
    marker = _NUMBERED if _NUMBERED.match(lines[i]) and not _BULLET.match(lines[i]) else _BULLET
    block = Block("list", [], int(marker is _NUMBERED))
    while i < len(lines):
        item = marker.match(lines[i])
        if item:
            block.lines.append(item.group(1).strip())
        elif lines[i].strip() and not _starts_block(lines, i):
            block.lines[-1] += "\n" + lines[i].strip()
        elif not lines[i].strip() and i + 1 < len(lines) and marker.match(lines[i + 1]):
            pass
        else:
            break
        i += 1
    blocks.append(block)
    return i


# ------------------------------------------------------------------ blocks as HTML


def table_html(lines: list[str], caption: str | None = None) -> str:
    """A pipe table (header, rule, rows) as an HTML table; rows are cut or padded to the header."""
    header = split_row(lines[0])
    align = []
    for cell in split_row(lines[1])[:len(header)]:
        side = ("center" if cell.startswith(":") and cell.endswith(":") else "right" if cell.endswith(":")
                else "left" if cell.startswith(":") else None)
        align.append(f' style="text-align: {side}"' if side else "")
    align += [""] * (len(header) - len(align))

    def row(cells: list[str], tag: str) -> str:
        cells = (cells + [""] * len(header))[:len(header)]
        return "<tr>" + "".join(f"<{tag}{a}>{inline_html(c)}</{tag}>" for c, a in zip(cells, align)) + "</tr>"

    out = ['<div class="table-wrap">', "<table>"]
    if caption is not None:
        out.append(f"<caption>{inline_html(caption)}</caption>")
    out += ["<thead>", row(header, "th"), "</thead>", "<tbody>"]
    out += [row(split_row(line), "td") for line in lines[2:]]
    out += ["</tbody>", "</table>", "</div>"]
    return "\n".join(out)


def figure_html(src: str, caption: str, tag: str = "img") -> str:
    """One figure (``tag="video"``: a video with controls) with its caption."""
    if tag == "video":
        media = (f'<video controls preload="metadata" src="{_url(src)}">'
                 f'<a href="{_url(src)}">{_text(src)}</a></video>')
    else:
        media = f'<img src="{_url(src)}" alt="{escape(plain_text(caption))}">'
    return f"<figure>{media}<figcaption>{inline_html(caption)}</figcaption></figure>"


def _images_only(lines: list[str]) -> bool:
    return all(_IMAGE_LINE.fullmatch(line) for line in lines)


class _Ids:
    """Unique ``id`` values from heading text."""

    def __init__(self):
        self.seen: dict[str, int] = {}

    def __call__(self, text: str) -> str:
        slug = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"
        n = self.seen.get(slug, 0)
        self.seen[slug] = n + 1
        return slug if n == 0 else f"{slug}-{n + 1}"


def blocks_html(blocks: list[Block], ids: _Ids, toc: list[tuple[int, str, str]]) -> list[str]:
    """Each block as HTML; the headings go into ``toc`` as ``(level, id, text)``."""
    out = []
    for k, block in enumerate(blocks):
        after = blocks[k + 1] if k + 1 < len(blocks) else None
        before = blocks[k - 1] if k else None
        if block.kind == "heading":
            text = plain_text(block.lines[0])
            anchor = ids(text)
            toc.append((block.level, anchor, text))
            out.append(f'<h{block.level} id="{anchor}">{inline_html(block.lines[0])}</h{block.level}>')
        elif block.kind == "table":
            caption = before.lines if before is not None and before.kind == "paragraph" \
                and not _images_only(before.lines) else None
            out.append(table_html(block.lines, None if caption is None else "\n".join(caption)))
        elif block.kind == "paragraph" and _images_only(block.lines):
            images = [_IMAGE_LINE.fullmatch(line) for line in block.lines]
            out.append("\n".join(figure_html(m["src"], m["alt"]) for m in images))
        elif block.kind == "paragraph":
            if after is not None and after.kind == "table":
                continue  # the table's caption
            out.append(f"<p>{inline_html(chr(10).join(block.lines))}</p>")
        elif block.kind == "list":
            tag = "ol" if block.level else "ul"
            out.append(f"<{tag}>\n" + "\n".join(f"<li>{inline_html(item)}</li>" for item in block.lines)
                       + f"\n</{tag}>")
        else:
            out.append("<pre><code>" + _text("\n".join(block.lines)) + "</code></pre>")
    return out


def markdown_html(markdown: str) -> str:
    """The Markdown subset as an HTML fragment (no page around it)."""
    return "\n".join(blocks_html(parse_blocks(markdown), _Ids(), []))


# ------------------------------------------------------------------ the page


def shown_images(markdown: str) -> list[str]:
    """The ``src`` of every image the Markdown shows, in order."""
    return [m["src"] for block in parse_blocks(markdown) if block.kind != "code"
            for line in block.lines for m in _INLINE.finditer(line) if m["src"] is not None]


def _toc_html(toc: list[tuple[int, str, str]]) -> str:
    items, open_sub = [], False
    for level, anchor, text in toc:
        link = f'<a href="#{anchor}">{_text(text)}</a>'
        if level == 3 and items:
            if not open_sub:
                items[-1] = items[-1].removesuffix("</li>") + "\n<ol>"
                open_sub = True
            items.append(f"<li>{link}</li>")
            continue
        if open_sub:
            items.append("</ol></li>")
            open_sub = False
        items.append(f"<li>{link}</li>")
    if open_sub:
        items.append("</ol></li>")
    return ('<nav aria-label="Contents">\n<strong>Contents</strong>\n<ol>\n' + "\n".join(items)
            + "\n</ol>\n</nav>")


def unshown_media(markdown: str, media: Iterable[str]) -> tuple[list[str], list[str]]:
    """Of the folder's ``media`` (file names), the videos and the figures the report does not show."""
    media, shown = sorted(set(media)), set(shown_images(markdown))
    videos = [m for m in media if m.lower().endswith(VIDEO_SUFFIXES)]
    images = [m for m in media if m.lower().endswith(IMAGE_SUFFIXES) and m not in shown]
    return videos, images


def report_page(markdown: str, media: Iterable[str] = (), title: str | None = None) -> str:
    """The whole page: ``markdown`` (a report's text) with a table of contents under its
    first heading, then the ``media`` (file names beside the page) it does not show: the
    videos, with controls, and the other figures.  ``title``: the page's title (default the
    first heading's text)."""
    ids, toc = _Ids(), []
    body = blocks_html(parse_blocks(markdown), ids, toc)
    videos, images = unshown_media(markdown, media)
    for heading, names, tag in (("Videos", videos, "video"), ("Other figures in this folder", images, "img")):
        if names:
            anchor = ids(heading)
            toc.append((2, anchor, heading))
            body.append(f'<h2 id="{anchor}">{_text(heading)}</h2>')
            body.append("\n".join(figure_html(n, f"{MEDIA_CAPTIONS.get(n, n)} (`{n}`)" if n in MEDIA_CAPTIONS
                                              else f"`{n}`", tag) for n in names))
    first = next((text for level, _, text in toc if level == 1), None)
    title = title or first or "lor_sim report"
    at = next((k + 1 for k, part in enumerate(body) if part.startswith("<h1")), 0)
    body.insert(at, _toc_html([t for t in toc if t[0] in (2, 3)]))
    return "\n".join([
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_text(title)}</title>",
        f"<style>\n{STYLE}\n</style>",
        "</head>",
        "<body>",
        "<main>",
        *body,
        "</main>",
        "</body>",
        "</html>",
        "",
    ])


__all__ = ["MEDIA_CAPTIONS", "inline_html", "markdown_html", "parse_blocks", "plain_text", "report_page",
           "shown_images", "split_row", "table_html",
           "unshown_media"]
