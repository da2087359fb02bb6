"""The deployment mirror of thesis 001 (spec sec. 8.3, claim C12): ONNX export and parity, FP16
emulation, latency, the ROS-like node and its watchdog, and a closed loop through the 2-D env."""

from __future__ import annotations

import logging
import math

import numpy as np
import onnx
import pytest
import torch

from thesis_lib.navigation.ddpg import Actor, NetConfig
from thesis_lib.navigation.deploy import geo, messages, node
from thesis_lib.navigation.deploy import onnx as op
from thesis_lib.navigation.deploy.bridge import ClosedLoopResult, SimBridge, run_closed_loop
from thesis_lib.navigation.deploy.bus import Bus

torch.set_num_threads(1)

SMALL = NetConfig(width=32, branch_width=16, laser_blocks=2)


def _states(n: int, seed: int = 0) -> np.ndarray:
    """Observations in the env's ranges: ranges/5 and 1/d in [0, 1], heading/pi in [-1, 1]."""
    rng = np.random.default_rng(seed)
    states = rng.random((n, 18)).astype(np.float32)
    states[:, 17] = 2.0 * states[:, 17] - 1.0
    return states


@pytest.fixture(scope="module")
def actor() -> Actor:
    """A small real actor with non-trivial heads and BN moving statistics far from their initial values."""
    torch.manual_seed(0)
    net = Actor(SMALL)
    with torch.no_grad():
        for head in (net.v_head, net.omega_head):
            head.weight.normal_(0.0, 0.5)
            head.bias.normal_(0.0, 0.5)
    net.train()
    generator = torch.Generator().manual_seed(1)
    with torch.no_grad():  # 300 BN batches from a shifted distribution (momentum 0.01): running stats move
        for _ in range(300):
            net(
                0.3 + 0.4 * torch.rand(64, 16, generator=generator),
                0.05 + 0.3 * torch.rand(64, 1, generator=generator),
                0.5 * torch.randn(64, 1, generator=generator),
            )
    net.eval()
    bn = net.laser[1]
    assert float(bn.running_mean.abs().max()) > 0.05 and float((bn.running_var - 1).abs().max()) > 0.05
    return net


@pytest.fixture(scope="module")
def exported(actor: Actor, tmp_path_factory: pytest.TempPathFactory):
    path = op.export_actor(actor, tmp_path_factory.mktemp("onnx") / "actor.onnx")
    return path, op.OnnxPolicy(path)


# --- ONNX -----------------------------------------------------------------------------------------------


def test_export_graph_names_dynamic_axis_and_folded_bn(actor: Actor, exported) -> None:
    path, _ = exported
    model = onnx.load(str(path))
    onnx.checker.check_model(model)
    summary = op.onnx_summary(path)
    assert summary["inputs"] == {"laser": ["batch", 16], "inv_dist": ["batch", 1], "heading": ["batch", 1]}
    assert summary["outputs"] == {"cmd": ["batch", 2]}
    assert summary["opset"] == 17
    n_bn = sum(isinstance(m, torch.nn.BatchNorm1d) for m in actor.modules())
    assert "BatchNormalization" not in summary["ops"] and summary["metadata"]["folded_batchnorm"] == str(n_bn)
    assert not actor.training


def test_onnx_parity_random_and_bn_eval_states(actor: Actor, exported, tmp_path) -> None:
    _, policy = exported
    random_states = _states(4000, seed=2)
    rng = np.random.default_rng(3)  # states like the ones the BN statistics were gathered on
    bn_states = np.concatenate(
        [
            0.3 + 0.4 * rng.random((4000, 16)),
            0.05 + 0.3 * rng.random((4000, 1)),
            0.5 * rng.standard_normal((4000, 1)),
        ],
        axis=1,
    ).astype(np.float32)
    actor.train()  # parity evaluates in eval mode and restores the flag
    assert op.parity(actor, policy, random_states) < 1e-5
    assert op.parity(actor, policy, bn_states) < 1e-5
    assert actor.training
    actor.eval()
    floor = op.float32_noise_floor(actor, bn_states)  # torch's own float32 error against float64
    assert 0.0 < floor < 1e-5 and op.parity(actor, policy, bn_states, reference="float64") < 3 * floor + 1e-7
    actions = policy(bn_states)
    assert np.ptp(actions[:, 0]) > 0.05 and np.ptp(actions[:, 1]) > 0.05  # the check is not on a constant
    # states the actor visits in the real env
    from thesis_lib.navigation.env import MaplessNavEnv

    on_policy = op.collect_states(MaplessNavEnv(), op.TorchPolicy(actor), 300, seed=0)
    assert on_policy.shape == (300, 18) and op.parity(actor, policy, on_policy) < 1e-5
    # without folding the BN nodes stay, and parity holds as well
    unfolded = op.export_actor(actor, tmp_path / "bn.onnx", fold_batchnorm=False)
    assert op.onnx_summary(unfolded)["ops"]["BatchNormalization"] > 0
    assert op.parity(actor, op.OnnxPolicy(unfolded), bn_states) < 1e-5


def test_onnx_dynamic_batch_and_single_state(exported) -> None:
    _, policy = exported
    states = _states(9, seed=4)
    batch = policy(states)
    assert batch.shape == (9, 2) and batch.dtype == np.float32
    assert policy(states[:1]).shape == (1, 2)
    np.testing.assert_allclose(policy(states[3]), batch[3], atol=1e-6)
    assert np.all((batch[:, 0] > 0) & (batch[:, 0] < 1) & (batch[:, 1] > -1) & (batch[:, 1] < 1))
    with pytest.raises(ValueError, match=r"\[B, 18\]"):
        policy(np.zeros((2, 17), dtype=np.float32))


def test_fp16_rounding_small_nonzero_deviation(actor: Actor) -> None:
    before = {k: v.clone() for k, v in actor.state_dict().items()}
    rounded = op.fp16_rounded(actor)
    assert isinstance(rounded, Actor) and not rounded.training
    for name, tensor in rounded.state_dict().items():  # weights and BN statistics are fp16 values
        if tensor.is_floating_point():
            assert torch.equal(tensor, tensor.half().float()), name
    for name, tensor in actor.state_dict().items():  # the original is untouched
        assert torch.equal(tensor, before[name]), name
    states = _states(2000, seed=5)
    deviation = op.action_deviation(actor, rounded, states)
    assert 0.0 < deviation["max"] < 1e-2
    half = op.action_deviation(actor, op.fp16_rounded(actor, activations=True), states)
    assert 0.0 < half["max"] < 5e-2


def test_latency_percentiles_all_engines(actor: Actor, exported) -> None:
    path, _ = exported
    results = op.latency_suite(actor, _states(50, seed=6), n_calls=200, warmup=5, onnx_path=path)
    assert set(results) == set(op.ENGINES)
    for stats in results.values():
        assert 0.0 < stats["p50_ms"] <= stats["p95_ms"] <= stats["p99_ms"] <= stats["max_ms"]
        assert stats["n_calls"] == 200
    with pytest.raises(ValueError, match="n_calls"):
        op.latency(lambda obs: obs, _states(2), n_calls=0)
    with pytest.raises(ValueError, match="opset"):
        op.export_actor(actor, "unused.onnx", opset=11)


# --- scans ----------------------------------------------------------------------------------------------


def _scan(
    ranges: np.ndarray, fov_deg: float = 270.0, stamp: float = 0.0, range_max: float = 30.0
) -> messages.LaserScan:
    fov = math.radians(fov_deg)
    n = len(ranges)
    return messages.LaserScan(
        header=messages.Header(stamp=stamp),
        angle_min=-fov / 2,
        angle_max=fov / 2,
        angle_increment=fov / (n - 1),
        range_min=0.05,
        range_max=range_max,
        ranges=ranges,
    )


def test_scan_to_beams_single_close_reading_shows_in_its_sector_only() -> None:
    ranges = np.full(1081, 4.0)
    angles = np.linspace(-math.radians(135), math.radians(135), 1081)
    near = int(np.argmin(np.abs(angles - math.radians(30.0))))  # 30 deg: sector 10 (22.5 .. 33.75 deg)
    ranges[near] = 0.5
    ranges[int(np.argmin(np.abs(angles - math.radians(120.0))))] = 0.2  # behind the 180 deg field: ignored
    beams = messages.scan_to_beams(_scan(ranges), messages.LASER_BEAM_ANGLES)
    expected = np.full(16, 4.0)
    expected[10] = 0.5
    np.testing.assert_allclose(beams, expected)
    # nearest mode reads the beam at the sector centre (28.125 deg), which does not see the 30 deg reading
    np.testing.assert_allclose(messages.scan_to_beams(_scan(ranges), mode="nearest"), np.full(16, 4.0))
    ranges[int(np.argmin(np.abs(angles - messages.LASER_BEAM_ANGLES[10])))] = 0.7
    nearest = messages.scan_to_beams(_scan(ranges), mode="nearest")
    assert nearest[10] == pytest.approx(0.7) and np.all(np.delete(nearest, 10) == 4.0)
    # the sector edges are inclusive at +-90 deg and a reading at -90 belongs to beam 0
    ranges = np.full(1081, 4.0)
    ranges[int(np.argmin(np.abs(angles + math.pi / 2)))] = 0.3
    assert messages.scan_to_beams(_scan(ranges))[0] == pytest.approx(0.3)


def test_scan_to_beams_invalid_readings_are_max_range() -> None:
    ranges = np.full(1081, 2.0)
    ranges[500:520] = np.inf  # no return
    ranges[560:580] = np.nan  # dropout
    ranges[600:620] = 0.01  # below range_min: invalid in ROS
    ranges[640:660] = 12.0  # valid but beyond the thesis's 5 m: clipped
    for low, high in ((500, 520), (560, 580), (600, 620), (640, 660)):
        for mode in ("min", "nearest"):
            scan_ranges = np.full(1081, np.inf)
            scan_ranges[low:high] = ranges[low:high]
            assert np.all(messages.scan_to_beams(_scan(scan_ranges), mode=mode) == 5.0)
    everything = messages.scan_to_beams(_scan(ranges))
    assert np.all(everything == 2.0)  # each of those bands sits inside a sector that also has 2 m readings


def test_scan_to_beams_other_layouts_and_errors() -> None:
    exact = messages.LaserScan(
        angle_min=float(messages.LASER_BEAM_ANGLES[0]),
        angle_max=float(messages.LASER_BEAM_ANGLES[-1]),
        angle_increment=math.radians(11.25),
        range_max=5.0,
        ranges=np.arange(1, 17) * 0.25,
    )
    for mode in ("min", "nearest"):
        np.testing.assert_allclose(
            messages.scan_to_beams(exact, mode=mode), np.arange(1, 17) * 0.25, rtol=1e-6
        )
    reversed_scan = messages.LaserScan(
        angle_min=math.radians(135),
        angle_max=math.radians(-135),
        angle_increment=-math.radians(0.25),
        range_max=30.0,
        ranges=np.linspace(1.0, 3.0, 1081),
    )  # index 0 is now the leftmost beam
    beams = messages.scan_to_beams(reversed_scan)
    assert np.all(np.diff(beams) < 0)  # rightmost (beam 0) is the farthest here
    full_turn = np.full(1440, 4.0)  # a 360 deg lidar from 0 to 2 pi: -22.9 deg is at 2 pi - 0.4
    full_turn[int(round((2 * math.pi - 0.4) / (2 * math.pi / 1440)))] = 0.6
    turn_scan = messages.LaserScan(
        angle_min=0.0,
        angle_max=2 * math.pi * 1439 / 1440,
        angle_increment=2 * math.pi / 1440,
        range_max=30.0,
        ranges=full_turn,
    )
    expected = np.full(16, 4.0)
    expected[5] = 0.6  # sector 5 spans -33.75 .. -22.5 deg
    np.testing.assert_allclose(messages.scan_to_beams(turn_scan), expected)
    narrow = _scan(np.full(361, 3.0), fov_deg=90.0)
    assert np.all(messages.scan_to_beams(narrow)[[0, 15]] == 5.0)  # unseen sectors read as free by default
    with pytest.raises(ValueError, match="empty"):
        messages.scan_to_beams(narrow, allow_gaps=False)
    with pytest.raises(ValueError, match="mode"):
        messages.scan_to_beams(narrow, mode="mean")
    with pytest.raises(ValueError, match="non-empty"):
        messages.scan_to_beams(messages.LaserScan(angle_increment=0.1, ranges=[]))


def test_depth_row_to_scan_flat_wall() -> None:
    scan = messages.depth_row_to_scan(np.full(160, 3.0), hfov_rad=math.pi / 2)
    assert scan.angle_min == pytest.approx(-scan.angle_max) and scan.angle_max < math.pi / 4
    assert np.all(np.isfinite(scan.ranges))  # no empty bin
    np.testing.assert_allclose(scan.ranges * np.cos(scan.angles()), 3.0, rtol=2e-2)
    beams = messages.scan_to_beams(scan, messages.DEPTH_BEAM_ANGLES, allow_gaps=False)
    assert np.all((beams >= 3.0 - 1e-3) & (beams < 3.0 / math.cos(math.pi / 4) + 1e-3))
    assert beams[7] == pytest.approx(3.0, abs=1e-3) and beams[0] > beams[7]
    holes = messages.depth_row_to_scan(np.where(np.arange(160) < 80, 0.0, 2.0))  # left half (u < 80): no data
    assert np.all(np.isinf(holes.ranges[holes.angles() > 0.02])) and np.all(
        holes.ranges[holes.angles() < -0.02] < 3
    )


# --- GPS and IMU ---------------------------------------------------------------------------------------


def test_gps_enu_round_trip_and_accuracy_over_100m() -> None:
    datum = geo.GeoDatum(latitude=43.7167, longitude=10.4)
    for bearing in np.linspace(0, 2 * math.pi, 13):
        east, north = 100.0 * math.cos(bearing), 100.0 * math.sin(bearing)
        lat, lon, alt = datum.to_geodetic(east, north, 2.0)
        back = datum.to_enu(lat, lon, alt)
        assert math.hypot(back[0] - east, back[1] - north) < 0.01 and back[2] == pytest.approx(2.0)
        # against the great-circle distance on the same sphere: the approximation is within a centimetre
        p1, p2, dl = math.radians(datum.latitude), math.radians(lat), math.radians(lon - datum.longitude)
        a = math.sin((p2 - p1) / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(dl / 2) ** 2
        assert abs(2 * datum.radius * math.asin(math.sqrt(a)) - 100.0) < 0.01
    with pytest.raises(ValueError, match="latitude"):
        geo.GeoDatum(latitude=float("nan"), longitude=0.0)


def test_quaternion_yaw_round_trip() -> None:
    for yaw in np.linspace(-math.pi + 1e-6, math.pi, 17):
        assert messages.yaw_from_quaternion(messages.quaternion_from_yaw(float(yaw))) == pytest.approx(
            yaw, abs=1e-12
        )
    q = messages.quaternion_from_yaw(0.7)
    assert messages.yaw_from_quaternion(messages.Quaternion(x=0, y=0, z=3 * q.z, w=3 * q.w)) == pytest.approx(
        0.7
    )


# --- the bus -------------------------------------------------------------------------------------------


def test_bus_timers_fire_in_order_on_the_simulated_clock() -> None:
    bus = Bus()
    calls: list[tuple[str, float]] = []
    bus.create_timer(0.2, lambda t: calls.append(("a", round(t, 9))))
    bus.create_timer(0.1, lambda t: calls.append(("b", round(t, 9))), first_at=0.0)
    bus.advance(0.4)
    assert calls == [("b", 0.0), ("b", 0.1), ("a", 0.2), ("b", 0.2), ("b", 0.3), ("a", 0.4), ("b", 0.4)]
    assert bus.now() == pytest.approx(0.4)
    got: list[messages.Twist] = []
    bus.subscribe("/cmd_vel", messages.Twist, got.append, node="listener")
    assert bus.publish("/cmd_vel", messages.Twist.from_vw(0.5, -0.1)) == 1 and got[0].linear.x == 0.5
    with pytest.raises(TypeError):
        bus.publish("/cmd_vel", messages.Imu())
    assert bus.graph()["/cmd_vel"]["subscribers"] == ["listener"]


# --- the node and its watchdog ------------------------------------------------------------------------


class Harness:
    """A node on a bus, messages published by hand, commands recorded."""

    def __init__(self, policy=None, **node_kwargs) -> None:
        self.bus = Bus()
        self.datum = geo.DEFAULT_DATUM
        self.calls: list[np.ndarray] = []

        def default_policy(obs: np.ndarray) -> np.ndarray:
            self.calls.append(obs.copy())
            return np.array([[0.8, -0.5]], dtype=np.float32)

        self.node = node.PolicyNode(
            self.bus,
            policy or default_policy,
            v_max=0.6,
            omega_max=1.5,
            datum=self.datum,
            first_tick=0.0,
            **node_kwargs,
        )
        self.cmds: list[messages.Twist] = []
        self.bus.subscribe("/cmd_vel", messages.Twist, self.cmds.append)

    def scan(self, ranges=None, stamp=None) -> None:
        ranges = np.full(1081, 4.0) if ranges is None else ranges
        self.bus.publish("/scan", _scan(ranges, stamp=self.bus.now() if stamp is None else stamp))

    def fix(self, east=0.0, north=0.0, stamp=None, lat=None) -> None:
        la, lo, _ = self.datum.to_geodetic(east, north)
        self.bus.publish(
            "/fix",
            messages.NavSatFix(
                header=messages.Header(stamp=self.bus.now() if stamp is None else stamp),
                latitude=la if lat is None else lat,
                longitude=lo,
            ),
        )

    def imu(self, yaw=0.0, stamp=None) -> None:
        self.bus.publish(
            "/imu/data",
            messages.Imu(
                header=messages.Header(stamp=self.bus.now() if stamp is None else stamp),
                orientation=messages.quaternion_from_yaw(yaw),
            ),
        )

    def goal(self, east=0.0, north=6.0) -> None:
        la, lo, _ = self.datum.to_geodetic(east, north)
        self.bus.publish("/goal", messages.NavSatFix(latitude=la, longitude=lo))

    def all(self) -> None:
        self.scan()
        self.fix()
        self.imu()
        self.goal()

    def tick(self) -> node.TimelineEntry:
        n = len(self.node.timeline)
        self.bus.advance_to(self.bus.now() if n == 0 else self.bus.now() + self.node.period)
        assert len(self.node.timeline) == n + 1
        return self.node.timeline[-1]


def test_node_drives_with_the_policy_on_fresh_inputs() -> None:
    h = Harness()
    h.all()
    entry = h.tick()
    assert entry.stop_reason is None
    assert h.cmds[-1].linear.x == pytest.approx(0.8 * 0.6) and h.cmds[-1].angular.z == pytest.approx(
        -0.5 * 1.5
    )
    # the goal 6 m north of a robot facing east: d = 6, heading = +pi/2; all ranges 4 m
    expected = messages.build_observation(np.full(16, 4.0), 6.0, math.pi / 2)
    np.testing.assert_allclose(h.calls[-1][0], expected, atol=1e-6)
    np.testing.assert_allclose(expected[16:], [1 / 6, 0.5], atol=1e-7)
    assert entry.scan_age_s == 0.0 and entry.latency_ms > 0


def test_node_stops_until_every_message_arrived(caplog) -> None:
    h = Harness()
    with caplog.at_level(logging.ERROR, logger="thesis_lib.navigation.deploy.node"):
        assert h.tick().stop_reason == "no_scan"
    assert "no /scan message" in caplog.text
    h.scan()
    h.fix()
    assert h.tick().stop_reason == "no_imu"
    assert all(c.linear.x == 0.0 and c.angular.z == 0.0 for c in h.cmds) and not h.calls


def test_watchdog_stale_scan_gives_zero_twist() -> None:
    h = Harness()
    h.all()
    assert h.tick().stop_reason is None
    h.bus.advance(0.4)  # scan from t=0; fix and IMU keep coming
    h.fix()
    h.imu()
    entry = h.tick()  # t = 0.6 > 0.5 after the scan
    assert entry.stop_reason == "stale_scan" and entry.v == 0.0 and entry.omega == 0.0
    assert h.cmds[-1] == messages.Twist()
    h.scan()
    assert h.tick().stop_reason is None  # recovers with a fresh scan
    h.bus.advance(0.7)
    h.scan()
    h.imu()
    assert h.tick().stop_reason == "stale_fix"


def test_nan_fix_stops_and_logs(caplog) -> None:
    h = Harness()
    h.all()
    h.fix(lat=float("nan"))
    with caplog.at_level(logging.ERROR, logger="thesis_lib.navigation.deploy.node"):
        entry = h.tick()
    assert entry.stop_reason == "bad_fix" and h.cmds[-1] == messages.Twist()
    assert "latitude/longitude must be finite" in caplog.text
    assert h.node.errors[-1][1] == "bad_fix"
    h.bus.publish(
        "/fix",
        messages.NavSatFix(
            header=messages.Header(stamp=h.bus.now()), status=messages.NavSatStatus(status=-1)
        ),
    )
    assert h.tick().stop_reason == "bad_fix"


@pytest.mark.parametrize(
    "ranges, fields",
    [
        (np.full(500, 4.0), {}),  # header says 1081 beams over 270 deg
        (np.array([]), {}),  # empty
        (np.full(16, 4.0), {}),  # 16 ranges, 1081-beam header
        (np.full(1081, 4.0), {"angle_increment": float("nan")}),  # broken header
        (np.full(1081, 4.0), {"header": messages.Header(stamp=float("nan"))}),
    ],
)
def test_malformed_scan_stops_without_raising(ranges, fields) -> None:
    h = Harness()
    h.all()
    message = {
        "header": messages.Header(stamp=h.bus.now()),
        "angle_min": -math.radians(135),
        "angle_max": math.radians(135),
        "angle_increment": math.radians(0.25),
        "range_max": 30.0,
        "ranges": ranges,
    }
    h.bus.publish("/scan", messages.LaserScan(**{**message, **fields}))
    entry = h.tick()
    assert entry.stop_reason == "bad_scan" and h.cmds[-1] == messages.Twist() and not h.calls
    assert h.node.errors[-1][1] == "bad_scan"


def test_safety_stops_obstacle_and_goal() -> None:
    h = Harness()
    h.all()
    ranges = np.full(1081, 4.0)
    ranges[540] = 0.9  # straight ahead, inside the 1 m collision rule
    h.scan(ranges)
    assert h.tick().stop_reason == "obstacle"
    h.scan()
    h.goal(east=0.5, north=0.5)
    assert h.tick().stop_reason == "goal_reached"
    ranges[540] = 0.9
    h.scan(ranges)
    assert h.tick().stop_reason == "obstacle"  # spec A13: the collision wins
    assert all(c == messages.Twist() for c in h.cmds) and not h.calls
    assert not h.node.errors  # safety stops are not errors


def test_policy_failures_become_stops() -> None:
    def broken(obs: np.ndarray) -> np.ndarray:
        raise RuntimeError("engine lost")

    for policy, needle in (
        (broken, "engine lost"),
        (lambda obs: np.array([[np.nan, 0.0]]), "finite"),
        (lambda obs: np.zeros(3), "2 finite"),
    ):
        h = Harness(policy=policy)
        h.all()
        assert h.tick().stop_reason == "policy_error" and h.cmds[-1] == messages.Twist()
        assert needle in h.node.errors[-1][2]


def test_node_accepts_a_posestamped_goal_and_clips_actions() -> None:
    h = Harness(policy=lambda obs: np.array([[1.7, -3.0]]))
    h.scan()
    h.fix(east=1.0, north=1.0)
    h.imu(yaw=math.pi / 2)
    h.bus.publish("/goal", messages.PoseStamped(pose=messages.Pose(position=messages.Point(x=1.0, y=-4.0))))
    entry = h.tick()
    assert entry.distance == pytest.approx(5.0) and abs(entry.heading) == pytest.approx(math.pi)
    assert h.cmds[-1].linear.x == pytest.approx(0.6) and h.cmds[-1].angular.z == pytest.approx(-1.5)


# --- closed loop through the real env -----------------------------------------------------------------


def _go_to_goal(obs: np.ndarray) -> np.ndarray:
    """Steer towards the target: omega ~ heading, v ~ cos(heading) (a hand-written stand-in policy)."""
    heading = float(np.asarray(obs).reshape(-1)[17]) * math.pi
    return np.array(
        [[np.clip(0.8 * math.cos(heading), 0.05, 1.0), np.clip(2.0 * heading, -1.0, 1.0)]], dtype=np.float32
    )


EASY = {
    "obstacles": [
        np.array([[10.0, 3.0], [12.0, 3.0], [12.0, 4.0], [10.0, 4.0]])
    ],  # one box ~3 m off the path
    "pose": (4.0, 4.0, 0.3),
    "target": (16.0, 10.0),
}


def _check_commands(result: ClosedLoopResult, v_max: float, omega_max: float) -> None:
    """Every command is the policy's action on the node's observation, and reaches env.step unchanged."""
    driving = [e for e in result.timeline if e.stop_reason is None]
    assert len(driving) == result.n_steps  # every step but the last tick (goal reached) was driven
    for k, entry in enumerate(result.timeline[: result.n_steps]):
        action = _go_to_goal(np.array(entry.observation))[0]
        assert entry.action == pytest.approx(tuple(action), abs=0)
        assert (entry.v, entry.omega) == pytest.approx((action[0] * v_max, action[1] * omega_max), rel=1e-6)
        np.testing.assert_allclose(result.actions[k], action, atol=1e-6)


def test_closed_loop_reaches_goal_and_matches_env_observations() -> None:
    from thesis_lib.navigation.env import MaplessNavEnv

    env = MaplessNavEnv(v_max=0.8, omega_max=1.2)
    # a scan whose beams fall on the 16 thesis angles (961 over 270 deg: 0.28125 deg apart), read nearest
    exact = run_closed_loop(
        env, _go_to_goal, steps=150, seed=0, options=EASY, n_scan_beams=961, scan_mode="nearest"
    )
    assert exact.outcome == "goal" and not exact.errors
    assert exact.timeline[-1].stop_reason == "goal_reached"
    node_obs = np.array([e.observation for e in exact.timeline])
    assert node_obs.shape == exact.env_observations.shape == (exact.n_steps + 1, 18)
    np.testing.assert_allclose(node_obs, exact.env_observations, atol=1e-5)  # noise-free: the same 18-vector
    assert np.sum(exact.env_observations[:, :16] < 1.0) > 10  # the box and the walls were in view
    _check_commands(exact, 0.8, 1.2)
    # default path: 1081 beams over 270 deg, min-pooled: the target inputs are exact, the ranges never longer
    pooled = run_closed_loop(env, _go_to_goal, steps=150, seed=0, options=EASY)
    assert pooled.outcome == "goal"
    node_obs = np.array([e.observation for e in pooled.timeline])
    np.testing.assert_allclose(node_obs[:, 16:], pooled.env_observations[:, 16:], atol=1e-6)
    assert np.all(node_obs[:, :16] <= pooled.env_observations[:, :16] + 1e-6)
    assert np.min(node_obs[:, :16] - pooled.env_observations[:, :16]) < -0.05
    _check_commands(pooled, 0.8, 1.2)
    assert set(pooled.graph) == {"/scan", "/fix", "/imu/data", "/goal", "/cmd_vel"}
    assert pooled.graph["/cmd_vel"]["publishers"] == ["policy_node"]


def test_closed_loop_with_sensor_noise_through_gym_make() -> None:
    import gymnasium as gym

    import thesis_lib.navigation.env  # noqa: F401  (registers thesis_lib/MaplessNav-v0)

    env = gym.make("thesis_lib/MaplessNav-v0")
    result = run_closed_loop(
        env,
        _go_to_goal,
        steps=200,
        seed=1,
        options=EASY,
        gps_noise=0.3,
        imu_noise=math.radians(2.0),
        node_phase_s=0.05,
        bridge_kwargs=dict(range_noise_const=0.01, range_noise_prop=0.01, range_dropout=0.02),
    )
    assert result.outcome == "goal" and not result.errors
    stamps = np.array([e.stamp for e in result.timeline])
    np.testing.assert_allclose(np.diff(stamps), 0.2, atol=1e-9)  # 5 Hz
    np.testing.assert_allclose([e.scan_age_s for e in result.timeline], 0.05, atol=1e-9)
    assert all(e.latency_ms < 200.0 for e in result.timeline)
    records = result.timeline_records()
    assert len(records) == result.n_steps + 1  # a tick on every state, the final one included


def _bridge_messages(**bridge_kwargs):
    """A bridge on a fresh E0 env, its messages recorded per topic, reset with seed 4."""
    from thesis_lib.navigation.env import MaplessNavEnv, NavConfig

    env = MaplessNavEnv(NavConfig())
    bus = Bus()
    got: dict[str, list] = {"/scan": [], "/fix": [], "/imu/data": []}
    for topic, msg_type in (
        ("/scan", messages.LaserScan),
        ("/fix", messages.NavSatFix),
        ("/imu/data", messages.Imu),
    ):
        bus.subscribe(topic, msg_type, got[topic].append, node="listener")
    bridge = SimBridge(env, bus, seed=9, **bridge_kwargs)
    bridge.reset(seed=4)
    return bridge, bus, got


def test_the_bridge_delivers_each_measurement_late_by_the_episode_latency_stamped_when_measured():
    bridge, bus, got = _bridge_messages(latency=(2, 2))
    assert got["/scan"] == [] and got["/fix"] == []  # nothing arrives before two periods
    bridge.cmd = messages.Twist.from_vw(0.8, 0.3)  # the robot moves, so each pose differs
    for _ in range(5):
        bus.advance(bridge.period)
    assert (
        len(got["/scan"]) == len(got["/fix"]) == len(got["/imu/data"]) == 4
    )  # 6 measured, 2 still held back
    np.testing.assert_allclose([m.header.stamp for m in got["/fix"]], [0.0, 0.2, 0.4, 0.6], atol=1e-9)
    fixes = np.array([geo.DEFAULT_DATUM.to_enu(m.latitude, m.longitude)[:2] for m in got["/fix"]])
    np.testing.assert_allclose(fixes, np.array(bridge.poses)[:4, :2], atol=1e-6)  # the poses when measured
    assert np.linalg.norm(fixes[-1] - fixes[0]) > 0.3
    with pytest.raises(ValueError, match="latency"):
        _bridge_messages(latency=(2, 1))


def test_the_bridge_adds_a_yaw_bias_per_episode_and_a_walking_gps_bias():
    bridge, bus, got = _bridge_messages(imu_yaw_bias=0.1, gps_bias_walk=0.05)
    for _ in range(200):
        bus.advance(bridge.period)
    yaw_error = (
        np.array([messages.yaw_from_quaternion(m.orientation) for m in got["/imu/data"]])
        - np.array(bridge.poses)[:, 2]
    )
    yaw_error = (yaw_error + np.pi) % (2 * np.pi) - np.pi
    assert (
        0 < abs(yaw_error[0]) <= 0.1 and np.ptp(yaw_error) < 1e-9
    )  # one bias for the episode, no white noise
    fix = np.array([geo.DEFAULT_DATUM.to_enu(m.latitude, m.longitude)[:2] for m in got["/fix"]])
    steps = np.diff(fix - np.array(bridge.poses)[:, :2], axis=0)
    assert np.std(steps) == pytest.approx(0.05, rel=0.15)  # a random walk of 0.05 m per publish and axis
