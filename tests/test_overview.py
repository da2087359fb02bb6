"""The results overview: verdict counts, headline claims linked to their ledger rows, `make part`'s
table of contents, and the figures' data files written during a build."""

import json
from html.parser import HTMLParser

import pytest
import yaml
from conftest import ROOT

from thesis_lib import book
from thesis_lib.cli import main
from thesis_lib.core.claims import Ledger, Summary, Verdict, claim_anchor, judge
from thesis_lib.core.overview_plot import plot_verdict_counts


def record(id, verdict):
    return judge(id=id, statement="s", source="t", measured=0, predicate=lambda m: verdict, tolerance="exact")


class Ids(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids, self.hrefs = [], []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.append(attrs["id"])
        if tag == "a":
            self.hrefs.append(attrs["href"])


def test_anchors_are_unique_across_parts_and_name_the_claim():
    assert claim_anchor("pvf", "C1") == "claim-pvf-c1"
    assert claim_anchor("navigation", "C1") != claim_anchor("pvf", "C1")
    assert claim_anchor("background", "background/C9") == "claim-background-c9"
    assert claim_anchor("navigation", "C2b") == "claim-navigation-c2b"


def test_a_ledger_of_one_part_gives_each_row_its_anchor_and_counts_every_verdict():
    ledger = Ledger([record("C1", Verdict.CONFIRMED), record("C2", Verdict.REFUTED)], "smoke", part="pvf")
    parser = Ids()
    parser.feed(ledger._repr_html_())
    assert parser.ids == ["claim-pvf-c1", "claim-pvf-c2"]
    assert ledger.counts() == {
        Verdict.CONFIRMED: 1,
        Verdict.PARTLY: 0,
        Verdict.REFUTED: 1,
        Verdict.INCONCLUSIVE: 0,
        Verdict.UNDERPOWERED: 0,
        Verdict.NOT_TESTABLE: 0,
    }
    assert 'id="' not in Ledger(ledger.records, "smoke")._repr_html_()  # the whole book's: no anchors


def test_summary_counts_and_lists_its_headlines():
    parts = {
        "Part A": Ledger([record("C1", Verdict.CONFIRMED), record("C2", Verdict.PARTLY)], "smoke", part="a"),
        "Part B": Ledger([record("C1", Verdict.NOT_TESTABLE)], "smoke", part="b"),
    }
    summary = Summary(
        parts, [("Part A", parts["Part A"].records[1], "x.html#claim-a-c2")], "smoke", "2026-12-21"
    )
    assert summary.count_rows() == [
        ["Part A", "1", "1", "0", "0", "0", "0", "2", "0 of 0"],
        ["Part B", "0", "0", "0", "0", "0", "1", "1", "0 of 0"],
        ["all", "1", "1", "0", "0", "0", "1", "3", "0 of 0"],
    ]
    text = summary.to_text()
    assert "profile smoke" in text and "[partly] Part A, C2" in text
    payload = json.loads(summary.to_json())
    assert (
        payload["counts"]["Part B"]["not testable"] == 1
        and payload["headlines"][0]["href"] == "x.html#claim-a-c2"
    )
    parser = Ids()
    parser.feed(summary._repr_html_())
    assert parser.hrefs == ["x.html#claim-a-c2"]
    fig = plot_verdict_counts(summary)
    assert [t.get_text() for t in fig.axes[0].get_yticklabels()] == ["Part A", "Part B"]


def test_every_catalog_names_headline_claims_and_a_title():
    for part, catalog in book.CATALOGS.items():
        assert catalog.TITLE and catalog.HEADLINE_CLAIMS, part
        assert (ROOT / catalog.LEDGER_NOTEBOOK).is_file()


def test_the_background_summary_links_its_headlines_to_its_ledger_page(capsys):
    summary = book.summary(["background"], profile="smoke")
    (title,) = summary.parts
    assert [r.id for _, r, _ in summary.headlines] == list(book.CATALOGS["background"].HEADLINE_CLAIMS)
    for _, r, href in summary.headlines:
        assert href == f"background/mdp_experiments.html#{claim_anchor('background', r.id)}"
    assert main(["claims", "--summary", "--part", "background", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["counts"][title]
    with pytest.raises(ValueError, match="unknown parts"):
        book.summary(["nope"])


def test_part_toc_keeps_the_part_the_background_and_the_pages_of_no_part():
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    cut = book.part_toc(toc, ["background", "highway"])
    captions = [p["caption"] for p in cut["parts"]]
    assert captions == [
        "Results",
        "Background",
        "Part III: Batch RL for highway driving (thesis 002)",
        "Back matter",
    ]
    assert cut["root"] == toc["root"]
    with pytest.raises(ValueError, match="unknown parts"):
        book.part_toc(toc, ["pvf2"])


def test_parts_in_build_reads_the_variable_and_rejects_unknown_parts(monkeypatch):
    monkeypatch.delenv(book.PARTS_VARIABLE, raising=False)
    assert book.parts_in_build() == list(book.CATALOGS)
    monkeypatch.setenv(book.PARTS_VARIABLE, "pvf,background")
    assert book.parts_in_build() == ["background", "pvf"]  # the book's order
    monkeypatch.setenv(book.PARTS_VARIABLE, "background,pfv")
    with pytest.raises(ValueError, match="pfv"):
        book.parts_in_build()


def test_draw_leaves_the_figures_data_where_the_build_asks(tmp_path, monkeypatch):
    monkeypatch.setenv(book.FIGURE_DATA_VARIABLE, str(tmp_path))
    book.draw("background/vi-vs-pi", profile="smoke")
    payload = json.loads((tmp_path / "background_vi-vs-pi.json").read_text())
    assert payload["id"] == "background/vi-vs-pi" and payload["profile"] == "smoke"
    assert payload["data"] == json.loads(
        json.dumps(book.registry.to_jsonable(book.data("background/vi-vs-pi", profile="smoke")))
    )


def test_precompute_rejects_an_unknown_part():
    with pytest.raises(ValueError, match="unknown part"):
        book.precompute("nope")
