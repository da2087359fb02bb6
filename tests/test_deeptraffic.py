"""The DeepTraffic re-implementation: invariants, determinism, the gymnasium view, the game's numbers."""

from __future__ import annotations

import json
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings
from hypothesis import strategies as st

from thesis_lib.highway import deeptraffic as dt
from thesis_lib.highway import env as traffic_env
from thesis_lib.highway.render import render_relative_grid, render_road

GAME_SETTINGS = dict(lanes_side=1, patches_ahead=10, patches_behind=0)  # those of the EXT numbers


def overlapping_pairs(batch: dt.TrafficBatch) -> np.ndarray:
    """(B, C, C) mask of car pairs whose 15 x 34 px rectangles intersect."""
    x, y = batch.x, batch.y
    ox = np.abs(x[:, :, None] - x[:, None, :]) < dt.CAR_WIDTH_PX
    oy = np.abs(y[:, :, None] - y[:, None, :]) < dt.CAR_LENGTH_PX
    pairs = ox & oy
    pairs[:, np.arange(dt.N_CARS), np.arange(dt.N_CARS)] = False
    return pairs


@settings(max_examples=12, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    actions=st.lists(st.integers(0, 4), min_size=4, max_size=12),
    engine=st.sampled_from(dt.ENGINES),
)
def test_invariants_hold_on_every_frame(seed: int, actions: list[int], engine: str) -> None:
    batch = dt.TrafficBatch(dt.DeepTrafficConfig(engine=engine), dt.run_keys(seed, 3))
    plan = np.repeat(np.asarray(actions)[:, None], 3, axis=1)
    plan[:, 1] = plan[::-1, 0]  # the runs follow different sequences
    for action in plan:
        batch.decide(action, on_frame=check_invariants)


def check_invariants(batch: dt.TrafficBatch) -> None:
    mph = dt.MPH_PER_PX_FRAME * batch.safety * batch.gas
    assert ((mph >= 0) & (mph <= dt.MAX_MPH + 1e-9)).all()
    assert ((batch.safety >= 0) & (batch.safety <= 2)).all()
    assert ((batch.gas >= 0) & (batch.gas <= 2)).all()
    assert ((batch.lane >= 0) & (batch.lane < dt.N_LANES)).all()
    assert ((batch.x >= 4 - 1e-9) & (batch.x <= dt.LANE_PX * (dt.N_LANES - 1) + 4 + 1e-9)).all()
    # Engine 1.x places the cars at random rows, on top of each other (its rules), and cars
    # tangled at the start can stay so: the no-overlap invariant is engine 2.0's.
    if batch.config.engine == "2.0":
        assert not overlapping_pairs(batch).any(), "two cars overlap"


def test_no_overlap_when_the_ego_weaves_between_lanes() -> None:
    """A case a review found: the ego changing lanes while a slower car enters its target lane ahead
    (the ego's centre column is still on its old lane)."""
    batch = dt.TrafficBatch(dt.DeepTrafficConfig(), dt.run_keys(123, 200))
    weave = [dt.LEFT, dt.RIGHT, dt.RIGHT, dt.LEFT]
    k = 0
    while not batch.run_over:
        batch.decide(weave[k % 4], on_frame=check_invariants)
        k += 1


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), actions=st.lists(st.integers(0, 4), min_size=2, max_size=8))
def test_same_seed_same_trajectory_and_batch_of_one_equals_batch(seed: int, actions: list[int]) -> None:
    keys = dt.run_keys(seed, 3)
    together = dt.TrafficBatch(dt.DeepTrafficConfig(), keys)
    alone = dt.TrafficBatch(dt.DeepTrafficConfig(), keys[1:2])
    for a in actions:
        obs_t, r_t = together.decide(a)
        obs_a, r_a = alone.decide(a)
        np.testing.assert_array_equal(obs_t[1:2], obs_a)
        np.testing.assert_array_equal(r_t[1:2], r_a)
    np.testing.assert_array_equal(together.y[1:2], alone.y)


def test_gymnasium_env_is_a_batch_of_one() -> None:
    env = gym.make("thesis_lib/DeepTraffic-v0", observation="relative")
    obs, _ = env.reset(seed=7)
    key = np.random.default_rng(7).integers(0, 2**63, dtype=np.uint64)  # how the env draws its key
    batch = dt.TrafficBatch(env.unwrapped.config, np.array([key], np.uint64))
    np.testing.assert_array_equal(obs, batch.observe()[0])
    for action in [1, 3, 0, 4, 2]:
        obs, reward, terminated, truncated, info = env.step(action)
        obs_b, reward_b = batch.decide(action)
        np.testing.assert_array_equal(obs, obs_b[0])
        assert reward == reward_b[0] and not terminated and not truncated
    assert set(info) == {"mph", "lane", "gas", "c", "lane_change_ok", "passed", "frame"}


@pytest.mark.parametrize("observation", dt.OBSERVATIONS)
@pytest.mark.parametrize("engine", dt.ENGINES)
def test_env_passes_the_gymnasium_checker(observation: str, engine: str) -> None:
    env = gym.make(
        "thesis_lib/DeepTraffic-v0", observation=observation, engine=engine, render_mode="rgb_array"
    )
    check_env(env.unwrapped)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (env.unwrapped.config.obs_dim,)


def test_episode_is_66_decisions_of_30_frames() -> None:
    env = gym.make("thesis_lib/DeepTraffic-v0")
    env.reset(seed=0)
    steps, truncated = 0, False
    while not truncated:
        _, _, terminated, truncated, info = env.step(0)
        assert not terminated
        steps += 1
    assert steps == 66 and info["frame"] == 1980


def test_lane_change_takes_30_frames_and_none_starts_mid_change() -> None:
    batch = dt.TrafficBatch(dt.DeepTrafficConfig(), dt.run_keys(3, 64))
    runs = np.arange(batch.n_runs)
    start = batch.lane[:, dt.EGO].copy()
    batch._apply_lane_change(np.full(batch.n_runs, dt.LEFT))
    moved = batch.lane[:, dt.EGO] != start
    assert moved.any()
    assert (batch.lane[moved, dt.EGO] == start[moved] - 1).all()
    again = batch.lane_change_allowed(runs[moved], np.zeros(moved.sum(), int), np.full(moved.sum(), -1))
    assert not again.any(), "a second change started while the first is under way"
    for frame in range(1, 31):
        batch.frame += 1
        batch._step_frame()
        mid = batch.mid_lane_change[moved]
        assert mid.all() if frame < 30 else not mid.any()


def test_ego_lane_change_is_refused_into_a_car_or_off_the_road() -> None:
    batch = dt.TrafficBatch(dt.DeepTrafficConfig(), dt.run_keys(0, 1))
    batch.lane[0, dt.EGO] = 0
    batch.x[0, dt.EGO] = 4.0
    assert not batch.lane_change_allowed(np.array([0]), np.array([0]), np.array([-1]))[0]
    # Put a car right beside the ego, in lane 1: the change to lane 1 must be refused.
    batch.lane[0, 1], batch.x[0, 1], batch.y[0, 1] = 1, 24.0, batch.y[0, dt.EGO]
    batch._stamp(batch.safety * batch.gas, batch._footprint(batch._front_rows()))
    assert not batch.lane_change_allowed(np.array([0]), np.array([0]), np.array([1]))[0]


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(0, 40))
def test_first_claims_keeps_the_first_of_two_changes_into_the_same_gap(seed: int, n: int) -> None:
    """Against the rule read literally: a change is dropped when an earlier kept change of the same
    road aims at the same lane less than 7 patches away."""
    rng = np.random.default_rng(seed)
    runs, lanes = np.sort(rng.integers(0, 3, n)), rng.integers(-1, dt.N_LANES + 1, n)
    y = rng.uniform(0.0, 200.0, n)
    expected = np.ones(n, dtype=bool)
    for j in range(n):
        expected[j] = not any(
            expected[i] and runs[i] == runs[j] and lanes[i] == lanes[j] and abs(y[i] - y[j]) < 7 * dt.PATCH_PX
            for i in range(j)
        )
    np.testing.assert_array_equal(dt._first_claims(runs, lanes, y), expected)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), decisions=st.integers(0, 6), engine=st.sampled_from(dt.ENGINES))
def test_map_is_the_footprints_stamped_in_car_order_then_the_ego(
    seed: int, decisions: int, engine: str
) -> None:
    """The map against the rule stamped cell by cell: every car, in index order, writes its c a over
    rows front..front+3 of the lanes under x, under x + 10 px and of its target lane (a later car
    wins a shared cell); then the ego writes its new c a (ten times it in engine 1.x)."""
    batch = dt.TrafficBatch(dt.DeepTrafficConfig(engine=engine), dt.run_keys(seed, 3))
    rng = np.random.default_rng(seed)
    for _ in range(decisions):
        batch.decide(rng.integers(0, len(dt.ACTIONS), size=3))
    ca = rng.uniform(
        0.0, 4.0, batch.safety.shape
    )  # values the dynamics would not give, to see whose cell is whose
    footprint = batch._footprint(batch._front_rows())
    batch._stamp(ca, footprint)
    ego_value = rng.uniform(0.0, 4.0, 3)
    batch._stamp_ego(ego_value, footprint)
    config = batch.config
    for run in range(3):
        expected = np.full((dt.N_LANES, dt.N_ROWS), config.empty)

        def stamp(car: int, value: float) -> None:
            x, front = batch.x[run, car], int(np.floor(batch.y[run, car] / dt.PATCH_PX))
            for lane in {
                int(np.floor(x / dt.LANE_PX)),
                int(np.floor((x + 10.0) / dt.LANE_PX)),
                int(batch.lane[run, car]),
            }:
                for row in range(front, front + 4):
                    if 0 <= lane < dt.N_LANES and 0 <= row < dt.N_ROWS:
                        expected[lane, row] = value

        for car in range(dt.N_CARS):
            stamp(car, ca[run, car])
        stamp(dt.EGO, ego_value[run])
        np.testing.assert_array_equal(batch.grid[run], expected)


def test_a_shared_cell_keeps_the_later_car() -> None:
    batch = dt.TrafficBatch(dt.DeepTrafficConfig(), dt.run_keys(0, 1))
    batch.y[0, 1:] = 2000.0  # far away, unstamped
    for car, row in ((3, 20), (7, 22)):  # car 7's first two rows are car 3's last two
        batch.lane[0, car], batch.x[0, car], batch.y[0, car] = 1, 24.0, row * dt.PATCH_PX
    ca = np.zeros_like(batch.safety)
    ca[0, 3], ca[0, 7] = 1.0, 2.0
    batch._stamp(ca, batch._footprint(batch._front_rows()))
    np.testing.assert_array_equal(batch.grid[0, 1, 20:26], [1.0, 1.0, 2.0, 2.0, 2.0, 2.0])


def test_forward_safety_caps_speed_by_distance_and_by_the_car_ahead() -> None:
    batch = dt.TrafficBatch(dt.DeepTrafficConfig(), dt.run_keys(0, 1))
    batch.y[0, 2:] = 2000.0  # far away, unstamped
    lead_ca = 1.2
    for patches, cap in [(1, 0.0), (2, 0.5), (3, 1.0), (4, 1.5)]:
        batch.lane[0, 1], batch.x[0, 1] = batch.lane[0, dt.EGO], batch.x[0, dt.EGO]
        # the car ahead's rear row is `patches` rows ahead of the ego's front row
        batch.y[0, 1] = (np.floor(batch.y[0, dt.EGO] / 10) - patches - 3) * 10
        ca = np.zeros_like(batch.safety)
        ca[0, 1] = lead_ca
        batch._stamp(ca, batch._footprint(batch._front_rows()))
        c = batch._forward_safety(batch._front_rows())[0, dt.EGO]
        assert c == pytest.approx(min(cap, lead_ca / batch.gas[0, dt.EGO]))


def test_reward_is_affine_in_mph() -> None:
    """C16's identity: the game's reward (N - 60)/20 equals 0.075 mph - 3 on the same trajectory."""
    mph = dt.TrafficBatch(dt.DeepTrafficConfig(), dt.run_keys(4, 8))
    game = dt.TrafficBatch(dt.DeepTrafficConfig(reward="deeptraffic"), dt.run_keys(4, 8))
    for a in [0, 3, 1, 4, 2, 0]:
        _, r_mph = mph.decide(a)
        _, r_game = game.decide(a)
        np.testing.assert_allclose(r_game, 0.075 * r_mph - 3.0, atol=1e-12)


def test_encodings_agree_with_the_raw_window() -> None:
    batch = dt.TrafficBatch(dt.DeepTrafficConfig(observation="relative"), dt.run_keys(5, 16))
    for _ in range(10):
        batch.decide(dt.LEFT)
    window, ego = batch.window(), batch.ego_features()
    grid = dt.encode(window, ego, dt.DeepTrafficConfig(observation="grid"))
    relative = dt.encode(window, ego, batch.config)
    assert np.isin(grid, [1.0]).mean() > 0.5 and grid.max() <= 1.0
    cells = relative[:, :-4]
    empty = window.reshape(len(window), -1) == 100.0
    np.testing.assert_allclose(cells[empty], np.broadcast_to(80.0 - ego[:, :1], cells.shape)[empty])
    compact = dt.encode(window, ego, dt.DeepTrafficConfig(observation="compact"))
    lanes = batch.config.window_lanes
    assert compact.shape == (16, 5 * lanes + 4)
    assert ((compact[:, :lanes] >= 0) & (compact[:, :lanes] <= batch.config.patches_ahead)).all()


@pytest.mark.parametrize("engine", dt.ENGINES)
def test_the_ego_sees_itself_at_its_own_speed(engine: str) -> None:
    """In the relative encoding the ego's own cells read 0 (its speed minus its speed), in either engine,
    although engine 1.x stamps the ego with ten times its speed in the game's grid."""
    batch = dt.TrafficBatch(dt.DeepTrafficConfig(engine=engine, observation="relative"), dt.run_keys(2, 8))
    for _ in range(5):
        batch.decide(dt.NOOP)
    cells = batch.observe()[:, :-4].reshape(8, batch.config.window_rows, batch.config.window_lanes)
    own = batch._ego_cells()
    assert own.sum(axis=(1, 2)).min() >= 4
    np.testing.assert_allclose(cells[own], 0.0, atol=1e-4)


def test_game_numbers_are_reproduced_statistically() -> None:
    """C14 at CI size (50 runs): do-nothing about 51.6 mph, always-decelerate about 44.5, accelerate
    = noop."""
    config = dt.DeepTrafficConfig(**GAME_SETTINGS)
    noop = dt.evaluate(dt.fixed_policy("noop"), config, runs=50)
    accelerate = dt.evaluate(dt.fixed_policy("accelerate"), config, runs=50)
    decelerate = dt.evaluate(dt.fixed_policy("decelerate"), config, runs=50)
    assert abs(noop.median - 51.6) < 3.0
    assert abs(decelerate.median - 44.5) < 3.0
    np.testing.assert_array_equal(noop.runs_mph, accelerate.runs_mph)
    compact = dt.DeepTrafficConfig(observation="compact", lanes_side=1)
    heuristic = dt.evaluate(dt.gap_seeking_policy(compact), compact, runs=50)
    assert heuristic.median > 62.0 and heuristic.median > noop.median + 10


def test_evaluation_is_deterministic_and_batch_size_free() -> None:
    config = dt.DeepTrafficConfig(frames_per_run=300, observation="compact")
    first = dt.evaluate(dt.fixed_policy("random", seed=1), config, runs=6, seed=9)
    again = dt.evaluate(dt.fixed_policy("random", seed=1), config, runs=6, seed=9)
    np.testing.assert_array_equal(first.runs_mph, again.runs_mph)
    policy = dt.gap_seeking_policy(config)  # a function of the observation: grouping cannot matter
    noop_split = dt.evaluate(policy, config, runs=6, seed=9, batch_size=4)
    noop_whole = dt.evaluate(policy, config, runs=6, seed=9)
    np.testing.assert_array_equal(noop_split.runs_mph, noop_whole.runs_mph)
    in_two_processes = dt.evaluate(policy, config, runs=6, seed=9, n_jobs=2)
    np.testing.assert_array_equal(in_two_processes.runs_mph, noop_whole.runs_mph)
    summary = first.summary()
    assert summary["runs"] == 6 and summary["median"] == pytest.approx(np.median(first.runs_mph))


@pytest.mark.parametrize(
    "settings_, field",
    [
        (dict(engine="3.0"), "engine"),
        (dict(observation="pixels"), "observation"),
        (dict(lanes_side=4), "lanes_side"),
        (dict(patches_ahead=0), "patches_ahead"),
        (dict(reward="speed"), "reward"),
    ],
)
def test_bad_settings_name_the_field(settings_: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        dt.DeepTrafficConfig(**settings_)


def test_bad_actions_and_policies_are_errors() -> None:
    batch = dt.TrafficBatch(dt.DeepTrafficConfig(), dt.run_keys(0, 2))
    with pytest.raises(ValueError, match="actions"):
        batch.decide(np.array([0, 5]))
    with pytest.raises(ValueError, match="policy"):
        dt.fixed_policy("brake")
    with pytest.raises(ValueError, match="compact"):
        dt.gap_seeking_policy(dt.DeepTrafficConfig())


def test_cli_prints_one_json_object() -> None:
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "thesis_lib.highway.deeptraffic",
            "evaluate",
            "--policy",
            "decelerate",
            "--runs",
            "4",
            "--frames",
            "200",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    summary = json.loads(out)
    assert set(summary) == {"mean", "sd", "median", "runs"} and summary["runs"] == 4
    bad = subprocess.run(
        [sys.executable, "-m", "thesis_lib.highway.deeptraffic", "evaluate", "--lanes-side", "9"],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "--lanes-side=9 must be an integer in [0, 3]" in bad.stderr
    for flags, message in (
        (["--frames", "29"], "--frames=29 is shorter than one decision"),
        (["--seed", "-1"], "argument --seed: must be a non-negative integer, got -1"),
    ):
        bad = subprocess.run(
            [sys.executable, "-m", "thesis_lib.highway.deeptraffic", "evaluate", *flags],
            capture_output=True,
            text=True,
        )
        assert bad.returncode == 2 and message in bad.stderr, bad.stderr


def test_renderings_are_rgb_images() -> None:
    batch = dt.TrafficBatch(dt.DeepTrafficConfig(), dt.run_keys(0, 2))
    for overlay in (None, "safety", "perception"):
        image = render_road(batch, 1, overlay=overlay, scale=1)
        assert image.shape == (700, 140, 3) and image.dtype == np.uint8
    assert (render_road(batch, 1) == np.array([220, 30, 40], np.uint8)).all(axis=-1).any()  # the ego
    grid = render_relative_grid(batch, 0, cell_px=4)
    assert grid.shape == (25 * 4, 5 * 4, 3)
    with pytest.raises(ValueError, match="overlay"):
        render_road(batch, 0, overlay="lidar")


# --- clones of the ego (otherAgents) ---------------------------------------------------------------


def clone_policy(name: str, config: dt.DeepTrafficConfig) -> dt.Policy:
    return dt.gap_seeking_policy(config) if name == "gap-seeking" else dt.fixed_policy(name)


@settings(max_examples=10, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, dt.MAX_OTHER_AGENTS),
    driver=st.sampled_from(["gap-seeking", "left", "right", "accelerate", "decelerate"]),
    actions=st.lists(st.integers(0, 4), min_size=3, max_size=8),
)
def test_clones_keep_the_invariants_and_the_determinism(
    seed: int, n: int, driver: str, actions: list[int]
) -> None:
    """With n clones driven by a policy of their observation: no overlap, speeds, gas and lanes in
    range on every frame; the same seed gives the same trajectory, alone or inside a batch."""
    config = dt.DeepTrafficConfig(other_agents=n, observation="compact")
    keys = dt.run_keys(seed, 3)
    together = dt.TrafficBatch(config, keys, clone_policy=clone_policy(driver, config))
    alone = dt.TrafficBatch(config, keys[2:], clone_policy=clone_policy(driver, config))
    for a in actions:
        obs_t, r_t = together.decide(a, on_frame=check_invariants)
        obs_a, r_a = alone.decide(a)
        np.testing.assert_array_equal(obs_t[2:], obs_a)
        np.testing.assert_array_equal(r_t[2:], r_a)
    np.testing.assert_array_equal(together.x[2:], alone.x)
    np.testing.assert_array_equal(together.gas[2:], alone.gas)


class RecordingPolicy:
    """Accelerates, and records for every call the frame and whether the input was the calling
    clone's own (its four car features at the end of the observation)."""

    def __init__(self) -> None:
        self.batch: dt.TrafficBatch | None = None
        self.calls: list[tuple[int, int]] = []

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        batch = self.batch
        if batch is not None:
            car = (batch.frame % 30) // 3 or 10
            np.testing.assert_allclose(obs[:, -4:], batch.ego_features(car), rtol=1e-6)
            self.calls.append((batch.frame, car))
        return np.full(len(obs), dt.ACCELERATE)


def test_clones_decide_on_staggered_frames_from_their_own_input() -> None:
    config = dt.DeepTrafficConfig(other_agents=3, observation="compact", frames_per_run=200)
    recorder = RecordingPolicy()
    batch = dt.TrafficBatch(config, dt.run_keys(4, 5), clone_policy=recorder)
    np.testing.assert_array_equal(batch.gas[:, 1:4], 1.7)  # clones start at a = 1.7
    assert (batch.gas[:, 4:] < 1.35).all() and (batch.gas[:, dt.EGO] == 2.0).all()
    recorder.batch = batch
    while not batch.run_over:
        batch.decide(dt.NOOP)
    expected = [(f, (f % 30) // 3) for f in range(1, 200) if f % 30 in (3, 6, 9)]
    assert recorder.calls == expected
    decisions = [sum(1 for _, car in expected if car == i) for i in (1, 2, 3)]
    np.testing.assert_allclose(batch.gas[:, 1:4], np.broadcast_to(1.7 + 0.02 * np.array(decisions), (5, 3)))
    assert (batch.gas[:, dt.EGO] == 2.0).all()


def test_the_score_with_clones_is_the_mean_speed_of_the_ego_and_its_clones() -> None:
    config = dt.DeepTrafficConfig(other_agents=4, observation="compact", frames_per_run=300)
    policy = dt.gap_seeking_policy(config)
    batch = dt.TrafficBatch(config, dt.run_keys(11, 6), clone_policy=policy)
    speeds = [dt.MPH_PER_PX_FRAME * batch.safety * batch.gas]  # frame 0, simulated by the reset
    obs = batch.observe()
    while not batch.run_over:
        obs, _ = batch.decide(
            policy(obs), on_frame=lambda b: speeds.append(dt.MPH_PER_PX_FRAME * b.safety * b.gas)
        )
    speeds = np.stack(speeds)  # (frames, B, 20)
    np.testing.assert_allclose(batch.run_mph(), speeds[:, :, :5].mean(axis=(0, 2)), atol=0.01)
    np.testing.assert_allclose(batch.run_mph(ego_only=True), speeds[:, :, 0].mean(axis=0), atol=0.01)
    assert not np.allclose(batch.run_mph(), batch.run_mph(ego_only=True))
    result = dt.evaluate(policy, config, runs=6, seed=11)
    np.testing.assert_array_equal(result.runs_mph, batch.run_mph())
    np.testing.assert_array_equal(result.ego_runs_mph, batch.run_mph(ego_only=True))
    solo = dt.evaluate(
        policy, dt.DeepTrafficConfig(observation="compact", frames_per_run=300), runs=6, seed=11
    )
    np.testing.assert_array_equal(solo.runs_mph, solo.ego_runs_mph)


def test_a_wrapping_clone_keeps_its_gas_and_a_game_car_gets_a_new_one() -> None:
    config = dt.DeepTrafficConfig(other_agents=1)
    batch = dt.TrafficBatch(config, dt.run_keys(2, 1), clone_policy=dt.fixed_policy("noop"))
    batch.gas[0, 1], batch.gas[0, 5] = 1.9, 1.9
    batch.y[0, 1], batch.y[0, 5] = dt.WRAP_BOTTOM_PX + 1, dt.WRAP_TOP_PX - 1
    batch._wrap()
    assert batch.y[0, 1] == dt.RESPAWN_TOP_PX and batch.y[0, 5] == dt.RESPAWN_BOTTOM_PX
    assert batch.gas[0, 1] == 1.9 and 1.0 <= batch.gas[0, 5] < 1.35


def test_clones_need_a_policy_engine_2_and_at_most_ten() -> None:
    with pytest.raises(ValueError, match="clone_policy"):
        dt.TrafficBatch(dt.DeepTrafficConfig(other_agents=2), dt.run_keys(0, 2))
    with pytest.raises(ValueError, match="clone_policy"):
        gym.make("thesis_lib/DeepTraffic-v0", other_agents=2)
    with pytest.raises(ValueError, match="engine"):
        dt.DeepTrafficConfig(other_agents=2, engine="1.x")
    with pytest.raises(ValueError, match="other_agents"):
        dt.DeepTrafficConfig(other_agents=11)

    def one_too_many(obs: np.ndarray) -> np.ndarray:
        return np.zeros(len(obs) + 1, dtype=int)

    batch = dt.TrafficBatch(
        dt.DeepTrafficConfig(other_agents=1), dt.run_keys(0, 2), clone_policy=one_too_many
    )
    with pytest.raises(ValueError, match="clone policy must return 2 actions"):
        batch.decide(dt.NOOP)  # clone 1 decides on frame 3
    with pytest.raises(ValueError, match="one per road"):
        dt.evaluate(one_too_many, dt.DeepTrafficConfig(frames_per_run=100), runs=2)


def test_env_with_clones_passes_the_gymnasium_checker_and_draws_them() -> None:
    config = dt.DeepTrafficConfig(observation="compact", other_agents=3)
    env = gym.make(
        "thesis_lib/DeepTraffic-v0",
        observation="compact",
        other_agents=3,
        clone_policy=dt.gap_seeking_policy(config),
        render_mode="rgb_array",
    )
    check_env(env.unwrapped)
    env.reset(seed=1)
    image = env.render()
    assert (image == np.array([200, 60, 200], np.uint8)).all(axis=-1).any()  # the clones' colour
    vector = traffic_env.DeepTrafficVectorEnv(2, clone_policy=dt.fixed_policy("right"), other_agents=2)
    vector.reset(seed=0)
    vector.step(np.array([0, 3]))
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "thesis_lib.highway.deeptraffic",
            "evaluate",
            "--policy",
            "left",
            "--other-agents",
            "2",
            "--runs",
            "3",
            "--frames",
            "200",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert json.loads(out)["runs"] == 3
