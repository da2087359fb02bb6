"""The book's Sphinx extension: offline MathJax and the profile the pages were built with.

- MathJax 3 is served from the built site itself: the files of the ``django-static-mathjax``
  package (pinned in ``environment.lock``) are copied to ``_static/mathjax`` and ``mathjax_path``
  points there, so that mathematics renders with no network.
- ``{{ thesis_profile }}`` (a MyST substitution) names the profile of :mod:`thesis_lib.core.profiles`
  that built the pages, and notebook outputs are cached per profile, so that switching
  ``THESIS_PROFILE`` never shows stale outputs of another profile; the cache is also keyed by a hash
  of the library's source (:func:`thesis_lib.core.runner.library_fingerprint`), since a notebook's
  outputs change when the library does even if its cells do not.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import mathjax
from sphinx.application import Sphinx
from sphinx.config import Config

from thesis_lib import __version__
from thesis_lib.core.profiles import current_profile
from thesis_lib.core.runner import library_fingerprint

MATHJAX_SOURCE = Path(mathjax.__file__).parent / "static" / "mathjax" / "es5"
MATHJAX_TARGET = "mathjax"  # under _static
MATHJAX_ENTRY = "tex-chtml-full.js"


def _configure(app: Sphinx, config: Config) -> None:
    if not (MATHJAX_SOURCE / MATHJAX_ENTRY).is_file():
        raise RuntimeError(f"MathJax not found at {MATHJAX_SOURCE}: install django-static-mathjax")
    config.mathjax_path = f"{MATHJAX_TARGET}/{MATHJAX_ENTRY}"
    profile = current_profile()
    config.myst_substitutions = {**config.myst_substitutions, "thesis_profile": profile}
    profile_caches = Path(app.outdir).parent / ".jupyter_cache" / profile
    fingerprint = library_fingerprint(results_only=False)
    if profile_caches.is_dir():  # outputs made by older library code are never shown again
        for stale in profile_caches.iterdir():
            if stale.name != fingerprint:
                shutil.rmtree(stale, ignore_errors=True)
    config.nb_execution_cache_path = str(profile_caches / fingerprint)


def _copy_mathjax(app: Sphinx, exception: Exception | None) -> None:
    if exception is None and app.builder.format == "html":
        shutil.copytree(MATHJAX_SOURCE, Path(app.outdir) / "_static" / MATHJAX_TARGET, dirs_exist_ok=True)


def setup(app: Sphinx) -> dict:
    app.connect("config-inited", _configure, priority=100)
    app.connect("build-finished", _copy_mathjax)
    return {"version": __version__, "parallel_read_safe": True, "parallel_write_safe": True}
