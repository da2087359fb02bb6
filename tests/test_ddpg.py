"""DDPG (thesis 001, sec. 4.2.2, Algorithm 1, sec. 5.2.4) against exact answers.

The learning test uses a one-step task whose optimal action is known in closed form: the state is
random, the reward is ``-||a - a*(s)||^2`` and the episode terminates, so ``Q(s, a) = r(s, a)`` and
the best policy is ``a*(s)``; DDPG must recover it to within a tolerance that a constant policy misses.
"""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
import torch

from thesis_lib.navigation import ddpg
from thesis_lib.navigation.sb3 import train_sb3
from thesis_lib.rl.replay import ReplayBuffer

N_LASER = 2
SMALL = ddpg.NetConfig(width=32, branch_width=8, laser_blocks=2, n_laser=N_LASER)
BOX = gym.spaces.Box(np.array([0.0, -1.0], np.float32), np.array([1.0, 1.0], np.float32))


class TargetEnv(gym.Env):
    """One step per episode: ``s = [laser (2) in [0,1], inv_dist in [0,1], heading in [-1,1]]``,
    reward ``-||a - a*(s)||^2`` with ``a*(s) = (0.1 + 0.5 laser_0 + 0.3 inv_dist, 0.8 heading)``."""

    def __init__(self) -> None:
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (N_LASER + 2,), np.float32)
        self.action_space = BOX
        self.state = np.zeros(N_LASER + 2, np.float32)

    @staticmethod
    def optimum(obs: np.ndarray) -> np.ndarray:
        return np.stack([0.1 + 0.5 * obs[:, 0] + 0.3 * obs[:, N_LASER], 0.8 * obs[:, N_LASER + 1]], axis=1)

    def _draw(self) -> np.ndarray:
        r = self.np_random
        self.state = np.concatenate([r.uniform(0, 1, N_LASER + 1), r.uniform(-1, 1, 1)]).astype(np.float32)
        return self.state

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self._draw(), {}

    def step(self, action):
        error = np.asarray(action, dtype=np.float64) - self.optimum(self.state[None])[0]
        return self._draw(), -float(error @ error), True, False, {}


class ShortEnv(gym.Env):
    """Random states; an episode terminates ("goal") when ``v > 0.8``, else is truncated
    ("timeout") after 4 steps. Reports ``d``, ``min_range`` and ``path_length`` in ``info`` and
    records every (terminated, truncated) pair it returns."""

    def __init__(self) -> None:
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (N_LASER + 2,), np.float32)
        self.action_space = BOX
        self.flags: list[tuple[bool, bool]] = []
        self.t = 0

    def _obs(self) -> np.ndarray:
        return self.np_random.uniform(-1, 1, N_LASER + 2).astype(np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return self._obs(), {"d": 5.0}

    def step(self, action):
        self.t += 1
        obs = self._obs()
        terminated = bool(action[0] > 0.8)
        truncated = not terminated and self.t >= 4
        self.flags.append((terminated, truncated))
        outcome = "goal" if terminated else ("timeout" if truncated else "none")
        info = {"outcome": outcome, "min_range": float(abs(obs[0])), "path_length": 0.5 * self.t}
        return obs, 1.0 if terminated else -0.1, terminated, truncated, info


def small_config(**changes) -> ddpg.DDPGConfig:
    return ddpg.DDPGConfig(
        **{
            **dict(net=SMALL, total_steps=300, warmup=50, batch_size=16, eval_every=100, eval_episodes=3),
            **changes,
        }
    )


# --- networks ---------------------------------------------------------------------------------------


def test_parameter_counts_at_full_width_c1():
    assert ddpg.parameter_counts(ddpg.Actor()) == (1_378_606, 8_192, 1_386_798)
    assert ddpg.parameter_counts(ddpg.Critic()) == (1_483_153, 9_216, 1_492_369)
    # the target copy (frozen) counts like its source; without BN nothing is non-trainable
    agent = ddpg.DDPGAgent(ddpg.DDPGConfig(net=SMALL))
    assert ddpg.parameter_counts(agent.target_critic) == ddpg.parameter_counts(agent.critic)
    assert ddpg.parameter_counts(ddpg.Actor(ddpg.NetConfig(norm="none")))[1] == 0


@pytest.mark.parametrize("norm", ddpg.NORMS)
def test_shapes_ranges_and_flat_split(norm):
    torch.manual_seed(0)
    net = ddpg.NetConfig(width=32, branch_width=8, laser_blocks=2, n_laser=16, norm=norm, branch_act="relu")
    actor, critic = ddpg.Actor(net), ddpg.Critic(net)
    obs = torch.randn(7, 18) * 5
    laser, inv_dist, heading = obs[:, :16], obs[:, 16:17], obs[:, 17:18]
    for mode in (True, False):
        actor.train(mode)
        critic.train(mode)
        out = actor(laser, inv_dist, heading)
        assert out.shape == (7, 2)
        assert torch.all((out[:, 0] > 0) & (out[:, 0] < 1)) and torch.all(out[:, 1].abs() < 1)
        assert torch.equal(actor.act(obs), out)
        q = critic(laser, inv_dist, heading, out)
        assert q.shape == (7, 1)
    actor.eval()
    critic.eval()
    assert torch.equal(actor.act(obs), actor(laser, inv_dist, heading))
    assert torch.equal(critic.q(obs, actor.act(obs)), critic(laser, inv_dist, heading, actor.act(obs)))
    with pytest.raises(ValueError, match=r"\(B, 18\)"):
        actor.act(obs[:, :17])


def test_heads_initialisation():
    actor = ddpg.Actor(ddpg.NetConfig(width=64, branch_width=16))
    assert actor.v_head.weight.abs().max() <= 3e-3 and actor.omega_head.bias.abs().max() <= 3e-3
    assert torch.all(actor.merge[0].bias == 0) and actor.merge[0].weight.abs().max() > 3e-3
    normal = ddpg.Actor(ddpg.NetConfig(width=64, branch_width=16, head_init="normal"))
    assert torch.all(normal.v_head.bias == 0) and 0 < normal.v_head.weight.std() < 3e-4


def test_invalid_configs_name_the_field():
    with pytest.raises(ValueError, match=r"norm='groupnorm' is not allowed; choose one of 'bn'"):
        ddpg.NetConfig(norm="groupnorm")
    with pytest.raises(
        ValueError, match=r"mode='uniform' is not allowed; choose one of 'template', 'ou', 'gaussian'"
    ):
        ddpg.NoiseConfig(mode="uniform")
    with pytest.raises(ValueError, match=r"mu=\(0.5,\) must be a pair"):
        ddpg.NoiseConfig(mu=(0.5,))
    with pytest.raises(ValueError, match=r"gamma=1.5 must be a number in \[0.0, 1.0\]"):
        ddpg.DDPGConfig(gamma=1.5)
    with pytest.raises(ValueError, match=r"warmup=100 must be at most buffer_size=10"):
        ddpg.DDPGConfig(buffer_size=10, warmup=100)
    assert ddpg.NoiseConfig(mu=[1, 0]).mu == (1.0, 0.0)  # stored as a tuple of floats


# --- exploration ------------------------------------------------------------------------------------


def test_template_noise_at_epsilon_one_ignores_the_actor_c4():
    """a = mu + eps [theta (mu_OU - mu) + sigma xi] with theta = 1, eps = 1 is mu_OU + sigma xi."""
    noise = ddpg.NoiseConfig()
    explore = ddpg.Exploration(noise, np.random.default_rng(5))
    xi = np.random.default_rng(5).standard_normal((50, 2))
    actor_outputs = np.random.default_rng(9).uniform([0, -1], [1, 1], (50, 2))
    actor_outputs[:2] = [[0.0, -1.0], [1.0, 1.0]]
    executed = np.array([explore(mu, 1.0) for mu in actor_outputs])
    np.testing.assert_allclose(executed, np.array(noise.mu) + noise.sigma * xi, rtol=0, atol=1e-12)
    # in general the executed action is (1 - eps) mu + eps (mu_OU + sigma xi)
    explore = ddpg.Exploration(noise, np.random.default_rng(5))
    mixed = np.array([explore(mu, 0.3) for mu in actor_outputs])
    np.testing.assert_allclose(
        mixed, 0.7 * actor_outputs + 0.3 * (np.array(noise.mu) + noise.sigma * xi), atol=1e-12
    )
    assert np.array_equal(
        ddpg.Exploration(noise, np.random.default_rng(0))(actor_outputs[3], 0.0), actor_outputs[3]
    )


def test_true_ou_state_is_reset_each_episode():
    noise = ddpg.NoiseConfig(mode="ou", theta=0.15, sigma=0.2)
    explore = ddpg.Exploration(noise, np.random.default_rng(3))
    xi = np.random.default_rng(3).standard_normal((10, 2))
    zero = np.zeros(2)
    first = np.array([explore(zero, 1.0) for _ in range(5)])
    assert not np.allclose(explore.state, noise.mu)
    explore.reset()
    assert np.array_equal(explore.state, noise.mu)
    second = np.array([explore(zero, 1.0) for _ in range(5)])

    def ou_path(draws):
        x, path = np.array(noise.mu), []
        for d in draws:
            x = x + noise.theta * (np.array(noise.mu) - x) + noise.sigma * d
            path.append(x)
        return np.array(path)

    np.testing.assert_allclose(first, ou_path(xi[:5]), atol=1e-12)
    np.testing.assert_allclose(second, ou_path(xi[5:]), atol=1e-12)  # restarted from mu, not from first[-1]
    # a = mu(s) + eps x: the OU mean adds a bias, it does not pull towards mu_OU
    assert np.allclose(
        ddpg.Exploration(ddpg.NoiseConfig(mode="ou", sigma=0.0), np.random.default_rng(0))(
            np.array([0.9, 0.1]), 0.5
        ),
        [0.9 + 0.25, 0.1],
    )


def test_epsilon_schedules_c5():
    noise = ddpg.NoiseConfig()
    assert ddpg.epsilon_at(noise, episode=0, step=123) == 1.0
    assert ddpg.epsilon_at(noise, episode=100, step=0) == pytest.approx(0.995**100)
    assert ddpg.epsilon_at(noise, episode=2000, step=0) == pytest.approx(0.995**2000) and 0.995**2000 < 1e-4
    floor = ddpg.NoiseConfig(eps_min=0.1)
    assert ddpg.epsilon_at(floor, episode=2000, step=0) == 0.1
    linear = ddpg.NoiseConfig(eps_schedule="linear_step", eps_explore_steps=1000)
    assert [ddpg.epsilon_at(linear, episode=7, step=t) for t in (0, 250, 1000, 5000)] == [1.0, 0.75, 0.0, 0.0]


# --- the update -------------------------------------------------------------------------------------


def random_batch(n: int = 16, seed: int = 0):
    g = torch.Generator().manual_seed(seed)
    obs = torch.rand(n, N_LASER + 2, generator=g)
    actions = torch.rand(n, 2, generator=g) * torch.tensor([1.0, 2.0]) - torch.tensor([0.0, 1.0])
    rewards, next_obs = torch.randn(n, generator=g), torch.rand(n, N_LASER + 2, generator=g)
    return obs, actions, rewards, next_obs, torch.rand(n, generator=g) < 0.5


def soft_tensors(module):
    return [t.detach().clone() for t in ddpg._soft_pairs(module, module)[0]]


def test_update_soft_updates_parameters_and_bn_buffers_by_tau():
    tau = 0.01
    agent = ddpg.DDPGAgent(ddpg.DDPGConfig(net=SMALL, tau=tau))
    for seed in range(3):  # make online and target differ (parameters and BN statistics)
        agent.update(*random_batch(seed=seed))
    pairs = ((agent.target_actor, agent.actor), (agent.target_critic, agent.critic))
    for target, _ in pairs:
        n_bn = sum(name.endswith(("running_mean", "running_var")) for name, _ in target.named_buffers())
        assert n_bn == 2 * sum(isinstance(m, torch.nn.BatchNorm1d) for m in target.modules()) > 0
    before = [soft_tensors(target) for target, _ in pairs]
    agent.update(*random_batch(seed=9))
    for (target, online), old_tensors in zip(pairs, before):
        after, source = soft_tensors(target), soft_tensors(online)
        assert len(after) == len(old_tensors) == len(source)
        moved = []
        for old, new, src in zip(old_tensors, after, source):
            torch.testing.assert_close(new, old + tau * (src - old), rtol=0, atol=2e-7)
            moved.append(bool((new - old).abs().max() > 1e-6))
        n_params = len(list(target.parameters()))
        assert all(moved[n_params:])  # every BN running mean and variance moved
        assert np.mean(moved[:n_params]) > 0.6  # (biases feeding a BN get no gradient and stay put)
    # the stand-alone helper does the same
    a, b = ddpg.Actor(SMALL), ddpg.Actor(SMALL)
    old = soft_tensors(a)
    ddpg.soft_update(a, b, 0.25)
    for o, n, s in zip(old, soft_tensors(a), soft_tensors(b)):
        torch.testing.assert_close(n, o + 0.25 * (s - o), rtol=0, atol=1e-6)


def test_bn_modes_and_frozen_actor_statistics_a14():
    agent = ddpg.DDPGAgent(ddpg.DDPGConfig(net=SMALL))
    frozen = ddpg.DDPGAgent(ddpg.DDPGConfig(net=SMALL, actor_bn_frozen_stats=True))
    for a in (agent, frozen):
        a.update(*random_batch())
        assert not any(
            m.training for net in (a.actor, a.critic, a.target_actor, a.target_critic) for m in net.modules()
        )  # everything is back in eval mode
        assert not torch.all(a.critic.merge[1].running_mean == 0)
    assert not torch.all(agent.actor.merge[1].running_mean == 0)
    assert torch.all(frozen.actor.merge[1].running_mean == 0) and torch.all(
        frozen.actor.merge[1].running_var == 1
    )


def test_terminal_mask_a11():
    agent = ddpg.DDPGAgent(ddpg.DDPGConfig(net=SMALL, gamma=0.9))
    agent.update(*random_batch())
    next_obs = torch.rand(2, N_LASER + 2)
    rewards = torch.tensor([1.5, -0.5])
    y = agent.targets(rewards, next_obs, torch.tensor([True, False]))
    assert y[0].item() == 1.5  # a goal or a collision: the target is the reward alone
    with torch.no_grad():
        bootstrap = agent.target_critic.q(next_obs, agent.target_actor.act(next_obs))[1, 0]
    assert y[1].item() == pytest.approx(-0.5 + 0.9 * bootstrap.item(), abs=1e-6)
    assert abs(bootstrap.item()) > 1e-6


def test_td3_targets_are_the_smaller_critic_at_a_smoothed_clipped_action():
    agent = ddpg.DDPGAgent(ddpg.DDPGConfig(net=SMALL, gamma=0.9, td3=True))
    assert len(agent.critics) == len(agent.target_critics) == 2
    next_obs, rewards = torch.rand(64, N_LASER + 2), torch.randn(64)
    terminal = torch.zeros(64, dtype=torch.bool)
    state = torch.get_rng_state()
    y = agent.targets(rewards, next_obs, terminal)
    torch.set_rng_state(state)  # the same smoothing noise again, by hand
    with torch.no_grad():
        action = agent.target_actor.act(next_obs)
        action = action + (torch.randn_like(action) * 0.2).clamp(-0.5, 0.5)
        action = torch.stack([action[:, 0].clamp(0.0, 1.0), action[:, 1].clamp(-1.0, 1.0)], dim=1)
        q1, q2 = (critic.q(next_obs, action)[:, 0] for critic in agent.target_critics)
    torch.testing.assert_close(y, rewards + 0.9 * torch.minimum(q1, q2))
    assert not torch.equal(q1, q2)  # two critics with their own weights
    unsmoothed = ddpg.DDPGAgent(ddpg.DDPGConfig(net=SMALL, td3=True, target_noise=0.0))
    with torch.no_grad():
        a = unsmoothed.target_actor.act(next_obs)
        q = torch.minimum(*(c.q(next_obs, a)[:, 0] for c in unsmoothed.target_critics))
    torch.testing.assert_close(unsmoothed.targets(rewards, next_obs, terminal), rewards + 0.99 * q)


def test_td3_delays_the_actor_and_the_targets():
    agent = ddpg.DDPGAgent(ddpg.DDPGConfig(net=SMALL, td3=True, policy_delay=2))
    moved = []
    for seed in range(4):
        actor, target, critic = (soft_tensors(m) for m in (agent.actor, agent.target_critic, agent.critic))
        agent.update(*random_batch(seed=seed))
        changed = [
            any(not torch.equal(a, b) for a, b in zip(old, soft_tensors(m)))
            for old, m in ((actor, agent.actor), (target, agent.target_critic), (critic, agent.critic))
        ]
        moved.append(changed)
    assert moved == [[True, True, True], [False, False, True], [True, True, True], [False, False, True]]


def test_uniform_warmup_draws_actions_from_the_box_until_the_warmup_is_stored(monkeypatch):
    stored: list[np.ndarray] = []

    class Recording(ReplayBuffer):
        def add(self, obs, action, reward, next_obs, terminal):
            stored.append(action.copy())
            return super().add(obs, action, reward, next_obs, terminal)

    monkeypatch.setattr(ddpg, "ReplayBuffer", Recording)
    noise = ddpg.NoiseConfig(mode="gaussian", sigma=0.0)  # after the warm-up: exactly mu(s)
    ddpg.train(
        ShortEnv(), small_config(total_steps=500, warmup=400, warmup_actions="uniform", noise=noise), seed=3
    )
    warm, after = np.array(stored[:400]), np.array(stored[400:])
    assert warm[:, 0].min() < 0.05 and warm[:, 0].max() > 0.95  # spread over the whole box
    assert warm[:, 1].min() < -0.9 and warm[:, 1].max() > 0.9
    assert after[:, 0].std() < 0.5 * warm[:, 0].std()  # then the actor's own actions


@pytest.mark.parametrize("norm", ["none", "bn"])
def test_mlp_topology_feeds_the_whole_state_to_plain_layers(norm):
    net = ddpg.NetConfig(topology="mlp", width=32, mlp_layers=3, n_laser=N_LASER, norm=norm)
    actor, critic = ddpg.Actor(net).eval(), ddpg.Critic(net).eval()
    linear = [m for m in actor.modules() if isinstance(m, torch.nn.Linear)]
    assert [(m.in_features, m.out_features) for m in linear] == [
        (4, 32),
        (32, 32),
        (32, 32),
        (32, 1),
        (32, 1),
    ]
    assert critic.merge[0].in_features == N_LASER + 2 + 2
    obs = torch.rand(5, N_LASER + 2)
    action = actor.act(obs)
    assert action.shape == (5, 2) and bool((action[:, 0] > 0).all() and (action[:, 0] < 1).all())
    assert critic.q(obs, action).shape == (5, 1)


def test_td3_learns_a_closed_form_optimum():
    # the same one-step problem as below, learnt by the recipe of the working agent (issue 19): plain
    # networks, TD3's fixes, a uniform warm-up and Gaussian noise that does not decay
    net = ddpg.NetConfig(topology="mlp", width=64, norm="none", n_laser=N_LASER)
    noise = ddpg.NoiseConfig(mode="gaussian", sigma=0.2, eps_decay=1.0)
    result = ddpg.train(
        TargetEnv(), closed_form_config(net, noise, td3=True, warmup_actions="uniform"), seed=0
    )
    rmse, _ = closed_form_errors(result)
    assert np.all(rmse < 0.1), rmse


def test_train_stores_terminated_not_truncated(monkeypatch):
    stored: list[bool] = []

    class Recording(ReplayBuffer):
        def add(self, obs, action, reward, next_obs, terminal):
            stored.append(bool(terminal))
            assert action.dtype == np.float32 and np.all(action >= BOX.low) and np.all(action <= BOX.high)
            return super().add(obs, action, reward, next_obs, terminal)

    monkeypatch.setattr(ddpg, "ReplayBuffer", Recording)
    env = ShortEnv()
    result = ddpg.train(env, small_config(total_steps=60, warmup=20), seed=1)
    assert stored == [t for t, _ in env.flags]
    assert any(tr for _, tr in env.flags) and any(t for t, _ in env.flags)
    ep = result.episodes
    assert set(ep["outcome"]) == {"goal", "timeout"}
    assert np.all(ep["start_distance"] == 5.0) and np.all(ep["path_length"] == 0.5 * ep["steps"])
    assert np.all(ep["steps"] <= 4) and ep["global_step"][-1] <= 60
    assert np.isnan(ep["critic_loss"][0]) and np.isfinite(ep["critic_loss"][-1])


# --- training ---------------------------------------------------------------------------------------


def test_same_seed_same_run_bit_for_bit():
    runs = [ddpg.train(ShortEnv(), small_config(), seed=s, eval_env=ShortEnv()) for s in (7, 7, 8)]
    a, b, c = runs
    assert a.episodes.keys() == b.episodes.keys()
    for key in a.episodes:
        if key != "wall_time_s":
            np.testing.assert_array_equal(a.episodes[key], b.episodes[key], err_msg=key)
    for key in a.evaluations:
        np.testing.assert_array_equal(a.evaluations[key], b.evaluations[key])
    assert all(np.array_equal(a.actor_state[k], b.actor_state[k]) for k in a.actor_state)
    assert not all(np.array_equal(a.actor_state[k], c.actor_state[k]) for k in a.actor_state)
    assert list(a.evaluations["step"]) == [0, 100, 200, 300]
    assert a.n_updates == 300 - 50 + 1
    np.testing.assert_allclose(a.episodes["epsilon"], 0.995 ** a.episodes["episode"])
    # plain, picklable data; the policy is the eval-mode actor
    restored = pickle.loads(pickle.dumps(a))
    obs = np.random.default_rng(0).uniform(-1, 1, (5, N_LASER + 2)).astype(np.float32)
    actions = restored.policy()(obs)
    assert actions.shape == (5, 2) and actions.dtype == np.float32
    with torch.no_grad():
        np.testing.assert_array_equal(actions, a.actor().act(torch.from_numpy(obs)).numpy())
    assert not a.actor().training


def closed_form_config(net: ddpg.NetConfig, noise: ddpg.NoiseConfig, **changes) -> ddpg.DDPGConfig:
    """2,000 steps of the one-step problem of :class:`TargetEnv`, with fast learners."""
    settings = dict(actor_lr=1e-3, critic_lr=1e-3, tau=0.01, warmup=200, total_steps=2000, batch_size=64)
    return ddpg.DDPGConfig(net=net, noise=noise, eval_every=2000, eval_episodes=20, **(settings | changes))


def closed_form_errors(result: ddpg.DDPGResult) -> tuple[np.ndarray, np.ndarray]:
    """Per-action RMSE of the trained policy against the optimum on 2,000 fixed states, and that of
    the best constant policy."""
    rng = np.random.default_rng(123)
    states = np.concatenate([rng.uniform(0, 1, (2000, N_LASER + 1)), rng.uniform(-1, 1, (2000, 1))], axis=1)
    states = states.astype(np.float32)
    optimum = TargetEnv.optimum(states)
    rmse = np.sqrt(((result.policy()(states) - optimum) ** 2).mean(axis=0))
    return rmse, np.sqrt(((optimum - optimum.mean(axis=0)) ** 2).mean(axis=0))


def test_ddpg_learns_a_closed_form_optimum():
    # Gaussian noise with a floor keeps exploring around mu(s), where the actor needs dQ/da (over
    # seeds 0-7 this budget gave per-action RMSEs of at most 0.04 for v and 0.08 for omega)
    net = ddpg.NetConfig(width=64, branch_width=16, laser_blocks=1, n_laser=N_LASER)
    noise = ddpg.NoiseConfig(mode="gaussian", eps_decay=0.996, eps_min=0.3)
    result = ddpg.train(TargetEnv(), closed_form_config(net, noise), seed=0, eval_env=TargetEnv())
    rmse, best_constant = closed_form_errors(result)
    tolerance = 0.1
    assert np.all(best_constant > 1.5 * tolerance)  # the test can fail: no constant policy passes
    assert np.all(rmse < tolerance), rmse
    assert result.evaluations["mean_return"][-1] > result.evaluations["mean_return"][0]
    noise = result.episodes["mean_abs_noise"]
    assert noise[-100:].mean() < 0.5 * noise[:100].mean()


# --- replay and the SB3 reference line --------------------------------------------------------------


def test_replay_buffer_stores_continuous_actions():
    buffer = ReplayBuffer(3, 4, rng=np.random.default_rng(0), replacement="fifo", action_dim=2)
    for i in range(4):
        buffer.add(np.full(4, i), np.array([0.1 * i, -0.1 * i]), float(i), np.full(4, i + 1), i == 3)
    contents = buffer.contents()
    assert contents.actions.dtype == np.float32 and contents.actions.shape == (3, 2)
    np.testing.assert_allclose(contents.actions[0], [0.3, -0.3])  # FIFO: slot 0 was overwritten by the 4th
    assert buffer.sample(5).actions.shape == (5, 2)
    with pytest.raises(ValueError, match=r"action must have shape \(2,\)"):
        buffer.add(np.zeros(4), 1, 0.0, np.zeros(4), False)
    with pytest.raises(ValueError, match="action_dim"):
        ReplayBuffer(3, 4, rng=np.random.default_rng(0), action_dim=0)
    assert ReplayBuffer(3, 4, rng=np.random.default_rng(0)).contents().actions.dtype == np.int64


@pytest.mark.parametrize("algo", ["ddpg", "td3"])
def test_sb3_reference_smoke(algo):
    result = train_sb3(
        TargetEnv(), algo=algo, total_steps=150, width=16, seed=0, learning_starts=50, batch_size=16
    )
    assert len(result.episodes["return"]) == 150 and set(result.episodes["outcome"]) == {"terminated"}
    assert result.episodes["global_step"][-1] == 150
    obs = np.random.default_rng(1).uniform(-1, 1, (6, N_LASER + 2)).astype(np.float32)
    actions = pickle.loads(pickle.dumps(result)).policy()(obs)
    assert actions.shape == (6, 2) and np.all(actions >= BOX.low) and np.all(actions <= BOX.high)
    np.testing.assert_array_equal(actions, result.policy()(obs))


def test_sb3_takes_several_gradient_steps_per_env_step_and_refuses_none():
    # one SB3 update per gradient step: the logged count follows gradient_steps, the env steps stay the same
    result = train_sb3(
        TargetEnv(),
        algo="td3",
        total_steps=120,
        width=16,
        seed=0,
        learning_starts=50,
        batch_size=16,
        gradient_steps=2,
    )
    assert result.episodes["global_step"][-1] == 120
    with pytest.raises(ValueError, match="gradient_steps must be an integer >= 1"):
        train_sb3(TargetEnv(), algo="td3", total_steps=10, width=16, seed=0, gradient_steps=0)
