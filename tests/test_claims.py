import json

import pytest

from thesis_lib.core.claims import Ledger, Verdict, fraction_verdict, judge


def record(measured, predicate):
    return judge(
        id="x/C1",
        statement="s",
        source="thesis",
        measured=measured,
        predicate=predicate,
        tolerance="< 1, a choice",
    )


def test_every_row_declares_its_tolerance():
    for bad in ("", "  ", None):
        with pytest.raises(ValueError, match="x/C1.*tolerance"):
            judge(id="x/C1", statement="s", source="t", measured=0, predicate=lambda m: True, tolerance=bad)
    assert record(0.1, lambda m: m < 1).tolerance == "< 1, a choice"


def test_verdict_comes_from_the_predicate():
    assert record(0.1, lambda m: m < 1).verdict is Verdict.CONFIRMED
    assert record(2.0, lambda m: m < 1).verdict is Verdict.REFUTED
    assert record(0.5, fraction_verdict).verdict is Verdict.PARTLY


def test_a_predicate_must_return_a_verdict_or_bool():
    with pytest.raises(ValueError, match="x/C1"):
        record(1.0, lambda m: "yes")


def test_fraction_verdict_bounds():
    assert fraction_verdict(1.0) is Verdict.CONFIRMED
    assert fraction_verdict(0.0) is Verdict.REFUTED
    with pytest.raises(ValueError):
        fraction_verdict(1.5)


def test_ledger_renders_as_text_html_and_json():
    ledger = Ledger([record(0.1, lambda m: m < 1)], profile="smoke")
    assert "confirmed" in ledger.to_text()
    assert "<table" in ledger._repr_html_() and "smoke" in ledger._repr_html_()
    payload = json.loads(ledger.to_json())
    assert payload["claims"][0]["verdict"] == "confirmed"
    assert payload["claims"][0]["thesis_value"] is None
    assert payload["claims"][0]["tolerance"] == "< 1, a choice" and "tolerance" in ledger._repr_html_()
