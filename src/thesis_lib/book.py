"""The book's figures and ledgers, by id: what the notebooks and ``python -m thesis_lib`` both call.

Every figure id is declared in its Part's ``catalog`` (read here without importing the Part) and
registered, with its compute and plot functions, by that Part's ``plots`` module, which this module
imports only when a figure of the Part is asked for. So ``figure_ids()`` costs no import of torch or
pymunk, and ``draw(id)`` imports exactly one Part.

- :func:`draw`: the matplotlib figure of an id under a profile (computed, or read from the cache);
- :func:`data`: the data behind it;
- :func:`reproduce`: the figure as PNG and its data as JSON, for ``python -m thesis_lib reproduce``;
- :func:`ledger`: the claims ledger of one Part, or of all;
- :func:`summary`: the results overview, computed from the ledgers;
- :func:`precompute`: each Part's independent experiments, side by side, cached (``make book`` runs it
  in the terminal first, where its progress bars show, so the pages then read results);
- :func:`parts_in_build`, :func:`part_toc`: the Parts a build holds (``make part``);
- :func:`store`: recompute a stored reference run.
"""

from __future__ import annotations

import datetime
import importlib
import json
import os
import posixpath
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

from thesis_lib.background import catalog as background_catalog
from thesis_lib.core import references, registry
from thesis_lib.core.claims import Ledger, StoredEvidence, Summary, claim_anchor
from thesis_lib.core.profiles import current_profile
from thesis_lib.core.provenance import provenance
from thesis_lib.core.registry import Declared
from thesis_lib.highway import catalog as highway_catalog
from thesis_lib.navigation import catalog as navigation_catalog
from thesis_lib.pvf import catalog as pvf_catalog

#: The Parts of the book, in its order, and their catalogs.
CATALOGS: dict[str, ModuleType] = {
    "background": background_catalog,
    "pvf": pvf_catalog,
    "navigation": navigation_catalog,
    "highway": highway_catalog,
}
DECLARED: dict[str, Declared] = {d.id: d for catalog in CATALOGS.values() for d in catalog.FIGURES}


def figure_ids() -> list[str]:
    """Every figure id of the book, sorted."""
    return sorted(DECLARED)


def ledger_parts() -> list[str]:
    """The Parts that have a claims ledger, sorted."""
    return sorted(CATALOGS)


def declared(id: str) -> Declared:
    """The declaration of figure ``id``; a ``ValueError`` lists the valid ids otherwise."""
    if id not in DECLARED:
        raise ValueError(f"unknown figure id {id!r}; figure ids: " + ", ".join(figure_ids()))
    return DECLARED[id]


def figure(id: str) -> registry.FigureSpec:
    """The registered compute and plot functions of figure ``id`` (importing its Part's plots module)."""
    part = declared(id).part
    importlib.import_module(f"thesis_lib.{part}.plots")
    if id not in registry.FIGURES:
        raise RuntimeError(
            f"figure {id!r} is declared in thesis_lib.{part}.catalog but thesis_lib.{part}.plots "
            "does not register it"
        )
    return registry.FIGURES[id]


def data(id: str, *, profile: str | None = None) -> Any:
    """The data behind figure ``id`` under ``profile`` (computed, or read from the result cache)."""
    return figure(id).compute(current_profile(profile))


#: Set by the book's Sphinx extension: the folder where :func:`draw` leaves each figure's data as JSON,
#: which the build then copies into the HTML and links from the figure's caption.
FIGURE_DATA_VARIABLE = "THESIS_FIGURE_DATA"


def data_file_name(id: str) -> str:
    """The file name of figure ``id``'s PNG or JSON, without suffix (ids hold dots and slashes)."""
    return id.replace("/", "_")


def draw(id: str, *, profile: str | None = None) -> Any:
    """The matplotlib figure ``id`` under ``profile``, computed (or read from the cache) and drawn;
    inside a book build (``$THESIS_FIGURE_DATA`` set) its data is also written there as JSON."""
    spec, profile = figure(id), current_profile(profile)
    values = spec.compute(profile)
    if os.environ.get(FIGURE_DATA_VARIABLE):
        folder = Path(os.environ[FIGURE_DATA_VARIABLE])
        folder.mkdir(parents=True, exist_ok=True)
        (folder / f"{data_file_name(id)}.json").write_text(_data_json(id, profile, values))
    return spec.plot(values)


def _data_json(id: str, profile: str, values: Any) -> str:
    payload = {
        "id": id,
        "title": declared(id).title,
        "profile": profile,
        "provenance": provenance(profile),
        "data": registry.to_jsonable(values),
    }
    return json.dumps(payload, indent=1)


def reproduce(id: str, *, profile: str | None = None, out_dir: Path | str = ".") -> tuple[Path, Path]:
    """Regenerate figure ``id`` under ``profile``: write ``<out>/<id>.png`` and its data as JSON."""
    import matplotlib  # the backend is chosen before pyplot is first imported, by the Part's plots

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spec, profile = figure(id), current_profile(profile)
    values = spec.compute(profile)
    fig = spec.plot(values)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    name = data_file_name(id)  # ids hold dots (pvf/fig-6.22): never use with_suffix here
    png, data_path = out_dir / f"{name}.png", out_dir / f"{name}.json"
    fig.savefig(png, dpi=150)
    plt.close(fig)
    data_path.write_text(_data_json(id, profile, values))
    return png, data_path


def ledger(part: str | None = None, *, profile: str | None = None) -> Ledger:
    """The claims ledger of ``part`` (all Parts when ``None``), computing what is not cached."""
    profile = current_profile(profile)
    if part is not None and part not in CATALOGS:
        raise ValueError(f"unknown part {part!r}; parts with claims: " + ", ".join(ledger_parts()))
    parts = [part] if part is not None else ledger_parts()
    records = [r for p in parts for r in importlib.import_module(f"thesis_lib.{p}.ledger").claims(profile)]
    return Ledger(records, profile=profile, part=part)


#: The page of the results overview, whose links to the ledgers' rows are relative to it.
OVERVIEW_PAGE = "notebooks/overview"


def summary(parts: Sequence[str] | None = None, *, profile: str | None = None) -> Summary:
    """The results overview of ``parts`` (every Part when ``None``, in the book's order): counts by
    verdict and the headline claims each Part's catalog lists, linked to their ledger rows."""
    profile = current_profile(profile)
    parts = list(CATALOGS) if parts is None else list(parts)
    unknown = [p for p in parts if p not in CATALOGS]
    if unknown:
        raise ValueError(f"unknown parts {unknown}; parts: " + ", ".join(CATALOGS))
    ledgers, headlines = {}, []
    for part in parts:
        catalog, book_ledger = CATALOGS[part], ledger(part, profile=profile)
        ledgers[catalog.TITLE] = book_ledger
        by_id = {r.id: r for r in book_ledger.records}
        page = posixpath.relpath(
            catalog.LEDGER_NOTEBOOK.removesuffix(".md"), posixpath.dirname(OVERVIEW_PAGE)
        )
        for claim_id in catalog.HEADLINE_CLAIMS:
            if claim_id not in by_id:
                raise RuntimeError(
                    f"{part}'s catalog lists headline claim {claim_id!r}, which its ledger lacks"
                )
            href = f"{page}.html#{claim_anchor(part, claim_id)}"
            headlines.append((catalog.TITLE, by_id[claim_id], href))
    built = datetime.date.today().isoformat()
    return Summary(
        ledgers, headlines, profile=profile, built=built, stored=stored_evidence(parts, ledgers, profile)
    )


def stored_evidence(parts: Sequence[str], ledgers: dict[str, Ledger], profile: str) -> list[StoredEvidence]:
    """The stored runs that ``profile`` reads for ``parts`` (their ``read_by``), and any a ledger row's
    measurement cites, with the rows that cite them and their cost."""
    evidence = []
    for name, (part, module) in stored_runs().items():
        if part not in parts:
            continue
        importlib.import_module(module)
        run, spec = references.load(name), references.spec(name)
        title = CATALOGS[part].TITLE
        rows = tuple(f"{r.id}" for r in ledgers[title].records if name in r.measured)
        if not rows and profile not in spec.read_by:
            continue
        p = run.provenance
        check = spec.check_doc or "no check: any change of its code needs the record re-made"
        if spec.unchecked:
            check += (
                f" It cannot run {', '.join(spec.unchecked)} for every setting ({spec.unchecked_why}): "
                "a change there needs the record re-made."
            )
        evidence.append(
            StoredEvidence(
                name, title, spec.notebook, rows, p["wall_time_s"] / 60, p["machine"], p["command"], check
            )
        )
    return evidence


def precompute(part: str | None = None, *, profile: str | None = None) -> dict[str, int]:
    """Run the independent experiments of ``part`` (every Part when ``None``) side by side and cache
    them; returns how many runs each Part computed (Parts with no such list are left out)."""
    parts = list(CATALOGS) if part is None else [part]
    if part is not None and part not in CATALOGS:
        raise ValueError(f"unknown part {part!r}; parts: " + ", ".join(CATALOGS))
    done = {}
    for name in parts:
        module = importlib.import_module(f"thesis_lib.{name}.ledger")
        if hasattr(module, "precompute"):
            done[name] = module.precompute(profile)
    return done


#: ``make part PART=...`` sets this to the Parts it builds (the Background always among them).
PARTS_VARIABLE = "THESIS_PARTS"


def part_toc(toc: dict, parts: Sequence[str]) -> dict:
    """The table of contents ``toc`` (``book/_toc.yml``, parsed) cut to ``parts``: the sections whose
    pages belong to one of them (``notebooks/<part>/``, ``book/chapters/<part>/``) and those that
    belong to no Part (the results, the back matter)."""
    unknown = [p for p in parts if p not in CATALOGS]
    if unknown:
        raise ValueError(f"unknown parts {unknown}; parts: " + ", ".join(CATALOGS))

    def owner(section: dict) -> str | None:
        for chapter in section.get("chapters", []):
            for part in CATALOGS:
                if chapter["file"].startswith((f"notebooks/{part}/", f"book/chapters/{part}/")):
                    return part
        return None

    return {**toc, "parts": [s for s in toc["parts"] if owner(s) in (None, *parts)]}


def parts_in_build() -> list[str]:
    """The Parts of the book being built: those ``$THESIS_PARTS`` names (comma-separated), else all."""
    named = [p for p in os.environ.get(PARTS_VARIABLE, "").split(",") if p]
    unknown = [p for p in named if p not in CATALOGS]
    if unknown:
        raise ValueError(f"{PARTS_VARIABLE} names unknown parts {unknown}; parts: " + ", ".join(CATALOGS))
    return [p for p in CATALOGS if p in named] if named else list(CATALOGS)


def execute_notebook(path: Path | str, *, out_root: Path | str = "_build/executed") -> Path:
    """Execute the MyST notebook ``path`` (a page of the book) as a reader would, in a fresh kernel
    in its own folder, under ``$THESIS_PROFILE``; write it with its outputs as ``.ipynb`` under
    ``out_root`` (same relative path) and return that path. A failing cell raises, naming it."""
    import jupytext  # the book's tooling: imported only when a notebook is run
    from nbclient import NotebookClient

    path = Path(path)
    notebook = jupytext.read(path) if path.suffix == ".md" and path.is_file() else None
    if notebook is None or "kernelspec" not in notebook.metadata:  # a page with code declares its kernel
        raise ValueError(f"not a notebook page of the book (a MyST .md file with a kernel): {str(path)!r}")
    NotebookClient(
        notebook, timeout=None, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    ).execute()
    relative = (
        path.resolve().relative_to(Path.cwd().resolve())
        if path.resolve().is_relative_to(Path.cwd().resolve())
        else Path(path.name)
    )
    target = Path(out_root) / relative.with_suffix(".ipynb")
    target.parent.mkdir(parents=True, exist_ok=True)
    jupytext.write(notebook, target, fmt="ipynb")
    return target


def stored_runs() -> dict[str, tuple[str, str]]:
    """Every stored reference run: name -> (its Part, the module that registers it)."""
    return {
        name: (part, module) for part, catalog in CATALOGS.items() for name, module in catalog.STORED.items()
    }


def navigation_evaluate(agent: str, **options) -> dict:
    """Part II: ``agent``'s outcome rates on a suite (:func:`thesis_lib.navigation.agents.evaluate_agent`)."""
    return importlib.import_module("thesis_lib.navigation.agents").evaluate_agent(agent, **options)


def highway_reference(profile: str | None = None) -> dict:
    """Part III: the reference driver, its thresholds chosen on selection runs and scored on the
    evaluation and held-out runs (:func:`thesis_lib.highway.reference.reference_driver`)."""
    reference = importlib.import_module("thesis_lib.highway.reference")
    return reference.summary(reference.reference_driver(profile))


def store(name: str, *, revalidate: bool = False) -> Path:
    """Recompute the stored run ``name`` with the library as it is, and write its JSON file; with
    ``revalidate``, repeat only its cheap check and record that today's code gives the same piece
    (:func:`thesis_lib.core.references.revalidate`)."""
    runs = stored_runs()
    if name not in runs:
        raise ValueError(f"unknown stored run {name!r}; stored runs: {', '.join(sorted(runs))}")
    importlib.import_module(runs[name][1])
    return references.revalidate(name) if revalidate else references.store(name)
