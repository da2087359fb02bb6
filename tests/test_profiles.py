import pytest

from thesis_lib.core import profiles


def test_default_is_book(monkeypatch):
    monkeypatch.delenv("THESIS_PROFILE", raising=False)
    assert profiles.current_profile() == "book"


def test_environment_variable_selects_profile(monkeypatch):
    monkeypatch.setenv("THESIS_PROFILE", "thesis")
    assert profiles.current_profile() == "thesis"
    assert profiles.current_profile("smoke") == "smoke"


def test_unknown_profile_lists_the_valid_ones(monkeypatch):
    monkeypatch.setenv("THESIS_PROFILE", "fast")
    with pytest.raises(ValueError, match=r"'fast'.*smoke, book, thesis"):
        profiles.current_profile()


def test_every_experiment_has_every_profile():
    for experiment, by_profile in profiles.BUDGETS.items():
        assert set(by_profile) == set(profiles.PROFILES), experiment
        keys = {tuple(sorted(b)) for b in by_profile.values()}
        assert len(keys) == 1, f"{experiment}: profiles disagree on budget fields"


def test_budgets_grow_from_smoke_to_thesis():
    for experiment, by_profile in profiles.BUDGETS.items():
        for key in by_profile["smoke"]:
            smoke, book, thesis = (by_profile[p][key] for p in ("smoke", "book", "thesis"))
            if key == "min_samples_split":  # smaller leaves are the bigger budget
                smoke, book, thesis = -smoke, -book, -thesis
            if key in {"batch_size", "all_ablations"}:  # protocol choices, not budgets (thesis 001)
                continue
            if isinstance(smoke, tuple):  # a list of settings to run: more of them is the bigger budget
                smoke, book, thesis = len(smoke), len(book), len(thesis)
            assert smoke <= book <= thesis, (experiment, key)


def test_unknown_experiment_is_an_error():
    with pytest.raises(ValueError, match="background"):
        profiles.budget("nope")
