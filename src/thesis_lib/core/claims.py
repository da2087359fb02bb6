"""The reproduction ledger: each claim of a thesis, what we measured, and a computed verdict.

A :class:`ClaimRecord` is made by :func:`judge`, which applies a predicate to the measured value:
verdicts are computed from runs, never typed. A :class:`Ledger` renders records as a table in a
notebook (HTML), in a terminal (text) or as JSON.

Claims judged by an interval follow one rule (:func:`interval_verdict`): confirmed when the interval
clears the claimed size in the claimed direction, refuted when it excludes it, inconclusive when it
straddles it, and underpowered when it rests on fewer than :data:`MIN_SEEDS` training seeds. A row
that can fail only through a bug (an identity, a count fixed by construction) is a *check of the code*
(``kind="check"``): shown in its ledger, never counted among the claims.
"""

from __future__ import annotations

import enum
import html
import json
import re
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # the listing of figure ids imports this module, and must not import scipy
    from thesis_lib.core.stats import Interval


class Verdict(enum.Enum):
    """How a measured value bears on the thesis's claim."""

    CONFIRMED = "confirmed"
    PARTLY = "partly"
    REFUTED = "refuted"
    #: a run exists, and its interval straddles the claimed size: it cannot decide
    INCONCLUSIVE = "inconclusive"
    #: a run exists on fewer training seeds than a verdict needs (:data:`MIN_SEEDS`)
    UNDERPOWERED = "underpowered"
    #: nothing to run or to compare with (a number lost from the thesis, a run the profile skips)
    NOT_TESTABLE = "not testable"


#: the kinds of row: a claim of a thesis, or a check of the code (fails only through a bug)
KINDS = ("claim", "check")

#: the fewest training seeds on which a claim about learned agents is confirmed or refuted
MIN_SEEDS = 5


@dataclass(frozen=True)
class ClaimRecord:
    """One row of the ledger.

    ``thesis_value`` is ``None`` when the thesis states no number (a theorem, or a value lost from
    a truncated text); ``measured`` is the reproduction's value, formatted. ``tolerance`` says what
    counts as agreement and where that comes from: the thesis's printed precision, a noise floor
    measured in the book, or a choice (called a choice); for a claim that cannot be tested, why not.
    ``kind`` is ``"claim"`` or ``"check"`` (a check of the code, not counted among the claims);
    ``intervals`` names the intervals the verdict rests on (estimate, bounds, method, seeds,
    episodes, per-seed values); ``copy_of`` names the row of another Part this one repeats, which
    the overview then counts once.
    """

    id: str
    statement: str
    source: str
    thesis_value: str | None
    tolerance: str
    measured: str
    verdict: Verdict
    kind: str = "claim"
    intervals: tuple[tuple[str, Interval], ...] = ()
    copy_of: str | None = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"claim {self.id!r}: kind must be one of {KINDS}, got {self.kind!r}")

    def as_dict(self) -> dict[str, Any]:
        row = asdict(self)
        row["verdict"] = self.verdict.value
        row["intervals"] = {name: interval.as_dict() for name, interval in self.intervals}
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
    kind: str = "claim",
    intervals: Callable[[Any], dict[str, Interval]] | None = None,
    copy_of: str | None = None,
) -> ClaimRecord:
    """Build a :class:`ClaimRecord` whose verdict is ``predicate(measured)``.

    A predicate returning ``True`` / ``False`` gives *confirmed* / *refuted*; it may also return a
    :class:`Verdict` (e.g. *partly*). ``tolerance`` (required, non-empty) is the row's declared
    tolerance and its source, in words (see :class:`ClaimRecord`); ``intervals(measured)`` names the
    intervals the verdict rests on, for the row's structured form.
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
    named = tuple((intervals(measured) if intervals else {}).items())
    return ClaimRecord(
        id, statement, source, thesis_value, tolerance, fmt(measured), verdict, kind, named, copy_of
    )


def interval_verdict(
    interval: Interval, *, size: float = 0.0, direction: int = 1, min_seeds: int = MIN_SEEDS
) -> Verdict:
    """The one rule for a claim judged by an interval (a rate against a threshold, or the difference
    of two settings against 0): *confirmed* when the whole interval lies beyond ``size`` in the claimed
    ``direction`` (+1: above, -1: below), *refuted* when it lies wholly on the other side, else
    *inconclusive*; *underpowered* on fewer than ``min_seeds`` training seeds or without bounds (pass
    ``min_seeds=1`` for a fixed policy, whose episodes are its only randomness)."""
    if direction not in (1, -1):
        raise ValueError(f"direction must be 1 or -1, got {direction!r}")
    if interval.n_seeds < min_seeds or not interval.defined:
        return Verdict.UNDERPOWERED
    low, high = sorted((direction * (interval.low - size), direction * (interval.high - size)))
    if low > 0:
        return Verdict.CONFIRMED
    return Verdict.REFUTED if high < 0 else Verdict.INCONCLUSIVE


def within_verdict(interval: Interval, margin: float, *, min_seeds: int = MIN_SEEDS) -> Verdict:
    """A claim that two settings are alike (their difference within ``±margin``): *confirmed* when the
    difference's whole interval lies inside the margin, *refuted* when it lies wholly outside it,
    else *inconclusive*; *underpowered* as :func:`interval_verdict`."""
    if interval.n_seeds < min_seeds or not interval.defined:
        return Verdict.UNDERPOWERED
    if -margin <= interval.low and interval.high <= margin:
        return Verdict.CONFIRMED
    if interval.low > margin or interval.high < -margin:
        return Verdict.REFUTED
    return Verdict.INCONCLUSIVE


def at_least_verdict(verdicts: Sequence[Verdict], k: int) -> Verdict:
    """A claim that at least ``k`` of several parts hold: *confirmed* when ``k`` are confirmed,
    *refuted* when more than ``len - k`` are refuted, else *underpowered* where a part is, else
    *inconclusive*."""
    if sum(v is Verdict.CONFIRMED for v in verdicts) >= k:
        return Verdict.CONFIRMED
    if sum(v is Verdict.REFUTED for v in verdicts) > len(verdicts) - k:
        return Verdict.REFUTED
    return Verdict.UNDERPOWERED if Verdict.UNDERPOWERED in verdicts else Verdict.INCONCLUSIVE


def all_of(*verdicts: Verdict) -> Verdict:
    """The verdict of a claim made of parts: *refuted* where one part is and none is confirmed,
    *partly* where some are confirmed and some refuted, else *underpowered* where a part is, else
    *confirmed* where all are, else *inconclusive*."""
    if not verdicts:
        raise ValueError("all_of needs at least one verdict")
    if Verdict.REFUTED in verdicts:
        return Verdict.PARTLY if Verdict.CONFIRMED in verdicts else Verdict.REFUTED
    if Verdict.UNDERPOWERED in verdicts:
        return Verdict.UNDERPOWERED
    if all(v is Verdict.CONFIRMED for v in verdicts):
        return Verdict.CONFIRMED
    return Verdict.INCONCLUSIVE


def fraction_verdict(fraction: float) -> Verdict:
    """*confirmed* if a property held in every repetition, *refuted* if in none, else *partly*."""
    if not 0.0 <= fraction <= 1.0:
        raise ValueError(f"fraction must lie in [0, 1], got {fraction}")
    if fraction == 1.0:
        return Verdict.CONFIRMED
    return Verdict.REFUTED if fraction == 0.0 else Verdict.PARTLY


def verdict_label(record: ClaimRecord) -> str:
    """The verdict as a ledger shows it: a check of the code passes or fails, a claim has its verdict."""
    if record.kind == "check":
        return "check passed" if record.verdict is Verdict.CONFIRMED else "check FAILED"
    return record.verdict.value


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
            [
                verdict_label(r)
                if c == "verdict"
                else str(getattr(r, c))
                if getattr(r, c) is not None
                else "n/a"
                for c in _COLUMNS
            ]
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

    def counts(self, *, copies: bool = True) -> dict[Verdict, int]:
        """How many claims (not checks of the code) have each verdict, every verdict listed, zeros
        included; without the rows that repeat another Part's (``copy_of``) where ``copies`` is False."""
        claims = [r for r in self.records if r.kind == "claim" and (copies or r.copy_of is None)]
        return {v: sum(r.verdict is v for r in claims) for v in Verdict}

    def checks(self, *, copies: bool = True) -> tuple[int, int]:
        """(passed, total) of the ledger's checks of the code (without those repeating another Part's
        where ``copies`` is False)."""
        checks = [r for r in self.records if r.kind == "check" and (copies or r.copy_of is None)]
        return sum(r.verdict is Verdict.CONFIRMED for r in checks), len(checks)

    def __str__(self) -> str:
        return self.to_text()


@dataclass(frozen=True)
class StoredEvidence:
    """A stored run the build reads rather than repeats: its name, its Part and page, the ledger rows
    whose measurement rests on it under this profile, its measured cost, the command that
    recomputes it, and how a change of code is checked against it (``check``)."""

    name: str
    part: str
    page: str
    rows: tuple[str, ...]
    minutes: float
    machine: str
    command: str
    check: str = ""


#: the columns of the overview's count table
COUNT_HEADS = ("part", *(v.value for v in Verdict), "claims", "checks of the code passed")


@dataclass(frozen=True)
class Summary:
    """The results overview: per Part, the counts by verdict, and a table of its headline claims.

    ``parts`` maps a Part's title to its :class:`Ledger`; ``headlines`` lists ``(title, record, href)``
    rows, ``href`` the link to the record's row in its Part's ledger page (or ``None``); ``stored`` the
    stored runs this profile reads (:class:`StoredEvidence`).
    """

    parts: dict[str, Ledger]
    headlines: Sequence[tuple[str, ClaimRecord, str | None]]
    profile: str
    built: str
    stored: Sequence[StoredEvidence] = ()

    def count_rows(self) -> list[list[str]]:
        """Per Part: its claims by verdict (a row repeating another Part's counted once, where it is
        first), their number, and its checks of the code passed of all; then the totals."""
        rows, totals, passed, checks = [], dict.fromkeys(Verdict, 0), 0, 0
        for title, ledger in self.parts.items():
            counts, (ok, n) = ledger.counts(copies=False), ledger.checks(copies=False)
            rows.append([title, *map(str, counts.values()), str(sum(counts.values())), f"{ok} of {n}"])
            totals = {v: totals[v] + counts[v] for v in Verdict}
            passed, checks = passed + ok, checks + n
        return [
            *rows,
            ["all", *map(str, totals.values()), str(sum(totals.values())), f"{passed} of {checks}"],
        ]

    def to_text(self) -> str:
        heads = COUNT_HEADS
        counts = [heads, *self.count_rows()]
        widths = [max(len(row[i]) for row in counts) for i in range(len(heads))]
        lines = [f"Results overview (profile {self.profile}, built {self.built})", ""]
        lines += ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in counts]
        lines += ["", "Headline claims:"]
        for title, record, _ in self.headlines:
            thesis = record.thesis_value if record.thesis_value is not None else "n/a"
            lines.append(f"- [{verdict_label(record)}] {title}, {record.id}: {record.statement}")
            lines.append(f"    thesis: {thesis}; measured: {record.measured}")
        if self.stored:
            lines += ["", "Read from stored runs, not recomputed by this build:"]
            for s in self.stored:
                rows = ", ".join(s.rows) or "figures only"
                lines.append(
                    f"- {s.name} ({s.part}, {s.page}): {rows}; {s.minutes:.0f} min on {s.machine}; "
                    f"`{s.command}`" + (f"; checked by: {s.check}" if s.check else "")
                )
        return "\n".join(lines)

    def to_json(self) -> str:
        return json.dumps(
            {
                "profile": self.profile,
                "built": self.built,
                "counts": {
                    t: {v.value: n for v, n in ledger.counts(copies=False).items()}
                    for t, ledger in self.parts.items()
                },
                "checks": {
                    t: dict(zip(("passed", "total"), ledger.checks(copies=False)))
                    for t, ledger in self.parts.items()
                },
                "headlines": [{"part": t, **r.as_dict(), "href": href} for t, r, href in self.headlines],
                "stored": [asdict(s) for s in self.stored],
            },
            indent=2,
        )

    def _repr_html_(self) -> str:
        esc = html.escape
        heads = COUNT_HEADS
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
                + f'<td class="verdict">{esc(verdict_label(r))}</td></tr>'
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
            + self._stored_html()
        )

    def _stored_html(self) -> str:
        if not self.stored:
            return ""
        esc = html.escape
        heads = (
            "stored run",
            "part",
            "page",
            "ledger rows it decides",
            "cost when it was made",
            "recompute with",
            "a change of code is checked by",
        )
        body = "".join(
            "<tr>"
            + "".join(
                f"<td>{c}</td>"
                for c in (
                    esc(s.name),
                    esc(s.part),
                    esc(s.page),
                    esc(", ".join(s.rows) or "figures only"),
                    esc(f"{s.minutes:.0f} min on {s.machine}"),
                    f"<code>{esc(s.command)}</code>",
                    f"<details><summary>its check</summary>{esc(s.check)}</details>" if s.check else "",
                )
            )
            + "</tr>"
            for s in self.stored
        )
        return (
            '<table class="claims-stored"><caption>Read from stored runs of the same code, not recomputed by '
            "this build</caption><thead><tr>"
            + "".join(f"<th>{esc(h)}</th>" for h in heads)
            + f"</tr></thead><tbody>{body}</tbody></table>"
        )

    def __str__(self) -> str:
        return self.to_text()
