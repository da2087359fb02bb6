"""Lockstep evaluation (thesis_lib.rl.rollout): the same episodes as one env played seed by seed."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from thesis_lib.navigation.env import MaplessNavEnv, suite
from thesis_lib.rl.rollout import run_episodes

SEEDS = [11, 12, 13, 14, 15, 16, 17]


def steer_policy(obs: np.ndarray) -> np.ndarray:
    """Row by row (so batching cannot change a bit): drive at 0.6 m/s and steer by the heading input."""
    return np.stack([np.full(len(obs), 0.6), np.tanh(3.0 * obs[:, -1])], axis=1).astype(np.float32)


def sequential(config, seeds):
    """The reference: one env, one seed after the other, the policy on a batch of one."""
    env, rows = MaplessNavEnv(config), []
    for seed in seeds:
        obs, _ = env.reset(seed=seed, options={"mode": "full"})
        total, steps = 0.0, 0
        while True:
            obs, reward, terminated, truncated, info = env.step(steer_policy(obs[None])[0])
            total, steps = total + reward, steps + 1
            if terminated or truncated:
                rows.append((info["outcome"], steps, total))
                break
    return rows


@pytest.mark.parametrize("suite_name", ["E0", "E3"])  # E3: dynamics, sensor and GPS noise, latency
def test_lockstep_episodes_equal_the_sequential_ones_for_any_number_of_lanes(suite_name):
    config = suite(suite_name, sensor="laser")
    expected = sequential(config, SEEDS)
    assert len({outcome for outcome, _, _ in expected}) > 1 or len({s for _, s, _ in expected}) > 1
    for lanes in (1, 3, len(SEEDS)):
        played = run_episodes(
            steer_policy, [MaplessNavEnv(config) for _ in range(lanes)], SEEDS, reset_options={"mode": "full"}
        )
        assert [e.seed for e in played] == SEEDS
        assert [(e.final_info["outcome"], e.steps, e.total_reward) for e in played] == expected


def test_on_step_sees_every_step_of_every_episode():
    counts: dict[int, int] = {}
    played = run_episodes(
        steer_policy,
        [MaplessNavEnv(suite("E0")) for _ in range(2)],
        SEEDS[:4],
        on_step=lambda index, action, reward, info: counts.__setitem__(index, counts.get(index, 0) + 1),
    )
    assert counts == {i: e.steps for i, e in enumerate(played)}
    assert all(e.terminated != e.truncated for e in played)


def test_actions_are_clipped_to_the_action_space():
    seen = []
    env = MaplessNavEnv(suite("E0"))
    original = env.step
    env.step = lambda action: (seen.append(np.array(action)), original(action))[1]
    run_episodes(lambda obs: np.full((len(obs), 2), 5.0, dtype=np.float32), env, [3])
    assert np.all(np.array(seen) <= env.action_space.high)


def test_bad_input_gives_clear_errors():
    env = MaplessNavEnv(suite("E0"))
    with pytest.raises(ValueError, match="at least one"):
        run_episodes(steer_policy, [], [1])
    with pytest.raises(ValueError, match="shape"):
        run_episodes(lambda obs: np.zeros((len(obs), 3), np.float32), env, [1])
    with pytest.raises(ValueError, match="same Box"):
        run_episodes(steer_policy, [env, gym.make("CartPole-v1")], [1])
