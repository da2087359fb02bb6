"""The whole book builds under the smoke profile with warnings as errors, and loads nothing from
another host (mathematics is rendered by a MathJax served from the site itself)."""

import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest

from conftest import ROOT


class Loads(HTMLParser):
    """Collects every URL a page loads by itself (scripts, styles, images, frames, media, fonts)."""

    LOADING = {"script": "src", "img": "src", "iframe": "src", "source": "src", "video": "src",
               "audio": "src", "embed": "src", "object": "data"}

    def __init__(self):
        super().__init__()
        self.urls = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag in self.LOADING and attrs.get(self.LOADING[tag]):
            self.urls.append(attrs[self.LOADING[tag]])
        if tag == "link" and attrs.get("href") and "stylesheet" in (attrs.get("rel") or "") + (
                attrs.get("as") or "") or tag == "link" and attrs.get("rel") in {"preload", "modulepreload", "icon"}:
            self.urls.append(attrs["href"])


REMOTE = re.compile(r"^(https?:)?//", re.I)


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("book")
    jupyter_book = Path(sys.executable).parent / "jupyter-book"
    done = subprocess.run(
        [str(jupyter_book), "build", ".", "--config", "book/_config.yml", "--toc", "book/_toc.yml",
         "--path-output", str(out), "-W", "-n", "--keep-going"],
        cwd=ROOT, capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stdout[-5000:] + done.stderr[-5000:]
    return out / "_build" / "html"


@pytest.mark.slow
def test_book_builds_with_every_page(built):
    assert (built / "index.html").is_file()
    background = built / "notebooks" / "background" / "mdp_experiments.html"
    text = background.read_text()
    assert text.count("<img") >= 3, "the Background notebook's figures are missing"
    assert "claims-ledger" in text
    assert "smoke" in (built / "book" / "intro.html").read_text()  # which profile built the pages


@pytest.mark.slow
def test_no_page_loads_anything_from_another_host(built):
    offenders = {}
    for page in built.rglob("*.html"):
        parser = Loads()
        parser.feed(page.read_text(errors="replace"))
        remote = [u for u in parser.urls if REMOTE.match(u)]
        if remote:
            offenders[str(page.relative_to(built))] = remote
    assert not offenders, offenders


@pytest.mark.slow
def test_mathjax_is_served_locally_with_its_fonts(built):
    page = (built / "book" / "chapters" / "background" / "mdp.html").read_text()
    match = re.search(r'<script[^>]+src="([^"]*tex-chtml-full\.js)"', page)
    assert match, "the MathJax script tag is missing"
    assert (built / "book" / "chapters" / "background" / match.group(1)).resolve().is_file()
    assert list((built / "_static" / "mathjax" / "output" / "chtml" / "fonts" / "woff-v2").glob("*.woff"))
    assert "\\(" in page or "\\[" in page  # the page holds mathematics for MathJax to typeset
