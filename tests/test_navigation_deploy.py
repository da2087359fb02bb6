"""The deployment page of Part II (thesis 001 sec. 5.3.2 mirrored; spec sec. 8.3, C12, R11-R13):
under the smoke profile the cached deployment job runs, its figures plot, parity is finite and the
closed loop through the ROS-like node produces a timeline."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import torch  # noqa: E402

from thesis_lib import book  # noqa: E402
from thesis_lib.navigation import deployment as nd  # noqa: E402
from thesis_lib.navigation import plots_deploy  # noqa: E402

torch.set_num_threads(1)

FIGURE_IDS = (
    "navigation/latency",
    "navigation/node-timeline",
    "navigation/node-graph",
    "navigation/watchdog",
)


@pytest.fixture(scope="module")
def dep() -> nd.Deployment:
    return nd.deployment("smoke")


def test_config_follows_the_profile_budget() -> None:
    from thesis_lib.core.profiles import budget

    config = nd.deploy_config("smoke")
    b = budget("navigation", "smoke")
    assert (config.parity_states, config.latency_calls, config.node_steps, config.suite_episodes) == (
        b["parity_states"],
        b["latency_calls"],
        b["node_steps"],
        b["suite_episodes"],
    )
    assert config.profile == "smoke" and config.parity_target == 1e-5
    with pytest.raises(ValueError, match="fault kind"):
        nd.DeployConfig(profile="smoke", faults=(("unplug", 1.0, 2.0),))
    with pytest.raises(ValueError, match="node_steps"):
        nd.DeployConfig(profile="smoke", node_steps=0)


def test_export_and_parity_are_finite_and_small(dep: nd.Deployment) -> None:
    assert dep.export["file_bytes"] > 0 and dep.export["opset"] == 17
    # every BN layer folded; the working agent's plain networks have none (tests/test_deploy.py folds the
    # thesis's actor)
    assert dep.export["folded_batchnorm"] == dep.export["bn_layers"]
    assert "BatchNormalization" not in dep.export["ops"]
    for name in nd.STATE_SETS:
        values = dep.parity[name]
        assert all(math.isfinite(v) and v >= 0 for v in values.values())
        assert values["float32"] < 1e-4  # float32 rounding, far below any action that matters
    assert math.isfinite(dep.parity_max)
    for mode in nd.FP16_MODES:
        for name in nd.STATE_SETS:
            deviation = dep.fp16[mode][name]
            assert 0 < deviation["max"] < 0.1 and deviation["mean"] <= deviation["max"]
    n = dep.config.suite_episodes
    assert set(dep.success) == {"torch", "onnx", "fp16"}
    assert all(len(o) == n for o in dep.outcomes.values()) and all(0 <= s <= 1 for s in dep.success.values())


def test_latency_samples_and_percentiles(dep: nd.Deployment) -> None:
    assert set(dep.latency) == set(nd.ENGINES) == set(dep.latency_samples)
    for engine, samples in dep.latency_samples.items():
        assert samples.shape == (dep.config.latency_calls,) and np.all(samples > 0)
        stats = dep.latency[engine]
        assert stats["p50_ms"] <= stats["p95_ms"] <= stats["p99_ms"] <= stats["max_ms"]


def test_closed_loop_produces_a_timeline_and_a_graph(dep: nd.Deployment) -> None:
    node = dep.node
    assert node.env_steps == dep.config.node_steps
    n = len(node.stamp)
    assert n >= node.env_steps + 1
    for array in (
        node.scan_age_s,
        node.latency_ms,
        node.v,
        node.omega,
        node.min_range_m,
        node.stop_reason,
        node.episode,
    ):
        assert len(array) == n
    assert np.all(np.diff(node.stamp) >= -1e-9)  # one bus clock over all episodes
    assert np.all(node.latency_ms > 0) and np.all(node.v >= 0) and np.all(node.v <= node.v_max + 1e-9)
    assert [e.outcome for e in node.episodes][-1] == "running" or node.episodes[-1].outcome in (
        "goal",
        "collision",
        "timeout",
        "stop:obstacle",
        "stop:goal_reached",
    )
    assert sum(e.n_steps for e in node.episodes) == node.env_steps
    assert set(node.graph) == {"/scan", "/fix", "/imu/data", "/goal", "/cmd_vel"}
    assert node.graph["/cmd_vel"]["publishers"] == ["policy_node"]
    assert node.graph["/scan"]["subscribers"] == ["policy_node"]
    driving = node.stop_reason == ""
    assert driving.any() and np.all(node.scan_age_s[driving] <= dep.config.stale_after)


def test_watchdog_stops_on_each_injected_fault(dep: nd.Deployment) -> None:
    wd = dep.watchdog
    expected = {"stale_scan": "stale_scan", "nan_fix": "bad_fix", "short_scan": "bad_scan"}
    for kind, start, end in wd.faults:
        window = (wd.stamp >= start - 1e-9) & (wd.stamp < end + 1e-9)
        assert np.any(wd.stop_reason[window] == expected[kind]), kind
    faulty = np.isin(wd.stop_reason, list(expected.values()))
    assert np.all(wd.v[faulty] == 0) and np.all(wd.omega[faulty] == 0)
    # beside the faults, only the first periods of an episode, before E3's 1-2 steps of latency have passed
    assert {reason for _, reason, _ in wd.errors} - {"no_scan"} == set(expected.values())
    assert all(
        message.startswith("no /scan message received yet")
        for _, reason, message in wd.errors
        if reason == "no_scan"
    )
    assert any(line.startswith("ERROR") and "stale_scan" in line for line in wd.log)
    assert "fault_injector" in wd.graph["/scan"]["publishers"]
    # the two loops share the first episode's seed: before the first fault they are the same run
    first = min(start for _, start, _ in wd.faults)
    a, b = dep.node.stamp < first - 1e-9, wd.stamp < first - 1e-9
    np.testing.assert_array_equal(dep.node.v[a], wd.v[b])
    np.testing.assert_array_equal(dep.node.omega[a], wd.omega[b])


def test_figures_are_registered_and_plot(dep: nd.Deployment) -> None:
    for id in FIGURE_IDS:
        spec = book.figure(id)
        assert book.declared(id).notebook == nd.NOTEBOOK
        fig = spec.plot(spec.compute("smoke"))
        assert fig.axes
        plt.close(fig)
    fig = plots_deploy.plot_node_timeline(dep.watchdog)
    plt.close(fig)
    fig = plots_deploy.plot_node_graph(dep.watchdog)
    plt.close(fig)
    table = plots_deploy.deployment_table_html(dep)
    assert table.startswith("<table") and "ONNX" in table
    assert "stale_scan" in plots_deploy.error_log_html(dep.watchdog)


def test_c12_values(dep: nd.Deployment) -> None:
    values = nd.c12("smoke")
    assert values["parity_target"] == 1e-5 and values["parity_max"] == dep.parity_max
    assert set(values["p99_ms"]) == set(nd.ENGINES) and values["control_period_ms"] == 200.0
    for key in (
        "success_torch",
        "success_onnx",
        "success_fp16",
        "fp16_max_deviation",
        "fp16_mean_deviation",
        "noise_floor",
        "node_tick_p99_ms",
    ):
        assert math.isfinite(values[key])


def test_graph_layers_places_the_loop() -> None:
    graph = {
        "/a": {"types": ["X"], "publishers": ["src"], "subscribers": ["mid"]},
        "/b": {"types": ["Y"], "publishers": ["mid"], "subscribers": ["src"]},
        "/c": {"types": ["Z"], "publishers": ["src"], "subscribers": ["mid"]},
    }  # src publishes most: the root
    position, edges = plots_deploy.graph_layers(graph)
    assert position[("node", "src")][0] == 0 and position[("topic", "/a")][0] == 1
    assert position[("node", "mid")][0] == 2 and position[("topic", "/b")][0] == 3
    assert [(a, b) for a, b, back in edges if back] == [(("topic", "/b"), ("node", "src"))]


def test_library_calls_name_what_is_wrong_with_their_input(tmp_path):
    from thesis_lib.navigation.deploy.geo import GeoDatum
    from thesis_lib.navigation.deploy.messages import Quaternion, yaw_from_quaternion
    from thesis_lib.navigation.deploy.onnx import OnnxPolicy

    with pytest.raises(ValueError, match="GeoDatum.latitude must be a number, got str"):
        GeoDatum("43.7", 10.4)
    with pytest.raises(ValueError, match="GeoDatum.longitude must be a number, got NoneType"):
        GeoDatum(43.7, None)
    assert GeoDatum(np.float32(43.7), 10).latitude == pytest.approx(43.7)
    with pytest.raises(ValueError, match="orientation must be a Quaternion, got NoneType"):
        yaw_from_quaternion(None)
    with pytest.raises(ValueError, match="orientation.w must be a finite number"):
        yaw_from_quaternion(Quaternion(w=float("nan")))
    with pytest.raises(ValueError, match="is a directory"):
        OnnxPolicy(tmp_path)
    with pytest.raises(ValueError, match="is missing"):
        OnnxPolicy(tmp_path / "actor.onnx")
