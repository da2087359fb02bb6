"""The deployed node fails safe: it never commands motion from an input it could not validate.

A robot stands in free space (every beam 4 m, the goal 10 m ahead) under a policy that always drives
forward. Every tick, each of the four topics gets either a fresh, valid message or one of many
corruptions (NaN, +-inf, wrong lengths, wrong field types, stale or future stamps, a GPS jump, a dead
lidar, a blind front sector). The test knows which ticks were corrupted: on those the node must publish
a zero Twist and say why; on the others it must drive. It publishes a command on every tick.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from thesis_lib.navigation.deploy import messages, node
from thesis_lib.navigation.deploy.bus import Bus
from thesis_lib.navigation.deploy.geo import DEFAULT_DATUM
from thesis_lib.navigation.deploy.node import PolicyNode

PERIOD = 0.2
N_SCAN = 181  # a 180 deg scan at 1 deg
GOAL = (10.0, 0.0)  # east, north of the datum: straight ahead of a robot facing east


def scan(now: float, **changes) -> messages.LaserScan:
    valid = messages.LaserScan(
        header=messages.Header(stamp=now),
        angle_min=-math.pi / 2,
        angle_max=math.pi / 2,
        angle_increment=math.pi / (N_SCAN - 1),
        range_min=0.05,
        range_max=5.0,
        ranges=np.full(N_SCAN, 4.0),
    )
    return dataclasses.replace(valid, **changes)


def fix(now: float, **changes) -> messages.NavSatFix:
    valid = messages.NavSatFix(
        header=messages.Header(stamp=now),
        status=messages.NavSatStatus(status=messages.NavSatStatus.STATUS_FIX),
        latitude=DEFAULT_DATUM.latitude,
        longitude=DEFAULT_DATUM.longitude,
    )
    return dataclasses.replace(valid, **changes)


def imu(now: float, **changes) -> messages.Imu:
    return dataclasses.replace(messages.Imu(header=messages.Header(stamp=now)), **changes)  # yaw 0: east


def ranges_with(values: dict[int, float]) -> np.ndarray:
    ranges = np.full(N_SCAN, 4.0)
    for i, v in values.items():
        ranges[i] = v
    return ranges


FRONT = N_SCAN // 2  # the beam at 0 deg
CORRUPTIONS = {
    "scan": [
        lambda t: scan(t, ranges=np.full(N_SCAN, np.nan)),  # a dead lidar
        lambda t: scan(t, ranges=np.full(N_SCAN, -np.inf)),  # everything too close
        lambda t: scan(t, ranges=np.full(N_SCAN, -1.0)),
        lambda t: scan(t, ranges=np.full(N_SCAN, 0.01)),  # below range_min everywhere
        lambda t: scan(t, ranges=ranges_with({FRONT: np.nan})),  # a blind spot straight ahead
        lambda t: scan(t, ranges=ranges_with({FRONT + 3: -np.inf})),
        lambda t: scan(t, ranges=ranges_with({i: np.nan for i in range(0, N_SCAN, 3)})),  # a third NaN
        lambda t: scan(t, ranges=np.full(N_SCAN - 40, 4.0)),  # fewer ranges than the angles imply
        lambda t: scan(t, ranges=()),
        lambda t: scan(t, ranges="4.0"),
        lambda t: scan(t, ranges=None),
        lambda t: scan(t, angle_increment=0.0),
        lambda t: scan(t, angle_min=math.nan),
        lambda t: scan(t, header=messages.Header(stamp=math.nan)),
        lambda t: scan(t, header=messages.Header(stamp=t - 1.0)),  # stale
        lambda t: scan(t, header=messages.Header(stamp=t + 100.0)),  # from the future
        lambda t: scan(t, header=None),
        lambda t: scan(t, angle_min="-1.57"),
        lambda t: scan(t, range_min=None, ranges=np.full(N_SCAN, np.nan)),
    ],
    "fix": [
        lambda t: fix(t, latitude=math.nan),
        lambda t: fix(t, latitude=math.inf),
        lambda t: fix(t, latitude="43.7"),
        lambda t: fix(t, latitude=None),
        lambda t: fix(t, latitude=200.0),
        lambda t: fix(t, latitude=DEFAULT_DATUM.latitude + 1.0),  # a 111 km jump
        lambda t: fix(t, status=messages.NavSatStatus(status=messages.NavSatStatus.STATUS_NO_FIX)),
        lambda t: fix(t, status=None),
        lambda t: fix(t, status=messages.NavSatStatus(status="0")),
        lambda t: fix(t, longitude=-math.inf),
        lambda t: fix(t, header=messages.Header(stamp=t - 2.0)),
        lambda t: fix(t, header=messages.Header(stamp=t + 100.0)),
    ],
    "imu": [
        lambda t: imu(t, orientation=None),
        lambda t: imu(t, orientation=messages.Quaternion(0.0, 0.0, 0.0, 0.0)),
        lambda t: imu(t, orientation=messages.Quaternion(math.nan, 0.0, 0.0, 1.0)),
        lambda t: imu(t, orientation=messages.Quaternion("0", 0.0, 0.0, 1.0)),
        lambda t: imu(t, header=messages.Header(stamp=t + 100.0)),
        lambda t: imu(t, header=messages.Header(stamp=-math.inf)),
    ],
    "goal": [
        lambda t: messages.PoseStamped(pose=messages.Pose(position=messages.Point(math.nan, 0.0))),
        lambda t: messages.PoseStamped(pose=messages.Pose(position=messages.Point(math.inf, 0.0))),
        lambda t: messages.PoseStamped(pose=messages.Pose(position=messages.Point("10", 0.0))),
    ],
}
VALID = {
    "scan": scan,
    "fix": fix,
    "imu": imu,
    "goal": lambda t: messages.PoseStamped(pose=messages.Pose(position=messages.Point(*GOAL))),
}
TOPICS = ("scan", "fix", "imu", "goal")


def tick_plan() -> st.SearchStrategy:
    """Per tick, for each topic: -1 (a valid message) or the index of a corruption."""
    return st.tuples(
        *(st.one_of(st.just(-1), st.just(-1), st.integers(0, len(CORRUPTIONS[k]) - 1)) for k in TOPICS)
    )


def run(plan: list[tuple[int, ...]]) -> tuple[list, int]:
    bus = Bus(start_time=0.0)
    commands: list = []
    bus.subscribe(messages.TOPICS["cmd_vel"], messages.Twist, commands.append, node="base")
    policy_node = PolicyNode(
        bus,
        lambda obs: np.array([[1.0, 0.0]]),
        v_max=1.0,
        omega_max=1.0,
        datum=DEFAULT_DATUM,
        first_tick=PERIOD,
    )
    for step, choices in enumerate(plan, start=1):
        t = step * PERIOD
        bus.advance_to(t - PERIOD / 2)  # the sensors publish between two ticks
        for key, choice in zip(TOPICS, choices):
            message = (VALID[key] if choice < 0 else CORRUPTIONS[key][choice])(t - PERIOD / 2)
            bus.publish(messages.TOPICS[key], message)
        bus.advance_to(t)
    return policy_node.timeline, len(commands)


@settings(max_examples=60, deadline=None)
@given(st.lists(tick_plan(), min_size=5, max_size=40))
def test_the_node_never_drives_on_an_input_it_could_not_validate(plan):
    plan = [(-1, -1, -1, -1), *plan]  # a GPS jump is a jump from a fix the node has accepted
    timeline, published = run(plan)
    assert published == len(plan) == len(timeline)  # a command every tick
    for choices, entry in zip(plan, timeline):
        corrupted = [TOPICS[i] for i, c in enumerate(choices) if c >= 0]
        if corrupted:
            assert entry.v == 0.0 and entry.omega == 0.0, (corrupted, entry)
            assert entry.stop_reason is not None
        else:
            assert entry.stop_reason is None and entry.v > 0, entry  # a valid tick drives


@pytest.mark.parametrize("key", TOPICS)
def test_every_corruption_stops_the_node_and_says_why(key):
    for index in range(len(CORRUPTIONS[key])):
        choices = tuple(index if k == key else -1 for k in TOPICS)
        timeline, _ = run([(-1, -1, -1, -1), choices, (-1, -1, -1, -1)])
        assert timeline[0].stop_reason is None  # valid inputs drive
        stopped = timeline[1]
        assert stopped.v == 0.0 and stopped.stop_reason is not None, (key, index)
        assert stopped.stop_reason.endswith(key), (key, index, stopped)  # it names the topic
        assert timeline[2].stop_reason is None, (key, index, timeline[2])  # and valid ones drive again


def test_the_stated_thresholds():
    assert node.MIN_USABLE_FRACTION == pytest.approx(0.9)
    # 10% NaN away from the front still drives; 11% does not
    for fraction, drives in ((0.10, True), (0.11, False)):
        nan_beams = {i: np.nan for i in range(int(round(fraction * N_SCAN)))}  # the rightmost beams
        bus = Bus(start_time=0.0)
        policy_node = PolicyNode(
            bus,
            lambda obs: np.array([[1.0, 0.0]]),
            v_max=1.0,
            omega_max=1.0,
            datum=DEFAULT_DATUM,
            first_tick=PERIOD,
        )
        bus.advance_to(PERIOD / 2)
        bus.publish(messages.TOPICS["scan"], scan(PERIOD / 2, ranges=ranges_with(nan_beams)))
        for key in ("fix", "imu", "goal"):
            bus.publish(messages.TOPICS[key], VALID[key](PERIOD / 2))
        bus.advance_to(PERIOD)
        assert (policy_node.timeline[0].stop_reason is None) == drives, (fraction, policy_node.timeline[0])
