"""The Part III experiment pipeline on tiny budgets: batches, determinism, the vector envs, SB3."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from thesis_lib.highway import deeptraffic as dt
from thesis_lib.highway import env as traffic_env
from thesis_lib.highway import experiments as highway

TINY = highway.ProtocolConfig(
    batch_transitions=132, fqi_iterations=2, n_trees=3, min_samples_split=5, eval_runs=4
)


def test_collected_batch_is_whole_runs_of_non_terminal_transitions() -> None:
    batch = highway.collect_batch(dt.fixed_policy("random", seed=0), TINY.env, 132, seed=1)
    assert len(batch) == 132 and not batch.terminal.any()
    assert batch.states.shape == (132, TINY.env.obs_dim)
    assert ((batch.rewards >= 0) & (batch.rewards <= 80)).all()
    # run-major order: the next state of a decision is the state of the run's next decision
    np.testing.assert_array_equal(batch.next_states[:65], batch.states[1:66])


def test_batch_length_follows_the_run_length() -> None:
    env = dt.DeepTrafficConfig(observation="compact", frames_per_run=301)  # 10 full decisions
    batch = highway.collect_batch(dt.fixed_policy("noop"), env, 20, seed=0)
    np.testing.assert_array_equal(batch.next_states[:9], batch.states[1:10])
    with pytest.raises(ValueError, match="multiple"):
        highway.collect_batch(dt.fixed_policy("noop"), env, 25, seed=0)


def test_epsilon_greedy_explores_at_the_stated_rate() -> None:
    obs = np.zeros((4000, 3))
    greedy = highway.EpsilonGreedy(dt.fixed_policy("left"), 0.0, seed=0)
    assert (greedy(obs) == dt.LEFT).all()
    mixed = highway.EpsilonGreedy(dt.fixed_policy("left"), 0.5, seed=0)(obs)
    # a random action is "left" one time in five: P(left) = 0.5 + 0.5 / 5
    assert abs((mixed == dt.LEFT).mean() - 0.6) < 0.03


def test_fqi_experiment_repeats_exactly_and_respects_eq_3_5() -> None:
    first = highway.fqi_experiment_run(TINY, 3)
    second = highway.fqi_experiment_run(TINY, 3)
    for a, b in ((first.random, second.random), (first.egreedy, second.egreedy)):
        np.testing.assert_array_equal(a.mean, b.mean)
        np.testing.assert_array_equal(a.sup_diff, b.sup_diff)
        assert a.within_bounds.all()
        assert 1 <= a.best_iteration <= TINY.fqi_iterations
    np.testing.assert_array_equal(first.rewards_egreedy, second.rewards_egreedy)
    assert first.animation_gif[:6] == b"GIF89a"


def test_an_extra_seed_of_batch_r_is_batch_r_under_that_seed() -> None:
    """fqi_seed_run under the main experiment's seed gives the main curve at the checkpoints exactly,
    so the seeds of Fig 5.5a differ only by their seed."""
    config = replace(TINY, fqi_iterations=6)
    assert highway.seed_checkpoints(config) == (5, 6) and highway.seed_checkpoints(TINY) == (2,)
    experiment = highway.fqi_experiment_run(config, 3)
    main = experiment.random
    runs = highway.fqi_seed_run(config, 3)
    assert runs.shape == (2, config.eval_runs)
    np.testing.assert_array_equal(runs.mean(axis=1), main.mean[[4, 5]])
    np.testing.assert_array_equal(highway.fqi_final_run(config, 3), main.final_runs_mph)
    other = highway.fqi_seed_run(config, 4)
    assert not np.array_equal(other, runs)
    # Fig 5.5 marks the seeds of batch R only when there is more than the main one
    import matplotlib.pyplot as plt

    from thesis_lib.highway import plots as plotting_highway

    levels = {"noop": np.array([50.0]), "random": np.array([55.0])}
    for means, marked in (
        (main.mean[[4, 5]][None], False),
        (np.stack([main.mean[[4, 5]], other.mean(1)]), True),
    ):
        data = highway.Fig55(experiment, levels, 60.0, highway.BatchRSeeds(np.array([5, 6]), means))
        fig = plotting_highway.plot_fqi_iterations(data)
        labels = fig.axes[0].get_legend_handles_labels()[1]
        assert any("over 2 seeds" in label for label in labels) is marked
        plt.close(fig)


def test_batch_r_seeds_put_the_main_seed_first(monkeypatch) -> None:
    from types import SimpleNamespace

    budgets = {**highway.budget("highway", "smoke"), "batch_r_seeds": 3}
    monkeypatch.setattr(highway, "budget", lambda part, profile=None: budgets)
    jobs = highway.batch_r_seed_jobs("smoke")
    assert (
        len(jobs) == 2
        and len({seed for _, seed in jobs}) == 2
        and highway.BASE_SEED not in {s for _, s in jobs}
    )
    main = SimpleNamespace(random=SimpleNamespace(mean=np.arange(1.0, 4.0)))  # iterates 1..3
    monkeypatch.setattr(highway, "fqi_experiment", lambda profile=None: main)
    monkeypatch.setattr(
        highway,
        "run_jobs",
        lambda f, jobs, desc=None: [np.full((1, 4), 10.0 * (i + 1)) for i, _ in enumerate(jobs)],
    )
    seeds = highway.batch_r_seeds("smoke")  # the smoke protocol runs 3 iterations: one checkpoint, the last
    np.testing.assert_array_equal(seeds.iterations, [3])
    np.testing.assert_array_equal(seeds.means, [[3.0], [10.0], [20.0]])


def test_protocol_rejects_partial_runs_and_bad_epsilon() -> None:
    with pytest.raises(ValueError, match="batch_transitions"):
        replace(TINY, batch_transitions=100)
    with pytest.raises(ValueError, match="epsilon"):
        replace(TINY, epsilon=1.5)


def test_vector_env_is_the_batch_and_resets_itself() -> None:
    envs = traffic_env.DeepTrafficVectorEnv(3, frames_per_run=95)  # 3 decisions of 30 frames, then the end
    obs, _ = envs.reset(seed=4)
    keys = np.random.default_rng(4).integers(0, 2**63, size=3, dtype=np.uint64)
    batch = dt.TrafficBatch(envs.config, keys)
    np.testing.assert_array_equal(obs, batch.observe())
    for step in range(3):
        obs, reward, terminated, truncated, info = envs.step(np.array([0, 3, 4]))
        obs_b, reward_b = batch.decide(np.array([0, 3, 4]))
        np.testing.assert_array_equal(reward, reward_b)
        assert not terminated.any()
        if step < 2:
            np.testing.assert_array_equal(obs, obs_b)
    assert truncated.all()
    np.testing.assert_array_equal(info["final_obs"], obs_b)
    assert not np.array_equal(obs, obs_b)  # new roads


def test_dqn_trains_on_parallel_roads() -> None:
    from thesis_lib.rl import dqn

    config = replace(dqn.DT_DQN, total_steps=400, burnin=100, start_learn_threshold=100, experience_size=400)
    envs = traffic_env.DeepTrafficVectorEnv(4, reward="deeptraffic")
    result = dqn.train_dqn(envs, config, seed=0)
    assert len(result.losses) == 400 - 100 + 1  # one update per transition from the 100th on
    again = dqn.train_dqn(traffic_env.DeepTrafficVectorEnv(4, reward="deeptraffic"), config, seed=0)
    np.testing.assert_array_equal(result.losses, again.losses)
    with pytest.raises(ValueError, match="multiple"):
        dqn.train_dqn(envs, replace(config, total_steps=402), seed=0)


def test_stable_baselines3_trains_on_the_roads() -> None:
    scores = highway.sb3_run(highway.SB3Config(total_steps=1_200, eval_runs=3), seed=0)
    assert scores.shape == (3,) and ((scores > 0) & (scores <= 80)).all()


def test_clone_runs_keep_the_game_score_and_the_ego_speed() -> None:
    from thesis_lib.highway import clones as highway_clones

    env = replace(TINY.env, frames_per_run=331)  # 11 decisions
    config = highway_clones.ClonesConfig(replace(TINY, env=env), (0, 3))
    runs = highway_clones.clones_run(config, 0)
    assert runs.counts == (0, 3)
    for name in highway_clones.POLICIES:
        assert runs.score[name].shape == runs.ego[name].shape == (2, TINY.eval_runs)
        np.testing.assert_array_equal(runs.score[name][0], runs.ego[name][0])  # no clones: the ego's speed
    with_clones = replace(env, other_agents=3)
    direct = dt.evaluate(dt.gap_seeking_policy(with_clones), with_clones, runs=TINY.eval_runs)
    np.testing.assert_array_equal(runs.score["gap-seeking"][1], direct.runs_mph)
    np.testing.assert_array_equal(runs.ego["gap-seeking"][1], direct.ego_runs_mph)


# --- every verdict predicate on made-up measurements, on both sides of its thresholds ----------------


def test_highway_predicates_on_both_sides_of_their_thresholds():
    from types import SimpleNamespace

    from thesis_lib.core.claims import Verdict
    from thesis_lib.highway import ledger as hl

    five = np.array([0.0, 0.5, -0.5, 0.2, -0.2])  # seed-to-seed spread around a mean
    gap = lambda mean, seeds=5: hl.seed_gap(mean + five[:seeds], 0.0)  # noqa: E731
    assert hl.c1_verdict((gap(8.0), gap(3.0))) is Verdict.CONFIRMED
    assert hl.c1_verdict((gap(5.1), gap(3.0))) is Verdict.INCONCLUSIVE  # the interval straddles 5 mph
    assert hl.c1_verdict((gap(8.0), gap(-3.0))) is Verdict.PARTLY  # must beat random too
    assert hl.c1_verdict((gap(8.0, seeds=3), gap(3.0, seeds=3))) is Verdict.UNDERPOWERED
    assert hl.c1_verdict((gap(8.0, seeds=1), gap(3.0, seeds=1))) is Verdict.UNDERPOWERED
    diff = lambda mean: (100, 100, gap(mean))  # noqa: E731
    assert hl.c2_verdict([diff(1.0), diff(2.0)]) is Verdict.CONFIRMED
    assert hl.c2_verdict([diff(-1.0), diff(-2.0)]) is Verdict.REFUTED
    assert hl.c2_verdict([diff(1.0), diff(0.1)]) is Verdict.INCONCLUSIVE
    assert hl.c3_verdict((53.0, 50.0, 49.0)) and not hl.c3_verdict((53.1, 50.0, 49.0))
    assert hl.c4_verdict((gap(2.0), gap(2.0))) is Verdict.CONFIRMED
    assert hl.c4_verdict((gap(2.0), gap(-1.0))) is Verdict.PARTLY
    assert hl.c4_verdict((gap(-1.0), gap(-1.0))) is Verdict.REFUTED
    assert hl.c5_verdict((61.0, 60.0, 0.009)) and not hl.c5_verdict((61.0, 60.0, 0.011))
    assert not hl.c5_verdict((59.0, 60.0, 1e-9))
    assert hl.c6_verdict((True, 9.0, 10.0, True)) and not hl.c6_verdict((True, 9.0, 10.0, False))
    fixed = next(f for f, ok in hl.CONVERGENT.items() if ok)
    free = next(f for f, ok in hl.CONVERGENT.items() if not ok)
    assert hl.c7_verdict(({fixed: True, free: False}, gap(1.0))) is Verdict.CONFIRMED
    assert hl.c7_verdict(({fixed: True, free: False}, gap(-1.0))) is Verdict.PARTLY
    assert hl.c7_verdict(({fixed: True, free: False}, gap(1.0, seeds=1))) is Verdict.UNDERPOWERED
    assert hl.c7_verdict(({fixed: False, free: True}, gap(1.0))) is Verdict.REFUTED
    assert hl.c8_verdict((0.95, 1e3, 1e-4, 0.95)) and not hl.c8_verdict((0.951, 1e3, 1e-4, 0.95))
    assert not hl.c8_verdict((0.9, 99.0, 1e-4, 0.95)) and not hl.c8_verdict((0.9, 1e3, 2e-3, 0.95))
    assert hl.c12_verdict((1e-10, 1e-7)) and not hl.c12_verdict((2e-9, 1e-7))
    assert not hl.c12_verdict((1e-10, 2e-6))
    assert hl.c14_verdict((52.9, 45.9, True)) and not hl.c14_verdict((53.1, 44.46, True))
    assert not hl.c14_verdict((51.57, 44.46, False))
    assert hl.c15_verdict((66.0, 70.0)) is Verdict.CONFIRMED
    assert hl.c15_verdict((62.9, 70.0)) is Verdict.PARTLY
    assert hl.c15_verdict((66.0, 76.6)) is Verdict.REFUTED
    same = SimpleNamespace(max_gap=0.0, agreement_untied={"kd-tree": 1.0, "extra-trees": 1.0})
    assert hl.c16_verdict(same) is Verdict.CONFIRMED
    assert hl.c16_verdict(SimpleNamespace(max_gap=0.0, agreement_untied={"kd-tree": 1.0, "x": 0.9})) is (
        Verdict.PARTLY
    )
    assert hl.c16_verdict(SimpleNamespace(max_gap=1e-8, agreement_untied=same.agreement_untied)) is (
        Verdict.REFUTED
    )
