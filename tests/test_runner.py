from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from thesis_lib.core import runner


@dataclass(frozen=True)
class Config:
    size: int
    log: str  # a file that records every real (uncached) call


def noisy_sum(config: Config, seed: int) -> float:
    with open(config.log, "a") as log:
        log.write("call\n")
    return float(np.random.default_rng(seed).standard_normal(config.size).sum())


def test_results_come_in_job_order_and_match_a_direct_call(tmp_path):
    config = Config(10, str(tmp_path / "log"))
    jobs = [(config, seed) for seed in range(6)]
    results = runner.run_jobs(noisy_sum, jobs, n_jobs=2, cache=False)
    assert results == [noisy_sum(config, seed) for seed in range(6)]


def test_second_run_is_served_from_the_cache(tmp_path):
    config = Config(5, str(tmp_path / "log"))
    jobs = [(config, seed) for seed in range(4)]
    first = runner.run_jobs(noisy_sum, jobs, n_jobs=1)
    second = runner.run_jobs(noisy_sum, jobs, n_jobs=1)
    assert first == second
    assert Path(config.log).read_text().count("call") == 4
    runner.run_jobs(noisy_sum, [(Config(6, config.log), 0)], n_jobs=1)  # a new config is computed
    assert Path(config.log).read_text().count("call") == 5


def test_cached_jobs_are_read_without_starting_workers(tmp_path, monkeypatch):
    config = Config(4, str(tmp_path / "log"))
    jobs = [(config, seed) for seed in range(4)]
    first = runner.run_jobs(noisy_sum, jobs[1:3], n_jobs=2)
    pools = []
    real_parallel = runner.joblib.Parallel
    monkeypatch.setattr(runner.joblib, "Parallel", lambda **kw: pools.append(kw) or real_parallel(**kw))
    mixed = runner.run_jobs(noisy_sum, jobs, n_jobs=2)  # seeds 1 and 2 cached, 0 and 3 not
    assert mixed == [noisy_sum(Config(4, str(tmp_path / "other")), seed) for seed in range(4)]
    assert mixed[1:3] == first
    assert Path(config.log).read_text().count("call") == 4  # only the two missing ones were computed
    assert len(pools) == 1
    assert runner.run_jobs(noisy_sum, jobs, n_jobs=2) == mixed
    assert len(pools) == 1  # everything cached: no worker pool at all


def test_without_the_variable_the_cache_is_the_checkouts_own(monkeypatch):
    from conftest import ROOT

    monkeypatch.delenv(runner.CACHE_ENV_VAR, raising=False)
    assert runner.cache_dir() == ROOT / ".cache"  # what make clean-cache removes


def test_cache_lives_in_the_configured_directory(tmp_path, monkeypatch):
    monkeypatch.setenv(runner.CACHE_ENV_VAR, str(tmp_path / "here"))
    assert runner.cache_dir() == tmp_path / "here"
    runner.run_jobs(noisy_sum, [(Config(2, str(tmp_path / "log")), 0)], n_jobs=1)
    assert any((tmp_path / "here").rglob("output.pkl"))


def test_bad_jobs_are_rejected():
    with pytest.raises(ValueError, match="pair"):
        runner.run_jobs(noisy_sum, [Config(1, "x")])


def test_dask_cluster_gives_the_same_results_as_the_local_backend(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    config = Config(8, str(tmp_path / "log"))
    jobs = [(config, seed) for seed in range(5)]
    local = runner.run_jobs(noisy_sum, jobs, n_jobs=2, cache=False)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster),
    ):
        remote = runner.run_jobs(noisy_sum, jobs, backend="dask", cache=False)
    assert remote == local


def test_fingerprint_follows_the_source_but_not_the_presentation():
    fingerprint = runner.library_fingerprint()
    assert fingerprint.startswith(runner.__version__ + "+")
    assert fingerprint == runner.library_fingerprint()
    assert runner.library_fingerprint(results_only=False) != fingerprint  # plotting.py is counted


def test_a_new_library_version_invalidates_the_cache(tmp_path, monkeypatch):
    config = Config(3, str(tmp_path / "log"))
    runner.run_jobs(noisy_sum, [(config, 0)], n_jobs=1)
    runner.run_jobs(noisy_sum, [(config, 0)], n_jobs=1)
    assert Path(config.log).read_text().count("call") == 1
    monkeypatch.setattr(runner, "library_fingerprint", lambda **kw: "9.9.9+feedface")
    runner.run_jobs(noisy_sum, [(config, 0)], n_jobs=1)
    assert Path(config.log).read_text().count("call") == 2
    monkeypatch.setattr(runner, "environment_fingerprint", lambda: "another-lock")  # e.g. numpy re-pinned
    runner.run_jobs(noisy_sum, [(config, 0)], n_jobs=1)
    assert Path(config.log).read_text().count("call") == 3


def test_the_environment_fingerprint_names_the_installed_packages():
    fingerprint = runner.environment_fingerprint()
    assert len(fingerprint) == 12 and fingerprint == runner.environment_fingerprint()
    assert runner.cache_key() == f"{runner.library_fingerprint()}+env.{fingerprint}"


def test_a_result_is_keyed_on_the_code_its_function_can_run(monkeypatch, tmp_path, request):
    # a copy of the package, so that modules can really be edited
    import shutil

    from thesis_lib.core import sources

    copy = tmp_path / "thesis_lib"
    shutil.copytree(sources.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__", "stored"))
    monkeypatch.setattr(sources, "PACKAGE", copy)

    def fresh() -> str:
        sources.modules.cache_clear()
        runner.code_fingerprint.cache_clear()
        return runner.code_fingerprint(("thesis_lib.highway.fqi",))

    request.addfinalizer(lambda: (sources.modules.cache_clear(), runner.code_fingerprint.cache_clear()))
    before = fresh()
    assert before.startswith(runner.__version__ + "+")
    for unrelated in ("highway/ledger.py", "navigation/ddpg.py", "highway/plots.py"):  # not run by FQI
        (copy / unrelated).write_text((copy / unrelated).read_text() + "\n# an edit\n")
        assert fresh() == before, unrelated
    for used in ("highway/trees.py", "rl/tabular.py", "highway/__init__.py"):  # imported, or run on import
        (copy / used).write_text((copy / used).read_text() + "\n# an edit\n")
        after = fresh()
        assert after != before, used
        before = after
    # a function outside the package (this test's) is keyed on the whole library
    assert runner.cache_key(noisy_sum, Config(1, "x")).startswith(runner.library_fingerprint())


def test_warm_cache_computes_each_missing_call_once_in_parallel(tmp_path):
    log = str(tmp_path / "log")
    calls = [(noisy_sum, Config(7, log), seed) for seed in range(3)]
    assert runner.warm_cache(calls, n_jobs=2) == 3
    assert runner.warm_cache(calls, n_jobs=2) == 0  # all cached now
    served = runner.run_jobs(noisy_sum, [(config, seed) for _, config, seed in calls], n_jobs=1)
    assert served == [noisy_sum(Config(7, str(tmp_path / "other")), seed) for seed in range(3)]
    assert Path(log).read_text().count("call") == 3  # run_jobs read what the workers cached
