"""The registry of every figure and claims ledger the book regenerates.

Experiment modules register their figures with :func:`register_figure` (an id such as
``background/vi-vs-pi`` or ``pvf/fig-6.22``, the notebook that shows it, and a plotting function)
and their claims with :func:`register_claims`. The command line (:mod:`thesis_lib.cli`) lists them
and regenerates any one of them without building the book.
"""

from __future__ import annotations

import dataclasses
import importlib
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from thesis_lib.claims import ClaimRecord, Ledger
from thesis_lib.profiles import current_profile

#: Modules whose import registers figures and claims, one per chapter.
EXPERIMENT_MODULES: tuple[str, ...] = (
    "thesis_lib.experiments.background",
    "thesis_lib.experiments.pvf",
    "thesis_lib.experiments.pvf_ablation",
    "thesis_lib.experiments.pvf_scaling",
    "thesis_lib.experiments.navigation_world",
    "thesis_lib.experiments.navigation",
    "thesis_lib.experiments.navigation_ablation",
    "thesis_lib.experiments.navigation_deploy",
    "thesis_lib.experiments.highway",
    "thesis_lib.experiments.highway_env_check",
    "thesis_lib.experiments.highway_scale",
    "thesis_lib.experiments.highway_clones",
)


@dataclass(frozen=True)
class FigureSpec:
    """A registered figure: ``plot(compute(profile))`` draws it."""

    id: str
    title: str
    notebook: str
    compute: Callable[[str], Any]
    plot: Callable[[Any], Any]


@dataclass(frozen=True)
class ClaimsSpec:
    """A registered claims ledger: ``compute(profile)`` returns its records."""

    part: str
    notebook: str
    compute: Callable[[str], list[ClaimRecord]]


FIGURES: dict[str, FigureSpec] = {}
CLAIMS: dict[str, ClaimsSpec] = {}


def register_figure(id: str, *, title: str, notebook: str, plot: Callable[[Any], Any]):
    """Decorator registering ``compute(profile) -> data`` as the data of figure ``id``."""

    def decorator(compute: Callable[[str], Any]) -> Callable[[str], Any]:
        if id in FIGURES:
            raise ValueError(f"figure id {id!r} is registered twice")
        FIGURES[id] = FigureSpec(id, title, notebook, compute, plot)
        return compute

    return decorator


def register_claims(part: str, *, notebook: str):
    """Decorator registering ``compute(profile) -> list[ClaimRecord]`` as the ledger of ``part``."""

    def decorator(compute: Callable[[str], list[ClaimRecord]]):
        if part in CLAIMS:
            raise ValueError(f"claims of part {part!r} are registered twice")
        CLAIMS[part] = ClaimsSpec(part, notebook, compute)
        return compute

    return decorator


def load() -> None:
    """Import every experiment module, so that all figures and claims are registered."""
    for module in EXPERIMENT_MODULES:
        importlib.import_module(module)


def figure(id: str) -> FigureSpec:
    """The registered figure ``id``; a ``ValueError`` lists the valid ids otherwise."""
    load()
    if id not in FIGURES:
        raise ValueError(f"unknown figure id {id!r}; registered ids: " + ", ".join(sorted(FIGURES)))
    return FIGURES[id]


def draw(id: str, *, profile: str | None = None) -> Any:
    """The matplotlib figure ``id`` under ``profile``, computed (or read from the cache) and drawn."""
    spec = figure(id)
    return spec.plot(spec.compute(current_profile(profile)))


def to_jsonable(value: Any) -> Any:
    """Plain JSON data from experiment results (dataclasses, arrays, numpy scalars, mappings)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, bytes):  # e.g. an animation: its size, not its content
        return {"bytes": len(value)}
    if value is None or isinstance(value, str | int | float | bool):
        return value
    return {"type": type(value).__name__, "repr": repr(value)[:500]}  # e.g. a fitted estimator


def reproduce(id: str, *, profile: str | None = None, out_dir: Path | str = ".") -> tuple[Path, Path]:
    """Regenerate figure ``id`` under ``profile``: write ``<out>/<id>.png`` and its data as JSON."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spec = figure(id)
    profile = current_profile(profile)
    data = spec.compute(profile)
    fig = spec.plot(data)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    name = id.replace("/", "_")  # ids hold dots (pvf/fig-6.22): never use with_suffix here
    png, data_path = out_dir / f"{name}.png", out_dir / f"{name}.json"
    fig.savefig(png, dpi=150)
    plt.close(fig)
    payload = {"id": id, "title": spec.title, "profile": profile, "data": to_jsonable(data)}
    data_path.write_text(json.dumps(payload, indent=1))
    return png, data_path


def ledger(part: str | None = None, *, profile: str | None = None) -> Ledger:
    """The claims ledger of ``part`` (all parts when ``None``), computing what is not cached."""
    load()
    profile = current_profile(profile)
    if part is not None and part not in CLAIMS:
        raise ValueError(f"unknown part {part!r}; parts with claims: " + ", ".join(sorted(CLAIMS)))
    parts = [part] if part is not None else sorted(CLAIMS)
    records = [record for p in parts for record in CLAIMS[p].compute(profile)]
    return Ledger(records, profile=profile)
