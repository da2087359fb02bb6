"""The reproduction ledger: each claim of a thesis, what we measured, and a computed verdict.

A :class:`ClaimRecord` is made by :func:`judge`, which applies a predicate to the measured value:
verdicts are computed from runs, never typed. A :class:`Ledger` renders records as a table in a
notebook (HTML), in a terminal (text) or as JSON.
"""

from __future__ import annotations

import enum
import html
import json
import re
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
    a truncated text); ``measured`` is the reproduction's value, formatted. ``tolerance`` says what
    counts as agreement and where that comes from: the thesis's printed precision, a noise floor
    measured in the book, or a choice (called a choice); for a claim that cannot be tested, why not.
    """

    id: str
    statement: str
    source: str
    thesis_value: str | None
    tolerance: str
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
    tolerance: str,
    thesis_value: str | None = None,
    fmt: Callable[[Any], str] = str,
) -> ClaimRecord:
    """Build a :class:`ClaimRecord` whose verdict is ``predicate(measured)``.

    A predicate returning ``True`` / ``False`` gives *confirmed* / *refuted*; it may also return a
    :class:`Verdict` (e.g. *partly*). ``tolerance`` (required, non-empty) is the row's declared
    tolerance and its source, in words (see :class:`ClaimRecord`).
    """
    if not isinstance(tolerance, str) or not tolerance.strip():
        raise ValueError(f"claim {id!r} needs a tolerance: what counts as agreement, and where it comes from")
    outcome = predicate(measured)
    if isinstance(outcome, Verdict):
        verdict = outcome
    elif isinstance(outcome, bool | np.bool_):
        verdict = Verdict.CONFIRMED if outcome else Verdict.REFUTED
    else:
        raise ValueError(f"predicate of claim {id!r} returned {outcome!r}, not a bool or Verdict")
    return ClaimRecord(id, statement, source, thesis_value, tolerance, fmt(measured), verdict)


def fraction_verdict(fraction: float) -> Verdict:
    """*confirmed* if a property held in every repetition, *refuted* if in none, else *partly*."""
    if not 0.0 <= fraction <= 1.0:
        raise ValueError(f"fraction must lie in [0, 1], got {fraction}")
    if fraction == 1.0:
        return Verdict.CONFIRMED
    return Verdict.REFUTED if fraction == 0.0 else Verdict.PARTLY


_COLUMNS = ("id", "statement", "source", "thesis_value", "tolerance", "measured", "verdict")
_HEADERS = ("id", "thesis's statement", "source", "thesis's value", "tolerance", "measured", "verdict")


def claim_anchor(part: str, claim_id: str) -> str:
    """The HTML id of claim ``claim_id``'s row in ``part``'s ledger (ids unique across the book)."""
    qualified = claim_id if claim_id.startswith(f"{part}/") else f"{part}/{claim_id}"
    return "claim-" + re.sub(r"[^a-z0-9]+", "-", qualified.lower()).strip("-")


@dataclass(frozen=True)
class Ledger:
    """A table of claim records; displays itself in notebooks. With ``part`` set, each HTML row has the
    id :func:`claim_anchor` gives it, which the results overview links to."""

    records: Sequence[ClaimRecord]
    profile: str | None = None
    part: str | None = None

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
            f"<tr{self._row_id(record)}>" + "".join(f"<td>{html.escape(cell)}</td>" for cell in row) + "</tr>"
            for record, row in zip(self.records, self.rows())
        )
        caption = (
            f"<caption>Claims ledger (profile: {html.escape(self.profile)})</caption>" if self.profile else ""
        )
        return (
            f'<table class="claims-ledger">{caption}<thead><tr>{head}</tr></thead>'
            f"<tbody>{body}</tbody></table>"
        )

    def _row_id(self, record: ClaimRecord) -> str:
        return f' id="{claim_anchor(self.part, record.id)}"' if self.part else ""

    def counts(self) -> dict[Verdict, int]:
        """How many claims have each verdict (every verdict listed, zeros included)."""
        return {v: sum(r.verdict is v for r in self.records) for v in Verdict}

    def __str__(self) -> str:
        return self.to_text()


@dataclass(frozen=True)
class Summary:
    """The results overview: per Part, the counts by verdict, and a table of its headline claims.

    ``parts`` maps a Part's title to its :class:`Ledger`; ``headlines`` lists ``(title, record, href)``
    rows, ``href`` the link to the record's row in its Part's ledger page (or ``None``).
    """

    parts: dict[str, Ledger]
    headlines: Sequence[tuple[str, ClaimRecord, str | None]]
    profile: str
    built: str

    def count_rows(self) -> list[list[str]]:
        rows = [
            [title, *map(str, ledger.counts().values()), str(len(ledger.records))]
            for title, ledger in self.parts.items()
        ]
        totals = [sum(ledger.counts()[v] for ledger in self.parts.values()) for v in Verdict]
        return [*rows, ["all", *map(str, totals), str(sum(totals))]]

    def to_text(self) -> str:
        heads = ["part", *(v.value for v in Verdict), "claims"]
        counts = [heads, *self.count_rows()]
        widths = [max(len(row[i]) for row in counts) for i in range(len(heads))]
        lines = [f"Results overview (profile {self.profile}, built {self.built})", ""]
        lines += ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in counts]
        lines += ["", "Headline claims:"]
        for title, record, _ in self.headlines:
            thesis = record.thesis_value if record.thesis_value is not None else "n/a"
            lines.append(f"- [{record.verdict.value}] {title}, {record.id}: {record.statement}")
            lines.append(f"    thesis: {thesis}; measured: {record.measured}")
        return "\n".join(lines)

    def to_json(self) -> str:
        return json.dumps(
            {
                "profile": self.profile,
                "built": self.built,
                "counts": {
                    t: {v.value: n for v, n in ledger.counts().items()} for t, ledger in self.parts.items()
                },
                "headlines": [{"part": t, **r.as_dict(), "href": href} for t, r, href in self.headlines],
            },
            indent=2,
        )

    def _repr_html_(self) -> str:
        esc = html.escape
        heads = ["part", *(v.value for v in Verdict), "claims"]
        counts = "".join(
            "<tr>" + "".join(f"<td>{esc(cell)}</td>" for cell in row) + "</tr>" for row in self.count_rows()
        )
        rows = []
        for title, r, href in self.headlines:
            name = f'<a href="{esc(href)}">{esc(r.id)}</a>' if href else esc(r.id)
            cells = [esc(title), name, esc(r.statement), esc(r.thesis_value or "n/a"), esc(r.measured)]
            rows.append(
                "<tr>"
                + "".join(f"<td>{c}</td>" for c in cells)
                + f'<td class="verdict">{esc(r.verdict.value)}</td></tr>'
            )
        headline_heads = ("part", "claim", "thesis's statement", "thesis's value", "measured", "verdict")
        return (
            f'<table class="claims-summary"><caption>Claims by verdict (profile: {esc(self.profile)}, '
            f"built {esc(self.built)})</caption><thead><tr>"
            + "".join(f"<th>{esc(h)}</th>" for h in heads)
            + f"</tr></thead><tbody>{counts}</tbody></table>"
            + '<table class="claims-headlines"><caption>Headline claims</caption><thead><tr>'
            + "".join(f"<th>{esc(h)}</th>" for h in headline_heads)
            + f"</tr></thead><tbody>{''.join(rows)}</tbody></table>"
        )

    def __str__(self) -> str:
        return self.to_text()
