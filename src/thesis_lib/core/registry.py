"""The registry of every figure the book regenerates.

A figure has an id (``background/vi-vs-pi``, ``pvf/fig-6.22``: the Part, then the thesis's own figure
number or a descriptive name), a title, the notebook that shows it, a ``compute(profile) -> data``
function and a ``plot(data) -> Figure`` function. The two halves live in two places, on purpose:

- each Part's ``catalog`` module *declares* its ids with :class:`Declared` (id, title, notebook),
  importing nothing but this module, so that listing every id costs no import of torch or pymunk;
- each Part's ``plots`` module *registers* the same ids with :func:`register_figure`, binding the
  experiment that computes the data to the function that draws it.

:mod:`thesis_lib.book` joins the two; the notebooks and ``python -m thesis_lib reproduce`` both draw
through it, so the book and the command line cannot disagree.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Declared:
    """A figure as its Part's catalog declares it: id, title and the notebook that shows it."""

    id: str
    title: str
    notebook: str

    @property
    def part(self) -> str:
        return self.id.split("/", 1)[0]


@dataclass(frozen=True)
class FigureSpec:
    """A registered figure: ``plot(compute(profile))`` draws it."""

    id: str
    compute: Callable[[str | None], Any]
    plot: Callable[[Any], Any]


FIGURES: dict[str, FigureSpec] = {}


def register_figure(id: str, *, compute: Callable[[str | None], Any], plot: Callable[[Any], Any]) -> None:
    """Register ``compute(profile) -> data`` and ``plot(data) -> Figure`` as figure ``id``."""
    if id in FIGURES:
        raise ValueError(f"figure id {id!r} is registered twice")
    FIGURES[id] = FigureSpec(id, compute, plot)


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
