"""The whole book builds under the smoke profile with warnings as errors, and loads nothing from
another host (mathematics is rendered by a MathJax served from the site itself)."""

import json
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest
from conftest import ROOT


class Loads(HTMLParser):
    """Collects every URL a page loads by itself: scripts, images, frames, media, and every
    ``<link>`` but the navigation ones (next, prev, index, search, ...), which only point."""

    LOADING = {
        "script": "src",
        "img": "src",
        "iframe": "src",
        "source": "src",
        "video": "src",
        "audio": "src",
        "embed": "src",
        "object": "data",
    }
    NAVIGATION = {
        "next",
        "prev",
        "index",
        "search",
        "canonical",
        "alternate",
        "author",
        "license",
        "help",
        "top",
        "up",
        "first",
        "last",
        "copyright",
    }

    def __init__(self):
        super().__init__()
        self.urls = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag in self.LOADING and attrs.get(self.LOADING[tag]):
            self.urls.append(attrs[self.LOADING[tag]])
        elif tag == "link" and attrs.get("href"):
            if not set((attrs.get("rel") or "").lower().split()) <= self.NAVIGATION:
                self.urls.append(attrs["href"])


REMOTE = re.compile(r"^(https?:)?//", re.I)


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("book")
    jupyter_book = Path(sys.executable).parent / "jupyter-book"
    done = subprocess.run(
        [
            str(jupyter_book),
            "build",
            ".",
            "--config",
            "book/_config.yml",
            "--toc",
            "book/_toc.yml",
            "--path-output",
            str(out),
            "-W",
            "-n",
            "--keep-going",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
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
    intro = (built / "book" / "intro.html").read_text()
    assert "built with the <strong>smoke</strong> profile" in intro  # which profile built the pages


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
    for sheet in built.rglob("*.css"):
        assert not re.search(r"(url\(|@import)\s*[\"']?(https?:)?//", sheet.read_text(errors="replace")), (
            sheet
        )


@pytest.mark.slow
def test_mathjax_is_served_locally_with_its_fonts(built):
    page = (built / "book" / "chapters" / "background" / "mdp.html").read_text()
    match = re.search(r'<script[^>]+src="([^"]*tex-chtml-full\.js)"', page)
    assert match, "the MathJax script tag is missing"
    assert (built / "book" / "chapters" / "background" / match.group(1)).resolve().is_file()
    assert list((built / "_static" / "mathjax" / "output" / "chtml" / "fonts" / "woff-v2").glob("*.woff"))
    assert "\\(" in page or "\\[" in page  # the page holds mathematics for MathJax to typeset


def test_the_load_detector_sees_remote_loads_and_ignores_links():
    parser = Loads()
    parser.feed(
        '<script src="https://cdn.example/mj.js"></script><a href="https://example.org">x</a>'
        '<link rel="stylesheet" href="//fonts.example/css"><link rel="next" href="https://n">'
        '<img src="_images/a.png">'
    )
    assert [u for u in parser.urls if REMOTE.match(u)] == ["https://cdn.example/mj.js", "//fonts.example/css"]


@pytest.mark.slow
def test_pages_offer_their_notebook_and_captions_say_how_to_remake_a_figure(built):
    page = built / "notebooks" / "background" / "mdp_experiments.html"
    text = page.read_text()
    notebook = re.search(r'href="([^"]*_sources/notebooks/background/mdp_experiments\.ipynb)"', text)
    assert notebook, "the download menu offers no .ipynb"
    executed = json.loads((page.parent / notebook.group(1)).resolve().read_text())
    assert any(c.get("outputs") for c in executed["cells"] if c["cell_type"] == "code")  # outputs included
    assert "python -m thesis_lib reproduce background/vi-vs-pi" in re.sub(r"<[^>]+>", "", text)
    data = re.search(r'href="([^"]*figure-data/background_vi-vs-pi\.json)"', text)
    assert data, "the caption does not link the figure's data"
    assert json.loads((page.parent / data.group(1)).resolve().read_text())["id"] == "background/vi-vs-pi"


@pytest.mark.slow
def test_the_overview_and_the_execution_page(built):
    overview = (built / "notebooks" / "overview.html").read_text()
    assert "claims-summary" in overview and "claims-headlines" in overview
    for href in re.findall(r'href="([^"#]*\.html)#(claim-[^"]+)"', overview):
        target = (built / "notebooks" / href[0]).resolve()
        assert f'id="{href[1]}"' in target.read_text(), href  # every headline links to its ledger row
    execution = (built / "book" / "execution.html").read_text()
    assert "notebooks/overview" in execution and "notebooks/pvf/conclusions" in execution


def chromium() -> str | None:
    """A headless-capable Chromium on this machine, if any."""
    return next((p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p), None)


#: The front page, the Background's mathematics, and one executed page per Part.
BROWSER_PAGES = (
    "book/intro.html",
    "book/chapters/background/mdp.html",
    "notebooks/overview.html",
    "notebooks/background/mdp_experiments.html",
    "notebooks/pvf/goal_transfer.html",
    "notebooks/navigation/training.html",
    "notebooks/highway/fqi_experiments.html",
)
UNRENDERED_TEX = re.compile(r"\\\(|\\\[|\$\$|\\begin\{")


#: The page's visible text, without code, scripts and what MathJax has typeset.
PAGE_TEXT = """(() => { const body = document.body.cloneNode(true);
  body.querySelectorAll('script, style, code, pre, textarea, mjx-container').forEach(n => n.remove());
  return body.textContent; })()"""
BROKEN_IMAGES = "Array.from(document.images).filter(i => !i.complete || i.naturalWidth === 0).map(i => i.src)"


@pytest.mark.slow
def test_a_real_browser_renders_the_pages_offline(built, tmp_path):
    browser = chromium()
    if browser is None:
        pytest.skip("no Chromium on this machine (apt-get install chromium gives one)")
    from cdp import Chromium

    with Chromium(browser, tmp_path) as chrome:
        for page in BROWSER_PAGES:
            session, requested = chrome.open((built / page).as_uri())
            elsewhere = [url for url in requested if not url.startswith(("file:", "data:", "blob:"))]
            assert not elsewhere, f"{page} asks another host for {elsewhere}"
            assert not chrome.evaluate(session, BROKEN_IMAGES), f"{page}: images that did not load"
            text = chrome.evaluate(session, PAGE_TEXT)
            assert not UNRENDERED_TEX.search(text), (
                f"{page}: TeX left unrendered: {UNRENDERED_TEX.findall(text)[:5]}"
            )
            if page == "book/chapters/background/mdp.html":
                assert chrome.evaluate(session, "document.querySelectorAll('mjx-container').length") > 10
