"""Part II experiments (thesis 001 ch. 5, reconstructed): binning, evaluation, verdicts, the ledger."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from thesis_lib.core.claims import Verdict
from thesis_lib.core.profiles import budget
from thesis_lib.navigation import ablation as ab
from thesis_lib.navigation import discrete as nd
from thesis_lib.navigation import experiments as nav
from thesis_lib.navigation import ledger
from thesis_lib.navigation.env import DiscreteActions, MaplessNavEnv, discrete_action_grid


def _fake_run(global_steps, outcomes, returns, total_steps=100):
    """A TrainRun whose logs are given, to test the binning against hand-computed means."""
    config = nav.run_config("smoke", steps=total_steps)
    n = len(global_steps)
    episodes = {key: np.zeros(n) for key in nav.CURVE_KEYS}
    episodes.update(
        global_step=np.array(global_steps),
        outcome=np.array(outcomes),
        episode=np.arange(n),
        **{"return": np.array(returns, float)},
    )
    evaluations = {
        "step": np.array([0, total_steps]),
        "success_rate": np.array([0.0, 0.5]),
        "collision_rate": np.array([1.0, 0.5]),
    }
    result = type("Result", (), {"episodes": episodes, "evaluations": evaluations})()
    return nav.TrainRun(config, 0, result, 1.0)


def test_training_curves_bin_by_env_steps_and_carry_empty_bins():
    run = _fake_run([10, 20, 60, 95], ["collision", "goal", "goal", "timeout"], [-100, 100, 50, -5])
    curves = nav.training_curves([run], n_bins=4)  # bins of 25 steps
    np.testing.assert_allclose(curves.values["return"][0], [0.0, 0.0, 50.0, -5.0])
    # bin 0 holds steps 10 and 20 (mean 0), bin 1 is empty and carries bin 0, bin 2 holds 60, bin 3 holds 95
    np.testing.assert_allclose(curves.rates["goal"][0], [0.5, 0.5, 1.0, 0.0])
    np.testing.assert_allclose(curves.rates["collision"][0], [0.5, 0.5, 0.0, 0.0])
    assert curves.episodes == (4,)


def test_training_curves_need_runs():
    with pytest.raises(ValueError, match="runs"):
        nav.training_curves([])


def test_evaluation_is_deterministic_and_scores_every_episode():
    def go_to_target(obs):  # steer towards the target at full speed: a policy with a known behaviour
        return np.stack([np.ones(len(obs)), np.clip(3.0 * obs[:, -1], -1, 1)], axis=1).astype(np.float32)

    env = nav.suite("E0")
    first = nav.evaluate_policy(go_to_target, env, episodes=5, seed=3)
    second = nav.evaluate_policy(go_to_target, env, episodes=5, seed=3)
    assert len(first.outcome) == 5 and set(first.outcome) <= set(nav.OUTCOMES)
    for field in dataclasses.fields(first):
        np.testing.assert_array_equal(getattr(first, field.name), getattr(second, field.name))
    assert sum(first.rate(o) for o in nav.OUTCOMES) == pytest.approx(1.0)
    goals = first.outcome == "goal"
    # a goal is declared within 1 m of the target: the path is at least the straight line less 1 m
    path = first.path_ratio[goals] * first.start_distance[goals]
    assert goals.any() and np.all(path >= first.start_distance[goals] - env.goal_radius - 1e-9)
    assert np.all(np.isnan(first.path_ratio[~goals]))
    with pytest.raises(ValueError, match="episodes"):
        nav.evaluate_policy(go_to_target, env, episodes=0, seed=3)
    with pytest.raises(ValueError, match="outcome"):
        first.rate("crash")


def test_noise_multiples_scale_the_e2_sensor_model():
    e0, e2 = nav.suite("E0"), nav.suite("E2")
    assert nav.noisy(e0, 0.0).range_noise_const == 0 and nav.noisy(e0, 0.0).range_dropout == 0
    doubled = nav.noisy(e0, 2.0)
    assert doubled.range_noise_prop == pytest.approx(2 * e2.range_noise_prop)
    assert doubled.beam_jitter_deg == pytest.approx(2 * e2.beam_jitter_deg)
    assert nav.noisy(e0, 100.0).range_dropout == 1.0


def test_verdict_rules():
    assert ledger.learned_verdict((0.6, 0.0, 0.5)) is Verdict.CONFIRMED
    assert ledger.learned_verdict((0.2, 0.0, 0.3)) is Verdict.PARTLY
    assert ledger.learned_verdict((0.0, 0.0, 0.05)) is Verdict.REFUTED


def test_ablations_change_one_setting_and_share_the_baseline():
    base = nav.run_config("smoke")
    assert ab.ablation_config("baseline", "smoke") == base  # the main laser run, read from the cache
    product = ab.ablation_config("product reward", "smoke")
    assert product.env == dataclasses.replace(base.env, reward_form="product")
    assert product.agent == base.agent
    wide = ab.ablation_config("wider networks", "smoke")
    assert (wide.agent.net.width, wide.agent.net.branch_width) == (256, 64)
    with pytest.raises(ValueError, match="unknown ablation"):
        ab.ablation_config("no walls", "smoke")
    with pytest.raises(ValueError, match="sensor"):
        nav.run_config("smoke", sensor="sonar")


def test_the_working_agents_ablations_change_one_setting_of_its_run():
    working = nav.agent_config("smoke", "working")
    assert ab.working_config("working agent", "smoke") == working  # its runs and evaluations, cached once
    bn = ab.working_config("batch normalisation", "smoke")
    assert bn.agent == dataclasses.replace(
        working.agent, net=dataclasses.replace(working.agent.net, norm="bn")
    )
    assert bn.env == working.env and not nav.batchable(bn) and nav.batchable(working)
    raw = ab.working_config("raw distance", "smoke")
    assert raw.env == dataclasses.replace(working.env, distance_feature="raw") and raw.agent == working.agent
    assert len({working.label, bn.label, raw.label}) == 3
    # the raw-distance agent is scored on suites that give it the input it was trained on
    jobs = ab.working_evaluation_jobs("smoke", ("raw distance",))
    assert {job.env.distance_feature for _, (job, _) in jobs} == {"raw"}
    assert {job.suite for _, (job, _) in jobs} == set(ab.WORKING_SUITES)
    with pytest.raises(ValueError, match="unknown working-agent ablation"):
        ab.working_config("no walls", "smoke")


def test_early_exploration_of_table_5_1_keeps_the_robot_moving():
    config = ab.early_jobs("smoke")[0][0]
    template = ab.early_run(config, 7)
    zero_mean = ab.early_run(
        dataclasses.replace(config, noise=dataclasses.replace(config.noise, mu=(0.0, 0.0))), 7
    )
    # at epsilon ~ 1 the template's v is N(0.5, 0.2^2) clipped: P(v < 0.05) ~ 1.2%; with mu_v = 0 about half
    assert template.slow_fraction < 0.1 < 0.3 < zero_mean.slow_fraction


def test_the_ledger_has_every_claim_with_a_computed_verdict():
    records = ledger.claims("smoke")
    assert [r.id for r in records] == [
        "C1",
        "C2",
        "C2b",
        "C3",
        "C3b",
        "C4",
        "C5",
        "C6",
        "C6b",
        *(f"C{i}" for i in range(7, 16)),
        "C15b",
    ]
    assert all(isinstance(r.verdict, Verdict) for r in records)
    c1 = records[0]
    assert c1.verdict is Verdict.CONFIRMED and "1,386,798 / 1,492,369" in c1.measured


def test_claims_of_ablations_a_profile_does_not_run_are_not_testable(monkeypatch):
    monkeypatch.setattr(ab, "ablation_names", lambda profile=None: ab.REQUIRED)
    records = {r.id: r for r in ledger.claims("smoke")}
    for claim in ("C7", "C9", "C13", "C15"):
        assert records[claim].verdict is Verdict.NOT_TESTABLE and "not run" in records[claim].measured
    assert records["C8"].verdict is not Verdict.NOT_TESTABLE  # the reward-form ablation is always run


def _evaluation(outcomes, linear, turn):
    n = len(outcomes)
    return nav.Evaluation(
        np.array(outcomes),
        np.full(n, 500),
        np.zeros(n),
        np.ones(n),
        np.full(n, np.nan),
        np.ones(n),
        np.ones(n),
        np.zeros(n, bool),
        np.zeros(n, bool),
        np.array(linear, float),
        np.array(turn, float),
    )


def test_timeout_kinds_name_how_each_time_out_happened():
    evals = [
        _evaluation(["timeout", "timeout", "goal"], [0.01, 0.3, 0.01], [0.9, 0.95, 0.0]),
        _evaluation(["timeout", "collision"], [0.5, 0.9], [0.1, 0.99]),
    ]
    # time-outs only: (0.01, 0.9) stayed in place (the linear rule first), (0.3, 0.95) circled, (0.5, 0.1)
    # wandered
    assert nav.timeout_kinds(evals) == pytest.approx(
        {"stayed in place": 1 / 3, "circled": 1 / 3, "wandered": 1 / 3}
    )
    assert all(np.isnan(v) for v in nav.timeout_kinds([_evaluation(["goal"], [0.5], [0.1])]).values())


def test_evaluation_records_the_mean_commands_of_each_episode():
    def spin(obs):  # creep and turn at full rate: every episode times out turning on the spot
        return np.tile(np.array([[0.02, 1.0]], np.float32), (len(obs), 1))

    e = nav.evaluate_policy(spin, nav.suite("E0"), episodes=2, seed=3)
    np.testing.assert_allclose(e.mean_linear, 0.02, rtol=1e-6)
    np.testing.assert_allclose(e.mean_turn, 1.0)
    assert nav.timeout_kinds([e]) == {"stayed in place": 1.0, "circled": 0.0, "wandered": 0.0}


def test_the_discrete_action_grid_is_five_turn_rates_by_three_speeds():
    grid = discrete_action_grid()
    assert grid.shape == (15, 2) and grid.dtype == np.float32
    np.testing.assert_array_equal(
        grid[7], np.float32([0.6, 0.0])
    )  # action 7: the middle speed, straight ahead
    np.testing.assert_array_equal(grid[:5, 1], [-1.0, -0.5, 0.0, 0.5, 1.0])
    with pytest.raises(ValueError, match="linear levels"):
        discrete_action_grid(linear=(0.5, 1.5))


def test_discrete_actions_execute_their_grid_row():
    config = nav.run_config("smoke").env
    discrete, continuous = DiscreteActions(MaplessNavEnv(config)), MaplessNavEnv(config)
    assert discrete.action_space.n == 15
    discrete.reset(seed=3), continuous.reset(seed=3)
    for action in (14, 0, 7, 7, 2):
        got = discrete.step(action)
        expected = continuous.step(discrete.grid[action])
        np.testing.assert_array_equal(got[0], expected[0])
        assert got[1:4] == expected[1:4]
    with pytest.raises(ValueError, match=r"integer in \[0, 15\)"):
        discrete.step(15)


def test_the_discrete_dqn_mirrors_the_main_laser_run_and_is_scored_on_the_ablations_episodes():
    base = ab.ablation_config("baseline", "smoke")
    config, seed = nd.jobs("smoke")[0]
    assert config.env == base.env and seed == ab.ablation_seeds("smoke")[0]
    assert (
        config.dqn.total_steps == base.agent.total_steps and config.dqn.hidden == (base.agent.net.width,) * 2
    )
    assert config.dqn.target_network == "hard" and config.dqn.gamma == base.agent.gamma
    run = nd.discrete_runs("smoke")[0]
    assert len(run.e0.outcome) == config.eval_episodes == ab.budget("navigation", "smoke")["sweep_episodes"]
    assert len(run.episode_returns) > 0
    assert {row["omega (rad/s)"] for row in nd.grid_table(config)} == {-1.0, -0.5, 0.0, 0.5, 1.0}


def test_comparisons_pair_seeds_by_episode_and_need_five_seeds_for_a_verdict():
    def evals(goals_per_seed: list[list[int]]) -> list:
        """One evaluation per seed; ``goals_per_seed[s][k]`` whether seed s reached the goal in episode k."""
        return [
            _evaluation(["goal" if g else "timeout" for g in goals], [0.5] * len(goals), [0.1] * len(goals))
            for goals in goals_per_seed
        ]

    rng = np.random.default_rng(0)
    easy = rng.random(100) < 0.5  # the layouts both settings find easy
    better = evals([list(easy | (rng.random(100) < 0.3)) for _ in range(5)])
    worse = evals([list(easy & (rng.random(100) < 0.8)) for _ in range(5)])
    m = ledger.outcome_comparison(better, worse)
    assert m.difference.estimate == pytest.approx(m.a.estimate - m.b.estimate)
    assert m.difference.low > 0 and ledger.comparison_verdict(m) is Verdict.CONFIRMED
    assert ledger.comparison_verdict(ledger.outcome_comparison(worse, better)) is Verdict.REFUTED
    assert ledger.comparison_verdict(ledger.outcome_comparison(better[:3], worse[:3])) is Verdict.UNDERPOWERED
    same = ledger.outcome_comparison(better, better)
    assert ledger.comparison_verdict(same) is Verdict.INCONCLUSIVE
    assert "cannot tell them apart" in ledger.comparison_text(same)
    controller = evals([list(easy)])[0]
    against = ledger.against_controller(better, controller)
    assert against.controller.n_seeds == 1 and "Wilson" in against.controller.method
    assert against.gap.estimate == pytest.approx(against.agent.estimate - controller.success)
    assert "two-way t over 5 seeds x 100 layouts" == against.agent.method


def test_sb3_td3_reference_has_the_working_agents_env_budget_and_learner():
    working = nav.agent_config("smoke", "working")
    td3 = nav.sb3_td3_config("smoke")
    assert td3.algo == "td3" and td3.env == working.env
    assert (td3.total_steps, td3.width, td3.batch_size, td3.learning_starts) == (
        working.agent.total_steps,
        working.agent.net.width,
        working.agent.batch_size,
        working.agent.warmup,
    )
    assert (td3.tau, td3.learning_rate, td3.gradient_steps) == (
        working.agent.tau,
        working.agent.critic_lr,
        working.agent.updates_per_step,
    ) and working.agent.actor_lr == working.agent.critic_lr  # SB3 has one learning rate
    assert working.agent.net.mlp_layers == 2  # SB3's MLPs have two hidden layers


def test_agents_and_their_runs():
    assert nav.agent_label("thesis", "depth") == "depth, thesis agent"
    with pytest.raises(ValueError, match="agent must be one of"):
        nav.agent_config("smoke", "sb3")
    assert nav.agent_config("smoke", "thesis") == nav.run_config("smoke")
    assert nav.agent_config("smoke", "working", sensor="depth") == nav.rung_config(
        "smoke", nav.WORKING, sensor="depth"
    )
    assert len(nav.agent_seeds("smoke", "working")) == budget("navigation", "smoke")["working_seeds"]
    # the working agent trains its seeds as one batched model, the thesis's networks one run per seed
    calls = nav.agent_calls("smoke", "working")
    assert [fn for fn, _, _ in calls] == [nav.train_runs] * len(nav.SENSORS)
    assert {fn for fn, _, _ in nav.agent_calls("smoke", "thesis")} == {nav.train_run}
