"""DQN (thesis 002, sec. 2.5.1, Algorithms 5 and 6) and its replay buffer, against exact answers.

The learning tests use a corridor MDP whose ``Q*`` comes from value iteration: DT-DQN (SGD, no target
network) and DQN-tgt (Adam, target network) must both recover it on every non-terminal pair.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from thesis_lib.rl import dqn, tabular
from thesis_lib.rl.replay import ReplayBuffer

GAMMA = 0.9
TIME_LIMIT = 4  # shorter than the corridor's longest optimal path: many episodes end truncated


def corridor_mdp() -> tabular.FiniteMDP:
    """States 0..5: 0 a pit and 5 a goal (both terminal), 1..4 a corridor; actions 0 left, 1 right.

    Stepping from 1 into the pit pays -1, from 4 onto the goal +1, every other move 0. So
    ``Q*(s, right) = gamma^(4 - s)``, ``Q*(1, left) = -1``, ``Q*(s, left) = gamma^(6 - s)`` for s >= 2.
    """
    n_states = 6
    P = np.zeros((n_states, 2, n_states))
    R = np.zeros((n_states, 2))
    terminal = np.zeros(n_states, dtype=bool)
    terminal[[0, 5]] = True
    P[terminal, :, :] = np.eye(n_states)[terminal][:, None, :]
    for s in range(1, 5):
        P[s, 0, s - 1] = P[s, 1, s + 1] = 1.0
    R[1, 0], R[4, 1] = -1.0, 1.0
    return tabular.FiniteMDP(P=P, R=R, gamma=GAMMA, terminal=terminal)


class FiniteMDPEnv(gym.Env):
    """A :class:`tabular.FiniteMDP` as a gymnasium env with one-hot observations; entering a terminal
    state terminates the episode. Episodes start from ``mdp.mu``."""

    def __init__(self, mdp: tabular.FiniteMDP) -> None:
        self.mdp = mdp
        self.observation_space = gym.spaces.Box(0.0, 1.0, (mdp.n_states,), np.float32)
        self.action_space = gym.spaces.Discrete(mdp.n_actions)
        self.state = 0

    def _obs(self) -> np.ndarray:
        return np.eye(self.mdp.n_states, dtype=np.float32)[self.state]

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.state = int(self.np_random.choice(self.mdp.n_states, p=self.mdp.mu))
        return self._obs(), {}

    def step(self, action):
        reward = float(self.mdp.R[self.state, action])
        self.state = self.mdp.sample_next_state(self.state, int(action), self.np_random)
        return self._obs(), reward, bool(self.mdp.terminal[self.state]), False, {}


class TruncationAsTermination(gym.Wrapper):
    """The bug of spec §6 item 13: a time-limit truncation reported as a termination."""

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated or truncated, truncated, info


def corridor_env() -> gym.Env:
    return gym.wrappers.TimeLimit(FiniteMDPEnv(corridor_mdp()), max_episode_steps=TIME_LIMIT)


def q_star() -> np.ndarray:
    mdp = corridor_mdp()
    return tabular.action_values(mdp, tabular.value_iteration(mdp, tol=1e-12).values)


NON_TERMINAL = ~corridor_mdp().terminal
ALL_OBS = np.eye(6, dtype=np.float32)
# a short run: 2,000 steps, learning from step 200, epsilon 1 for 500 steps then decaying to 0.05
SHORT = dict(total_steps=2_000, experience_size=2_000, start_learn_threshold=200, burnin=500, gamma=GAMMA)
# the spec's learning rates are tuned for DeepTraffic's 200k steps; these reach Q* in 2k steps
DT_DQN_SHORT = dqn.DQNConfig(**SHORT, learning_rate=0.03)  # SGD, L2 0.01, MSE, no target network
DQN_TGT_SHORT = dqn.DQNConfig.dqn_tgt("hard", **SHORT, learning_rate=1e-3, sync_every=100)  # Adam, Huber
TOL = 0.01


def learned_q(result: dqn.DQNResult) -> np.ndarray:
    with torch.no_grad():
        return result.network(torch.from_numpy(ALL_OBS)).numpy()


def test_the_corridor_q_star_is_the_hand_solution():
    expected = np.array(
        [[0, 0], [-1, GAMMA**3], [GAMMA**4, GAMMA**2], [GAMMA**3, GAMMA], [GAMMA**2, 1], [0, 0]]
    )
    assert np.allclose(q_star(), expected, atol=1e-10)


@pytest.mark.parametrize("config", [DT_DQN_SHORT, DQN_TGT_SHORT], ids=["DT-DQN", "DQN-tgt"])
def test_dqn_learns_q_star_and_the_optimal_policy(config):
    # Time-limit truncations keep their bootstrap, so the target is the Q* of the MDP without the limit.
    result = dqn.train_dqn(corridor_env(), config, seed=0)
    error = np.abs(learned_q(result) - q_star())[NON_TERMINAL]
    assert error.max() <= TOL, error
    actions = dqn.greedy_policy(result.network)(ALL_OBS)
    assert np.array_equal(actions[NON_TERMINAL], np.ones(4, dtype=int))  # always right
    assert len(result.losses) == SHORT["total_steps"] - SHORT["start_learn_threshold"] + 1
    assert result.episode_lengths.max() == TIME_LIMIT and result.episode_lengths.sum() <= SHORT["total_steps"]


def test_zeroing_the_bootstrap_on_truncation_would_miss_q_star():
    # The learning test above can tell the two conventions apart.
    result = dqn.train_dqn(TruncationAsTermination(corridor_env()), DT_DQN_SHORT, seed=0)
    assert np.abs(learned_q(result) - q_star())[NON_TERMINAL].max() > 0.1


def test_td_targets_zero_the_bootstrap_only_on_termination():
    rewards = torch.tensor([1.0, 2.0, 3.0, 4.0])
    next_q = torch.tensor([[0.0, 5.0], [1.0, -1.0], [2.0, 2.0], [7.0, 3.0]])
    terminal = torch.tensor([False, True, False, True])  # row 2 is, say, truncated: it bootstraps
    targets = dqn.td_targets(rewards, next_q, terminal, 0.5)
    assert torch.equal(targets, torch.tensor([1.0 + 0.5 * 5.0, 2.0, 3.0 + 0.5 * 2.0, 4.0]))
    with pytest.raises(ValueError, match="bool"):
        dqn.td_targets(rewards, next_q, terminal.float(), 0.5)
    with pytest.raises(ValueError, match="next_q"):
        dqn.td_targets(rewards, next_q[:3], terminal, 0.5)


@pytest.mark.parametrize("target_network", [None, "soft"])
def test_the_same_seed_gives_identical_weights(target_network):
    config = dqn.DQNConfig(
        **{**SHORT, "total_steps": 500, "start_learn_threshold": 100, "burnin": 100},
        target_network=target_network,
    )
    first, second = (dqn.train_dqn(corridor_env(), config, seed=3) for _ in range(2))
    other = dqn.train_dqn(corridor_env(), config, seed=4)
    for name, value in first.network.state_dict().items():
        assert torch.equal(value, second.network.state_dict()[name])
    assert np.array_equal(first.losses, second.losses)
    assert np.array_equal(first.episode_returns, second.episode_returns)
    assert not torch.equal(first.network.layers.fc1.weight, other.network.layers.fc1.weight)


def test_algorithm_5_steps_on_every_transition():
    config = dqn.DQNConfig(**{**SHORT, "total_steps": 300, "burnin": 50}, replay=False)
    result = dqn.train_dqn(corridor_env(), config, seed=0)
    assert np.array_equal(result.loss_steps, np.arange(300))
    assert np.all(np.isfinite(result.losses))


def test_evaluations_at_the_start_every_eval_every_steps_and_at_the_end():
    config = dqn.DQNConfig(**{**SHORT, "total_steps": 250, "start_learn_threshold": 50, "burnin": 50})
    seen = []

    def eval_fn(policy):
        actions = policy(ALL_OBS)
        assert actions.shape == (6,) and actions.dtype == np.int64
        seen.append(actions)
        return float(actions.mean())

    result = dqn.train_dqn(corridor_env(), config, seed=0, eval_fn=eval_fn, eval_every=100)
    assert [step for step, _ in result.eval_curve] == [0, 100, 200, 250]
    assert [value for _, value in result.eval_curve] == [float(a.mean()) for a in seen]
    on_the_dot = dqn.train_dqn(corridor_env(), config, seed=0, eval_fn=eval_fn, eval_every=125)
    assert [step for step, _ in on_the_dot.eval_curve] == [0, 125, 250]
    with pytest.raises(ValueError, match="eval_every"):
        dqn.train_dqn(corridor_env(), config, seed=0, eval_every=10)


def test_train_dqn_rejects_bad_input():
    config = dqn.DQNConfig(**{**SHORT, "total_steps": 10, "start_learn_threshold": 5, "burnin": 5})
    continuous = FiniteMDPEnv(corridor_mdp())
    continuous.action_space = gym.spaces.Box(-1.0, 1.0, (1,))
    with pytest.raises(ValueError, match="Discrete"):
        dqn.train_dqn(continuous, config, seed=0)
    with pytest.raises(ValueError, match="seed"):
        dqn.train_dqn(corridor_env(), config, seed=None)


# --- the epsilon schedule, the network, the policy ---------------------------------------------------


def test_epsilon_schedule_values():
    schedule = dict(burnin=100, total_steps=1_100, epsilon_min=0.05)
    ages = [0, 100, 101, 600, 1_000, 1_050, 1_100, 10_000]
    expected = [1.0, 1.0, 0.999, 0.5, 0.1, 0.05, 0.05, 0.05]
    assert np.allclose([dqn.epsilon_schedule(age, **schedule) for age in ages], expected)
    with pytest.raises(ValueError, match="burnin"):
        dqn.epsilon_schedule(0, burnin=5, total_steps=5, epsilon_min=0.05)
    with pytest.raises(ValueError, match="age"):
        dqn.epsilon_schedule(-1, **schedule)


def test_layer_table_of_the_default_network_is_the_fig_5_3_reconstruction():
    network = dqn.QNetwork(125, 5, dqn.DT_DQN.hidden)
    rows = dqn.layer_table(network)
    assert [(r["name"], r["kind"], r["in_features"], r["out_features"], r["activation"]) for r in rows] == [
        ("fc1", "fc", 125, 100, "relu"),
        ("fc2", "fc", 100, 100, "relu"),
        ("out", "fc", 100, 5, "linear"),
    ]
    assert [r["n_params"] for r in rows] == [125 * 100 + 100, 100 * 100 + 100, 100 * 5 + 5]
    assert sum(r["n_params"] for r in rows) == sum(p.numel() for p in network.parameters()) == 23_205
    assert [r["out_features"] for r in dqn.layer_table(dqn.QNetwork(3, 2, ()))] == [2]


def test_convnetjs_initialisation():
    torch.manual_seed(0)
    network = dqn.QNetwork(400, 5, (300,), init="convnetjs")
    assert torch.all(network.layers.fc1.bias == 0.1) and torch.all(network.layers.out.bias == 0.0)
    assert abs(network.layers.fc1.weight.std().item() - 400**-0.5) < 0.002
    with pytest.raises(ValueError, match="init"):
        dqn.QNetwork(4, 2, init="xavier")


def test_greedy_policy_breaks_ties_toward_the_lowest_action_and_explores_with_epsilon():
    network = dqn.QNetwork(3, 4, ())
    with torch.no_grad():
        network.layers.out.weight.zero_()
        network.layers.out.bias.copy_(torch.tensor([1.0, 3.0, 3.0, 2.0]))
    obs = np.random.default_rng(0).random((50, 3))
    assert np.array_equal(dqn.greedy_policy(network)(obs), np.ones(50, dtype=int))
    explored = dqn.greedy_policy(network, epsilon=1.0, rng=np.random.default_rng(0))(np.zeros((4_000, 3)))
    assert np.allclose(np.bincount(explored, minlength=4) / 4_000, 0.25, atol=0.03)
    with pytest.raises(ValueError, match="rng"):
        dqn.greedy_policy(network, epsilon=0.1)
    with pytest.raises(ValueError, match="batch"):
        dqn.greedy_policy(network)(np.zeros(3))


# --- configuration ----------------------------------------------------------------------------------


def test_defaults_are_dt_dqn_and_the_preset_is_dqn_tgt():
    c = dqn.DT_DQN
    assert (c.hidden, c.gamma, c.total_steps, c.experience_size, c.start_learn_threshold, c.burnin) == (
        (100, 100),
        0.9,
        200_000,
        100_000,
        1_000,
        5_000,
    )
    assert (
        c.epsilon_min,
        c.epsilon_test,
        c.batch_size,
        c.optimizer,
        c.learning_rate,
        c.momentum,
        c.weight_decay,
        c.loss,
        c.target_network,
        c.replay,
        c.replacement,
    ) == (0.05, 0.0, 64, "sgd", 0.001, 0.0, 0.01, "mse", None, True, "random")
    t = dqn.DQN_TGT
    assert (t.optimizer, t.learning_rate, t.weight_decay, t.loss, t.target_network, t.sync_every) == (
        "adam",
        1e-4,
        0.0,
        "huber",
        "hard",
        1000,
    )
    soft = dqn.DQNConfig.dqn_tgt("soft", gamma=0.8)
    assert (soft.target_network, soft.tau, soft.gamma) == ("soft", 0.005, 0.8)


@pytest.mark.parametrize(
    "changes, field",
    [
        (dict(optimizer="rmsprop"), "optimizer"),
        (dict(loss="l1"), "loss"),
        (dict(target_network="both"), "target_network"),
        (dict(replacement="lifo"), "replacement"),
        (dict(init="xavier"), "init"),
        (dict(burnin=200_000), "burnin"),
        (dict(start_learn_threshold=200_000), "start_learn_threshold"),
        (dict(gamma=1.5), "gamma"),
        (dict(hidden=(100, 0)), "hidden"),
        (dict(batch_size=0), "batch_size"),
        (dict(tau=0.0), "tau"),
        (dict(epsilon_min=-0.1), "epsilon_min"),
        (dict(learning_rate=0.0), "learning_rate"),
        (dict(momentum=1.0), "momentum"),
        (dict(replay="yes"), "replay"),
        (dict(total_steps=1.5), "total_steps"),
    ],
)
def test_config_validation_names_the_field(changes, field):
    with pytest.raises(ValueError, match=rf"^{field}\b.* (must be|is not allowed)"):
        dqn.DQNConfig(**changes)


def test_config_validation_lists_the_allowed_values():
    with pytest.raises(ValueError, match=r"one of 'sgd', 'adam'"):
        dqn.DQNConfig(optimizer="rmsprop")
    with pytest.raises(ValueError, match="'hard' or 'soft'"):
        dqn.DQNConfig.dqn_tgt(None)


# --- the replay buffer ------------------------------------------------------------------------------


def fill(buffer: ReplayBuffer, values) -> list[int]:
    """Add one transition per value ``v``: s = (v, v), a = v % 3, r = v, s' = (v + 1, v + 1)."""
    return [buffer.add(np.full(2, v), v % 3, float(v), np.full(2, v + 1), v % 2 == 0) for v in values]


def test_random_replacement_keeps_the_capacity_and_overwrites_uniform_slots():
    buffer = ReplayBuffer(5, 2, rng=np.random.default_rng(7), replacement="random")
    assert fill(buffer, range(5)) == [0, 1, 2, 3, 4]
    slots = fill(buffer, range(5, 505))
    assert len(buffer) == 5 and buffer.n_added == 505
    # the slots are the generator's uniform draws, the ConvNetJS rule (replay draws nothing else here)
    assert slots == [int(s) for s in np.random.default_rng(7).integers(5, size=500)]
    assert np.all(np.bincount(slots, minlength=5) > 70)
    expected = np.arange(5)
    for value, slot in zip(range(5, 505), slots):
        expected[slot] = value
    stored = buffer.contents()
    assert np.array_equal(stored.rewards, expected) and np.array_equal(stored.obs[:, 0], expected)
    assert np.array_equal(stored.next_obs[:, 1], expected + 1) and np.array_equal(
        stored.actions, expected % 3
    )
    assert np.array_equal(stored.terminal, expected % 2 == 0)


def test_fifo_replacement_overwrites_the_oldest():
    buffer = ReplayBuffer(3, 2, rng=np.random.default_rng(0), replacement="fifo")
    assert fill(buffer, range(7)) == [0, 1, 2, 0, 1, 2, 0]
    assert len(buffer) == 3
    assert np.array_equal(buffer.contents().rewards, [6.0, 4.0, 5.0])


def test_sampling_is_uniform_with_replacement():
    buffer = ReplayBuffer(10, 2, rng=np.random.default_rng(0))
    fill(buffer, range(3))
    batch = buffer.sample(3_000)
    assert len(batch) == 3_000 and batch.obs.shape == (3_000, 2) and batch.obs.dtype == np.float32
    assert batch.actions.dtype == np.int64 and batch.terminal.dtype == bool
    assert np.allclose(np.bincount(batch.rewards.astype(int)) / 3_000, 1 / 3, atol=0.03)
    assert np.array_equal(batch.next_obs[:, 0], batch.obs[:, 0] + 1)  # rows stay whole transitions


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(capacity=0, obs_dim=2), "capacity"),
        (dict(capacity=3, obs_dim=0), "obs_dim"),
        (dict(capacity=3, obs_dim=2, replacement="lifo"), "replacement"),
    ],
)
def test_replay_buffer_rejects_bad_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        ReplayBuffer(**kwargs, rng=np.random.default_rng(0))


def test_replay_buffer_rejects_bad_transitions_and_empty_sampling():
    buffer = ReplayBuffer(3, 2, rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="empty"):
        buffer.sample(1)
    with pytest.raises(ValueError, match="shape"):
        buffer.add(np.zeros(3), 0, 0.0, np.zeros(2), False)
    fill(buffer, range(1))
    with pytest.raises(ValueError, match="n must"):
        buffer.sample(0)
