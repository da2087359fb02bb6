"""Computed prose (issue 20): no number with a unit in a notebook's text or figure captions unless it is
glued from a run (``{glue:text}``) or quoted from a thesis (``{thesis}``); and
:func:`thesis_lib.core.prose.premise`."""

import re

import jupytext
import numpy as np
import pytest
from conftest import ROOT
from test_notebooks import NOTEBOOKS

from thesis_lib.core import prose
from thesis_lib.core.prose import premise

#: A number with a unit a run could have produced: what the text must not type by hand.
NUMBER_WITH_UNIT = re.compile(
    r"(?<![\w.,-])\d[\d,]*(?:\.\d+)?\s?(?:%|mph\b|m/s\b|ms\b|s\b|min\b|minutes?\b|seconds?\b|hours?\b|m\b|"
    r"steps?\b|episodes?\b|transitions?\b|iterations?\b|runs?\b|seeds?\b|updates?\b|goals?\b)"
)
#: What is not prose: code, mathematics, glued values, thesis quotations, other roles' targets, links'
#: addresses, HTML comments. (A 95% interval names a confidence level, not a result.)
NOT_PROSE = [
    re.compile(p, re.S)
    for p in (
        r"```.*?```",
        r"`[^`\n]*`",
        r"\$\$.*?\$\$",
        r"\$[^$\n]+\$",
        r"\]\([^)]*\)",
        r"<!--.*?-->",
        r"95%\s+(?:(?:Wilson|bootstrap|confidence|two-way|t)\s+)*(?:intervals?|bands?|CIs?)",
    )
]
ROLE = re.compile(r"\{(?:glue(?::\w+)?|thesis|cite(?::\w+)?|doc|numref|ref|eq|prf:ref|download)\}`[^`]*`")


def typed_numbers(markdown: str) -> list[str]:
    """The numbers with a unit in ``markdown`` that are neither glued nor quoted from a thesis."""
    text = ROLE.sub(" ", markdown)
    for pattern in NOT_PROSE:
        text = pattern.sub(" ", text)
    text = "\n".join(line for line in text.splitlines() if not line.lstrip().startswith(">"))
    return NUMBER_WITH_UNIT.findall(text)


def test_the_detector_sees_typed_numbers_and_nothing_else():
    assert typed_numbers("FQI reaches 68.2 mph after 20 iterations and 5 seeds.") == [
        "68.2 mph",
        "20 iterations",
        "5 seeds",
    ]
    clean = (
        "FQI reaches {glue:text}`fqi_mph:.1f` mph; the thesis prints {thesis}`51.57 mph`; "
        "with the 95% Wilson interval; `--episodes 100 runs`; $x = 3 s$; [the page](page.md#5-m)\n"
        "> the thesis: 16 iterations\n```bash\nmake book  # 15 minutes\n```\nTable 5.1, eq. 5.3, 2-D, 3 x 3."
    )
    assert typed_numbers(clean) == []


def reader_text(cell) -> str:
    """What a reader reads of ``cell``: a markdown cell's text, a code cell's figure caption."""
    if cell.cell_type == "markdown":
        return cell.source
    return str(cell.metadata.get("mystnb", {}).get("figure", {}).get("caption", ""))


@pytest.mark.parametrize("entry", NOTEBOOKS)
def test_no_number_of_a_run_is_typed_into_the_prose(entry):
    notebook = jupytext.read(ROOT / f"{entry}.md")
    typed = [n for cell in notebook.cells for n in typed_numbers(reader_text(cell))]
    assert not typed, (
        f"{entry}: glue these from the cell that computes them, or quote the thesis with {{thesis}}: {typed}"
    )


def test_a_premise_fails_the_build_only_under_the_profiles_the_prose_describes(tmp_path, monkeypatch):
    monkeypatch.setenv("THESIS_CACHE_DIR", str(tmp_path))
    assert premise("FQI levels off", lambda m: m["rise"] < 0.5, rise=np.float64(0.1), profile="book")
    assert prose.recorded("FQI levels off", "book") == {"rise": 0.1}
    with pytest.raises(AssertionError, match=r"FQI levels off.*book profile.*\"rise\": 2"):
        premise("FQI levels off", lambda m: m["rise"] < 0.5, rise=2, profile="book")
    assert premise("FQI levels off", lambda m: m["rise"] < 0.5, rise=2, profile="smoke") is False
    assert prose.recorded("FQI levels off", "smoke") == {"rise": 2}
    assert prose.plain({"a": np.arange(2), "b": (np.True_, "x")}) == {"a": [0, 1], "b": [True, "x"]}
    with pytest.raises(ValueError, match="sentence"):
        premise("", lambda m: True)
    with pytest.raises(ValueError, match="function of the measurements"):
        premise("FQI levels off", True)
    with pytest.raises(TypeError, match="must be a number"):
        premise("FQI levels off", lambda m: True, run=object())


#: A reference a reader cannot follow: the project's specification, or its issues.
UNFOLLOWABLE = re.compile(r"\bspec\b|\bspec's\b|\bspecification|\bissue \d+", re.I)


@pytest.mark.parametrize(
    "page",
    sorted(p.relative_to(ROOT).as_posix() for d in ("notebooks", "book") for p in (ROOT / d).rglob("*.md")),
)
def test_no_page_cites_a_document_outside_the_book(page):
    text = (ROOT / page).read_text().replace("kernelspec", "")
    assert not UNFOLLOWABLE.findall(text), f"{page} cites the project's specification or issues"
