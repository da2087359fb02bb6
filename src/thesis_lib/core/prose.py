"""Computed prose: the checks behind the sentences of a page that interpret a result.

A number that a page's text quotes from a run is glued from the cell that computes it (myst-nb's
``glue`` and ``{glue:text}``), so that the text is right under every profile. A sentence that
*interprets* a result ("FQI levels off at about 68 mph") cannot be glued; :func:`premise` states the
fact it rests on, in a hidden cell next to it, as a test of named measurements::

    premise("the compact encoding makes each fit cheaper", lambda m: m["relative_s"] >= 2 * m["compact_s"],
            relative_s=encodings["relative"].fit_seconds, compact_s=encodings["compact"].fit_seconds)

and fails the build when a run no longer supports it. The measurements are recorded (as JSON, under
the cache directory, by profile), so that the test of a premise can be re-evaluated without the run:
``python -m thesis_lib premises --save`` keeps the book profile's in :data:`RECORD`, and the test suite
evaluates every page's premises on them, so that a premise edited away from its data fails in CI, not
only in a cold build. A test may use only its argument ``m``, ``np`` and Python's builtins.
Numbers printed in a thesis are quoted with the book's ``{thesis}`` role (see ``sphinxext``).
"""

from __future__ import annotations

import ast
import hashlib
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from thesis_lib.core.profiles import current_profile
from thesis_lib.core.provenance import CHECKOUT
from thesis_lib.core.runner import cache_dir

#: The profiles whose runs the book's interpretive sentences describe. The ``smoke`` profile only
#: exercises the code on tiny budgets, where a sentence about the results need not hold.
DESCRIBED_PROFILES = ("book", "thesis")

#: The book profile's recorded measurements, kept in the repository for the test suite.
RECORD = CHECKOUT / "tests" / "data" / "premises-book.json"


def plain(value: Any) -> Any:
    """``value`` as JSON holds it: arrays and tuples as lists, numpy scalars as Python numbers (a NaN
    stays a NaN: Python's JSON writes and reads it back)."""
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray | list | tuple):
        return [plain(v) for v in (value.tolist() if isinstance(value, np.ndarray) else value)]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value)
    if isinstance(value, str):
        return value
    raise TypeError(f"a premise's measurement must be a number, a string or a list of them, got {value!r}")


def record_path(sentence: str, profile: str) -> Path:
    """Where the measurements of the premise of ``sentence`` under ``profile`` are recorded."""
    digest = hashlib.sha256(sentence.encode()).hexdigest()[:16]
    return cache_dir() / "premises" / profile / f"{digest}.json"


def premise(
    sentence: str, test: Callable[[dict[str, Any]], Any], *, profile: str | None = None, **measured
) -> bool:
    """Check that ``test(m)``, the fact behind ``sentence`` of the prose, holds of this run's
    measurements ``m`` (the keyword arguments, as :func:`plain` values), and record them.

    Under a profile of :data:`DESCRIBED_PROFILES` a false premise raises an ``AssertionError`` that
    quotes the sentence, so the build fails instead of publishing a sentence its run contradicts; under
    the others it returns the result unchecked.
    """
    if not isinstance(sentence, str) or not sentence:
        raise ValueError(f"a premise needs the sentence it supports, got {sentence!r}")
    if not callable(test):
        raise ValueError(f"a premise's test must be a function of the measurements, got {test!r}")
    profile = current_profile(profile)
    m = plain(measured)
    holds = bool(test(m))
    path = record_path(sentence, profile)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"sentence": sentence, "measured": m, "holds": holds}, indent=1))
    if not holds and profile in DESCRIBED_PROFILES:
        raise AssertionError(
            f"the page says {sentence!r}, which this run ({profile} profile) no longer supports: "
            f"rewrite the sentence or find what changed (measured: {json.dumps(m)[:500]})"
        )
    return holds


def recorded(sentence: str, profile: str) -> dict[str, Any] | None:
    """The measurements last recorded for the premise of ``sentence`` under ``profile``, or None."""
    path = record_path(sentence, profile)
    return json.loads(path.read_text())["measured"] if path.exists() else None


# --- the premises of the pages, read from their sources ----------------------------------------------

#: What a premise's test may name besides its argument: numpy and these builtins.
TEST_BUILTINS = {f.__name__: f for f in (abs, all, any, len, max, min, round, sorted, sum, zip, float, int)}


@dataclass(frozen=True)
class PagePremise:
    """A :func:`premise` call as a page's source has it: the sentence, the test's source, the names of
    the measurements."""

    page: str
    sentence: str
    test: str
    names: tuple[str, ...]

    def evaluate(self, measured: Mapping[str, Any]) -> bool:
        """The test on ``measured`` (recorded measurements), with only ``np`` and :data:`TEST_BUILTINS`
        in scope."""
        if set(measured) != set(self.names):
            raise ValueError(
                f"{self.page}: the premise {self.sentence!r} measures {sorted(self.names)}, the record has "
                f"{sorted(measured)}"
            )
        test = eval(self.test, {"__builtins__": TEST_BUILTINS, "np": np})  # a page's own code
        return bool(test(dict(measured)))


def _calls(source: str):
    """The ``premise(...)`` calls of a code cell's ``source`` (IPython's ``%`` and ``!`` lines left out)."""
    code = "\n".join(line for line in source.splitlines() if not line.lstrip().startswith(("%", "!")))
    for node in ast.walk(ast.parse(code)):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "premise":
            yield node


def page_premises(root: Path) -> list[PagePremise]:
    """Every :func:`premise` call in the pages under ``root / "notebooks"``, in page order.

    Raises ``ValueError`` for a call whose sentence is not a string literal, whose test is not a
    one-argument ``lambda`` naming only its argument, ``np`` and :data:`TEST_BUILTINS`, or whose
    sentence another premise has already.
    """
    import jupytext  # the pages' reader: needed here only

    found: list[PagePremise] = []
    for path in sorted((root / "notebooks").rglob("*.md")):
        page = path.relative_to(root).as_posix()
        for cell in jupytext.read(path).cells:
            if cell.cell_type != "code":
                continue
            for call in _calls(cell.source):
                found.append(_page_premise(page, call))
    sentences = [p.sentence for p in found]
    twice = sorted({s for s in sentences if sentences.count(s) > 1})
    if twice:
        raise ValueError(f"two premises share a sentence (each must be its own): {twice}")
    return found


def _page_premise(page: str, call: ast.Call) -> PagePremise:
    where = f"{page}, line {call.lineno} of its cell"
    if len(call.args) != 2 or not (
        isinstance(call.args[0], ast.Constant) and isinstance(call.args[0].value, str)
    ):
        raise ValueError(f"{where}: a premise is premise('sentence', lambda m: ..., name=value, ...)")
    test = call.args[1]
    if not (isinstance(test, ast.Lambda) and len(test.args.args) == 1 and not test.args.defaults):
        raise ValueError(f"{where}: a premise's test must be a lambda of one argument, the measurements")
    argument = test.args.args[0].arg
    inner = {n.id for n in ast.walk(test.body) if isinstance(n, ast.Name)}
    bound = {a.arg for n in ast.walk(test.body) if isinstance(n, ast.Lambda) for a in n.args.args} | {
        t.id
        for n in ast.walk(test.body)
        if isinstance(n, ast.comprehension)
        for t in ast.walk(n.target)
        if isinstance(t, ast.Name)
    }
    unknown = sorted(inner - bound - {argument, "np"} - set(TEST_BUILTINS))
    if unknown:
        raise ValueError(
            f"{where}: a premise's test may name only its argument, np and builtins, not {unknown}"
        )
    names = tuple(k.arg for k in call.keywords if k.arg != "profile")
    if None in names:
        raise ValueError(f"{where}: a premise names each measurement (no **kwargs)")
    return PagePremise(page, call.args[0].value, ast.unparse(test), names)


def report(profile: str | None = None, root: Path | None = None) -> list[tuple[PagePremise, bool | None]]:
    """Every page premise with whether its test holds on the measurements last recorded under
    ``profile`` (None where none is recorded: the page has not run under it on this machine)."""
    profile = current_profile(profile)
    rows = []
    for p in page_premises(root or CHECKOUT):
        measured = recorded(p.sentence, profile)
        rows.append((p, None if measured is None else p.evaluate(measured)))
    return rows


def save_record(root: Path | None = None, path: Path = RECORD, *, pending: str | None = None) -> Path:
    """Write the book profile's recorded measurements of every page premise to ``path`` (the test
    suite's :data:`RECORD`): ``{"premises": {sentence: {"page", "measured"}}, "pending": {sentence:
    reason}}``.

    Raises ``ValueError`` where a premise is false on its record, and where one has no measurement
    recorded (build the book first: ``make book``), unless ``pending`` gives the reason: those are then
    listed as pending, and the test suite reports them as skipped until a later record has them.
    """
    entries, waiting, missing, failing = {}, {}, [], []
    for p, holds in report("book", root):
        if holds is None:
            missing.append(f"{p.page}: {p.sentence!r}")
            waiting[p.sentence] = f"{p.page}: {pending}"
        elif not holds:
            failing.append(f"{p.page}: {p.sentence!r}")
        else:
            entries[p.sentence] = {"page": p.page, "measured": recorded(p.sentence, "book")}
    problems = [f"false on their record: {failing}"] * bool(failing)
    if missing and pending is None:
        problems.append(f"not recorded under the book profile (build the book first): {missing}")
    if problems:
        raise ValueError("cannot save the premises' record: " + "; ".join(problems))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"premises": entries, "pending": waiting}, indent=1, sort_keys=True) + "\n")
    return path


def load_record(path: Path = RECORD) -> tuple[dict[str, dict], dict[str, str]]:
    """The record :func:`save_record` wrote: the recorded premises, and the pending ones with their reason."""
    record = json.loads(path.read_text())
    return record["premises"], record["pending"]
