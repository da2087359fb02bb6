"""The 2-D navigation world of thesis 001 (spec secs. 3.2-3.6, 4 and 8.1): geometry, rules, seeding."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import matplotlib
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

matplotlib.use("Agg")

from thesis_lib.navigation import env as nav  # noqa: E402
from thesis_lib.navigation.env import (  # noqa: E402
    SUITES,
    LayoutError,
    MaplessNavEnv,
    NavConfig,
    beam_angles,
    nav_reward,
    suite,
)

DIAG = 20.0 * math.sqrt(2.0)
OPEN = {"obstacles": [], "pose": (10.0, 10.0, 0.0), "target": (16.0, 10.0)}
FAST = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _box(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def _inside_convex(point, polygon) -> bool:
    p = np.asarray(polygon, dtype=float)
    edges = np.roll(p, -1, axis=0) - p
    rel = np.asarray(point, dtype=float) - p
    cross = edges[:, 0] * rel[:, 1] - edges[:, 1] * rel[:, 0]
    return bool(np.all(cross > 0) or np.all(cross < 0))


def _ray_box(origin, angle, box):
    """Distance from ``origin`` along ``angle`` to the axis-aligned ``box`` (slab method), or inf."""
    (x0, y0), (x1, y1) = box[0], box[2]
    d = np.array([math.cos(angle), math.sin(angle)])
    t_near, t_far = 0.0, math.inf
    for axis, (lo, hi) in enumerate(((x0, x1), (y0, y1))):
        if abs(d[axis]) < 1e-15:
            if not lo <= origin[axis] <= hi:
                return math.inf
            continue
        t1, t2 = sorted(((lo - origin[axis]) / d[axis], (hi - origin[axis]) / d[axis]))
        t_near, t_far = max(t_near, t1), min(t_far, t2)
    return t_near if t_near <= t_far else math.inf


# ---- gymnasium API ----


@pytest.mark.parametrize("sensor", ["laser", "depth"])
@pytest.mark.parametrize("dynamics", ["kinematic", "dynamic"])
def test_check_env(sensor, dynamics):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings are failures here
        check_env(gym.make("thesis_lib/MaplessNav-v0", sensor=sensor, dynamics=dynamics).unwrapped)


def test_registration_passes_kwargs_through():
    env = gym.make("thesis_lib/MaplessNav-v0", sensor="depth", n_obstacles=5)
    assert env.unwrapped.config.sensor == "depth" and env.unwrapped.config.n_obstacles == 5
    env = gym.make("thesis_lib/MaplessNav-v0", config=suite("E1"), max_steps=7)
    assert env.unwrapped.config.dynamics == "dynamic" and env.unwrapped.config.max_steps == 7
    assert env.observation_space.shape == (18,) and env.observation_space.dtype == np.float32
    assert np.array_equal(env.action_space.low, [0, -1]) and np.array_equal(env.action_space.high, [1, 1])


# ---- geometry ----


def test_beam_angles_a1_schemes():
    deg = np.degrees
    centred = deg(beam_angles("centred", 16, "laser"))
    assert centred[0] == pytest.approx(-84.375) and centred[-1] == pytest.approx(84.375)
    assert np.allclose(np.diff(centred), 11.25)
    left = deg(beam_angles("left_closed", 16, "laser"))
    assert left[0] == pytest.approx(-90.0) and left[-1] == pytest.approx(78.75)
    lin = deg(beam_angles("linspace", 16, "laser"))
    assert (
        lin[0] == pytest.approx(-90.0) and lin[-1] == pytest.approx(90.0) and np.allclose(np.diff(lin), 12.0)
    )
    depth = deg(beam_angles("centred", 16, "depth"))
    assert (
        depth[0] == pytest.approx(-42.1875)
        and depth[-1] == pytest.approx(42.1875)
        and np.allclose(np.diff(depth), 5.625)
    )
    assert deg(beam_angles("left_closed", 16, "depth"))[-1] == pytest.approx(39.375)
    env = MaplessNavEnv(beam_scheme="linspace")
    assert np.allclose(env.beam_angles, beam_angles("linspace"))
    with pytest.raises(ValueError, match="scheme"):
        beam_angles("closed")


def test_raycast_against_box_equals_geometric_distance():
    box = _box(8.0, 4.0, 10.0, 6.0)
    env = MaplessNavEnv()
    env.reset(seed=0, options={"obstacles": [box], "pose": (4.0, 5.0, 0.0), "target": (16.0, 16.0)})
    angles = np.radians(np.linspace(-40.0, 40.0, 81))
    expected = np.array([min(_ray_box((4.0, 5.0), a, box), 5.0) for a in angles])
    assert np.allclose(env.scan(angles), expected, atol=1e-9)
    assert env.scan([0.0])[0] == pytest.approx(4.0, abs=1e-12)
    # The same box seen from a rotated robot: yaw pi/2 at (9, 1) looks straight at the face y = 4.
    env.reset(options={"obstacles": [box], "pose": (9.0, 1.0, math.pi / 2), "target": (16.0, 16.0)})
    assert env.scan([0.0])[0] == pytest.approx(3.0, abs=1e-12)
    assert env.scan([math.pi / 2])[0] == pytest.approx(5.0)  # left is -x: the wall at x = 0 is 9 m away
    assert env.scan([-math.pi / 2])[0] == pytest.approx(5.0)
    assert env.scan([math.pi])[0] == pytest.approx(1.0, abs=1e-12)  # behind: the wall y = 0
    # Depth rays start at the front edge, 1 m ahead of the centre.
    depth = MaplessNavEnv(sensor="depth")
    depth.reset(options={"obstacles": [box], "pose": (4.0, 5.0, 0.0), "target": (16.0, 16.0)})
    assert np.allclose(depth.sensor_origin(), [5.0, 5.0])
    assert depth.scan([0.0])[0] == pytest.approx(3.0, abs=1e-12)
    ranges = depth.last_ranges
    assert np.allclose(ranges, [min(_ray_box((5.0, 5.0), a, box), 5.0) for a in depth.beam_angles], atol=1e-9)


def test_target_is_invisible_and_obstacle_polygons():
    env = MaplessNavEnv()
    env.reset(options={"obstacles": [], "pose": (10.0, 10.0, 0.0), "target": (12.0, 10.0)})
    assert env.scan([0.0])[0] == pytest.approx(5.0)  # the 1 x 1 target 2 m ahead is not seen
    env.reset(seed=4)
    polygons = env.obstacle_polygons
    assert len(polygons) == 10 and all(p.shape == (4, 2) for p in polygons)
    extents = [np.ptp(p, axis=0) for p in polygons]
    assert all(np.allclose(e, (1.0, 2.0)) or np.allclose(e, (2.0, 1.0)) for e in extents)  # two orientations
    mixed = MaplessNavEnv(obstacle_shapes="mixed", n_obstacles=30)
    mixed.reset(seed=1)
    kinds = {o.kind for o in mixed._obstacles}
    assert kinds == {"box", "circle", "lwall"}
    assert any(p.shape == (32, 2) for p in mixed.obstacle_polygons)


def test_kinematic_unicycle_is_exact():
    env = MaplessNavEnv()
    env.reset(options=dict(OPEN, pose=(10.0, 10.0, 0.3)))
    _, _, _, _, info = env.step([1.0, 1.0])
    T, psi = 0.2, 0.3
    expected = [10.0 + math.sin(psi + T) - math.sin(psi), 10.0 - math.cos(psi + T) + math.cos(psi), psi + T]
    assert np.allclose(info["pose"], expected, atol=1e-9)
    assert info["path_length"] == pytest.approx(2 * math.sin(T / 8) * 4, rel=1e-9)  # four chords of the arc
    assert info["steps"] == 1 and len(env.trajectory) == 2


def test_physical_contact_and_unsensed_contact():
    behind = _box(8.5, 9.0, 9.2, 11.0)  # overlaps the robot's rear edge (x = 9), outside the 180 deg FOV
    env = MaplessNavEnv()
    _, info = env.reset(options={"obstacles": [behind], "pose": (10.0, 10.0, 0.0), "target": (16.0, 10.0)})
    assert info["physical_contact"] and info["unsensed_contact"]
    _, reward, terminated, _, info = env.step([0.0, 0.0])
    assert info["unsensed_contact"] and not terminated and info["outcome"] == "none" and reward < 0
    contact_rule = MaplessNavEnv(collision_rule="contact")
    contact_rule.reset(options={"obstacles": [behind], "pose": (10.0, 10.0, 0.0), "target": (16.0, 10.0)})
    _, reward, terminated, _, info = contact_rule.step([0.0, 0.0])
    assert terminated and info["outcome"] == "collision" and reward == -100.0
    # The box corners are 1.118 m from the centre: an obstacle between the front beams escapes the rule.
    clear = MaplessNavEnv()
    _, info = clear.reset(options={"obstacles": [], "pose": (10.0, 10.0, 0.0), "target": (16.0, 10.0)})
    assert not info["physical_contact"] and not info["unsensed_contact"]


def test_dynamic_body_is_blocked_by_an_obstacle():
    box = _box(8.0, 4.0, 10.0, 6.0)
    env = MaplessNavEnv(dynamics="dynamic", collision_range=0.0)
    env.reset(options={"obstacles": [box], "pose": (4.0, 5.0, 0.0), "target": (16.0, 16.0)})
    for _ in range(40):
        _, _, terminated, _, info = env.step([1.0, 0.0])
        assert not terminated
    assert info["physical_contact"]
    assert 6.9 < env.pose[0] < 7.01  # the front edge rests on the face x = 8
    kinematic = MaplessNavEnv(collision_range=0.0)
    kinematic.reset(options={"obstacles": [box], "pose": (4.0, 5.0, 0.0), "target": (16.0, 16.0)})
    for _ in range(40):
        kinematic.step([1.0, 0.0])
    assert kinematic.pose[0] > 10.0  # a kinematic body drives through


# ---- reward and termination ----


def test_reward_values_at_hand_computed_states():
    cfg = NavConfig()
    assert nav_reward(cfg, DIAG / 2, 2.0) == pytest.approx(-0.5 / 4.0)
    assert nav_reward(cfg, DIAG / 2, 0.4) == pytest.approx(-0.5)  # n clipped up to 1 m
    assert nav_reward(cfg, DIAG / 2, 9.0) == pytest.approx(-0.5 / 25.0)  # n clipped down to 5 m
    product = NavConfig(reward_form="product")
    assert nav_reward(product, DIAG / 2, 2.0) == pytest.approx(-0.5 * 4.0)
    initial = NavConfig(reward_dist_norm="initial_distance")
    assert nav_reward(initial, 5.0, 1.0, initial_distance=10.0) == pytest.approx(-0.5)
    raw = NavConfig(reward_dist_norm="none")
    assert nav_reward(raw, 3.0, 2.0) == pytest.approx(-0.75)
    normalized = NavConfig(reward_n_units="normalized")
    assert nav_reward(normalized, DIAG / 2, 2.5) == pytest.approx(-0.5 / 0.25)
    none = NavConfig(shaping="none")
    assert nav_reward(none, 7.0, 2.0) == pytest.approx(-0.01)
    for c in (cfg, product, none):
        assert nav_reward(c, 0.5, 3.0, goal=True) == 100.0
        assert nav_reward(c, 9.0, 0.5, collision=True) == -100.0
        assert nav_reward(c, 0.5, 0.5, goal=True, collision=True) == -100.0
    # Non-terminal ratio rewards lie in [-1, 0) (spec 3.5).
    assert -1.0 <= nav_reward(cfg, DIAG, 1.0) < 0.0


def test_progress_reward_values_at_hand_computed_states():
    only = NavConfig(shaping="none", step_cost=0.0, reward_progress=10.0)
    assert nav_reward(only, 7.0, 2.0, previous_distance=7.2) == pytest.approx(2.0)  # 0.2 m closer
    assert nav_reward(only, 7.0, 2.0, previous_distance=6.9) == pytest.approx(-1.0)  # 0.1 m away
    assert nav_reward(only, 7.0, 2.0, previous_distance=7.0) == 0.0
    both = NavConfig(reward_progress=10.0)  # eq. 5.3 kept as an added term
    assert nav_reward(both, DIAG / 2, 2.0, previous_distance=DIAG / 2 + 0.1) == pytest.approx(1.0 - 0.5 / 4.0)
    assert (
        nav_reward(both, 0.5, 3.0, previous_distance=1.5, goal=True) == 100.0
    )  # terminal rewards replace it
    assert nav_reward(both, 9.0, 0.5, previous_distance=9.5, collision=True) == -100.0
    with pytest.raises(ValueError, match="previous_distance"):
        nav_reward(both, 7.0, 2.0)
    with pytest.raises(ValueError, match="reward_progress"):
        NavConfig(reward_progress=-1.0)


def test_the_env_pays_the_progress_of_each_step():
    env = MaplessNavEnv(NavConfig(shaping="none", step_cost=0.0, reward_progress=10.0))
    _, info = env.reset(options={"obstacles": [], "pose": (4.0, 10.0, 0.0), "target": (16.0, 10.0)})
    d = info["d"]
    for _ in range(3):
        _, reward, _, _, info = env.step([1.0, 0.0])
        assert reward == pytest.approx(10.0 * (d - info["d"]))
        assert reward == pytest.approx(10.0 * 0.2)  # 1 m/s for 0.2 s, straight at the target
        d = info["d"]


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        ({}, -(6.0 / DIAG) / 25.0),
        ({"reward_form": "product"}, -(6.0 / DIAG) * 25.0),
        ({"reward_dist_norm": "initial_distance"}, -1.0 / 25.0),
        ({"shaping": "none"}, -0.01),
    ],
)
def test_env_reward_is_computed_from_the_post_step_state(overrides, expected):
    env = MaplessNavEnv(**overrides)
    env.reset(options=OPEN)  # open arena: every beam reads the 5 m maximum; d = 6 m
    _, reward, terminated, truncated, info = env.step([0.0, 0.0])
    assert reward == pytest.approx(expected) and not terminated and not truncated
    assert info["d"] == pytest.approx(6.0) and info["min_range"] == pytest.approx(5.0)
    _, reward, _, _, info = env.step([1.0, 0.0])  # 0.2 m closer after the step
    assert info["d"] == pytest.approx(5.8)
    assert reward == pytest.approx(nav_reward(env.config, 5.8, 5.0, initial_distance=6.0))


def test_termination_precedence_and_timeout():
    wall = _box(10.9, 9.0, 12.0, 11.0)  # 0.9 m ahead of the centre: the sensor rule fires
    env = MaplessNavEnv()
    env.reset(options={"obstacles": [wall], "pose": (10.0, 10.0, 0.0), "target": (10.5, 10.0)})
    _, reward, terminated, truncated, info = env.step([0.0, 0.0])
    assert terminated and not truncated and reward == -100.0
    assert info["outcome"] == "collision" and info["goal_and_collision"] and info["d"] < 1.0
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0.0, 0.0])
    env.reset(options={"obstacles": [], "pose": (10.0, 10.0, 0.0), "target": (10.5, 10.0)})
    _, reward, terminated, _, info = env.step([0.0, 0.0])
    assert terminated and reward == 100.0 and info["outcome"] == "goal"
    short = MaplessNavEnv(max_steps=3)
    short.reset(options=OPEN)
    results = [short.step([0.0, 0.0]) for _ in range(3)]
    assert [r[3] for r in results] == [False, False, True] and not any(r[2] for r in results)
    assert results[-1][4]["outcome"] == "timeout" and -1.0 < results[-1][1] < 0.0  # no terminal reward


def test_actions_are_clipped_to_the_box():
    env = MaplessNavEnv()
    env.reset(options=OPEN)
    _, _, _, _, info = env.step([5.0, 0.0])
    assert info["pose"][0] == pytest.approx(10.2)
    env.reset(options=OPEN)
    _, _, _, _, info = env.step([-3.0, 0.0])
    assert info["pose"][0] == pytest.approx(10.0)
    with pytest.raises(ValueError, match="action"):
        env.step([np.nan, 0.0])


# ---- reset semantics (spec 3.6) ----


def _run_to(env, outcome, policy, limit=2000):
    for _ in range(limit):
        obs, reward, terminated, truncated, info = env.step(policy(env))
        if terminated or truncated:
            assert info["outcome"] == outcome
            return info
    raise AssertionError("episode did not end")


def _go_to_target(env):
    x, y, yaw = env.pose
    tx, ty = env.target
    h = nav._wrap(math.atan2(ty - y, tx - x) - yaw)
    return [0.0 if abs(h) > 0.3 else 1.0, float(np.clip(3 * h, -1, 1))]


def test_thesis_reset_after_goal_moves_only_the_target():
    env = MaplessNavEnv(n_obstacles=0)  # an empty arena, so the straight-to-target policy always wins
    env.reset(seed=11)
    info = _run_to(env, "goal", _go_to_target)
    pose, target, polys = env.pose, env.target, env.obstacle_polygons
    obs, info = env.reset()
    assert np.array_equal(env.pose, pose) and np.array_equal(info["pose"], pose)
    assert not np.array_equal(env.target, target)
    assert math.dist(env.target, pose[:2]) >= 3.0 and info["steps"] == 0 and info["path_length"] == 0.0
    assert info["life_goals"] == 1
    # With obstacles: the layout is kept too.
    env = MaplessNavEnv()
    env.reset(options={"obstacles": [_box(2, 2, 4, 3)], "pose": (10.0, 10.0, 0.0), "target": (10.5, 10.0)})
    env.step([0.0, 0.0])
    polys, pose = env.obstacle_polygons, env.pose
    env.reset()
    assert len(env.obstacle_polygons) == 1 and np.array_equal(env.obstacle_polygons[0], polys[0])
    assert np.array_equal(env.pose, pose)
    assert env._space.point_query_nearest(tuple(env.target), 2.0, nav._RAY_FILTER) is None  # 2 m clearance


def test_reset_after_collision_timeout_or_full_mode_redraws_everything():
    env = MaplessNavEnv()
    env.reset(seed=5)
    polys = env.obstacle_polygons
    _run_to(env, "collision", lambda e: [1.0, 0.0])
    env.reset()
    assert not all(np.array_equal(a, b) for a, b in zip(polys, env.obstacle_polygons))
    short = MaplessNavEnv(max_steps=2)
    short.reset(seed=5)
    polys = short.obstacle_polygons
    _run_to(short, "timeout", lambda e: [0.0, 0.0])
    short.reset()
    assert not all(np.array_equal(a, b) for a, b in zip(polys, short.obstacle_polygons))
    full = MaplessNavEnv(n_obstacles=0)
    full.reset(seed=11)
    _run_to(full, "goal", _go_to_target)
    pose = full.pose
    full.reset(options={"mode": "full"})
    assert not np.array_equal(full.pose, pose)
    evaluation = MaplessNavEnv(suite("E0"))
    assert evaluation.config.reset_mode == "full"


def test_sampling_rules_hold():
    env = MaplessNavEnv()
    for seed in range(15):
        _, info = env.reset(seed=seed)
        x, y, _ = env.pose
        assert env._space.point_query_nearest((x, y), 1.5, nav._RAY_FILTER) is None
        assert env._space.point_query_nearest(tuple(env.target), 2.0, nav._RAY_FILTER) is None
        assert info["d"] >= 3.0 and info["min_range"] >= 1.5 and not info["physical_contact"]
        boxes = env.obstacle_polygons
        for i, a in enumerate(boxes):
            assert np.all(a >= 0.5 - 1e-9) and np.all(a <= 19.5 + 1e-9)  # centres in [1.5, 18.5]^2
            for b in boxes[i + 1 :]:  # separated by at least the 0.5 m margin (axis-aligned boxes)
                gap_x = max(b[:, 0].min() - a[:, 0].max(), a[:, 0].min() - b[:, 0].max(), 0.0)
                gap_y = max(b[:, 1].min() - a[:, 1].max(), a[:, 1].min() - b[:, 1].max(), 0.0)
                assert math.hypot(gap_x, gap_y) >= 0.5 - 1e-9
    depth = MaplessNavEnv(sensor="depth")
    for seed in range(10):
        _, info = depth.reset(seed=seed)
        assert info["min_range"] >= 1.5


def test_fixed_layout_and_layout_error():
    fixed = MaplessNavEnv(layout="fixed", layout_seed=3)
    fixed.reset(seed=0)
    first = fixed.obstacle_polygons
    fixed.reset(seed=1)
    assert all(np.array_equal(a, b) for a, b in zip(first, fixed.obstacle_polygons))
    other = MaplessNavEnv(layout="fixed", layout_seed=3)
    other.reset(seed=9)
    assert all(np.array_equal(a, b) for a, b in zip(first, other.obstacle_polygons))
    crowded = MaplessNavEnv(n_obstacles=400, max_sampling_attempts=20, max_layout_attempts=2)
    with pytest.raises(LayoutError, match="n_obstacles=400"):
        crowded.reset(seed=0)


# ---- observation ----


def test_observation_from_raw_quantities():
    env = MaplessNavEnv()
    ranges = np.array([0.0, 2.5, 5.0, 7.0, np.inf, np.nan] + [5.0] * 10)
    obs = env.observation_from(ranges, 2.0, 1.5 * math.pi)
    assert obs.dtype == np.float32 and obs.shape == (18,)
    assert np.allclose(obs[:6], [0.0, 0.5, 1.0, 1.0, 1.0, 1.0])
    assert obs[16] == pytest.approx(0.5) and obs[17] == pytest.approx(-0.5)
    assert env.observation_from(ranges, 0.01, math.pi)[16] == pytest.approx(10.0)
    assert env.observation_from(ranges, 0.0, -math.pi)[17] == pytest.approx(1.0)  # (-pi, pi]
    raw = MaplessNavEnv(distance_feature="raw")
    assert raw.observation_from(ranges, DIAG / 2, 0.0)[16] == pytest.approx(0.5)
    metres = MaplessNavEnv(observation_scale="raw")
    o = metres.observation_from(ranges, 2.0, 1.0)
    assert o[1] == pytest.approx(2.5) and o[17] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="n_beams"):
        env.observation_from(ranges[:5], 2.0, 0.0)
    prev = MaplessNavEnv(include_prev_action=True)
    assert prev.observation_space.shape == (20,)
    prev.reset(options=OPEN)
    obs, *_ = prev.step([0.25, -0.5])
    assert np.allclose(obs[18:], [0.25, -0.5])


@pytest.mark.parametrize("name", ["E0", "E3", "E4-40"])
def test_observations_stay_in_bounds(name):
    env = MaplessNavEnv(suite(name, "laser"))
    rng = np.random.default_rng(0)
    obs, info = env.reset(seed=2)
    for _ in range(300):
        assert env.observation_space.contains(obs)
        obs, reward, terminated, truncated, info = env.step(rng.uniform([0, -1], [1, 1]))
        assert -100.0 <= reward <= 100.0
        if terminated or truncated:
            obs, info = env.reset()


def test_latency_delays_the_observation():
    base = MaplessNavEnv(n_obstacles=3)
    late = MaplessNavEnv(n_obstacles=3, obs_latency=(2, 2))
    o_base, _ = base.reset(seed=8)
    o_late, _ = late.reset(seed=8)
    seen_base, seen_late = [o_base], [o_late]
    for _ in range(6):
        seen_base.append(base.step([0.3, 0.2])[0])
        seen_late.append(late.step([0.3, 0.2])[0])
    assert np.array_equal(seen_late[1], seen_base[0]) and np.array_equal(seen_late[2], seen_base[0])
    for t in range(2, 7):
        assert np.array_equal(seen_late[t], seen_base[t - 2])


# ---- property tests ----


actions = st.lists(
    st.tuples(st.floats(-0.5, 1.5, allow_nan=False), st.floats(-1.5, 1.5, allow_nan=False)),
    min_size=1,
    max_size=8,
)


@FAST
@given(
    seed=st.integers(0, 2**31 - 1),
    plan=actions,
    sensor=st.sampled_from(["laser", "depth"]),
    name=st.sampled_from(["E0", "E2"]),
)
def test_ranges_lie_in_0_to_max_range(seed, plan, sensor, name):
    env = MaplessNavEnv(suite(name, sensor))
    _, info = env.reset(seed=seed)
    for k in range(60):
        assert 0.0 <= info["min_range"] <= 5.0
        assert np.all((env.last_ranges >= 0.0) & (env.last_ranges <= 5.0))
        _, _, terminated, truncated, info = env.step(plan[k % len(plan)])
        if terminated or truncated:
            break
    scan = env.scan(np.linspace(-math.pi, math.pi, 37))
    assert np.all((scan >= 0.0) & (scan <= 5.0))


@FAST
@given(seed=st.integers(0, 2**31 - 1), plan=actions, repeat=st.integers(1, 15))
def test_dynamic_robot_never_passes_through_walls_or_obstacles(seed, plan, repeat):
    # The sensor rule is off (collision_range 0) so the robot keeps pushing into what it meets.
    env = MaplessNavEnv(
        suite("E1"), collision_range=0.0, collision_rule="sensor", max_steps=120, n_obstacles=14
    )
    env.reset(seed=seed)
    polygons = env.obstacle_polygons
    schedule = [a for a in plan for _ in range(repeat)]
    for k in range(120):
        _, _, terminated, truncated, info = env.step(schedule[k % len(schedule)])
        x, y, _ = info["pose"]
        assert 0.0 < x < 20.0 and 0.0 < y < 20.0
        assert not any(_inside_convex((x, y), p) for p in polygons)
        if terminated or truncated:
            break


@FAST
@given(
    seed=st.integers(0, 2**31 - 1),
    plan=actions,
    name=st.sampled_from(["E0", "E3"]),
    sensor=st.sampled_from(["laser", "depth"]),
)
def test_same_seed_gives_the_same_episode(seed, plan, name, sensor):
    def episode(env):
        obs, _ = env.reset(seed=seed)
        seen, rewards = [obs], []
        for k in range(40):
            obs, reward, terminated, truncated, _ = env.step(plan[k % len(plan)])
            seen.append(obs)
            rewards.append(reward)
            if terminated or truncated:
                obs, _ = env.reset()
                seen.append(obs)
        return np.stack(seen), np.array(rewards)

    config = suite(name, sensor)
    a, b = MaplessNavEnv(config), MaplessNavEnv(config)
    obs_a, rew_a = episode(a)
    obs_b, rew_b = episode(b)
    assert np.array_equal(obs_a, obs_b) and np.array_equal(rew_a, rew_b)
    obs_c, rew_c = episode(a)  # the same env, re-seeded
    assert np.array_equal(obs_a, obs_c) and np.array_equal(rew_a, rew_c)


# ---- suites and configuration ----


@pytest.mark.parametrize("sensor", ["laser", "depth"])
@pytest.mark.parametrize("name", SUITES)
def test_each_suite_builds_and_runs(name, sensor):
    config = suite(name, sensor)
    assert config.reset_mode == "full" and config.sensor == sensor
    env = MaplessNavEnv(config)
    obs, info = env.reset(seed=3)
    for _ in range(5):
        obs, reward, terminated, truncated, info = env.step([0.5, 0.1])
        assert env.observation_space.contains(obs) and set(info) >= {
            "outcome",
            "d",
            "min_range",
            "pose",
            "unsensed_contact",
            "physical_contact",
            "path_length",
            "steps",
        }
        if terminated or truncated:
            env.reset()


def test_suite_settings():
    assert suite("E0") == NavConfig(reset_mode="full")
    e1 = MaplessNavEnv(suite("E1"))
    e1.reset(seed=0)
    params = e1.body_params
    assert (
        105.0 <= params["mass"] <= 195.0
        and 0.4 <= params["friction"] <= 1.0
        and 0.1 <= params["actuator_lag"] <= 0.3
    )
    assert suite("E2", "depth").depth_max_range == 4.0 and suite("E2", "depth").range_noise_quad == 0.005
    assert suite("E2").range_noise_const == 0.01 and suite("E2").range_noise_prop == 0.01
    e3 = suite("E3")
    assert (
        e3.dynamics == "dynamic"
        and e3.obstacle_shapes == "mixed"
        and e3.obs_latency == (1, 2)
        and e3.gps_noise == 0.5
    )
    for name, side, count in (("E4-40", 40.0, 40), ("E4-60", 60.0, 90)):
        config = suite(name)
        assert config.arena_size == side and config.n_obstacles == count
        env = MaplessNavEnv(config)
        for seed in range(3):
            _, info = env.reset(seed=seed)
            assert 3.0 <= info["d"] <= 50.0
    with pytest.raises(ValueError, match="name"):
        suite("E9")


def test_defaults_are_the_training_env():
    cfg = NavConfig()
    assert (cfg.arena_size, cfg.n_obstacles, cfg.obstacle_size, cfg.n_beams, cfg.max_range) == (
        20.0,
        10,
        (2.0, 1.0),
        16,
        5.0,
    )
    assert (
        cfg.collision_range,
        cfg.goal_radius,
        cfg.max_steps,
        cfg.physics_dt,
        cfg.control_dt,
        cfg.substeps,
    ) == (1.0, 1.0, 500, 0.05, 0.2, 4)
    assert cfg.sensor == "laser" and cfg.dynamics == "kinematic" and cfg.reset_mode == "thesis"
    noise = (
        "range_noise_const",
        "range_noise_prop",
        "range_noise_quad",
        "range_dropout",
        "beam_jitter_deg",
        "range_quantum",
        "gps_noise",
        "gps_bias_walk",
        "imu_yaw_noise_deg",
        "imu_yaw_bias_deg",
        "control_jitter",
    )
    assert all(getattr(cfg, name) == 0.0 for name in noise) and cfg.obs_latency == (0, 0)
    table = nav.provenance_table()
    assert len(table) == len(nav.fields(NavConfig))
    assert all(row["provenance"].split()[0] in ("THESIS", "AMBIG", "REC") for row in table)
    assert "[THESIS §5.2.3] side of the square arena" in NavConfig.__doc__


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("sensor", "lidar"),
        ("beam_scheme", "closed"),
        ("reward_form", "sum"),
        ("reward_dist_norm", "max"),
        ("reward_n_units", "cm"),
        ("shaping", "dense"),
        ("distance_feature", "log"),
        ("collision_rule", "pixel"),
        ("layout", "grid"),
        ("reset_mode", "partial"),
        ("dynamics", "rigid"),
        ("obstacle_shapes", "stars"),
        ("n_obstacles", -1),
        ("n_obstacles", 2.5),
        ("n_beams", 0),
        ("arena_size", 0.0),
        ("max_range", float("nan")),
        ("physics_dt", 0.0),
        ("control_dt", 0.17),
        ("range_dropout", 1.5),
        ("friction_range", (1.0, 0.4)),
        ("obs_latency", (2, 1)),
        ("obstacle_size", (2.0,)),
        ("collision_range", 5.0),
        ("depth_max_range", 6.0),
        ("include_prev_action", 1),
        ("max_start_target_distance", 1.0),
    ],
)
def test_bad_config_raises_value_error_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        NavConfig(**{field: value})


def test_bad_env_arguments():
    with pytest.raises(ValueError, match="unknown NavConfig field"):
        MaplessNavEnv(n_obstacle=3)
    with pytest.raises(ValueError, match="render_mode"):
        MaplessNavEnv(render_mode="human")
    env = MaplessNavEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0.0, 0.0])
    with pytest.raises(ValueError, match="mode"):
        env.reset(options={"mode": "half"})
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"layout": 1})


# ---- rendering ----


def test_rendering():
    import matplotlib.pyplot as plt

    from thesis_lib.navigation.render import animate, draw_layout, render_frame

    env = MaplessNavEnv(render_mode="rgb_array")
    env.reset(seed=0)
    frames = [env.render()]
    env.step([0.5, 0.2])
    frames.append(env.render())
    assert frames[0].shape == (480, 480, 3) and frames[0].dtype == np.uint8
    assert not np.array_equal(frames[0], frames[1])
    small = render_frame(env, path=env.trajectory, beams=False, size=120)
    assert small.shape == (120, 120, 3)
    red = (frames[1][..., 0] > 180) & (frames[1][..., 1] < 80) & (frames[1][..., 2] < 80)
    green = (frames[1][..., 1] > 120) & (frames[1][..., 0] < 90) & (frames[1][..., 2] < 90)
    assert red.sum() > 500 and green.sum() > 50  # obstacles and target are drawn
    assert MaplessNavEnv().render() is None
    fig, ax = plt.subplots()
    assert draw_layout(ax, env, path=env.trajectory) is ax
    plt.close(fig)
    html = animate(frames)
    assert "<script" in html and "http://" not in html and "https://" not in html


def test_realism_does_not_change_the_layouts_of_a_seed():
    """Noise and body randomisation draw from their own streams: E0 and E2/E1 meet the same episodes."""
    starts = []
    for name in ("E0", "E1", "E2"):
        env = MaplessNavEnv(suite(name))
        _, info = env.reset(seed=21)
        starts.append((info["pose"], env.target, env.obstacle_polygons))
    for pose, target, polygons in starts[1:]:
        assert np.array_equal(pose, starts[0][0]) and np.array_equal(target, starts[0][1])
        assert all(np.array_equal(a, b) for a, b in zip(polygons, starts[0][2]))
