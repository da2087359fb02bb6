"""The reproduction ledger: each claim of a thesis, what we measured, and a computed verdict.

A :class:`ClaimRecord` is made by :func:`judge`, which applies a predicate to the measured value:
verdicts are computed from runs, never typed. A :class:`Ledger` renders records as a table in a
notebook (HTML), in a terminal (text) or as JSON.
"""

from __future__ import annotations

import enum
import html
import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np


class Verdict(enum.Enum):
    """How a measured value bears on the thesis's claim."""

    CONFIRMED = "confirmed"
    PARTLY = "partly"
    REFUTED = "refuted"
    NOT_TESTABLE = "not testable"


@dataclass(frozen=True)
class ClaimRecord:
    """One row of the ledger.

    ``thesis_value`` is ``None`` when the thesis states no number (a theorem, or a value lost from
    a truncated text); ``measured`` is the reproduction's value, formatted.
    """

    id: str
    statement: str
    source: str
    thesis_value: str | None
    measured: str
    verdict: Verdict

    def as_dict(self) -> dict[str, Any]:
        row = asdict(self)
        row["verdict"] = self.verdict.value
        return row


def judge(
    *,
    id: str,
    statement: str,
    source: str,
    measured: Any,
    predicate: Callable[[Any], bool | Verdict],
    thesis_value: str | None = None,
    fmt: Callable[[Any], str] = str,
) -> ClaimRecord:
    """Build a :class:`ClaimRecord` whose verdict is ``predicate(measured)``.

    A predicate returning ``True`` / ``False`` gives *confirmed* / *refuted*; it may also return a
    :class:`Verdict` (e.g. *partly*).
    """
    outcome = predicate(measured)
    if isinstance(outcome, Verdict):
        verdict = outcome
    elif isinstance(outcome, bool | np.bool_):
        verdict = Verdict.CONFIRMED if outcome else Verdict.REFUTED
    else:
        raise ValueError(f"predicate of claim {id!r} returned {outcome!r}, not a bool or Verdict")
    return ClaimRecord(id, statement, source, thesis_value, fmt(measured), verdict)


def fraction_verdict(fraction: float) -> Verdict:
    """*confirmed* if a property held in every repetition, *refuted* if in none, else *partly*."""
    if not 0.0 <= fraction <= 1.0:
        raise ValueError(f"fraction must lie in [0, 1], got {fraction}")
    if fraction == 1.0:
        return Verdict.CONFIRMED
    return Verdict.REFUTED if fraction == 0.0 else Verdict.PARTLY


_COLUMNS = ("id", "statement", "source", "thesis_value", "measured", "verdict")
_HEADERS = ("id", "thesis's statement", "source", "thesis's value", "measured", "verdict")


@dataclass(frozen=True)
class Ledger:
    """A table of claim records; displays itself in notebooks."""

    records: Sequence[ClaimRecord]
    profile: str | None = None

    def rows(self) -> list[list[str]]:
        return [
            [str(r.as_dict()[c]) if r.as_dict()[c] is not None else "n/a" for c in _COLUMNS]
            for r in self.records
        ]

    def to_json(self) -> str:
        return json.dumps({"profile": self.profile, "claims": [r.as_dict() for r in self.records]}, indent=2)

    def to_text(self) -> str:
        rows = [list(_HEADERS), *self.rows()]
        widths = [min(60, max(len(row[i]) for row in rows)) for i in range(len(_HEADERS))]
        lines = []
        for k, row in enumerate(rows):
            cells = [cell if len(cell) <= w else cell[: w - 1] + "…" for cell, w in zip(row, widths)]
            lines.append("  ".join(cell.ljust(w) for cell, w in zip(cells, widths)).rstrip())
            if k == 0:
                lines.append("  ".join("-" * w for w in widths))
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        head = "".join(f"<th>{html.escape(h)}</th>" for h in _HEADERS)
        body = "".join(
            "<tr>" + "".join(f"<td>{html.escape(cell)}</td>" for cell in row) + "</tr>" for row in self.rows()
        )
        caption = (
            f"<caption>Claims ledger (profile: {html.escape(self.profile)})</caption>" if self.profile else ""
        )
        return (
            f'<table class="claims-ledger">{caption}<thead><tr>{head}</tr></thead>'
            f"<tbody>{body}</tbody></table>"
        )

    def __str__(self) -> str:
        return self.to_text()
