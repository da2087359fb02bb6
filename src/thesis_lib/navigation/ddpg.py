"""Deep deterministic policy gradient (thesis 001, sec. 4.2.2 and Algorithm 1) with the branchy actor
and critic of sec. 5.2.4, in one file that reads top to bottom.

An actor ``mu(s | theta^mu)`` maps the 18-D state (16 laser ranges, the reciprocal target distance
``1/d_t`` and the heading error ``h_t``, sec. 5.2.1) to the action ``[v, omega]``, ``v`` in (0, 1)
from a sigmoid and ``omega`` in (-1, 1) from a tanh. A critic ``Q(s, a | theta^Q)`` scores a state
and an action. After every environment step (Algorithm 1, one update per step) a minibatch of ``N``
stored transitions (eq. 4.3) moves

- the critic towards the targets of the slowly moving target networks ``Q'`` and ``mu'`` (eqs. 4.7
  and 4.10)::

      y_i = r_i + gamma Q'(s_{i+1}, mu'(s_{i+1}))   if s_{i+1} is not terminal,   y_i = r_i otherwise,
      L = (1/N) sum_i (y_i - Q(s_i, a_i))^2;

- the actor along the deterministic policy gradient (eq. 4.9), i.e. it minimises
  ``-(1/N) sum_i Q(s_i, mu(s_i))``;
- the target networks softly (eq. 4.4): ``theta' <- tau theta + (1 - tau) theta'``, BN running
  statistics included (spec §5.4).

Algorithm 1 prints no terminal mask, but eq. 4.3 stores ``is_terminal``; here (spec A11) a goal or
a collision (gymnasium ``terminated``) zeroes the bootstrap and a time-out (``truncated``) keeps it.

Exploration follows eq. 5.2, ``a = mu(s) + epsilon N``, with Table 5.1's "Ornstein-Uhlenbeck"
parameters (theta 1, sigma 0.2, mu 0.5 for v and 0 for omega) and ``epsilon <- 0.995 epsilon``
after each episode. The default ``"template"`` reading of N (spec §3.4, A4) evaluates the OU drift at
the actor's own output, ``a = mu(s) + epsilon [theta (mu_OU - mu(s)) + sigma xi]``, which for
theta = 1 is ``(1 - epsilon) mu(s) + epsilon (mu_OU + sigma xi)``: early on the executed action is
pulled towards ``v = 0.5`` whatever the actor says, which is the thesis's stated purpose ("the
actions assume a desired values if the predicted action is too small and agent get stack").
The noisy action is clipped to the action box and the clipped action is stored (spec A7).

Batch normalisation modes (spec §5.4, A14), one choice among several a Keras program could make:

- acting, evaluation and both target networks: eval mode (running statistics);
- the critic step: the critic in train mode (batch statistics; its running statistics move);
- the actor step: the actor in train mode (batch statistics; its running statistics move, unless
  ``actor_bn_frozen_stats``, where they keep their initial values, as when Keras' BN update ops never
  run because the actor is trained by ``tf.gradients``/``apply_gradients`` instead of ``fit``), the
  critic in eval mode, so that ``dQ/da`` is the gradient of the function the actor is scored by,
  not of a batch-dependent one.

The thesis text stops inside sec. 5.2.4, before its hyper-parameter table (sec. 5.2.5). Every config
field is a :func:`~thesis_lib.core.config.setting` that says where its default comes from: ``THESIS``
(stated in thesis 001), ``EXT`` (the Keras DDPG template the thesis's code resembles, or Lillicrap et
al. 2016), ``AMBIG`` (one reading of an ambiguous passage, with the spec's id) or ``REC`` (recommended
by the reproduction's spec where both are silent).
"""

from __future__ import annotations

import contextlib
import copy
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from thesis_lib.core.config import is_int, parameters_docstring, setting, validate
from thesis_lib.core.progress import progress
from thesis_lib.core.seeding import seed_everything, spawn_seeds
from thesis_lib.rl.replay import ReplayBuffer
from thesis_lib.rl.rollout import env_list, run_episodes

NORMS: tuple[str, ...] = ("bn", "none", "layernorm")
TOPOLOGIES: tuple[str, ...] = ("thesis", "mlp")
WARMUP_ACTIONS: tuple[str, ...] = ("policy", "uniform")
BRANCH_ACTS: tuple[str, ...] = ("linear", "relu")
HEAD_INITS: tuple[str, ...] = ("uniform", "normal")
NOISE_MODES: tuple[str, ...] = ("template", "ou", "gaussian")
EPS_SCHEDULES: tuple[str, ...] = ("episode", "linear_step")
ACTION_DIM = 2  # [v, omega] (sec. 5.2.1)
_ACTION_LOW, _ACTION_HIGH = (
    torch.tensor([0.0, -1.0]),
    torch.tensor([1.0, 1.0]),
)  # v in [0, 1], omega in [-1, 1]

Policy = Callable[[np.ndarray], np.ndarray]


# --- configuration ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class NetConfig:
    """Sizes and options of the actor (Fig 5.3) and the critic (Fig 5.4), thesis sec. 5.2.4.

    The book profile trains width 256, the smoke profile 64 (spec §5.6), with the same topology. Every
    Linear layer but the heads is Xavier-uniform with zero bias (EXT, the Keras default).
    """

    topology: str = setting(
        "thesis",
        "THESIS §5.2.4 / REC (issue 19)",
        '"thesis": the branched networks of Figs 5.3 and 5.4; "mlp": mlp_layers x [Dense(width) -> norm -> '
        "ReLU] fed the whole state (the critic: state and action), the heads unchanged (Lillicrap et al.'s "
        "and TD3's networks)",
        choices=TOPOLOGIES,
    )
    mlp_layers: int = setting(
        2, "EXT (Fujimoto et al. 2018)", 'hidden layers of topology="mlp"', integer=True, low=1, high=100
    )
    width: int = setting(
        512, "THESIS §5.2.4", 'nodes of every wide fully connected layer ("512 nodes")', integer=True, low=1
    )
    branch_width: int = setting(
        100,
        "THESIS §5.2.4",
        'nodes of the last layer of each input branch, before the merge ("100 nodes")',
        integer=True,
        low=1,
    )
    laser_blocks: int = setting(
        5,
        "THESIS §5.2.4",
        '[Dense(width) -> BN -> ReLU] blocks of the laser branch ("5 fully-connected layers"); the other '
        "branches have one",
        integer=True,
        low=1,
    )
    n_laser: int = setting(
        16,
        "THESIS §5.2.1",
        'range readings in the state ("a 16-dimensional vector of distance measures")',
        integer=True,
        low=1,
    )
    norm: str = setting(
        "bn",
        "THESIS §5.2.4 / REC C15",
        'normalisation after each wide layer: "bn" (THESIS, batch normalisation); "none" or "layernorm" (C15 '
        "ablations)",
        choices=NORMS,
    )
    branch_act: str = setting(
        "linear",
        "REC §5.1 (A9)",
        'activation of the Dense(branch_width) layers, which the thesis does not state: "linear" (Keras\' '
        'default) or "relu"',
        choices=BRANCH_ACTS,
    )
    head_init: str = setting(
        "uniform",
        "EXT §5.4",
        'output heads: "uniform" U(-3e-3, 3e-3) weights and biases (Lillicrap et al.); "normal" N(0, 1e-4^2) '
        "weights, zero biases (the Keras template)",
        choices=HEAD_INITS,
    )
    bn_momentum: float = setting(
        0.01,
        "EXT §5.4",
        "torch BatchNorm1d momentum, the weight of a new batch in the running statistics (Keras' momentum "
        "0.99)",
        low=0.0,
        high=1.0,
    )
    bn_eps: float = setting(
        1e-3,
        "EXT §5.4",
        "variance epsilon of the normalisation layers, LayerNorm's too (Keras' default)",
        low=0.0,
        low_open=True,
    )

    def __post_init__(self) -> None:
        validate(self)

    @property
    def obs_dim(self) -> int:
        """Length of the flat state: ``n_laser`` ranges, ``1/d`` and the heading."""
        return self.n_laser + 2


NetConfig.__doc__ = parameters_docstring(NetConfig)


@dataclass(frozen=True)
class NoiseConfig:
    """The exploration noise ``N`` of eq. 5.2, ``a = mu(s) + epsilon N`` (spec §3.4).

    ``mode`` says how ``N`` is drawn (spec A4; ``xi ~ N(0, I)`` fresh at every step):

    - ``"template"`` (the default, the thesis under the Keras-template reading):
      ``a = mu(s) + max(epsilon, 0) [theta (mu_OU - mu(s)) + sigma xi]``, the OU drift evaluated
      at the actor's output, no noise state;
    - ``"ou"``: a true OU state ``x <- x + theta (mu_OU - x) dt + sigma sqrt(dt) xi``, reset to
      ``mu_OU`` at the start of every episode (Algorithm 1, "Initialize random process N"),
      and ``a = mu(s) + epsilon x``;
    - ``"gaussian"``: ``a = mu(s) + epsilon sigma xi`` (``theta`` and ``mu`` unused).

    ``eps_schedule="episode"`` gives ``epsilon = eps0 * eps_decay^k`` in the ``k``-th episode (0-based);
    ``"linear_step"`` (the template's) ``epsilon = eps0 - t / eps_explore_steps`` at the 0-based step
    ``t``; either is floored at ``eps_min``. ``mu`` is stored as a tuple of floats.
    """

    mode: str = setting(
        "template",
        "AMBIG A4",
        'how N is drawn: "template" (the OU drift at the actor\'s output), "ou" (a true OU state) or '
        '"gaussian"',
        choices=NOISE_MODES,
    )
    theta: float = setting(1.0, "THESIS Table 5.1", "OU mean-reversion rate", low=0.0, low_open=True)
    sigma: float = setting(0.2, "THESIS Table 5.1", "OU noise scale", low=0.0)
    mu: tuple[float, float] = setting(
        (0.5, 0.0), "THESIS Table 5.1", "OU mean per action (v, omega)", pair=True
    )
    dt: float = setting(
        1.0,
        "REC §3.4",
        "time step of the \"ou\" mode's discretisation (the template's implicit step)",
        low=0.0,
        low_open=True,
    )
    eps0: float = setting(1.0, "REC §3.4", "initial epsilon", low=0.0)
    eps_decay: float = setting(
        0.995,
        "THESIS §5.2.1",
        'decay of epsilon ("epsilon -> 0 with decay rate of 0.995"), applied once per episode under '
        'eps_schedule="episode"',
        low=0.0,
        high=1.0,
    )
    eps_schedule: str = setting(
        "episode",
        "AMBIG A4",
        '"episode": eps0 * eps_decay^k in the k-th episode; "linear_step": eps0 - t / eps_explore_steps at '
        "step t (the template)",
        choices=EPS_SCHEDULES,
    )
    eps_explore_steps: int = setting(
        100_000,
        "EXT §3.4",
        'exploration horizon of "linear_step" (the template\'s EXPLORE)',
        integer=True,
        low=1,
    )
    eps_min: float = setting(
        0.0, "THESIS §5.2.1", 'floor of epsilon ("epsilon -> 0"); a positive floor is an ablation', low=0.0
    )

    def __post_init__(self) -> None:
        with contextlib.suppress(TypeError, ValueError):  # anything but numbers is left to validate to refuse
            values = np.ravel(self.mu)
            if values.dtype.kind in "iuf":
                object.__setattr__(self, "mu", tuple(float(m) for m in values))
        validate(self)


NoiseConfig.__doc__ = parameters_docstring(NoiseConfig)


@dataclass(frozen=True)
class DDPGConfig:
    """Every setting of a DDPG run (spec §5.5); the thesis's own table (sec. 5.2.5) is missing (A10), so
    the training settings are the Keras template's and Lillicrap et al.'s (EXT) or the book's (REC).

    ``critic_l2`` is Adam's ``weight_decay`` on the critic, i.e. the gradient of ``critic_l2/2 ||W||^2``.
    ``warmup`` is at most ``buffer_size``.
    """

    net: NetConfig = setting(
        NetConfig(), "THESIS §5.2.4", "actor and critic sizes (Figs 5.3 and 5.4)", instance=NetConfig
    )
    noise: NoiseConfig = setting(
        NoiseConfig(),
        "THESIS Table 5.1 / AMBIG A4",
        "exploration (Table 5.1 and eq. 5.2, the template reading)",
        instance=NoiseConfig,
    )
    actor_lr: float = setting(
        1e-4,
        "EXT §5.5 (A10)",
        "Adam learning rate of the actor (template, Lillicrap)",
        low=0.0,
        low_open=True,
    )
    critic_lr: float = setting(
        1e-3,
        "EXT §5.5 (A10)",
        "Adam learning rate of the critic (template, Lillicrap)",
        low=0.0,
        low_open=True,
    )
    gamma: float = setting(0.99, "EXT §5.5 (A10)", "discount factor (template, Lillicrap)", low=0.0, high=1.0)
    tau: float = setting(
        1e-3,
        "EXT §5.5 (A10)",
        "soft-update rate of eq. 4.4 (template, Lillicrap)",
        low=0.0,
        high=1.0,
        low_open=True,
    )
    buffer_size: int = setting(
        100_000, "EXT §5.5 (A10)", "replay capacity, FIFO (template; Lillicrap 10^6)", integer=True, low=1
    )
    batch_size: int = setting(
        64,
        "EXT §5.5 (A10)",
        "minibatch size N of Algorithm 1 (Lillicrap; the template and the spec's thesis profile use 32)",
        integer=True,
        low=1,
    )
    critic_l2: float = setting(
        0.0, "EXT §5.5 (A10)", "L2 weight decay of the critic (template; Lillicrap 1e-2)", low=0.0
    )
    warmup: int = setting(
        1_000,
        "REC §5.5",
        "stored transitions before the first update (0 is the template)",
        integer=True,
        low=0,
    )
    reward_scale: float = setting(
        1.0,
        "REC (issue 19)",
        "the learner sees reward_scale * r (the logs keep r); 1: the thesis's rewards as they are",
        low=0.0,
        low_open=True,
    )
    warmup_actions: str = setting(
        "policy",
        "THESIS Algorithm 1 / REC (issue 19)",
        '"policy": the warm-up steps act like any other (mu(s) + noise); "uniform": actions drawn uniformly '
        "from the action box until warmup transitions are stored (Fujimoto et al. 2018)",
        choices=WARMUP_ACTIONS,
    )
    td3: bool = setting(
        False,
        "EXT (Fujimoto et al. 2018; issue 19)",
        "TD3's three fixes: twin critics and the smaller of their targets, target-policy smoothing, "
        "delayed actor and target updates",
        boolean=True,
    )
    target_noise: float = setting(
        0.2, "EXT (Fujimoto et al. 2018)", "sigma of the target-policy smoothing noise (td3)", low=0.0
    )
    target_noise_clip: float = setting(
        0.5, "EXT (Fujimoto et al. 2018)", "the smoothing noise is clipped to +-this (td3)", low=0.0
    )
    policy_delay: int = setting(
        2,
        "EXT (Fujimoto et al. 2018)",
        "critic updates per actor and target update (td3)",
        integer=True,
        low=1,
    )
    updates_per_step: int = setting(
        1, "THESIS Algorithm 1", "gradient updates after each environment step once warm", integer=True, low=1
    )
    update_every: int = setting(
        1,
        "THESIS Algorithm 1 / REC (issue 19)",
        "environment steps between two rounds of updates (1: after every step, Algorithm 1; 2 halves the "
        "updates per step)",
        integer=True,
        low=1,
    )
    total_steps: int = setting(
        300_000,
        "REC §5.6 (A5)",
        "environment steps to train for (the spec's thesis profile; the book and smoke profiles shorten it)",
        integer=True,
        low=1,
    )
    eval_every: int = setting(
        5_000,
        "REC §5.7",
        "environment steps between deterministic evaluations (with eval_env)",
        integer=True,
        low=1,
    )
    eval_episodes: int = setting(
        50, "REC §5.7", "episodes per evaluation, on the fixed seeds of eval_seeds", integer=True, low=1
    )
    eval_seed: int = setting(
        2018,
        "REC (the book's choice)",
        "root of the evaluation seeds: every evaluation of every run plays the same episodes",
        integer=True,
        low=0,
    )
    actor_bn_frozen_stats: bool = setting(
        False,
        "AMBIG A14",
        "keep the actor's BN running statistics at their initial values, as template-style Keras code whose "
        "BN update ops never run",
        boolean=True,
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.warmup > self.buffer_size:
            raise ValueError(f"warmup={self.warmup!r} must be at most buffer_size={self.buffer_size!r}")


DDPGConfig.__doc__ = parameters_docstring(DDPGConfig)


# --- the networks (Figs 5.3 and 5.4) ----------------------------------------------------------------


def _norm(net: NetConfig) -> nn.Module:
    if net.norm == "bn":
        return nn.BatchNorm1d(net.width, eps=net.bn_eps, momentum=net.bn_momentum)
    if net.norm == "layernorm":
        return nn.LayerNorm(net.width, eps=net.bn_eps)
    return nn.Identity()


def _wide_blocks(n_in: int, n_blocks: int, net: NetConfig) -> list[nn.Module]:
    """``n_blocks`` x ``[Dense(width) -> norm -> ReLU]``, the first one fed ``n_in`` features."""
    layers: list[nn.Module] = []
    for i in range(n_blocks):
        layers += [nn.Linear(n_in if i == 0 else net.width, net.width), _norm(net), nn.ReLU()]
    return layers


def _branch(n_in: int, n_blocks: int, net: NetConfig) -> nn.Sequential:
    """An input branch: the wide blocks, then ``Dense(branch_width)`` (linear by default, A9)."""
    layers = _wide_blocks(n_in, n_blocks, net) + [nn.Linear(net.width, net.branch_width)]
    if net.branch_act == "relu":
        layers.append(nn.ReLU())
    return nn.Sequential(*layers)


def _initialise(module: nn.Module, heads: list[nn.Linear], net: NetConfig) -> None:
    """Xavier-uniform weights and zero biases (Keras' defaults), then the heads' ``head_init``."""
    for layer in module.modules():
        if isinstance(layer, nn.Linear):
            nn.init.xavier_uniform_(layer.weight)
            nn.init.zeros_(layer.bias)
    for head in heads:
        if net.head_init == "uniform":
            nn.init.uniform_(head.weight, -3e-3, 3e-3)
            nn.init.uniform_(head.bias, -3e-3, 3e-3)
        else:
            nn.init.normal_(head.weight, 0.0, 1e-4)
            nn.init.zeros_(head.bias)


def _split(obs: torch.Tensor, n_laser: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    if obs.ndim != 2 or obs.shape[1] != n_laser + 2:
        raise ValueError(f"obs must have shape (B, {n_laser + 2}), got {tuple(obs.shape)}")
    return obs[:, :n_laser], obs[:, n_laser : n_laser + 1], obs[:, n_laser + 1 : n_laser + 2]


def _add_state_branches(module: nn.Module, net: NetConfig | None) -> NetConfig:
    """Give ``module`` the three state branches that the actor and the critic share (Figs 5.3, 5.4):
    ``laser`` (``laser_blocks`` wide blocks), ``distance`` and ``heading`` (one each); identities
    under ``topology="mlp"``. Returns the validated :class:`NetConfig`."""
    net = NetConfig() if net is None else net
    if not isinstance(net, NetConfig):
        raise ValueError(f"net must be a NetConfig, got {type(net).__name__}")
    module.n_laser = net.n_laser
    if net.topology == "mlp":
        module.laser, module.distance, module.heading = nn.Identity(), nn.Identity(), nn.Identity()
    else:
        module.laser = _branch(net.n_laser, net.laser_blocks, net)
        module.distance = _branch(1, 1, net)
        module.heading = _branch(1, 1, net)
    return net


def _merge_blocks(net: NetConfig) -> int:
    """Wide blocks after the merge: one in the thesis's networks, ``mlp_layers`` in a plain MLP."""
    return net.mlp_layers if net.topology == "mlp" else 1


def _state_input(
    module: nn.Module, laser: torch.Tensor, inv_dist: torch.Tensor, heading: torch.Tensor
) -> torch.Tensor:
    """The branches' outputs, concatenated (the merge layer's input); the raw state under ``"mlp"``."""
    return torch.cat([module.laser(laser), module.distance(inv_dist), module.heading(heading)], dim=1)


class Actor(nn.Module):
    """The actor ``mu(s | theta^mu)`` of Fig 5.3 (spec §5.1).

    Three input branches, laser ``n_laser -> laser_blocks x [Dense(width) BN ReLU] -> Dense(branch_width)``,
    distance and heading ``1 -> Dense(width) BN ReLU -> Dense(branch_width)``; their concatenation
    (the merge layer, ``3 branch_width`` features) goes through ``Dense(width) BN ReLU`` and then two
    heads, ``Dense(1) -> sigmoid`` (linear velocity ``v``) and ``Dense(1) -> tanh`` (angular
    velocity ``omega``), "combined in one 2-dimensional vector" only at the end.

    Submodules: ``laser``, ``distance``, ``heading`` (the branches), ``merge``, ``v_head``, ``omega_head``.
    """

    def __init__(self, net: NetConfig | None = None) -> None:
        super().__init__()
        self.net = net = _add_state_branches(self, net)
        merged = net.obs_dim if net.topology == "mlp" else 3 * net.branch_width
        self.merge = nn.Sequential(*_wide_blocks(merged, _merge_blocks(net), net))
        self.v_head = nn.Linear(net.width, 1)
        self.omega_head = nn.Linear(net.width, 1)
        _initialise(self, [self.v_head, self.omega_head], net)

    def forward(self, laser: torch.Tensor, inv_dist: torch.Tensor, heading: torch.Tensor) -> torch.Tensor:
        """``laser (B, n_laser)``, ``inv_dist (B, 1)``, ``heading (B, 1)`` -> ``(B, 2)`` actions
        ``[v, omega]``, ``v`` in (0, 1) and ``omega`` in (-1, 1)."""
        h = self.merge(_state_input(self, laser, inv_dist, heading))
        return torch.cat([torch.sigmoid(self.v_head(h)), torch.tanh(self.omega_head(h))], dim=1)

    def act(self, obs: torch.Tensor) -> torch.Tensor:
        """The flat state ``(B, n_laser + 2)``, split as ``[0:n]``, ``[n:n+1]``, ``[n+1:n+2]`` ->
        ``(B, 2)``."""
        return self(*_split(obs, self.n_laser))


class Critic(nn.Module):
    """The critic ``Q(s, a | theta^Q)`` of Fig 5.4 (spec §5.2).

    The actor's three state branches plus an action branch, ``2 -> Dense(width) BN ReLU ->
    Dense(branch_width)``: the action enters at the input, through its own branch (sec. 5.2.4).
    The four outputs are concatenated (``4 branch_width`` features) and, where the thesis text
    stops, the spec's reconstruction (A9) follows: ``Dense(width) BN ReLU -> Dense(1)`` (linear).

    Submodules: ``laser``, ``distance``, ``heading``, ``action``, ``merge``, ``q_head``.
    """

    def __init__(self, net: NetConfig | None = None) -> None:
        super().__init__()
        self.net = net = _add_state_branches(self, net)
        if net.topology == "mlp":
            self.action = nn.Identity()
            merged = net.obs_dim + ACTION_DIM
        else:
            self.action = _branch(ACTION_DIM, 1, net)
            merged = 4 * net.branch_width
        self.merge = nn.Sequential(*_wide_blocks(merged, _merge_blocks(net), net))
        self.q_head = nn.Linear(net.width, 1)
        _initialise(self, [self.q_head], net)

    def forward(
        self, laser: torch.Tensor, inv_dist: torch.Tensor, heading: torch.Tensor, action: torch.Tensor
    ) -> torch.Tensor:
        """State parts as in :meth:`Actor.forward` and ``action (B, 2)`` -> ``(B, 1)`` values ``Q(s, a)``."""
        return self.q_from_features(self.state_features(torch.cat([laser, inv_dist, heading], dim=1)), action)

    def q(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The flat state ``(B, n_laser + 2)`` and ``action (B, 2)`` -> ``(B, 1)`` values."""
        return self.q_from_features(self.state_features(obs), action)

    def state_features(self, obs: torch.Tensor) -> torch.Tensor:
        """The three state branches' outputs, concatenated: ``(B, n_laser + 2)`` -> ``(B, 3
        branch_width)``."""
        return _state_input(self, *_split(obs, self.n_laser))

    def q_from_features(self, features: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The action branch, the merge and the Q head on precomputed :meth:`state_features`."""
        return self.q_head(self.merge(torch.cat([features, self.action(action)], dim=1)))


def parameter_counts(module: nn.Module) -> tuple[int, int, int]:
    """``(trainable, non_trainable, keras_total)`` as Keras' ``model.summary()`` counts them.

    ``trainable`` counts every parameter (weights, biases, BN/LayerNorm scales and shifts), whether
    or not ``requires_grad`` is set (so a frozen target copy counts like its source);
    ``non_trainable`` counts the BN running means and variances (torch buffers; Keras' "moving"
    weights), not torch's ``num_batches_tracked`` counter. At full width the actor totals
    1,386,798 and the critic 1,492,369 (spec §5.3, claim C1).
    """
    trainable = sum(p.numel() for p in module.parameters())
    non_trainable = sum(
        b.numel() for name, b in module.named_buffers() if name.endswith(("running_mean", "running_var"))
    )
    return trainable, non_trainable, trainable + non_trainable


# --- exploration (eqs. 4.11, 4.12, 5.2; spec §3.4) ---------------------------------------------------


def epsilon_at(noise: NoiseConfig, *, episode: int, step: int) -> float:
    """The noise weight epsilon of eq. 5.2 in the 0-based ``episode`` at the 0-based global ``step``.

    ``"episode"``: ``max(eps_min, eps0 * eps_decay^episode)``; ``"linear_step"``:
    ``max(eps_min, eps0 - step / eps_explore_steps)``. Never negative.
    """
    if not isinstance(noise, NoiseConfig):
        raise ValueError(f"noise must be a NoiseConfig, got {type(noise).__name__}")
    if not (is_int(episode) and episode >= 0 and is_int(step) and step >= 0):
        raise ValueError(f"episode and step must be integers >= 0, got {episode!r} and {step!r}")
    if noise.eps_schedule == "episode":
        eps = noise.eps0 * noise.eps_decay ** int(episode)
    else:
        eps = noise.eps0 - int(step) / noise.eps_explore_steps
    return float(max(noise.eps_min, eps, 0.0))


class Exploration:
    """The behaviour policy's perturbation ``mu_hat = mu(s) + epsilon N`` (eq. 5.2), before clipping.

    Parameters
    ----------
    noise
        The noise settings (mode, Table 5.1 parameters).
    rng
        The generator of the ``xi ~ N(0, I)`` draws; one ``(2,)`` draw per call, in every mode and
        whatever epsilon is, so the stream does not depend on the schedule.
    """

    def __init__(self, noise: NoiseConfig, rng: np.random.Generator) -> None:
        if not isinstance(noise, NoiseConfig):
            raise ValueError(f"noise must be a NoiseConfig, got {type(noise).__name__}")
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        self.noise = noise
        self.rng = rng
        self.mu = np.asarray(noise.mu, dtype=np.float64)
        self.state = self.mu.copy()  # the OU state x of mode "ou"

    def reset(self) -> None:
        """Start a new episode: the OU state goes back to ``mu`` (Algorithm 1, "Initialize random
        process N")."""
        self.state = self.mu.copy()

    def __call__(self, action: np.ndarray, epsilon: float) -> np.ndarray:
        """The perturbed action (float64, not clipped) for the actor's ``(2,)`` output ``action``."""
        noise = self.noise
        action = np.asarray(action, dtype=np.float64)
        xi = self.rng.standard_normal(ACTION_DIM)
        eps = max(float(epsilon), 0.0)
        if noise.mode == "template":  # the OU drift evaluated at the actor's output, dt = 1
            return action + eps * (noise.theta * (self.mu - action) + noise.sigma * xi)
        if noise.mode == "ou":  # a true OU state, Euler-Maruyama step of eq. 4.12
            self.state = (
                self.state
                + noise.theta * (self.mu - self.state) * noise.dt
                + noise.sigma * math.sqrt(noise.dt) * xi
            )
            return action + eps * self.state
        return action + eps * noise.sigma * xi


# --- the learner (eqs. 4.7-4.10, Algorithm 1) ---------------------------------------------------------


def soft_update(target: nn.Module, source: nn.Module, tau: float) -> None:
    """``theta' <- tau theta + (1 - tau) theta'`` (eq. 4.4) for every parameter and BN running
    mean and variance of ``target`` (spec §5.4: Keras' ``get_weights`` includes them)."""
    targets, sources = _soft_pairs(target, source)
    with torch.no_grad():
        torch._foreach_lerp_(targets, sources, float(tau))


def _soft_pairs(target: nn.Module, source: nn.Module) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
    def tensors(module: nn.Module) -> list[torch.Tensor]:
        buffers = [b for name, b in module.named_buffers() if name.endswith(("running_mean", "running_var"))]
        return [p.data for p in module.parameters()] + buffers

    targets, sources = tensors(target), tensors(source)
    if len(targets) != len(sources) or any(t.shape != s.shape for t, s in zip(targets, sources)):
        raise ValueError("target and source must have the same architecture")
    return targets, sources


def _set_norm_training(norms: list[nn.Module], training: bool) -> None:
    for module in norms:  # only BN layers behave differently in train mode (there is no dropout)
        module.training = training


class DDPGAgent:
    """Actor, critic, their target copies and optimisers; :meth:`update` is one step of Algorithm 1.

    All four networks live in eval mode; :meth:`update` switches the BN layers to train mode for
    the critic step and the actor step only (see the module docstring). Sets torch to one thread.

    Parameters
    ----------
    config
        The run's settings (its ``net``, learning rates, ``gamma``, ``tau``, ``critic_l2`` and
        ``actor_bn_frozen_stats`` are used here). Weights are drawn from torch's global generator.
    """

    def __init__(self, config: DDPGConfig) -> None:
        if not isinstance(config, DDPGConfig):
            raise ValueError(f"config must be a DDPGConfig, got {type(config).__name__}")
        torch.set_num_threads(1)  # spec §5.6: two threads were several times slower on 2 cores
        self.config = config
        self.actor = Actor(config.net).eval()
        self.critic = Critic(config.net).eval()
        # theta^{Q'} <- theta^Q, theta^{mu'} <- theta^mu (Algorithm 1, line 2)
        self.target_actor = copy.deepcopy(self.actor).requires_grad_(False)
        self.target_critic = copy.deepcopy(self.critic).requires_grad_(False)
        # TD3: a second critic and its target; the actor follows the first one (Fujimoto et al. 2018)
        self.critics = [self.critic]
        self.target_critics = [self.target_critic]
        if config.td3:
            self.critics.append(Critic(config.net).eval())
            self.target_critics.append(copy.deepcopy(self.critics[1]).requires_grad_(False))
        self._actor_norms = [m for m in self.actor.modules() if isinstance(m, nn.BatchNorm1d)]
        self._critic_norms = [
            m for critic in self.critics for m in critic.modules() if isinstance(m, nn.BatchNorm1d)
        ]
        if config.actor_bn_frozen_stats:
            for module in self._actor_norms:
                module.momentum = 0.0  # running <- (1 - 0) running + 0 batch: never moves
        self._actor_params = list(self.actor.parameters())
        named = [item for critic in self.critics for item in critic.named_parameters()]
        weights = [p for name, p in named if name.endswith("weight") and p.ndim == 2]
        others = [p for name, p in named if not (name.endswith("weight") and p.ndim == 2)]
        self.actor_optimizer = torch.optim.Adam(self._actor_params, lr=config.actor_lr, fused=True)
        self.critic_optimizer = torch.optim.Adam(
            [dict(params=weights, weight_decay=config.critic_l2), dict(params=others, weight_decay=0.0)],
            lr=config.critic_lr,
            fused=True,
        )
        self._soft_actor = _soft_pairs(self.target_actor, self.actor)
        pairs = [_soft_pairs(t, c) for t, c in zip(self.target_critics, self.critics)]
        self._soft_critic = ([t for p in pairs for t in p[0]], [c for p in pairs for c in p[1]])
        self._critic_steps = 0
        self._q_mu = torch.full((), math.nan)

    def act(self, obs: np.ndarray) -> np.ndarray:
        """The deterministic action ``mu(s)`` (eval mode) of one flat state: ``(obs_dim,)`` -> ``(2,)``."""
        with torch.inference_mode():
            return self.actor.act(torch.from_numpy(np.asarray(obs, dtype=np.float32)).view(1, -1))[0].numpy()

    def targets(self, rewards: torch.Tensor, next_obs: torch.Tensor, terminal: torch.Tensor) -> torch.Tensor:
        """``y = r`` where ``terminal``, else ``r + gamma Q'(s', mu'(s'))`` (eq. 4.10 with the A11 mask);
        ``rewards (B,)``, ``next_obs (B, obs_dim)``, ``terminal (B,)`` bool -> ``(B,)``.

        With ``td3``, ``mu'(s')`` gains clipped Gaussian noise and is clipped to the action box
        (target-policy smoothing), and ``Q'`` is the smaller of the two target critics."""
        config = self.config
        with torch.no_grad():
            next_action = self.target_actor.act(next_obs)
            if config.td3:
                smoothing = torch.randn_like(next_action) * config.target_noise
                smoothing = smoothing.clamp(-config.target_noise_clip, config.target_noise_clip)
                next_action = torch.maximum(torch.minimum(next_action + smoothing, _ACTION_HIGH), _ACTION_LOW)
            next_q = torch.stack(
                [critic.q(next_obs, next_action).squeeze(1) for critic in self.target_critics]
            )
            next_q = next_q.min(dim=0).values
            return torch.where(terminal, rewards, rewards + config.gamma * next_q)

    def update(
        self,
        obs: torch.Tensor,
        actions: torch.Tensor,
        rewards: torch.Tensor,
        next_obs: torch.Tensor,
        terminal: torch.Tensor,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """One DDPG update on a minibatch; returns the critic loss and the mean ``Q(s, mu(s))``
        (0-d tensors, detached: reading them with ``.item()`` is left to the caller).

        Shapes: ``obs, next_obs (B, obs_dim)``, ``actions (B, 2)``, ``rewards (B,)``, ``terminal (B,)`` bool.
        With ``td3``, the loss is the sum of both critics' and an update that leaves the actor alone
        returns the ``Q(s, mu(s))`` of the last one that did not (NaN before the first).
        """
        y = self.targets(rewards, next_obs, terminal)
        # critic: minimise (1/N) sum (y_i - Q(s_i, a_i))^2 (eq. 4.7), BN on batch statistics; with
        # td3 both critics regress on the same targets
        _set_norm_training(self._critic_norms, True)
        critic_loss = sum(F.mse_loss(critic.q(obs, actions).squeeze(1), y) for critic in self.critics)
        self.critic_optimizer.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_optimizer.step()
        _set_norm_training(self._critic_norms, False)
        self._critic_steps += 1
        if self.config.td3 and (self._critic_steps - 1) % self.config.policy_delay:
            return critic_loss.detach(), self._q_mu  # TD3: the actor and the targets wait
        # actor: ascend (1/N) sum Q(s_i, mu(s_i)) (eq. 4.9), the critic in eval mode; only the
        # actor's parameters receive gradients, and the critic's state branches, which do not
        # depend on the action, run without autograd
        _set_norm_training(self._actor_norms, True)
        with torch.no_grad():
            features = self.critic.state_features(obs)
        q_mu = self.critic.q_from_features(features, self.actor.act(obs)).mean()
        self.actor_optimizer.zero_grad(set_to_none=True)
        (-q_mu).backward(inputs=self._actor_params)
        self.actor_optimizer.step()
        _set_norm_training(self._actor_norms, False)
        # target networks (eq. 4.4), parameters and BN running statistics
        with torch.no_grad():
            torch._foreach_lerp_(self._soft_actor[0], self._soft_actor[1], self.config.tau)
            torch._foreach_lerp_(self._soft_critic[0], self._soft_critic[1], self.config.tau)
        self._q_mu = q_mu.detach()
        return critic_loss.detach(), self._q_mu


# --- evaluation -------------------------------------------------------------------------------------


def eval_seeds(config: DDPGConfig) -> list[int]:
    """The ``eval_episodes`` reset seeds of every periodic evaluation (derived from ``eval_seed``)."""
    return spawn_seeds(int(config.eval_seed), int(config.eval_episodes))


def _outcome(info: dict, terminated: bool) -> str:
    outcome = info.get("outcome")
    if outcome is None or outcome == "none":
        return "terminated" if terminated else "truncated"
    return str(outcome)


def evaluate(policy: Policy, env: gym.Env | Sequence[gym.Env], seeds: list[int]) -> dict[str, float]:
    """Play one deterministic episode of ``policy`` per seed (``env.reset(seed=s)``).

    ``policy`` maps ``(B, obs_dim)`` to ``(B, 2)`` (see :meth:`DDPGResult.policy`); actions are
    clipped to ``env.action_space``. ``env`` may be a list of envs with the same settings: their
    episodes then run in lockstep, the policy called once per step on all of them
    (:func:`~thesis_lib.rl.rollout.run_episodes`). Returns the fractions of episodes that
    ended in a goal (``info["outcome"] == "goal"``), a collision and a time-out (``"timeout"``, or
    any truncation), the mean return and the mean episode length.
    """
    played = run_episodes(policy, env, seeds)
    outcomes = [
        "timeout" if (e.truncated and not e.terminated) else _outcome(e.final_info, e.terminated)
        for e in played
    ]
    returns = [e.total_reward for e in played]
    lengths = [e.steps for e in played]
    outcomes_arr = np.array(outcomes)
    return dict(
        success_rate=float(np.mean(outcomes_arr == "goal")),
        collision_rate=float(np.mean(outcomes_arr == "collision")),
        timeout_rate=float(np.mean(outcomes_arr == "timeout")),
        mean_return=float(np.mean(returns)),
        mean_steps=float(np.mean(lengths)),
    )


# --- training ---------------------------------------------------------------------------------------


def actor_from_state(net: NetConfig, state: dict[str, np.ndarray]) -> Actor:
    """An eval-mode :class:`Actor` of ``net`` with the weights ``state`` (a numpy ``state_dict``)."""
    actor = Actor(net)
    actor.load_state_dict({name: torch.from_numpy(np.array(value)) for name, value in state.items()})
    return actor.eval().requires_grad_(False)


def actor_policy(actor: Actor) -> Policy:
    """The deterministic policy of ``actor`` (eval mode, no gradients) as a numpy batch function
    ``(B, obs_dim)`` -> ``(B, 2)`` float32. It reads the actor's current weights at each call."""
    norms = [m for m in actor.modules() if isinstance(m, nn.BatchNorm1d)]

    def policy(obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if obs.ndim != 2:
            raise ValueError(f"obs must be a batch of shape (B, {actor.n_laser + 2}), got shape {obs.shape}")
        was_training = actor.training
        switch = was_training or any(m.training for m in norms)  # an agent's actor is already in eval mode
        if switch:
            actor.eval()
        try:
            with torch.inference_mode():
                return actor.act(torch.from_numpy(obs)).numpy()
        finally:
            if switch:
                actor.train(was_training)

    return policy


@dataclass(frozen=True, eq=False)
class DDPGResult:
    """What :func:`train` returns: plain data (numpy arrays, dicts, configs), picklable and small.

    Attributes
    ----------
    config, seed
        The run's settings.
    episodes
        One entry per episode that ended during training (an episode still running at the end is
        left out), each an array (spec §5.7): ``episode`` (0-based), ``global_step`` (steps done
        when it ended), ``steps``, ``return``, ``outcome`` (``info["outcome"]``, else
        ``"terminated"``/``"truncated"``), ``epsilon`` (its noise weight; for ``"linear_step"``, at
        its first step), ``start_distance`` (``info["d"]`` at its reset), ``path_length`` (the last
        ``info["path_length"]``), ``min_clearance`` (the least ``info["min_range"]``; these three
        are NaN where ``info`` lacks them), ``unsensed_contacts`` (steps with
        ``info["unsensed_contact"]``), ``critic_loss`` and ``mean_q`` (means over its updates of the
        critic loss and of ``Q(s, mu(s))``; NaN before the warm-up ends), ``mean_abs_noise`` (mean
        of ``|a - mu(s)|`` over its steps and both actions, with ``a`` the clipped executed action)
        and ``wall_time_s`` (seconds since training began).
    evaluations
        Deterministic evaluations (:func:`evaluate` on :func:`eval_seeds`) at step 0, every
        ``eval_every`` steps and at the end: arrays ``step``, ``success_rate``, ``collision_rate``,
        ``timeout_rate``, ``mean_return``, ``mean_steps``; empty arrays without ``eval_env``.
    actor_state
        The trained actor's ``state_dict`` (parameters and BN buffers) as numpy arrays.
    net
        The actor's :class:`NetConfig`.
    n_updates
        Gradient updates made.
    wall_time_s
        Seconds spent in :func:`train`, evaluations included.
    """

    config: DDPGConfig
    seed: int
    episodes: dict[str, np.ndarray]
    evaluations: dict[str, np.ndarray]
    actor_state: dict[str, np.ndarray]
    net: NetConfig
    n_updates: int
    wall_time_s: float

    def actor(self) -> Actor:
        """A fresh eval-mode torch :class:`Actor` with the trained weights."""
        return actor_from_state(self.net, self.actor_state)

    def policy(self) -> Policy:
        """The trained deterministic policy, ``(B, n_laser + 2)`` numpy -> ``(B, 2)`` numpy."""
        return actor_policy(self.actor())


_EVAL_KEYS = ("success_rate", "collision_rate", "timeout_rate", "mean_return", "mean_steps")
_LOG_KEYS = (
    "episode",
    "global_step",
    "steps",
    "return",
    "outcome",
    "epsilon",
    "start_distance",
    "path_length",
    "min_clearance",
    "unsensed_contacts",
    "critic_loss",
    "mean_q",
    "mean_abs_noise",
    "wall_time_s",
)


class EvaluationLog:
    """The deterministic evaluations of one run while it trains (:attr:`DDPGResult.evaluations`)."""

    def __init__(self, config: DDPGConfig, envs: list[gym.Env]) -> None:
        self.envs, self.seeds = envs, eval_seeds(config)
        self.rows: dict[str, list] = {key: [] for key in ("step", *_EVAL_KEYS)}

    def run(self, step: int, policy: Policy) -> None:
        """Score ``policy`` on the fixed episodes at env step ``step`` (nothing without envs)."""
        if not self.envs:
            return
        self.rows["step"].append(step)
        for key, value in evaluate(policy, self.envs, self.seeds).items():
            self.rows[key].append(value)

    def arrays(self) -> dict[str, np.ndarray]:
        return {
            key: np.array(values, dtype=np.int64 if key == "step" else np.float64)
            for key, values in self.rows.items()
        }


class EpisodeLog:
    """The per-episode log of one run while it trains (:attr:`DDPGResult.episodes`).

    :meth:`begin` at each reset, :meth:`step` after each env step, :meth:`update` after each gradient
    update, :meth:`end` when an episode ends; losses are summed as tensors and read once per episode.
    """

    def __init__(self, start: float) -> None:
        self.start = start
        self.log: dict[str, list] = {key: [] for key in _LOG_KEYS}
        self.episode = 0
        self._zero = torch.zeros(())

    def begin(self, info: dict) -> None:
        self.steps, self.ret, self.noise, self.updates, self.contacts = 0, 0.0, 0.0, 0, 0
        self.loss, self.q = self._zero.clone(), self._zero.clone()
        self.min_range, self.path = math.inf, math.nan
        self.start_d = float(info.get("d", math.nan))
        self.epsilon: float | None = None

    def step(self, epsilon: float, action: np.ndarray, mu: np.ndarray, reward: float, info: dict) -> None:
        if self.epsilon is None:
            self.epsilon = epsilon
        self.noise += float(np.abs(action - mu).mean())
        self.ret += float(reward)
        self.steps += 1
        if "min_range" in info:
            self.min_range = min(self.min_range, float(info["min_range"]))
        if "path_length" in info:
            self.path = float(info["path_length"])
        self.contacts += int(bool(info.get("unsensed_contact", False)))

    def update(self, loss: torch.Tensor, q: torch.Tensor) -> None:
        self.loss += loss
        self.q += q
        self.updates += 1

    def end(self, global_step: int, info: dict, terminated: bool) -> None:
        row = dict(
            episode=self.episode,
            global_step=global_step,
            steps=self.steps,
            outcome=_outcome(info, terminated),
            epsilon=self.epsilon,
            start_distance=self.start_d,
            path_length=self.path,
            min_clearance=self.min_range if math.isfinite(self.min_range) else math.nan,
            unsensed_contacts=self.contacts,
            critic_loss=self.loss.item() / self.updates if self.updates else math.nan,
            mean_q=self.q.item() / self.updates if self.updates else math.nan,
            mean_abs_noise=self.noise / self.steps,
            wall_time_s=time.perf_counter() - self.start,
        )
        row["return"] = self.ret
        for key in _LOG_KEYS:
            self.log[key].append(row[key])
        self.episode += 1

    def arrays(self) -> dict[str, np.ndarray]:
        dtypes = dict(
            episode=np.int64, global_step=np.int64, steps=np.int64, unsensed_contacts=np.int64, outcome=str
        )
        return {key: np.array(values, dtype=dtypes.get(key, np.float64)) for key, values in self.log.items()}


def check_spaces(config: DDPGConfig, env: gym.Env, eval_envs: list[gym.Env]) -> None:
    """Refuse envs whose action is not a ``(2,)`` box or whose observation does not fit ``config.net``."""
    obs_dim = config.net.obs_dim
    for name, space in (("env", env), *(("eval_env", e) for e in eval_envs)):
        if not (isinstance(space.action_space, gym.spaces.Box) and space.action_space.shape == (ACTION_DIM,)):
            raise ValueError(f"{name}.action_space must be a Box of shape (2,), got {space.action_space}")
        if not (
            isinstance(space.observation_space, gym.spaces.Box)
            and space.observation_space.shape == (obs_dim,)
        ):
            raise ValueError(
                f"{name}.observation_space must be a Box of shape ({obs_dim},) "
                f"(net.n_laser={config.net.n_laser} + 2), got {space.observation_space}"
            )


def train(
    env: gym.Env,
    config: DDPGConfig,
    *,
    seed: int,
    eval_env: gym.Env | Sequence[gym.Env] | None = None,
    progress_desc: str | None = None,
) -> DDPGResult:
    """Train the actor and critic on ``env`` by Algorithm 1 (one update per step after the warm-up).

    Each step: ``a_t = clip(mu(s_t) + epsilon N_t)`` to ``env.action_space`` (eq. 5.2, spec A7; a
    uniform draw from the box until ``warmup`` transitions are stored when ``warmup_actions="uniform"``),
    execute it, store ``(s_t, a_t, r_t, s_{t+1}, terminated)`` in the FIFO buffer (the clipped
    action), and, once ``warmup`` transitions are stored, every ``update_every`` steps make
    ``updates_per_step`` :meth:`DDPGAgent.update` calls on minibatches drawn uniformly (with
    replacement). An episode ends on ``terminated`` or ``truncated``; then the noise process is
    reset, epsilon decays and ``env.reset()`` is called without a seed (the env implements the
    thesis's reset semantics itself, from its last outcome).

    Parameters
    ----------
    env
        A gymnasium env whose observation is a flat ``(n_laser + 2,)`` vector (``config.net.n_laser``
        ranges, ``1/d``, heading) and whose action space is a ``Box`` of shape ``(2,)``. It is reset
        with a seed derived from ``seed`` once.
    config
        The run's settings.
    seed
        Seeds torch (the initial weights; one thread, :func:`thesis_lib.core.seeding.seed_everything`)
        and three independent numpy streams: the noise, the replay sampling and the env's first
        reset. The same seed gives the same logs and weights bit for bit on one machine.
    eval_env
        If given, the deterministic policy is evaluated on it at step 0, every ``eval_every`` steps
        and at the end, on ``eval_episodes`` episodes with the fixed :func:`eval_seeds`. A list of
        envs with the same settings plays those episodes in lockstep (:func:`evaluate`).
    progress_desc
        Label of the progress bar (:func:`thesis_lib.core.progress.progress`).
    """
    if not isinstance(config, DDPGConfig):
        raise ValueError(f"config must be a DDPGConfig, got {type(config).__name__}")
    if not is_int(seed):
        raise ValueError(f"seed must be an int, got {seed!r}")
    obs_dim = config.net.obs_dim
    eval_envs = env_list(eval_env)
    check_spaces(config, env, eval_envs)
    start = time.perf_counter()

    # Independent streams: exploration noise, replay sampling, the env's first reset; torch for weights.
    seed_everything(int(seed))
    noise_seq, replay_seq, env_seq = np.random.SeedSequence(int(seed)).spawn(3)
    exploration = Exploration(config.noise, np.random.default_rng(noise_seq))
    buffer = ReplayBuffer(
        config.buffer_size,
        obs_dim,
        rng=np.random.default_rng(replay_seq),
        replacement="fifo",
        action_dim=ACTION_DIM,
    )  # R, FIFO (sec. 4.2.1.1)
    agent = DDPGAgent(config)  # Algorithm 1, lines 1-2
    low = env.action_space.low.astype(np.float32)
    high = env.action_space.high.astype(np.float32)
    uniform_warmup = config.warmup_actions == "uniform"
    evaluations = EvaluationLog(config, eval_envs)
    eval_policy = actor_policy(agent.actor)
    log = EpisodeLog(start)
    n_updates = 0

    evaluations.run(0, eval_policy)
    obs, info = env.reset(seed=int(env_seq.generate_state(1, dtype=np.uint32)[0]))  # observe s_1
    obs = np.asarray(obs, dtype=np.float32)
    log.begin(info)
    for step in progress(range(config.total_steps), desc=progress_desc or "DDPG", total=config.total_steps):
        # a_t = mu(s_t) + epsilon N_t (eq. 5.2), clipped to the box; the clipped action is stored (A7)
        epsilon = epsilon_at(config.noise, episode=log.episode, step=step)
        mu = agent.act(obs)
        if uniform_warmup and len(buffer) < config.warmup:
            action = exploration.rng.uniform(low, high).astype(np.float32)
        else:
            action = np.clip(exploration(mu, epsilon), low, high).astype(np.float32)

        next_obs, reward, terminated, truncated, info = env.step(action)
        next_obs = np.asarray(next_obs, dtype=np.float32)
        # terminal = goal/collision only; the learner sees the scaled reward
        buffer.add(obs, action, float(reward) * config.reward_scale, next_obs, bool(terminated))
        log.step(epsilon, action, mu, reward, info)

        warm = len(buffer) >= max(config.warmup, 1)
        if warm and (step + 1) % config.update_every == 0:  # Algorithm 1: sample, targets, critic, actor
            for _ in range(config.updates_per_step):
                batch = buffer.sample(config.batch_size)
                loss, q = agent.update(
                    torch.from_numpy(batch.obs),
                    torch.from_numpy(batch.actions),
                    torch.from_numpy(batch.rewards),
                    torch.from_numpy(batch.next_obs),
                    torch.from_numpy(batch.terminal),
                )
                log.update(loss, q)
                n_updates += 1

        if terminated or truncated:
            log.end(step + 1, info, bool(terminated))
            exploration.reset()  # "Initialize random process N" (Algorithm 1)
            obs, info = env.reset()  # no seed: the env applies its own reset semantics
            obs = np.asarray(obs, dtype=np.float32)
            log.begin(info)
        else:
            obs = next_obs

        if (step + 1) % config.eval_every == 0 and step + 1 < config.total_steps:
            evaluations.run(step + 1, eval_policy)
    evaluations.run(config.total_steps, eval_policy)

    return DDPGResult(
        config=config,
        seed=int(seed),
        episodes=log.arrays(),
        evaluations=evaluations.arrays(),
        actor_state={
            name: value.detach().cpu().numpy().copy() for name, value in agent.actor.state_dict().items()
        },
        net=config.net,
        n_updates=n_updates,
        wall_time_s=time.perf_counter() - start,
    )
