"""The book's figures and ledgers, by id: what the notebooks and ``python -m thesis_lib`` both call.

Every figure id is declared in its Part's ``catalog`` (read here without importing the Part) and
registered, with its compute and plot functions, by that Part's ``plots`` module, which this module
imports only when a figure of the Part is asked for. So ``figure_ids()`` costs no import of torch or
pymunk, and ``draw(id)`` imports exactly one Part.

- :func:`draw`: the matplotlib figure of an id under a profile (computed, or read from the cache);
- :func:`data`: the data behind it;
- :func:`reproduce`: the figure as PNG and its data as JSON, for ``python -m thesis_lib reproduce``;
- :func:`ledger`: the claims ledger of one Part, or of all;
- :func:`store`: recompute a stored reference run.
"""

from __future__ import annotations

import importlib
import json
from pathlib import Path
from types import ModuleType
from typing import Any

from thesis_lib.background import catalog as background_catalog
from thesis_lib.core import references, registry
from thesis_lib.core.claims import Ledger
from thesis_lib.core.profiles import current_profile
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


def draw(id: str, *, profile: str | None = None) -> Any:
    """The matplotlib figure ``id`` under ``profile``, computed (or read from the cache) and drawn."""
    spec = figure(id)
    return spec.plot(spec.compute(current_profile(profile)))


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
    name = id.replace("/", "_")  # ids hold dots (pvf/fig-6.22): never use with_suffix here
    png, data_path = out_dir / f"{name}.png", out_dir / f"{name}.json"
    fig.savefig(png, dpi=150)
    plt.close(fig)
    payload = {
        "id": id,
        "title": declared(id).title,
        "profile": profile,
        "data": registry.to_jsonable(values),
    }
    data_path.write_text(json.dumps(payload, indent=1))
    return png, data_path


def ledger(part: str | None = None, *, profile: str | None = None) -> Ledger:
    """The claims ledger of ``part`` (all Parts when ``None``), computing what is not cached."""
    profile = current_profile(profile)
    if part is not None and part not in CATALOGS:
        raise ValueError(f"unknown part {part!r}; parts with claims: " + ", ".join(ledger_parts()))
    parts = [part] if part is not None else ledger_parts()
    records = [r for p in parts for r in importlib.import_module(f"thesis_lib.{p}.ledger").claims(profile)]
    return Ledger(records, profile=profile)


def stored_runs() -> dict[str, tuple[str, str]]:
    """Every stored reference run: name -> (its Part, the module that registers it)."""
    return {
        name: (part, module) for part, catalog in CATALOGS.items() for name, module in catalog.STORED.items()
    }


def navigation_evaluate(agent: str, **options) -> dict:
    """Part II: ``agent``'s outcome rates on a suite (:func:`thesis_lib.navigation.agents.evaluate_agent`)."""
    return importlib.import_module("thesis_lib.navigation.agents").evaluate_agent(agent, **options)


def store(name: str, *, revalidate: bool = False) -> Path:
    """Recompute the stored run ``name`` with the library as it is, and write its JSON file; with
    ``revalidate``, repeat only its cheap check and record that today's code gives the same piece
    (:func:`thesis_lib.core.references.revalidate`)."""
    runs = stored_runs()
    if name not in runs:
        raise ValueError(f"unknown stored run {name!r}; stored runs: {', '.join(sorted(runs))}")
    importlib.import_module(runs[name][1])
    return references.revalidate(name) if revalidate else references.store(name)
