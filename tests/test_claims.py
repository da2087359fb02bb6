import json
from dataclasses import replace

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


def interval(low, high, seeds=5):
    from thesis_lib.core.stats import Interval

    return Interval((low + high) / 2, low, high, "made up", seeds, 100, (0.4, 0.5, 0.6, 0.5, 0.45)[:seeds])


def test_one_rule_for_claims_judged_by_an_interval():
    from thesis_lib.core.claims import interval_verdict

    assert interval_verdict(interval(0.71, 0.9), size=0.7) is Verdict.CONFIRMED
    assert interval_verdict(interval(0.5, 0.69), size=0.7) is Verdict.REFUTED
    assert interval_verdict(interval(0.6, 0.8), size=0.7) is Verdict.INCONCLUSIVE
    assert interval_verdict(interval(-0.3, -0.1), direction=-1) is Verdict.CONFIRMED
    assert interval_verdict(interval(0.71, 0.9, seeds=3), size=0.7) is Verdict.UNDERPOWERED
    assert interval_verdict(interval(0.71, 0.9, seeds=1), size=0.7, min_seeds=1) is Verdict.CONFIRMED
    with pytest.raises(ValueError, match="direction"):
        interval_verdict(interval(0.1, 0.2), direction=0)


def test_a_claim_of_parts_and_the_power_note():
    from thesis_lib.core.claims import all_of
    from thesis_lib.core.stats import power_text

    C, R, I, U = Verdict.CONFIRMED, Verdict.REFUTED, Verdict.INCONCLUSIVE, Verdict.UNDERPOWERED
    assert all_of(C, C) is C and all_of(C, R) is Verdict.PARTLY and all_of(R, I) is R
    assert all_of(C, I) is I and all_of(C, U) is U and all_of(R, U) is R
    text = power_text(interval(0.6, 0.8, seeds=3), size=0.65)
    assert "seeds would tell an effect of this size" in text and "made up" in text
    assert "one seed" in power_text(interval(0.6, 0.8, seeds=1))


def test_checks_of_the_code_and_copies_are_not_counted_among_the_claims():
    from thesis_lib.core.claims import Summary

    claim = record(0.1, lambda m: m < 1)
    check = judge(
        id="x/C2",
        statement="s",
        source="t",
        measured=0,
        predicate=lambda m: m == 0,
        tolerance="exact",
        kind="check",
    )
    copy = judge(
        id="y/C9",
        statement="s",
        source="t",
        measured=0,
        predicate=lambda m: True,
        tolerance="exact",
        copy_of="x/C1",
    )
    ledger = Ledger([claim, check], part="x")
    assert ledger.counts()[Verdict.CONFIRMED] == 1 and ledger.checks() == (1, 1)
    assert "check passed" in ledger.to_text()
    summary = Summary({"x": ledger, "y": Ledger([copy], part="y")}, [], profile="smoke", built="now")
    rows = summary.count_rows()
    assert rows[-1][1] == "1" and rows[-1][-2] == "1" and rows[-1][-1] == "1 of 1"  # the copy counted once
    assert json.loads(summary.to_json())["checks"]["x"] == {"passed": 1, "total": 1}
    copied_check = Ledger([replace(check, id="y/C2", copy_of="x/C2")], part="y")
    assert copied_check.checks() == (1, 1) and copied_check.checks(copies=False) == (0, 0)
    headline = Summary({"x": ledger}, [("x", check, None)], profile="smoke", built="now")
    assert "[check passed] x, x/C2" in headline.to_text()
    with pytest.raises(ValueError, match="kind"):
        judge(id="z", statement="s", source="t", measured=0, predicate=bool, tolerance="t", kind="other")


def test_claims_json_carries_each_rows_intervals():
    row = judge(
        id="x/C3",
        statement="s",
        source="t",
        measured=0.8,
        predicate=lambda m: True,
        tolerance="t",
        intervals=lambda m: {"rate": interval(0.7, 0.9)},
    )
    payload = json.loads(Ledger([row]).to_json())["claims"][0]["intervals"]["rate"]
    assert payload["n_seeds"] == 5 and payload["low"] == 0.7 and len(payload["per_seed"]) == 5
