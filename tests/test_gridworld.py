"""The three-rooms gridworld of thesis 000 (Ferrante 2007, sec. 6.1-6.3) and its performance metric.

Calibration values are those of spec sec. 8.1 (doors at row 6, stay on failure, +1 on entering the
goal, the exact E[1/T] metric of spec sec. 3.5).
"""

import dataclasses
import functools

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from thesis_lib.pvf import domain as gridworld
from thesis_lib.pvf.domain import (
    EAST,
    GOAL_TRANSFER_SETTINGS,
    NORTH,
    SOUTH,
    THREE_ROOMS_ACTIONS,
    WEST,
    RoomsConfig,
    Samples,
    ThreeRoomsEnv,
    cell_of,
    chain_adjacency,
    random_walk,
    state_index,
    three_rooms,
)
from thesis_lib.rl import tabular


@functools.cache
def domain(**fields):
    return three_rooms(**fields)


@functools.cache
def optimum(**fields):
    """The value-iteration optimum of the domain with ``fields``: (values, policy, performance)."""
    d = domain(**fields)
    result = tabular.value_iteration(d.mdp)
    assert result.converged
    return result.values, result.policy, tabular.mean_inverse_hitting_time(d.mdp, result.policy)


def s_of(cell, d=None):
    return (d or domain()).state_index(cell)


# --- layout -----------------------------------------------------------------------------------------


def test_size_actions_and_indexing():
    d = domain()
    assert d.n_states == 330 and d.n_actions == 4 and d.shape == (11, 30)
    assert THREE_ROOMS_ACTIONS == ("north", "south", "west", "east")
    assert d.goal_state == 329 == state_index(d.config, (11, 30))
    assert state_index(d.config, (1, 1)) == 0 and state_index(d.config, (2, 1)) == 30
    for s in (0, 29, 30, 177, 329):
        assert state_index(d.config, cell_of(d.config, s)) == s
        assert tuple(d.cells[s]) == cell_of(d.config, s)
    assert np.array_equal(d.to_grid(np.arange(330))[1, 0], 30)
    with pytest.raises(ValueError):
        state_index(d.config, (12, 1))
    with pytest.raises(ValueError):
        cell_of(d.config, 330)


@pytest.mark.parametrize(
    "cell, blocked_actions",
    [
        ((1, 1), {NORTH, WEST}),
        ((1, 10), {NORTH, EAST}),  # wall 10|11
        ((6, 10), set()),  # the door of wall 1
        ((1, 11), {NORTH, WEST}),
        ((6, 11), set()),
        ((5, 20), {EAST}),  # wall 20|21
        ((6, 20), set()),  # the door of wall 2
        ((7, 21), {WEST}),
        ((11, 30), {SOUTH, EAST}),
        ((11, 15), {SOUTH}),
        ((4, 15), set()),
    ],
)
def test_thin_walls_block_exactly_the_right_moves(cell, blocked_actions):
    d = domain()
    assert {a for a in range(4) if d.blocked[s_of(cell), a]} == blocked_actions


def test_blocked_count_and_wall_segments():
    d = domain()
    # outer border: 30 + 30 + 11 + 11; two interior walls of 10 wall cells, each seen from both sides
    assert d.blocked.sum() == 82 + 2 * 10 * 2
    assert d.wall_segments() == [
        ((10.0, 0.0), (10.0, 5.0)),
        ((10.0, 6.0), (10.0, 11.0)),
        ((20.0, 0.0), (20.0, 5.0)),
        ((20.0, 6.0), (20.0, 11.0)),
    ]
    assert three_rooms(door_rows=(1, 11)).wall_segments()[0] == ((10.0, 1.0), (10.0, 10.0))


# --- dynamics and the learning MDP ------------------------------------------------------------------


@pytest.mark.parametrize("fields", [{}, {"fail_mode": "random"}, {"tilt": "towards"}, {"tilt": "against"}])
def test_dynamics_are_stochastic_and_respect_walls(fields):
    d = domain(**fields)
    assert np.allclose(d.dynamics.sum(axis=2), 1.0) and np.all(d.dynamics >= 0)
    # no transition ever crosses a wall: successors are the cell itself or a 4-neighbour
    moves = np.abs(d.cells[None, :, :] - d.cells[:, None, :]).sum(axis=2)  # (S, S) Manhattan distance
    reach = d.dynamics.sum(axis=1) > 0
    assert np.all(moves[reach] <= 1)
    s, t = s_of((3, 10)), s_of((3, 11))
    assert d.dynamics[s, :, t].sum() == 0 and d.dynamics[t, :, s].sum() == 0


def test_flat_dynamics():
    d = domain()
    s = s_of((5, 5))
    for a, target in zip(range(4), [(4, 5), (6, 5), (5, 4), (5, 6)], strict=True):
        assert d.dynamics[s, a, s_of(target)] == pytest.approx(0.9)
        assert d.dynamics[s, a, s] == pytest.approx(0.1)
    assert d.dynamics[s_of((1, 10)), EAST, s_of((1, 10))] == 1.0  # blocked: stay with probability 1
    assert d.dynamics[s_of((6, 10)), EAST, s_of((6, 11))] == pytest.approx(0.9)
    r = domain(fail_mode="random")
    assert r.dynamics[s, NORTH, s_of((4, 5))] == pytest.approx(0.925)
    assert r.dynamics[s, NORTH, s_of((5, 6))] == pytest.approx(0.025)
    assert r.dynamics[s, NORTH, s] == 0.0


def test_tilted_dynamics():
    s = s_of((5, 5))
    t = domain(tilt="towards").dynamics
    assert t[s, EAST, s_of((5, 6))] == pytest.approx(1.0)  # success 0.9, failure moves east too
    assert t[s, SOUTH, s_of((6, 5))] == pytest.approx(0.9) and t[s, SOUTH, s_of((5, 6))] == pytest.approx(0.1)
    assert t[s, NORTH, s_of((4, 5))] == pytest.approx(0.7) and t[s, NORTH, s_of((5, 6))] == pytest.approx(0.3)
    assert t[s, WEST, s_of((5, 4))] == pytest.approx(0.7) and t[s, WEST, s_of((5, 6))] == pytest.approx(0.3)
    wall = s_of((2, 10))  # east is blocked by wall 10|11: a failure stays
    assert t[wall, NORTH, s_of((1, 10))] == pytest.approx(0.7) and t[wall, NORTH, wall] == pytest.approx(0.3)
    g = domain(tilt="against").dynamics
    assert g[s, WEST, s_of((5, 4))] == pytest.approx(1.0)
    assert g[s, NORTH, s_of((4, 5))] == pytest.approx(0.9) and g[s, NORTH, s_of((5, 4))] == pytest.approx(0.1)
    assert g[s, EAST, s_of((5, 6))] == pytest.approx(0.7) and g[s, EAST, s_of((5, 4))] == pytest.approx(0.3)
    strong = three_rooms(tilt="against", p_low=0.5).dynamics
    assert strong[s, SOUTH, s_of((6, 5))] == pytest.approx(0.5)


def test_learning_mdp_has_a_terminal_goal_and_pays_on_entering():
    d = domain()
    g = d.goal_state
    assert d.mdp.terminal.sum() == 1 and d.mdp.terminal[g]
    assert np.all(d.mdp.P[g, :, g] == 1.0) and np.all(d.mdp.R[g] == 0.0)
    assert d.dynamics[g, WEST, s_of((11, 29))] == pytest.approx(0.9)  # the collection model leaves the goal
    assert d.mdp.R[s_of((10, 30)), SOUTH] == pytest.approx(0.9)
    assert d.mdp.R[s_of((11, 29)), EAST] == pytest.approx(0.9)
    assert d.mdp.R[s_of((11, 29)), NORTH] == 0.0
    assert (d.mdp.R > 0).sum() == 2
    assert d.mdp.gamma == 0.9
    assert np.allclose(d.mdp.mu[d.non_goal_states], 1 / 329) and d.mdp.mu[g] == 0


# --- regression values: the spec's calibration of the reconstructed layout and metric (sec. 8.1) ----
# These are not the thesis's numbers: they are what the spec's authors computed for the layout and the
# 1/T metric they recommend, which this library reproduces to 0.002. The thesis's own values (0.075,
# 0.092, 0.105, 0.089, 0.098-0.111) are checked with their stated tolerance, the spec's ±0.005, in
# tests/test_pvf_experiments.py and by claim C1.


@pytest.mark.parametrize(
    "goal, expected",
    [((11, 30), 0.071), ((6, 30), 0.091), ((8, 27), 0.106), ((11, 20), 0.087), ((11, 21), 0.086)],
)
def test_optimal_performance_keeps_the_specs_calibration_values(goal, expected):
    assert optimum(goal=goal)[2] == pytest.approx(expected, abs=0.002)


def test_mirror_goal_has_the_same_optimum():
    assert optimum(goal=(11, 1))[2] == pytest.approx(optimum(goal=(11, 30))[2], abs=1e-12)
    # and V* is the mirror image
    v30, v1 = domain().to_grid(optimum()[0]), domain().to_grid(optimum(goal=(11, 1))[0])
    assert np.allclose(v30, v1[:, ::-1], atol=1e-9)


def test_the_3x3_block_around_8_27_keeps_the_specs_calibration_range():
    source, targets = GOAL_TRANSFER_SETTINGS[5]
    assert source in targets and len(targets) == 9
    values = [optimum(goal=goal)[2] for goal in targets]
    print("3x3 block optima:", np.round(values, 4))
    assert min(values) == pytest.approx(0.098, abs=0.002)
    assert max(values) == pytest.approx(0.113, abs=0.002)


def test_tilted_sources_have_nearly_the_flat_optimal_policy():
    flat = domain()
    _, flat_policy, _ = optimum()
    states = flat.non_goal_states
    agreement = {}
    for tilt in ("towards", "against"):
        _, policy, perf = optimum(tilt=tilt)
        agreement[tilt] = float(np.mean(policy[states] == flat_policy[states]))
        print(f"tilt={tilt}: agreement {agreement[tilt]:.4f}, source optimum {perf:.4f}")
    assert agreement["towards"] >= 0.95
    assert agreement["against"] >= 0.90
    assert optimum(tilt="towards")[2] == pytest.approx(0.077, abs=0.002)
    assert optimum(tilt="against")[2] == pytest.approx(0.044, abs=0.002)


# --- the inverse-hitting-time metric ----------------------------------------------------------------


def corridor(n, **fields):
    return three_rooms(RoomsConfig(n_rows=1, n_cols=n, room_width=n, door_rows=(), goal=(1, n), **fields))


def test_inverse_hitting_time_on_a_deterministic_corridor():
    c = corridor(3, success=1.0)
    east = np.full(3, EAST)
    assert np.allclose(tabular.inverse_hitting_times(c.mdp, east), [1 / 2, 1, 1])
    assert tabular.mean_inverse_hitting_time(c.mdp, east) == pytest.approx((1 / 2 + 1 + 1) / 3)
    assert np.allclose(tabular.inverse_hitting_times(c.mdp, np.full(3, WEST)), [0, 0, 1])  # never arrives
    c5 = corridor(5, success=1.0)
    assert np.allclose(
        tabular.inverse_hitting_times(c5.mdp, np.full(5, EAST), horizon=2), [0, 0, 1 / 2, 1, 1]
    )
    # discounted return: +1 on entering, so V = gamma^(T - 1)
    assert tabular.mean_discounted_return(c.mdp, east) == pytest.approx((0.9 + 1 + 0) / 3)


def test_inverse_hitting_time_of_a_geometric_wait():
    p = 0.6
    c = corridor(2, success=p)
    # T ~ Geometric(p): E[1/T] = sum_t p (1-p)^(t-1) / t = -p ln(p) / (1 - p)
    assert tabular.inverse_hitting_times(c.mdp, np.full(2, EAST))[0] == pytest.approx(
        -p * np.log(p) / (1 - p)
    )


def test_inverse_hitting_time_against_monte_carlo():
    c = corridor(4, success=0.6, fail_mode="random")
    policy = np.array([EAST, EAST, WEST, EAST])  # the third cell detours
    exact = tabular.inverse_hitting_times(c.mdp, policy, horizon=50)
    rng = np.random.default_rng(0)
    n = 40_000
    cumulative = np.cumsum(c.mdp.P[np.arange(4), policy], axis=1)
    for start in range(3):
        s = np.full(n, start)
        hit = np.zeros(n)
        for t in range(1, 51):
            s = np.minimum((rng.random(n)[:, None] >= cumulative[s]).sum(axis=1), 3)
            new = (s == 3) & (hit == 0)
            hit[new] = 1 / t
        assert hit.mean() == pytest.approx(exact[start], abs=4 * hit.std() / np.sqrt(n))
    assert exact[3] == 1.0


def test_inverse_hitting_time_needs_a_terminal_state():
    with pytest.raises(ValueError, match="terminal"):
        tabular.mean_inverse_hitting_time(tabular.random_mdp(3, 2, gamma=0.9, seed=0), np.zeros(3, int))


# --- sample collection ------------------------------------------------------------------------------


def test_random_walk_is_deterministic_and_passes_through_the_goal():
    d = domain()
    a, b = random_walk(d, 200, 150, seed=7), random_walk(d, 200, 150, seed=7)
    assert len(a) == 200 * 150
    for field in dataclasses.fields(Samples):
        assert np.array_equal(getattr(a, field.name), getattr(b, field.name))
    assert not np.array_equal(a.s, random_walk(d, 200, 150, seed=8).s)
    assert np.any(a.s == d.goal_state), "the walk must not stop at the goal"
    # consecutive samples of an episode chain up; starts are never the goal
    s, s_next = a.s.reshape(200, 150), a.s_next.reshape(200, 150)
    assert np.array_equal(s[:, 1:], s_next[:, :-1]) and np.all(s[:, 0] != d.goal_state)
    assert np.array_equal(a.terminal, a.s_next == d.goal_state)
    assert np.array_equal(a.r, (a.terminal & (a.s != d.goal_state)).astype(float))
    assert a.r.sum() > 0


def test_random_walk_follows_the_dynamics():
    d = domain()
    samples = random_walk(d, 1000, 150, seed=1)
    counts = np.zeros((d.n_states, 4, d.n_states))
    np.add.at(counts, (samples.s, samples.a, samples.s_next), 1)
    assert np.all(counts[d.dynamics == 0] == 0)
    moved = (~d.blocked)[samples.s, samples.a]
    assert np.mean(samples.s_next[moved] != samples.s[moved]) == pytest.approx(0.9, abs=0.005)
    assert np.bincount(samples.a, minlength=4) / len(samples) == pytest.approx(np.full(4, 0.25), abs=0.005)
    one_step = random_walk(d, 150_000, 1, seed=2)
    assert len(one_step) == 150_000 and not np.any(one_step.s == d.goal_state)


def test_random_walk_with_a_policy():
    d = domain()
    east = random_walk(d, 50, 20, seed=0, policy=np.full(d.n_states, EAST))
    assert np.all(east.a == EAST)
    mixed = np.tile([0.5, 0.0, 0.0, 0.5], (d.n_states, 1))
    walk = random_walk(d, 100, 50, seed=0, policy=mixed)
    assert set(np.unique(walk.a)) == {NORTH, EAST}
    with pytest.raises(ValueError):
        random_walk(d, 10, 10, seed=0, policy=np.ones((d.n_states, 4)))


def test_for_lspi_drops_the_transitions_that_leave_the_goal():
    d = domain()
    samples = random_walk(d, 300, 150, seed=3)
    lspi = samples.for_lspi()
    assert len(lspi) == len(samples) - np.sum(samples.s == d.goal_state)
    assert not np.any(lspi.s == d.goal_state)
    assert lspi.terminal.sum() == samples.r.sum() == lspi.r.sum()
    assert len(samples.for_lspi(d.goal_state)) == len(lspi) and samples.goal_state == d.goal_state
    anonymous = dataclasses.replace(samples, goal_state=None)
    assert len(anonymous.for_lspi()) == len(lspi)  # inferred from the terminal transitions


# --- the gymnasium environment ----------------------------------------------------------------------


def test_the_gym_env_passes_check_env_and_reaches_the_goal():
    env = gym.make(gridworld.THREE_ROOMS_ENV_ID, render_mode="rgb_array")
    check_env(env.unwrapped)
    assert env.observation_space == gym.spaces.Discrete(330) and env.action_space == gym.spaces.Discrete(4)
    _, policy, _ = optimum()
    obs, _ = env.reset(seed=0)
    total, steps, terminated, truncated = 0.0, 0, False, False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(int(policy[obs]))
        total, steps = total + reward, steps + 1
    assert terminated and total == 1.0 and obs == 329 and info["cell"] == (11, 30) and steps < 100
    frame = env.render()
    assert frame.shape == (11 * ThreeRoomsEnv.CELL_PIXELS, 30 * ThreeRoomsEnv.CELL_PIXELS, 3)
    assert frame.dtype == np.uint8


def test_the_gym_env_truncates_and_forwards_config():
    env = ThreeRoomsEnv(max_episode_steps=3, goal=(1, 1))
    assert env.domain.goal_state == 0
    env.reset(seed=1)
    outcomes = [env.step(EAST)[2:4] for _ in range(3)]  # east never reaches (1, 1)
    assert outcomes == [(False, False), (False, False), (False, True)]
    with pytest.raises(ValueError):
        ThreeRoomsEnv(render_mode="human")


# --- chain graph and configuration validation -------------------------------------------------------


def test_chain_adjacency():
    W = chain_adjacency(50)
    assert W.shape == (50, 50) and np.array_equal(W, W.T) and np.all(np.diag(W) == 0)
    assert np.array_equal(W.sum(axis=1), [1] + [2] * 48 + [1])
    assert np.array_equal(chain_adjacency(50, sparse=True).toarray(), W)


@pytest.mark.parametrize(
    "fields, name",
    [
        ({"goal": (12, 30)}, "goal"),
        ({"goal": (0, 5)}, "goal"),
        ({"goal": (1, 31)}, "goal"),
        ({"goal": 5}, "goal"),
        ({"door_rows": (12,)}, "door_rows"),
        ({"door_rows": (0,)}, "door_rows"),
        ({"door_rows": (6, 6)}, "door_rows"),
        ({"success": 1.1}, "success"),
        ({"p_high": -0.1}, "p_high"),
        ({"p_low": 2.0}, "p_low"),
        ({"fail_mode": "bounce"}, "fail_mode"),
        ({"tilt": "sideways"}, "tilt"),
        ({"tilt": "towards", "fail_mode": "random"}, "fail_mode"),
        ({"n_cols": 25}, "n_cols"),
        ({"room_width": 0}, "room_width"),
        ({"n_rows": 0}, "n_rows"),
        ({"gamma": 1.0}, "gamma"),
    ],
)
def test_bad_config_fields_raise(fields, name):
    with pytest.raises(ValueError, match=name):
        RoomsConfig(**fields)


def test_config_normalises_and_overrides():
    cfg = RoomsConfig(door_rows=[5, 7], goal=[8, 27])
    assert cfg.door_rows == (5, 7) and cfg.goal == (8, 27)
    d = three_rooms(cfg, goal=(6, 30))
    assert d.config.door_rows == (5, 7) and d.goal_state == state_index(cfg, (6, 30))
    assert not d.blocked[s_of((5, 10), d), EAST] and d.blocked[s_of((6, 10), d), EAST]


def test_inverse_hitting_times_of_many_policies_equal_each_alone_bit_for_bit():
    d = three_rooms(RoomsConfig())
    rng = np.random.default_rng(5)
    optimal = tabular.value_iteration(d.mdp).policy
    # random policies (some starts can never arrive, and are left out of the sum), the optimum
    policies = [rng.integers(0, d.mdp.n_actions, d.mdp.n_states) for _ in range(3)] + [optimal]
    together = tabular.inverse_hitting_times_of(d.mdp, policies, horizon=400)
    for row, policy in zip(together, policies):
        np.testing.assert_array_equal(row, tabular.inverse_hitting_times(d.mdp, policy, horizon=400))
    assert together[-1].mean() > together[:-1].mean(axis=1).max()
    with pytest.raises(ValueError, match="at least one policy"):
        tabular.inverse_hitting_times_of(d.mdp, [])


def test_starts_that_can_never_arrive_score_zero_beside_those_that_can():
    c = corridor(4, success=0.6)
    detour = np.array([WEST, EAST, EAST, EAST])  # the first cell pushes into the wall: it never arrives
    away = np.full(4, WEST)  # no start but the goal's arrives
    together = tabular.inverse_hitting_times_of(c.mdp, [away, detour, away])
    np.testing.assert_array_equal(together[0], [0, 0, 0, 1])
    np.testing.assert_array_equal(together[1], tabular.inverse_hitting_times(c.mdp, detour))
    np.testing.assert_array_equal(together[2], together[0])
    # the second cell alone: T - 1 ~ a sum of two Geometric(0.6) waits, E[1/T] against a long explicit sum
    p, t = 0.6, np.arange(1, 400)
    p_t = (t - 1) * p**2 * (1 - p) ** (t - 2)  # P(T = t), t >= 2 (two successes, the last at step t)
    assert together[1][0] == 0 and together[1][1] == pytest.approx(float((p_t / t).sum()), rel=1e-12)
