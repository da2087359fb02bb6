"""The reactive reference controller of Part II: it solves the task from the observation alone."""

from __future__ import annotations

import numpy as np
import pytest

from thesis_lib.navigation.controller import ControllerConfig, ReactiveController
from thesis_lib.navigation.env import NavConfig, suite
from thesis_lib.navigation.experiments import evaluate_policy

#: 40 fixed E0 episodes, none of them the ones the gains were set by hand on (seed 777).
EPISODES, SEED = 40, 2024


def test_reaches_the_goal_in_three_quarters_of_forty_fixed_episodes():
    first = evaluate_policy(ReactiveController(suite("E0")), suite("E0"), episodes=EPISODES, seed=SEED)
    goals = int((first.outcome == "goal").sum())
    assert goals >= 30, f"{goals} goals in {EPISODES} episodes"
    again = evaluate_policy(ReactiveController(suite("E0")), suite("E0"), episodes=EPISODES, seed=SEED)
    np.testing.assert_array_equal(first.outcome, again.outcome)  # deterministic: the same count again
    np.testing.assert_array_equal(first.steps, again.steps)


def _obs(ranges_m, d: float, heading: float, env: NavConfig | None = None) -> np.ndarray:
    env = NavConfig() if env is None else env
    obs = np.empty((1, env.obs_dim), dtype=np.float32)
    obs[0, : env.n_beams] = np.asarray(ranges_m) / env.max_range
    obs[0, env.n_beams] = 1.0 / d
    obs[0, env.n_beams + 1] = heading / np.pi
    return obs


def test_free_space_drives_straight_at_a_target_ahead_and_turns_toward_one_aside():
    controller = ReactiveController()
    v, omega = controller(_obs(np.full(16, 5.0), 8.0, 0.0))[0]
    assert v == pytest.approx(1.0) and omega == pytest.approx(0.0)
    v, omega = controller(_obs(np.full(16, 5.0), 8.0, 0.3))[0]
    assert 0.0 < v < 1.0 and omega == pytest.approx(1.5 * 0.3, rel=1e-5)
    v, omega = controller(_obs(np.full(16, 5.0), 8.0, -3.0))[0]  # behind: turn in place, to the right
    assert v == 0.0 and omega == -1.0


def test_an_obstacle_ahead_stops_the_robot_and_turns_it_toward_the_freer_side():
    ranges = np.full(16, 5.0)
    ranges[6:10] = 1.1  # a wall 0.1 m beyond the collision range, straight ahead
    ranges[:6] = 2.0  # and something on the right
    v, omega = ReactiveController()(_obs(ranges, 8.0, 0.0))[0]
    assert v == 0.0
    assert omega > 0.5  # to the left, where the beams see more room


def test_a_return_on_one_side_turns_the_robot_away_from_it():
    ranges = np.full(16, 5.0)
    ranges[2] = 1.5  # a return on the right (negative bearing)
    _, omega = ReactiveController()(_obs(ranges, 8.0, 0.0))[0]
    assert omega > 0.0
    _, omega = ReactiveController()(_obs(ranges[::-1], 8.0, 0.0))[0]
    assert omega < 0.0


def test_bad_settings_and_observations_are_refused_with_their_name():
    with pytest.raises(ValueError, match="slow_clearance"):
        ControllerConfig(stop_clearance=1.0, slow_clearance=0.5)
    with pytest.raises(ValueError, match="influence"):
        ControllerConfig(influence=0.0)
    with pytest.raises(ValueError, match="distance_feature"):
        ReactiveController(NavConfig(distance_feature="raw"))
    with pytest.raises(ValueError, match="env must be a NavConfig"):
        ReactiveController("E0")
    with pytest.raises(ValueError, match=r"shape \(B, 18\)"):
        ReactiveController()(np.zeros(18))
