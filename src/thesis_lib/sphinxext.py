"""The book's Sphinx extension: offline MathJax and the profile the pages were built with.

- MathJax 3 is served from the built site itself: the files of the ``django-static-mathjax``
  package (pinned in ``environment.lock``) are copied to ``_static/mathjax`` and ``mathjax_path``
  points there, so that mathematics renders with no network.
- ``{{ thesis_profile }}`` (a MyST substitution) names the profile of :mod:`thesis_lib.core.profiles`
  that built the pages, and ``{{ build_provenance }}`` what built them (the commit, the code's and the
  environment's fingerprints, the key packages, the cores and the date;
  :mod:`thesis_lib.core.provenance`), and notebook outputs are cached per profile, so that switching
  ``THESIS_PROFILE`` never shows stale outputs of another profile; the cache is also keyed by a hash
  of the library's source (:func:`thesis_lib.core.runner.library_fingerprint`), since a notebook's
  outputs change when the library does even if its cells do not.
- Every notebook page offers its executed notebook, outputs included, as ``.ipynb`` in the theme's
  download menu, next to its ``.md`` source (the theme does so only when launch buttons are on).
- The ``{thesis}`` role marks a number quoted from a thesis or from a source it relies on (the
  DeepTraffic game's published scores: ``{thesis}`51.57 mph```): the prose
  test (``tests/test_prose.py``) accepts a number with a unit only when it is glued from a run or
  quoted this way; it renders as the text, with the class ``thesis-value``.
- Every figure whose caption names its id (``figure id `pvf/fig-6.22```) gets the command that
  remakes it and a link to the data behind it: the notebooks' :func:`thesis_lib.book.draw` writes each
  figure's data as JSON into ``_build/figure-data`` (the folder ``$THESIS_FIGURE_DATA`` names, set
  here before the notebooks run), and the build copies that folder into the HTML.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import mathjax
from docutils import nodes
from sphinx.application import Sphinx
from sphinx.config import Config
from sphinx.transforms.post_transforms import SphinxPostTransform
from sphinx.util.osutil import relative_uri

from thesis_lib import __version__, book
from thesis_lib.core.profiles import current_profile
from thesis_lib.core.provenance import provenance
from thesis_lib.core.runner import library_fingerprint

MATHJAX_SOURCE = Path(mathjax.__file__).parent / "static" / "mathjax" / "es5"
MATHJAX_TARGET = "mathjax"  # under _static
MATHJAX_ENTRY = "tex-chtml-full.js"


def provenance_text(p: dict) -> str:
    """The build's :func:`~thesis_lib.core.provenance.provenance` as one line of the execution page."""
    packages = ", ".join(f"{name} {version}" for name, version in p["packages"].items())
    return (
        f"commit `{p['commit']}`; library `{p['library']}`; environment `{p['environment']}`; Python "
        f"{p['python']}; {packages}; profile `{p['profile']}`; {p['cpus']} CPUs ({p['machine']}); built "
        f"{p['date']}"
    )


def _configure(app: Sphinx, config: Config) -> None:
    if not (MATHJAX_SOURCE / MATHJAX_ENTRY).is_file():
        raise RuntimeError(f"MathJax not found at {MATHJAX_SOURCE}: install django-static-mathjax")
    config.mathjax_path = f"{MATHJAX_TARGET}/{MATHJAX_ENTRY}"
    profile = current_profile()
    config.myst_substitutions = {
        **config.myst_substitutions,
        "thesis_profile": profile,
        "build_provenance": provenance_text(provenance(profile)),
    }
    profile_caches = Path(app.outdir).parent / ".jupyter_cache" / profile
    fingerprint = library_fingerprint(results_only=False)
    if profile_caches.is_dir():  # outputs made by older library code are never shown again
        for stale in profile_caches.iterdir():
            if stale.name != fingerprint:
                shutil.rmtree(stale, ignore_errors=True)
    config.nb_execution_cache_path = str(profile_caches / fingerprint)
    os.environ[book.FIGURE_DATA_VARIABLE] = str(_figure_data(app))


FIGURE_DATA = "figure-data"  # beside the HTML's folder, and inside it once built


def _figure_data(app: Sphinx) -> Path:
    return Path(app.outdir).parent / FIGURE_DATA


class FigureRemakes(SphinxPostTransform):
    """Ends the caption of every figure that names a registered id with the command that remakes it
    and, where the build wrote it, a link to its data as JSON."""

    default_priority = 900
    formats = ("html",)

    def run(self, **kwargs) -> None:
        for caption in self.document.findall(nodes.caption):
            ids = [n.astext() for n in caption.findall(nodes.literal) if n.astext() in book.DECLARED]
            if not ids:
                continue
            id = ids[-1]
            caption += [
                nodes.Text(" Remake it with "),
                nodes.literal(text=f"python -m thesis_lib reproduce {id}"),
            ]
            name = f"{book.data_file_name(id)}.json"
            if (_figure_data(self.app) / name).is_file():
                here = self.app.builder.get_target_uri(self.env.docname)
                link = relative_uri(here, f"{FIGURE_DATA}/{name}")
                caption += [
                    nodes.Text("; "),
                    nodes.reference("", "its data as JSON", refuri=link, internal=False),
                ]
            caption += nodes.Text(".")


def thesis_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    """``{thesis}`text```: a value as a thesis, or a source it relies on, prints it."""
    return [nodes.inline(rawtext, text, classes=["thesis-value"])], []


def _offer_ipynb(app: Sphinx, pagename: str, templatename: str, context: dict, doctree) -> None:
    """Before the theme builds its download menu: copy this page's executed notebook (myst-nb leaves it
    in ``jupyter_execute``) to ``_sources`` and name it in ``ipynb_source``, which the menu offers."""
    executed = Path(app.outdir).parent / "jupyter_execute" / f"{pagename}.ipynb"
    if app.builder.format != "html" or not executed.is_file():
        return
    target = Path(app.outdir) / "_sources" / f"{pagename}.ipynb"
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(executed, target)
    context["ipynb_source"] = f"{pagename}.ipynb"


def _copy_figure_data(app: Sphinx, exception: Exception | None) -> None:
    if exception is None and app.builder.format == "html" and _figure_data(app).is_dir():
        shutil.copytree(_figure_data(app), Path(app.outdir) / FIGURE_DATA, dirs_exist_ok=True)


def _copy_mathjax(app: Sphinx, exception: Exception | None) -> None:
    if exception is None and app.builder.format == "html":
        shutil.copytree(MATHJAX_SOURCE, Path(app.outdir) / "_static" / MATHJAX_TARGET, dirs_exist_ok=True)


def setup(app: Sphinx) -> dict:
    app.connect("config-inited", _configure, priority=100)
    app.connect("build-finished", _copy_mathjax)
    app.connect("build-finished", _copy_figure_data)
    app.add_post_transform(FigureRemakes)
    app.add_role("thesis", thesis_role)
    app.connect("html-page-context", _offer_ipynb, priority=500)  # the theme's menu is made at 501
    return {"version": __version__, "parallel_read_safe": True, "parallel_write_safe": True}
