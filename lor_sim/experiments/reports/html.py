"""A report's Markdown as one self-contained HTML page (``index.html`` beside ``report.md``).

Pure: :func:`report_page` takes the Markdown a report wrote and the names of the figures and
videos in its folder, and returns the page's text; the command writes it.  The Markdown is
converted by Python-Markdown (its ``tables``, ``fenced_code``, ``sane_lists`` and ``toc``
extensions), which escapes text (a ``<`` or ``&`` in a label stays text).  On the page the
level-2 and level-3 headings are listed in a table of contents under the title, wide tables
scroll, and an image alone in its paragraph becomes a ``<figure>`` with its alt text as the
caption.  Figures and videos in the folder that the report does not show are added at the
end, each with a caption (:data:`MEDIA_CAPTIONS` for the files the commands write, else the
file name).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from html import escape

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
nav ul { margin: .2rem 0; padding-left: 1.4rem; }
.table-wrap { overflow-x: auto; margin: 1rem 0; }
table { border-collapse: collapse; font-size: .9rem; font-variant-numeric: tabular-nums; }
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

_IMAGES_PARAGRAPH = re.compile(r"<p>((?:\s*<img [^>]*>\s*)+)</p>")
_IMG = re.compile(r'<img alt="(?P<alt>[^"]*)" src="(?P<src>[^"]*)" ?/?>')
_MARKDOWN_IMAGE = re.compile(r"!\[[^\]]*\]\((?P<src>[^()\s]+)\)")


def _converter():
    import markdown

    return markdown.Markdown(extensions=["tables", "fenced_code", "sane_lists", "toc"],
                             extension_configs={"toc": {"toc_depth": "2-3"}})


def _figures(match: re.Match) -> str:
    return "\n".join(f'<figure><img src="{m["src"]}" alt="{m["alt"]}"><figcaption>{m["alt"]}</figcaption></figure>'
                     for m in _IMG.finditer(match[1]))


def markdown_html(markdown: str) -> tuple[str, str]:
    """``markdown`` as HTML, and its table of contents (level-2 and level-3 headings)."""
    converter = _converter()
    body = converter.convert(markdown)
    body = _IMAGES_PARAGRAPH.sub(_figures, body)
    body = body.replace("<table>", '<div class="table-wrap"><table>').replace("</table>", "</table></div>")
    return body, converter.toc_tokens


def _toc_html(tokens: list[dict]) -> str:
    def items(level_tokens):
        out = []
        for token in level_tokens:
            sub = f"\n<ul>\n{items(token['children'])}\n</ul>" if token["children"] else ""
            out.append(f'<li><a href="#{token["id"]}">{token["name"]}</a>{sub}</li>')
        return "\n".join(out)

    return f'<nav aria-label="Contents">\n<strong>Contents</strong>\n<ul>\n{items(tokens)}\n</ul>\n</nav>'


def shown_images(markdown: str) -> list[str]:
    """The ``src`` of every image the Markdown shows, in order."""
    return [m["src"] for m in _MARKDOWN_IMAGE.finditer(markdown)]


def unshown_media(markdown: str, media: Iterable[str]) -> tuple[list[str], list[str]]:
    """Of the folder's ``media`` (file names), the videos and the figures the report does not show."""
    media, shown = sorted(set(media)), set(shown_images(markdown))
    videos = [m for m in media if m.lower().endswith(VIDEO_SUFFIXES)]
    images = [m for m in media if m.lower().endswith(IMAGE_SUFFIXES) and m not in shown]
    return videos, images


def _media_markdown(markdown: str, media: Iterable[str]) -> tuple[str, list[str]]:
    """The sections of the videos and the other figures (Markdown for the figures, HTML for the videos)."""
    videos, images = unshown_media(markdown, media)
    extra, video_html = [], []
    if videos:
        extra.append("## Videos\n\nVIDEOS_HERE")
        video_html = [f'<figure><video controls preload="metadata" src="{escape(name, quote=True)}"></video>'
                      f"<figcaption>{escape(MEDIA_CAPTIONS.get(name, name))} (<code>{escape(name)}</code>)"
                      f"</figcaption></figure>" for name in videos]
    if images:
        extra.append("## Other figures in this folder\n\n" + "\n".join(
            f"![{MEDIA_CAPTIONS.get(name, name)}]({name})" for name in images))
    return "\n\n".join(extra), video_html


def report_page(markdown: str, media: Iterable[str] = (), title: str | None = None) -> str:
    """The whole page: ``markdown`` (a report's text) with a table of contents under its
    first heading, then the ``media`` (file names beside the page) it does not show: the
    videos, with controls, and the other figures.  ``title``: the page's title (default the
    first heading's text)."""
    extra, videos = _media_markdown(markdown, media)
    body, toc = markdown_html(markdown + ("\n\n" + extra if extra else ""))
    body = body.replace("<p>VIDEOS_HERE</p>", "\n".join(videos))
    first = re.search(r"^# (.+)$", markdown, re.M)
    title = title or (first[1].strip() if first else "lor_sim report")
    nav = _toc_html(toc)
    end_h1 = body.find("</h1>")
    body = body[:end_h1 + 5] + "\n" + nav + body[end_h1 + 5:] if end_h1 >= 0 else nav + "\n" + body
    return "\n".join([
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{escape(title)}</title>",
        f"<style>\n{STYLE}\n</style>",
        "</head>",
        "<body>",
        "<main>",
        body,
        "</main>",
        "</body>",
        "</html>",
        "",
    ])


__all__ = ["IMAGE_SUFFIXES", "MEDIA_CAPTIONS", "VIDEO_SUFFIXES", "markdown_html", "report_page", "shown_images",
           "unshown_media"]
