"""Part II's world and agent pages: every figure runs and plots, the parameter counts, the reward readings."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
import torch

from thesis_lib import book
from thesis_lib.core import registry
from thesis_lib.core.profiles import budget
from thesis_lib.navigation import plots_world as plots
from thesis_lib.navigation import world
from thesis_lib.navigation.ddpg import Actor, Critic, DDPGConfig, NetConfig, NoiseConfig, parameter_counts
from thesis_lib.navigation.env import NavConfig, nav_reward

IDS = (
    "navigation/fig-5.1",
    "navigation/fig-5.2",
    "navigation/reward",
    "navigation/fig-5.3",
    "navigation/fig-5.4",
    "navigation/table-5.1",
)


@pytest.fixture(autouse=True)
def _one_thread():
    torch.set_num_threads(1)


@pytest.mark.parametrize("id", IDS)
def test_every_figure_runs_under_smoke_and_plots(id):
    spec = book.figure(id)
    assert book.declared(id).notebook in (world.NOTEBOOK_ENV, world.NOTEBOOK_AGENT)
    data = spec.compute("smoke")
    registry.to_jsonable(data)  # plain data: the command line can write it as JSON
    fig = spec.plot(data)
    try:
        assert isinstance(fig, plt.Figure) and fig.axes
    finally:
        plt.close(fig)


def test_full_width_parameter_counts_are_the_specs():
    actor, critic = world.fig_5_3("smoke"), world.fig_5_4("smoke")
    assert actor.full.total == world.SPEC_TOTALS["actor"] == 1_386_798
    assert critic.full.total == world.SPEC_TOTALS["critic"] == 1_492_369
    assert (actor.full.trainable, actor.full.non_trainable) == (1_378_606, 8_192)
    assert (critic.full.trainable, critic.full.non_trainable) == (1_483_153, 9_216)
    assert (actor.full.bn_layers, critic.full.bn_layers) == (8, 9)
    for data in (actor, critic):
        parts = [r["full"] for r in data.rows if r["part"].endswith(("branch", "merge", "heads"))]
        assert sum(parts) == data.full.total  # the table's parts add up to the total


@pytest.mark.parametrize("profile", ["smoke", "book", "thesis"])
def test_trained_widths_follow_the_profile(profile):
    b = budget("navigation", profile)
    net = NetConfig(width=b["width"], branch_width=b["branch_width"])
    for fn, cls in ((world.fig_5_3, Actor), (world.fig_5_4, Critic)):
        data = fn(profile)
        assert (data.trained.width, data.trained.branch_width) == (b["width"], b["branch_width"])
        assert data.trained.total == parameter_counts(cls(net))[2]
        assert data.profile == profile


def test_layout_is_read_off_the_modules():
    actor = world.network_layout(Actor(NetConfig()))
    assert [b.name for b in actor.branches] == ["laser", "distance", "heading"]
    assert [len(b.blocks) for b in actor.branches] == [6, 2, 2]
    assert actor.merge_width == 300 and [h.name for h in actor.heads] == ["v_head", "omega_head"]
    assert [h.blocks[0].activation for h in actor.heads] == ["sigmoid", "tanh"]
    assert actor.branches[0].blocks[0].label == "Dense 512 · BN · ReLU"
    assert actor.branches[0].blocks[-1].label == "Dense 100 (linear)"
    critic = world.network_layout(Critic(NetConfig(width=32, branch_width=8, norm="layernorm")))
    assert [b.name for b in critic.branches] == ["laser", "distance", "heading", "action"]
    assert critic.merge_width == 32 and critic.non_trainable == 0
    assert critic.branches[3].width == 2 and critic.heads[0].blocks[0].activation == "linear"
    assert critic.trunk[0].label == "Dense 32 · LN · ReLU"


def test_product_penalty_grows_with_clearance_and_ratio_shrinks():
    data = world.reward("smoke")
    assert data.clearance[0] == 1.0 and data.clearance[-1] == 5.0
    assert np.all(data.ratio < 0) and np.all(data.product < 0)
    assert np.all(np.diff(np.abs(data.product), axis=1) > 0)  # |-d n^2| increases with n
    assert np.all(np.diff(np.abs(data.ratio), axis=1) < 0)  # |-d / n^2| decreases with n
    assert np.all(data.best_clearance["ratio"] == 5.0) and np.all(data.best_clearance["product"] == 1.0)
    # the values are the environment's own reward function
    i = int(np.argmin(np.abs(data.d_hat - 0.5)))
    d = data.distance[i]
    assert data.ratio[i, -1] == pytest.approx(nav_reward(NavConfig(), d, 5.0)) == pytest.approx(-0.5 / 25)
    assert data.product[i, -1] == pytest.approx(-0.5 * 25)


def test_scenes_are_the_documented_layouts():
    sensors = world.fig_5_1("smoke")
    laser, depth = sensors.laser, sensors.depth
    np.testing.assert_array_equal(laser.pose, depth.pose)
    np.testing.assert_array_equal(laser.target, depth.target)
    assert laser.fov_deg == pytest.approx(180.0) and depth.fov_deg == pytest.approx(90.0)
    assert np.sum(laser.ranges < 5.0) >= 5 and np.sum(depth.ranges < 5.0) >= 4
    x, y, yaw = laser.pose
    assert np.allclose(depth.origin, [x + math.cos(yaw), y + math.sin(yaw)])
    assert np.allclose(laser.observation[:16], laser.ranges / 5.0)
    layouts = world.fig_5_2("smoke")
    assert (layouts.laser.sensor, layouts.depth.sensor) == ("laser", "depth")
    assert all(len(s.obstacles) == 10 and s.target_distance >= 3.0 for s in (layouts.laser, layouts.depth))
    assert world.fig_5_2("book").laser.seed == layouts.laser.seed  # fixed seeds, whatever the profile


def test_noise_samples_follow_the_two_readings():
    data = world.table_5_1("smoke")
    assert [r["value"] for r in data.table] == [r["thesis"] for r in data.table] == [1.0, 0.2, 0.5, 0.0]
    assert data.template.shape == data.ou.shape == (3, world.NOISE_STEPS, 2)
    a = data.action
    low, high = np.array([0.0, -1.0]), np.array([1.0, 1.0])
    for k, eps in enumerate(data.epsilons):
        # template = (1 - eps) a + eps (mu + sigma xi) and ou = a + eps (mu + sigma xi) for theta = dt = 1,
        # with the same xi: wherever neither was clipped, they differ by exactly eps * a
        inside = np.all([(x > low) & (x < high) for x in (data.template[k], data.ou[k])], axis=0)
        diff = data.ou[k] - data.template[k]
        np.testing.assert_allclose(diff[inside], np.broadcast_to(eps * a, diff.shape)[inside], atol=1e-12)
        assert inside.mean() > 0.9
        # the template pulls omega towards mu = 0: its mean is (1 - eps) a_omega, within 4 standard errors
        assert abs(data.template[k, :, 1].mean() - (1 - eps) * a[1]) < 4 * 0.2 * eps / math.sqrt(
            world.NOISE_STEPS
        )
    assert data.eps_episode[0] == 1.0 and data.eps_episode[1] == pytest.approx(0.995)
    assert data.episodes_to["0.1"] == math.ceil(math.log(0.1) / math.log(0.995))
    linear = next(v for k, v in data.eps_by_step.items() if k.startswith("linear_step"))
    assert np.all(np.diff(linear) <= 0) and linear[-1] == 0.0


def test_hyperparameters_carry_the_profiles_values_and_provenance():
    rows = world.hyperparameters("smoke")
    agent = {r.name: r for r in rows if r.group == "agent"}
    env = {r.name: r for r in rows if r.group == "environment"}
    b = budget("navigation", "smoke")
    assert agent["net.width"].value == f"{b['width']:,}" and agent["net.width"].default == "512"
    assert (
        agent["net.width"].provenance.startswith("REC: smoke profile")
        and "THESIS" in agent["net.width"].provenance
    )
    assert agent["batch_size"].value == f"{b['batch_size']:,}"
    assert agent["total_steps"].value == f"{b['train_steps']:,}"
    assert agent["noise.theta"].provenance == "THESIS Table 5.1" and agent["gamma"].provenance.startswith(
        "EXT"
    )
    assert agent["noise.mode"].provenance.startswith("AMBIG A4")
    assert agent["noise.mu"].value == "(0.5, 0)" and agent["net.norm"].description.startswith("normalisation")
    assert env["arena_size"].provenance.startswith("THESIS") and env["reward_form"].provenance.startswith(
        "AMBIG"
    )
    assert env["reset_mode"].value == "thesis"
    assert all(r.provenance.split(":")[0].split()[0] in {"THESIS", "AMBIG", "EXT", "REC"} for r in rows)
    assert all(r.description for r in rows)
    nested = len(NetConfig.__dataclass_fields__) + len(NoiseConfig.__dataclass_fields__)
    assert len(agent) == len(DDPGConfig.__dataclass_fields__) - 2 + nested  # net and noise, flattened
    assert len(env) == len(NavConfig.__dataclass_fields__)
    assert world.agent_config("thesis").net == NetConfig()
    assert world.agent_config("smoke").noise == NoiseConfig()


def test_env_speed_and_random_episode():
    speed = world.env_speed("smoke")
    assert speed.dynamics == ("kinematic", "dynamic") and speed.steps == 1_000
    assert np.all(speed.steps_per_s > 0) and np.all(speed.episodes >= 0)
    episode = plots.random_episode(seed=3, steps=5, size=64)
    assert len(episode.frames) == len(episode.actions) + 1 <= 6
    assert episode.frames[0].shape == (64, 64, 3) and episode.frames[0].dtype == np.uint8
    html = plots.animation_html(episode.frames[:2])
    assert "<script" in html.data


def test_table_html_escapes_and_checks_widths():
    table = plots.table_html([{"a": "<b>", "b": 12345}], {"a": "A & B", "b": "n"}).data
    assert "&lt;b&gt;" in table and "A &amp; B" in table and "12,345" in table
    assert "<td>x</td>" in plots.table_html([("x", 1.5)], ["name", "value"]).data
    with pytest.raises(ValueError, match="cells"):
        plots.table_html([("x",)], ["name", "value"])
