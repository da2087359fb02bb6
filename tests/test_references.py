"""Stored reference runs: the JSON round trip, the staleness check, and every shipped stored run."""

import dataclasses
import json

import numpy as np
import pytest

from thesis_lib import book, cli
from thesis_lib.core import references, registry
from thesis_lib.highway import experiments as highway
from thesis_lib.highway import scale as highway_scale
from thesis_lib.navigation import ablation as ab
from thesis_lib.navigation import experiments as nav
from thesis_lib.navigation import ladder as nl


@dataclasses.dataclass(frozen=True)
class _Config:
    size: int = 3
    sizes: tuple[int, ...] = (1, 2)


@pytest.fixture
def toy(monkeypatch, tmp_path):
    """A stored run ``toy`` registered for the test, whose configuration the test can change."""
    current = {"config": _Config()}
    monkeypatch.setitem(
        references.STORED,
        "toy",
        references.StoredSpec(
            "toy",
            "notebooks/none.md",
            lambda: {"curve": np.array([1.5, np.nan]), "n": np.int64(4)},
            lambda: current["config"],
            tmp_path,
            check=lambda: {"n": current["n"]},
            check_doc="repeats n",
            module="thesis_lib.core.stats",
        ),
    )
    current["n"] = 4
    return current, tmp_path


def test_stored_data_is_json_with_nan_as_null():
    value = {"config": _Config(), "x": np.arange(3), "y": (np.float32(0.5), float("nan"))}
    assert registry.to_jsonable(value) == {
        "config": {"size": 3, "sizes": [1, 2]},
        "x": [0, 1, 2],
        "y": [0.5, None],
    }
    json.dumps(registry.to_jsonable(value), allow_nan=False)


def test_a_stored_run_round_trips_with_its_provenance(toy):
    _, directory = toy
    written = references.store("toy", directory=directory)
    run = references.load("toy", directory=directory)
    assert written == directory / "toy.json"
    np.testing.assert_array_equal(run.array("curve"), [1.5, np.nan])
    assert run.data["n"] == 4 and run.config == {"size": 3, "sizes": [1, 2]}
    assert run.provenance["command"] == "python -m thesis_lib store toy"
    assert run.provenance["library"].startswith("0.") and run.provenance["wall_time_s"] >= 0
    assert "this build read it" in run.describe()


def test_a_stored_run_of_another_configuration_is_stale_and_says_where(toy):
    current, directory = toy
    with pytest.raises(references.StaleReference, match="missing.*python -m thesis_lib store toy"):
        references.load("toy", directory=directory)
    references.store("toy", directory=directory)
    current["config"] = _Config(sizes=(1, 5))
    with pytest.raises(references.StaleReference, match=r"differs at sizes\[1\].*store toy"):
        references.load("toy", directory=directory)
    with pytest.raises(ValueError, match="unknown stored run 'nope'.*toy"):
        references.load("nope", directory=directory)


def test_a_stored_run_knows_its_code_and_a_change_needs_a_revalidation_or_a_new_record(toy, monkeypatch):
    current, directory = toy
    references.store("toy", directory=directory)
    record = json.loads((directory / "toy.json").read_text())
    code = record["provenance"]["code"]
    assert "core/stats.py" in code
    assert "core/references.py" not in code and not any(f.startswith("plots") for f in code)
    references.load("toy", directory=directory)  # the code has not moved
    changed = {**code, "core/stats.py": "0" * 12}
    monkeypatch.setattr(references.StoredSpec, "code", lambda self: changed)
    with pytest.raises(
        references.StaleReference, match=r"core/stats\.py changed since.*--revalidate.*repeats n"
    ):
        references.load("toy", directory=directory)
    current["n"] = 5  # the check no longer gives the stored piece: only a new record mends it
    with pytest.raises(references.StaleReference, match="re-computed n differ.*store toy"):
        references.revalidate("toy", directory=directory)
    current["n"] = 4
    references.revalidate("toy", directory=directory)
    run = references.load("toy", directory=directory)
    assert run.provenance["revalidated"]["code"] == changed and run.provenance["revalidated"]["piece"] == [
        "n"
    ]
    assert run.provenance["code"] == code  # what it was made with stays on record


def test_every_check_of_a_shipped_stored_run_repeats_its_piece():
    for name, stored in references.STORED.items():
        if stored.check is not None:
            run = references.load(name)
            piece = registry.to_jsonable(stored.check())
            assert piece and all(references._at(run.data, key) == value for key, value in piece.items()), name


def test_a_piece_may_name_a_path_into_the_data_and_a_check_declares_what_it_cannot_run(toy, monkeypatch):
    current, directory = toy
    data = {"batch_r": {"mean": [67.1, 67.4]}, "n": 4}
    assert references._at(data, "batch_r.mean[1]") == 67.4 and references._at(data, "n") == 4
    assert references._at(data, "batch_r.mean[2]") is None and references._at(data, "batch_e.mean") is None
    references.store("toy", directory=directory)
    toy_spec = references.STORED["toy"]
    monkeypatch.setitem(
        references.STORED,
        "toy",
        dataclasses.replace(
            toy_spec,
            check=lambda: {"curve[0]": 1.5, "n": 4},
            unchecked=("core/stats.py",),
            unchecked_why="why",
        ),
    )
    references.revalidate("toy", directory=directory)  # the path's value is as stored
    code = json.loads((directory / "toy.json").read_text())["provenance"]["code"]
    monkeypatch.setattr(references.StoredSpec, "code", lambda self: {**code, "core/stats.py": "0" * 12})
    with pytest.raises(
        references.StaleReference, match=r"core/stats\.py changed.*cannot run that code \(why\)"
    ):
        references.revalidate("toy", directory=directory)
    with pytest.raises(ValueError, match="say why"):
        references.register_stored(
            "other", notebook="n.md", config=dict, directory=directory, unchecked=("a",)
        )


def test_the_command_line_lists_stored_runs_and_refuses_an_unknown_one(capsys):
    assert cli.main(["store", "no-such-run"]) == 2
    assert "unknown stored run" in capsys.readouterr().err
    assert cli.main(["list"]) == 0
    assert "stored: highway-thesis-scale" in capsys.readouterr().out


def test_every_stored_run_matches_the_configuration_the_library_runs_now():
    assert (
        set(references.STORED)
        == set(book.stored_runs())
        == {
            highway_scale.REFERENCE,
            highway_scale.SEEDS_REFERENCE,
            ab.STORED_ABLATIONS,
            nl.STORED_LADDER,
            ab.STORED_WORKING,
        }
    )
    for name in references.STORED:
        run = references.load(name)  # raises StaleReference otherwise
        assert run.provenance["wall_time_s"] > 0


def test_the_stored_thesis_scale_run_has_its_protocol_sizes():
    run = references.load(highway_scale.REFERENCE)
    config = highway.protocol("thesis")
    assert len(run.array("batch_r", "mean")) == len(run.array("batch_e", "mean")) == config.fqi_iterations
    assert run.array("seed_means").shape == (5, len(highway.seed_checkpoints(config)))


def test_stored_evaluations_come_back_as_the_arrays_they_were():
    live = nav.Evaluation(
        np.array(["goal", "timeout"]),
        np.array([12, 500]),
        np.array([90.5, -3.0]),
        np.array([4.0, 6.0]),
        np.array([1.2, np.nan]),
        np.array([0.4, 0.9]),
        np.array([1.0, 1.5]),
        np.array([False, True]),
        np.array([False, True]),
        np.array([0.5, 0.1]),
        np.array([0.2, 0.3]),
    )
    stored = json.loads(json.dumps(registry.to_jsonable(nav.evaluation_data(live))))
    back = nav.evaluation_from_data(stored)
    for field in dataclasses.fields(nav.Evaluation):
        a, b = getattr(live, field.name), getattr(back, field.name)
        assert a.dtype.kind == b.dtype.kind, field.name
        np.testing.assert_array_equal(a, b)
    assert back.rate("timeout") == 0.5


def test_the_book_profile_reads_the_ablations_it_does_not_train_from_the_stored_run(monkeypatch):
    trained = ab._trained
    monkeypatch.setattr(
        ab, "_trained", lambda profile, names: trained("smoke", names)
    )  # no book-size training
    results = ab.ablations("book")
    assert (
        results.stored
        == ab.stored_names()
        == ("no shaping", "contact termination", "fixed layout", "no normalisation", "wider networks")
    )
    assert results.names == [*ab.REQUIRED, *ab.stored_names()]
    assert ("contact termination", "E1") in results.evals and "stored run" in results.provenance
    episodes = {len(e.outcome) for name in ab.stored_names() for e in results.evals[(name, "E0")]}
    assert episodes == {ab.budget("navigation", "book")["sweep_episodes"]}


def test_the_book_profile_reads_the_ladders_middle_rungs_from_the_stored_run():
    # the book profile trains the thesis's runs and the working agent, and reads the six rungs between
    assert nl.live_rungs("book") == (nav.RUNGS[0], nav.WORKING) and nl.live_rungs("smoke") == nav.RUNGS
    assert nl.STORED_RUNGS == nav.RUNGS[1:-1]
    curves, evals = nl._from_stored(references.load(nl.STORED_LADDER))
    assert tuple(curves) == tuple(evals) == nl.STORED_RUNGS
    b = nav.budget("navigation", "book")
    for rung in nl.STORED_RUNGS:
        assert len(evals[rung]) == curves[rung].success.shape[0] == b["working_seeds"]
        assert {len(e.outcome) for e in evals[rung]} == {b["suite_episodes"]}
        assert curves[rung].steps[-1] == b["working_steps"]


def test_the_book_profile_reads_the_working_agents_ablations_from_the_stored_run():
    # the build trains the working agent itself; its two ablations are the stored run, at its seeds
    assert ab.working_trained("book") == ("working agent",)
    assert ab.working_trained("smoke") == tuple(ab.WORKING_ABLATIONS)
    assert ab.working_calls("book") == []
    curves, evals = ab._from_stored(references.load(ab.STORED_WORKING))
    assert tuple(curves) == ("batch normalisation", "raw distance")
    assert set(evals) == {(name, suite) for name in curves for suite in ab.WORKING_SUITES}
    b = nav.budget("navigation", "book")
    for name, curve in curves.items():
        assert curve.success.shape[0] == b["working_seeds"] and curve.steps[-1] == b["working_steps"]
        assert all(
            {len(e.outcome) for e in evals[(name, s)]} == {b["suite_episodes"]} for s in ab.WORKING_SUITES
        )


def test_the_stored_seeds_run_the_whole_experiment_at_the_book_protocol():
    run = references.load(highway_scale.SEEDS_REFERENCE)
    config = highway.protocol("book")
    assert run.config["seeds"] == highway_scale.extra_seeds()
    for batch in ("batch_r", "batch_e"):
        assert [len(c["mean"]) for c in run.data[batch]] == [
            config.fqi_iterations
        ] * highway_scale.EXTRA_SEEDS
    spread = highway_scale.seed_spread("smoke")  # another protocol: the stored seeds are not drawn
    assert spread.seeds == [highway.BASE_SEED] and spread.stored == [False] and not spread.provenance


def test_editing_a_module_a_record_depends_on_makes_it_stale(toy, monkeypatch, tmp_path, request):
    # a copy of the package, so that a module can really be edited
    import shutil

    from thesis_lib.core import sources

    copy = tmp_path / "thesis_lib"
    shutil.copytree(sources.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__", "stored"))
    monkeypatch.setattr(sources, "PACKAGE", copy)
    sources.modules.cache_clear()
    request.addfinalizer(sources.modules.cache_clear)  # after monkeypatch restores PACKAGE
    _, directory = toy
    references.store("toy", directory=directory)
    references.load("toy", directory=directory)
    unrelated = copy / "highway" / "trees.py"  # not imported by core/stats.py
    unrelated.write_text(unrelated.read_text() + "\n# an edit\n")
    references.load("toy", directory=directory)
    stats = copy / "core" / "stats.py"
    stats.write_text(stats.read_text() + "\n# an edit\n")
    with pytest.raises(references.StaleReference, match=r"core/stats\.py changed since"):
        references.load("toy", directory=directory)
