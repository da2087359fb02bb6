"""Several seeds of one DDPG run trained as one batched model: the runs of ``ddpg.train``, faster.

A claim about what DDPG can do needs several seeds, and a 2-core machine trains one seed at a time per
core. The networks of the working agent are small (two hidden layers), so one update of one seed is a
handful of small matrix products, dominated by the cost of launching them. Here ``S`` seeds share every
launch: the seeds' weights are stacked along a leading dimension and each layer is one batched matrix
product (``torch.baddbmm``) over ``(S, batch, features)``; the seeds' envs step in lockstep and one
batched actor call acts for all of them. Each seed keeps its own everything else:

- its initial weights, drawn exactly as :func:`~thesis_lib.navigation.ddpg.train` draws them (the
  same :class:`~thesis_lib.navigation.ddpg.DDPGAgent` construction after ``seed_everything(seed)``);
- its exploration noise, replay buffer and env, with the same independent streams;
- its target-policy smoothing noise (TD3), from a generator that continues torch's global stream
  where that seed's construction left it, as in a separate run;
- its optimiser state: Adam is elementwise, so one Adam over stacked tensors is ``S`` Adams, and the
  gradient of the summed losses with respect to a seed's weights is that seed's gradient alone.

What differs is floating-point rounding: a batched matrix product may sum in another order than the
separate one, so the runs agree with separate runs to rounding at first and, as any chaotic process
does, drift apart over a long run (the tests compare a short one, with the tolerance that implies).

Only ``topology="mlp"`` networks without normalisation are supported: batch normalisation couples the
samples of a batch and the thesis's branched networks are a different launch pattern.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import gymnasium as gym
import numpy as np
import torch
from torch import nn

from thesis_lib.core.config import is_int
from thesis_lib.core.progress import progress
from thesis_lib.core.seeding import seed_everything
from thesis_lib.navigation.ddpg import (
    ACTION_DIM,
    DDPGAgent,
    DDPGConfig,
    DDPGResult,
    EpisodeLog,
    EvaluationLog,
    Exploration,
    actor_from_state,
    actor_policy,
    check_spaces,
    epsilon_at,
)
from thesis_lib.rl.replay import ReplayBuffer
from thesis_lib.rl.rollout import env_list

_LOW, _HIGH = torch.tensor([0.0, -1.0]), torch.tensor([1.0, 1.0])


class StackedMLP:
    """``S`` MLPs of one shape as stacked leaf tensors: ``weights[k]`` ``(S, in, out)``, ``biases[k]``
    ``(S, 1, out)``; ReLU between layers, none after the last."""

    def __init__(self, layers: list[list[nn.Linear]]) -> None:
        # layers[k][s]: layer k of network s; torch's Linear computes x W^T + b
        self.weights = [torch.stack([l.weight.detach().T for l in layer]).contiguous() for layer in layers]
        self.biases = [torch.stack([l.bias.detach()[None] for l in layer]).contiguous() for layer in layers]
        for t in self.parameters():
            t.requires_grad_(True)

    def parameters(self) -> list[torch.Tensor]:
        return [t for pair in zip(self.weights, self.biases) for t in pair]

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        last = len(self.weights) - 1
        for k, (w, b) in enumerate(zip(self.weights, self.biases)):
            x = torch.baddbmm(b, x, w)
            if k < last:
                x = torch.relu(x)
        return x

    def copy(self) -> StackedMLP:
        """A detached copy that takes no gradient (a target network)."""
        other = object.__new__(StackedMLP)
        other.weights = [w.detach().clone() for w in self.weights]
        other.biases = [b.detach().clone() for b in self.biases]
        return other


def _linears(module: nn.Module) -> list[nn.Linear]:
    return [m for m in module.merge if isinstance(m, nn.Linear)]


def _actor_layers(agent: DDPGAgent) -> list[nn.Linear]:
    """The actor's layers, its two one-unit heads joined into one ``(width, 2)`` layer."""
    head = nn.Linear(agent.config.net.width, ACTION_DIM)
    with torch.no_grad():
        head.weight.copy_(torch.cat([agent.actor.v_head.weight, agent.actor.omega_head.weight]))
        head.bias.copy_(torch.cat([agent.actor.v_head.bias, agent.actor.omega_head.bias]))
    return [*_linears(agent.actor), head]


def _squash(z: torch.Tensor) -> torch.Tensor:
    """The actor's heads: ``v = sigmoid(z_0)`` in (0, 1), ``omega = tanh(z_1)`` in (-1, 1)."""
    return torch.cat([torch.sigmoid(z[..., :1]), torch.tanh(z[..., 1:])], dim=-1)


class BatchedAgent:
    """The actors, critics, targets and optimisers of ``len(seeds)`` runs, built as :func:`train` builds
    each; :meth:`update` is :meth:`DDPGAgent.update` for every seed at once."""

    def __init__(self, config: DDPGConfig, seeds: Sequence[int]) -> None:
        net = config.net
        if net.topology != "mlp" or net.norm != "none":
            raise ValueError(
                'the batched trainer needs topology="mlp" and norm="none" networks; '
                f"got topology={net.topology!r}, norm={net.norm!r}"
            )
        self.config, self.n = config, len(seeds)
        agents, self.generators = [], []
        for seed in seeds:
            seed_everything(int(seed))
            agents.append(DDPGAgent(config))
            generator = torch.Generator()
            generator.set_state(torch.get_rng_state())  # the stream a separate run goes on drawing from
            self.generators.append(generator)
        self.n_critics = len(agents[0].critics)
        self.actor = StackedMLP([list(layer) for layer in zip(*(_actor_layers(a) for a in agents))])
        critic_layers = [
            _linears(a.critics[c]) + [a.critics[c].q_head] for c in range(self.n_critics) for a in agents
        ]
        self.critic = StackedMLP([list(layer) for layer in zip(*critic_layers)])  # index c * S + s
        self.target_actor, self.target_critic = self.actor.copy(), self.critic.copy()
        weights = self.critic.weights
        self.actor_optimizer = torch.optim.Adam(self.actor.parameters(), lr=config.actor_lr, fused=True)
        self.critic_optimizer = torch.optim.Adam(
            [
                dict(params=weights, weight_decay=config.critic_l2),
                dict(params=self.critic.biases, weight_decay=0.0),
            ],
            lr=config.critic_lr,
            fused=True,
        )
        self._critic_steps = 0
        self._q_mu = torch.full((self.n,), float("nan"))

    def act(self, obs: np.ndarray) -> np.ndarray:
        """``mu_s(obs_s)`` for every seed: ``(S, obs_dim)`` -> ``(S, 2)``."""
        with torch.no_grad():
            return _squash(self.actor(torch.from_numpy(obs)[:, None]))[:, 0].numpy()

    def _q(self, critic: StackedMLP, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """``(S, B, .)`` states and actions -> ``(n_critics, S, B)`` values."""
        x = torch.cat([obs, action], dim=-1).repeat(self.n_critics, 1, 1)
        return critic(x)[..., 0].view(self.n_critics, self.n, -1)

    def update(self, obs, actions, rewards, next_obs, terminal) -> tuple[torch.Tensor, torch.Tensor]:
        """One update of every seed on its own minibatch (tensors with a leading seed dimension);
        returns each seed's critic loss and mean ``Q(s, mu(s))``, shapes ``(S,)``."""
        config = self.config
        with torch.no_grad():
            next_action = _squash(self.target_actor(next_obs))
            if config.td3:
                noise = (
                    torch.stack([torch.randn(next_action.shape[1:], generator=g) for g in self.generators])
                    * config.target_noise
                )
                noise = noise.clamp(-config.target_noise_clip, config.target_noise_clip)
                next_action = torch.maximum(torch.minimum(next_action + noise, _HIGH), _LOW)
            next_q = self._q(self.target_critic, next_obs, next_action).min(dim=0).values
            y = torch.where(terminal, rewards, rewards + config.gamma * next_q)
        q = self._q(self.critic, obs, actions)
        losses = ((q - y[None]) ** 2).mean(dim=2).sum(dim=0)  # per seed: the sum of its critics' losses
        self.critic_optimizer.zero_grad(set_to_none=True)
        losses.sum().backward()
        self.critic_optimizer.step()
        self._critic_steps += 1
        if config.td3 and (self._critic_steps - 1) % config.policy_delay:
            return losses.detach(), self._q_mu
        first = [w[: self.n] for w in self.critic.weights], [b[: self.n] for b in self.critic.biases]
        x = torch.cat([obs, _squash(self.actor(obs))], dim=-1)
        for k, (w, b) in enumerate(zip(*first)):  # the first critic, its weights frozen for this step
            x = torch.baddbmm(b.detach(), x, w.detach())
            if k < len(first[0]) - 1:
                x = torch.relu(x)
        q_mu = x[..., 0].mean(dim=1)
        self.actor_optimizer.zero_grad(set_to_none=True)
        (-q_mu.sum()).backward()
        self.actor_optimizer.step()
        with torch.no_grad():
            for target, source in ((self.target_actor, self.actor), (self.target_critic, self.critic)):
                torch._foreach_lerp_(
                    target.parameters(), [p.detach() for p in source.parameters()], config.tau
                )
        self._q_mu = q_mu.detach()
        return losses.detach(), self._q_mu

    def actor_state(self, s: int) -> dict[str, np.ndarray]:
        """Seed ``s``'s actor as the ``state_dict`` of a :class:`~thesis_lib.navigation.ddpg.Actor`."""
        w, b = self.actor.weights, self.actor.biases
        state = {}
        for k in range(len(w) - 1):
            state[f"merge.{3 * k}.weight"] = w[k][s].detach().T.numpy().copy()
            state[f"merge.{3 * k}.bias"] = b[k][s, 0].detach().numpy().copy()
        head_w, head_b = w[-1][s].detach().T.numpy(), b[-1][s, 0].detach().numpy()
        state["v_head.weight"], state["v_head.bias"] = head_w[:1].copy(), head_b[:1].copy()
        state["omega_head.weight"], state["omega_head.bias"] = head_w[1:].copy(), head_b[1:].copy()
        return state


def train_seeds(
    envs: Sequence[gym.Env],
    config: DDPGConfig,
    *,
    seeds: Sequence[int],
    eval_envs: Sequence[gym.Env | Sequence[gym.Env]] | None = None,
    progress_desc: str | None = None,
) -> list[DDPGResult]:
    """Train one run per seed, in lockstep (see the module docstring); ``envs[s]`` is seed ``s``'s
    training env and ``eval_envs[s]`` its evaluation envs (or ``None``). Returns one
    :class:`~thesis_lib.navigation.ddpg.DDPGResult` per seed, as :func:`train` would."""
    if not isinstance(config, DDPGConfig):
        raise ValueError(f"config must be a DDPGConfig, got {type(config).__name__}")
    if not seeds or not all(is_int(s) for s in seeds) or len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds must be distinct ints, at least one, got {seeds!r}")
    envs = list(envs)
    eval_lists = [env_list(e) for e in (eval_envs or [None] * len(seeds))]
    if len(envs) != len(seeds) or len(eval_lists) != len(seeds):
        raise ValueError(
            f"need one env and one eval_envs entry per seed: {len(seeds)} seeds, {len(envs)} envs"
        )
    for env, evals in zip(envs, eval_lists):
        check_spaces(config, env, evals)
    start = time.perf_counter()
    n, obs_dim = len(seeds), config.net.obs_dim
    agent = BatchedAgent(config, seeds)
    explorations, buffers, first_resets = [], [], []
    for seed in seeds:
        noise_seq, replay_seq, env_seq = np.random.SeedSequence(int(seed)).spawn(3)
        explorations.append(Exploration(config.noise, np.random.default_rng(noise_seq)))
        buffers.append(
            ReplayBuffer(
                config.buffer_size,
                obs_dim,
                rng=np.random.default_rng(replay_seq),
                replacement="fifo",
                action_dim=2,
            )
        )
        first_resets.append(int(env_seq.generate_state(1, dtype=np.uint32)[0]))
    low, high = envs[0].action_space.low.astype(np.float32), envs[0].action_space.high.astype(np.float32)
    logs = [EpisodeLog(start) for _ in seeds]
    evaluations = [EvaluationLog(config, e) for e in eval_lists]

    def evaluate_all(step: int) -> None:
        for s, evaluation in enumerate(evaluations):
            if evaluation.envs:
                evaluation.run(step, actor_policy(actor_from_state(config.net, agent.actor_state(s))))

    evaluate_all(0)
    obs = np.zeros((n, obs_dim), dtype=np.float32)
    for s, env in enumerate(envs):
        first, info = env.reset(seed=first_resets[s])
        obs[s] = first
        logs[s].begin(info)
    n_updates = 0
    for step in progress(
        range(config.total_steps), desc=progress_desc or f"DDPG x{n}", total=config.total_steps
    ):
        mu = agent.act(obs)
        next_obs = np.empty_like(obs)
        ended: list[tuple[int, dict, bool]] = []
        for s in range(n):
            epsilon = epsilon_at(config.noise, episode=logs[s].episode, step=step)
            if config.warmup_actions == "uniform" and len(buffers[s]) < config.warmup:
                action = explorations[s].rng.uniform(low, high).astype(np.float32)
            else:
                action = np.clip(explorations[s](mu[s], epsilon), low, high).astype(np.float32)
            o, reward, terminated, truncated, info = envs[s].step(action)
            next_obs[s] = o
            buffers[s].add(obs[s], action, float(reward) * config.reward_scale, next_obs[s], bool(terminated))
            logs[s].step(epsilon, action, mu[s], reward, info)
            if terminated or truncated:
                ended.append((s, info, bool(terminated)))
        warm = len(buffers[0]) >= max(config.warmup, 1)
        if warm and (step + 1) % config.update_every == 0:  # as in train: after the step, before a reset
            for _ in range(config.updates_per_step):
                batches = [buffer.sample(config.batch_size) for buffer in buffers]
                losses, q = agent.update(
                    *(torch.from_numpy(np.stack([getattr(b, key) for b in batches])) for key in _BATCH_KEYS)
                )
                for s in range(n):
                    logs[s].update(losses[s], q[s])
                n_updates += 1
        for s, info, terminated in ended:
            logs[s].end(step + 1, info, terminated)
            explorations[s].reset()
            o, info = envs[s].reset()
            next_obs[s] = o
            logs[s].begin(info)
        obs = next_obs
        if (step + 1) % config.eval_every == 0 and step + 1 < config.total_steps:
            evaluate_all(step + 1)
    evaluate_all(config.total_steps)
    wall = time.perf_counter() - start
    return [
        DDPGResult(
            config=config,
            seed=int(seed),
            episodes=logs[s].arrays(),
            evaluations=evaluations[s].arrays(),
            actor_state=agent.actor_state(s),
            net=config.net,
            n_updates=n_updates,
            wall_time_s=wall,
        )
        for s, seed in enumerate(seeds)
    ]


_BATCH_KEYS = ("obs", "actions", "rewards", "next_obs", "terminal")
