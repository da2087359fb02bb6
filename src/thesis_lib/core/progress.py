"""Progress bars for long loops: tqdm, shown on an interactive terminal, silent in CI logs and builds.

``THESIS_PROGRESS=1`` forces the bars on, ``THESIS_PROGRESS=0`` forces them off; otherwise tqdm shows
them only when standard error is a terminal (and never when ``CI`` is set).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator
from typing import TypeVar

from tqdm.std import tqdm

T = TypeVar("T")


def _disabled() -> bool | None:
    forced = os.environ.get("THESIS_PROGRESS", "").strip()
    if forced in {"0", "1"}:
        return forced == "0"
    if os.environ.get("CI"):
        return True
    return None  # tqdm decides: off when not writing to a terminal


def progress(iterable: Iterable[T], *, desc: str, total: int | None = None) -> Iterator[T]:
    """Wrap ``iterable`` in a tqdm bar labelled ``desc``."""
    return iter(tqdm(iterable, desc=desc, total=total, disable=_disabled(), leave=False))
