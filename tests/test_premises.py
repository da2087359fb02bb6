"""The premises of the pages (:func:`thesis_lib.core.prose.premise`), evaluated on the measurements the
book profile recorded (``tests/data/premises-book.json``, written by ``python -m thesis_lib premises
--save`` after ``make book``): a premise edited so that it no longer follows from its data, or a page
whose premises changed without a new record, fails here and not only in a cold build of the book."""

import json
import textwrap
from pathlib import Path

import pytest
from conftest import ROOT

from thesis_lib.core import prose

PREMISES = prose.page_premises(ROOT)
RECORD, PENDING = prose.load_record()


def test_the_pages_state_their_premises_and_the_record_is_theirs():
    assert len(PREMISES) >= 25  # every interpreting sentence of the book has its premise
    sentences = {p.sentence for p in PREMISES}
    stale = sorted((set(RECORD) | set(PENDING)) - sentences)
    assert not stale, f"recorded premises no page states any more (save the record again): {stale}"
    assert not set(RECORD) & set(PENDING), "a premise is both recorded and pending"
    missing = [f"{p.page}: {p.sentence!r}" for p in PREMISES if p.sentence not in RECORD | PENDING]
    assert not missing, (
        "premises with no book-profile measurement in tests/data/premises-book.json: build the book "
        f"(make book), then python -m thesis_lib premises --save: {missing}"
    )
    assert len(RECORD) >= len(PREMISES) / 2, "most premises must be judged on a record, not pending"


@pytest.mark.parametrize("page_premise", PREMISES, ids=lambda p: f"{Path(p.page).stem}: {p.sentence[:40]}")
def test_each_premise_holds_on_its_recorded_book_measurements(page_premise):
    if page_premise.sentence in PENDING:
        pytest.skip(f"no book-profile measurement recorded yet: {PENDING[page_premise.sentence]}")
    entry = RECORD.get(page_premise.sentence)
    if entry is None:
        pytest.fail(f"not recorded: {page_premise.sentence!r} (see the test above)")
    assert entry["page"] == page_premise.page
    assert page_premise.evaluate(entry["measured"]), (
        f"{page_premise.page}: the premise of {page_premise.sentence!r} is false on the book profile's "
        f"measurements {entry['measured']}"
    )


def write_page(root: Path, code: str) -> None:
    page = root / "notebooks" / "part" / "page.md"
    page.parent.mkdir(parents=True)
    page.write_text(f"# A page\n\n```{{code-cell}} ipython3\n{textwrap.dedent(code)}```\n")


def test_a_premise_is_read_from_its_page_and_judged_on_a_record(tmp_path):
    write_page(
        tmp_path,
        """
        %matplotlib inline
        premise("FQI levels off", lambda m: all(d < 0.5 for d in m["rises"]), rises=[0.1, 0.2])
    """,
    )
    (p,) = prose.page_premises(tmp_path)
    assert (p.page, p.sentence, p.names) == ("notebooks/part/page.md", "FQI levels off", ("rises",))
    assert p.evaluate({"rises": [0.1, 0.2]}) and not p.evaluate({"rises": [0.1, 0.9]})
    with pytest.raises(ValueError, match="measures"):
        p.evaluate({"other": 1})


@pytest.mark.parametrize(
    "code, message",
    [
        ("premise(text, lambda m: True)\n", "premise\\('sentence'"),
        ('premise("s", holds)\n', "lambda of one argument"),
        ('premise("s", lambda m: m["a"] < LIMIT, a=1)\n', "LIMIT"),
        ('premise("s", lambda m: True, **values)\n', "names each measurement"),
        ('premise("s", lambda m: True)\npremise("s", lambda m: False)\n', "share a sentence"),
    ],
)
def test_a_premise_the_record_could_not_judge_is_refused(tmp_path, code, message):
    write_page(tmp_path, code)
    with pytest.raises(ValueError, match=message):
        prose.page_premises(tmp_path)


def test_the_record_is_saved_only_when_every_premise_holds_on_it(tmp_path, monkeypatch):
    monkeypatch.setenv("THESIS_CACHE_DIR", str(tmp_path / "cache"))
    write_page(tmp_path, 'premise("FQI levels off", lambda m: m["rise"] < 0.5, rise=0.1)\n')
    with pytest.raises(ValueError, match="build the book first"):
        prose.save_record(tmp_path, tmp_path / "record.json")
    pending = prose.save_record(tmp_path, tmp_path / "record.json", pending="its page did not run")
    assert prose.load_record(pending) == (
        {},
        {"FQI levels off": "notebooks/part/page.md: its page did not run"},
    )
    prose.premise("FQI levels off", lambda m: m["rise"] < 0.5, rise=0.1, profile="book")
    saved = prose.save_record(tmp_path, tmp_path / "record.json")
    assert prose.load_record(saved) == (
        {"FQI levels off": {"page": "notebooks/part/page.md", "measured": {"rise": 0.1}}},
        {},
    )
    prose.premise("FQI levels off", lambda m: True, rise=0.9, profile="smoke")  # another profile's
    prose.record_path("FQI levels off", "book").write_text(json.dumps({"measured": {"rise": 0.9}}))
    with pytest.raises(ValueError, match="false on their record"):
        prose.save_record(tmp_path, tmp_path / "record.json")
