"""Deep Q-learning (thesis 002, sec. 2.5.1: Algorithm 5, vanilla DQN, and Algorithm 6, DQN with
experience replay, plus the target-network variant), in one file that reads top to bottom.

The network ``Q_theta`` is moved, one gradient step per environment step, towards the TD target

    y_j = r_j                                     if s_{j+1} is terminal,
    y_j = r_j + gamma * max_a Q_theta'(s_{j+1}, a)   otherwise,

where ``theta' = theta`` without a target network (the thesis's Algorithms 5 and 6, and ConvNetJS),
or the weights of a separate target network, synchronised as ``theta' <- theta`` every
``sync_every`` updates ("hard") or softly, ``theta' <- tau theta + (1 - tau) theta'``, after every
update ("soft"; this equation is lost from the thesis text and restored here). Corrected thesis errata:

- **E5**: the greedy action is ``a_t = argmax_a Q(s_t, a)`` (the thesis prints ``max``);
- **E6**: the terminal test and the target network's bootstrap refer to ``s_{j+1}`` (printed ``s_j``,
  and ``s_t`` in Algorithm 5).

Episode ends follow the gymnasium convention (spec §6 item 13): ``terminated`` (a crash, a goal)
zeroes the bootstrap, ``truncated`` (a time limit, DeepTraffic's end of run) does not: the state
after a time limit still has a future.

The default configuration is "DT-DQN" (spec §4.6): the semantics of ConvNetJS ``deepqlearn``, the
brain DeepTraffic trained and which the thesis most likely used. In ConvNetJS each ``backward``
stores the transition, replacing a random slot once the memory is full, and, once enough samples
are stored, makes one SGD update on 64 transitions drawn uniformly with replacement, with targets
from the *current* network (no target network) and the squared error ``(Q(s, a) - y)^2 / 2`` on the
taken action only; the L2 penalty ``l2_decay ||W||^2 / 2`` acts on the weights, not the biases, and
the summed gradient is divided by the batch size. "DQN-tgt" (:meth:`DQNConfig.dqn_tgt`) is the
target-network ablation of sec. 2.5.1: Adam, the Huber loss and a hard or soft target network.

Thesis 002 gives neither the Fig 5.3 architecture nor any hyper-parameter (its Ch. 5 is missing from
the source); every field of :class:`DQNConfig` carries the provenance of its default (the
library's configuration idiom, :mod:`thesis_lib.core.config`): ``THESIS`` (stated in thesis 002),
``EXT`` (ConvNetJS / DeepTraffic, public material outside the thesis) or ``REC`` (recommended by
the reproduction's spec where both are silent).
"""

from __future__ import annotations

import copy
import time
from collections import OrderedDict
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from thesis_lib.core.config import is_int, parameters_docstring, setting, validate
from thesis_lib.core.progress import progress
from thesis_lib.core.seeding import seed_everything
from thesis_lib.rl.replay import REPLACEMENTS, Batch, ReplayBuffer

OPTIMIZERS: tuple[str, ...] = ("sgd", "adam")
LOSSES: tuple[str, ...] = ("mse", "huber")
TARGET_NETWORKS: tuple[str | None, ...] = (None, "hard", "soft")
INITS: tuple[str, ...] = ("convnetjs", "torch")

Policy = Callable[[np.ndarray], np.ndarray]


# --- configuration ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class DQNConfig:
    """Every setting of a DQN run; the defaults are DT-DQN (spec §4.6).

    Thesis 002 gives neither the Fig 5.3 architecture nor any hyper-parameter, so each field carries
    its provenance: THESIS (thesis 002 states it, section given), EXT (ConvNetJS ``deepqlearn`` or the
    DeepTraffic sample, spec §4.6) or REC (the spec's recommendation where both are silent). Bad values
    raise ``ValueError`` naming the field and what it allows.
    """

    hidden: tuple[int, ...] = setting(
        (100, 100),
        "REC §4.6",
        "widths of the hidden ReLU layers: the Fig 5.3 reconstruction (125 -> FC 100 ReLU -> FC 100 ReLU -> "
        "5 "
        "linear); the figure itself is missing",
        sequence=True,
        integer=True,
        low=1,
    )
    init: str = setting(
        "convnetjs",
        "EXT §4.6",
        'weight initialisation: "convnetjs": weights N(0, 1/fan_in), biases 0.1 before a ReLU and 0 '
        'elsewhere (ConvNetJS Vol and bias_pref); "torch": torch\'s default',
        choices=INITS,
    )
    gamma: float = setting(
        0.9,
        "REC §4.6",
        "discount factor, the same as FQI's (ConvNetJS default 0.8; DeepTraffic sample 0.7)",
        low=0.0,
        high=1.0,
    )
    total_steps: int = setting(
        200_000,
        "REC §4.6",
        "environment steps (decisions) to train for, also ConvNetJS learning_steps_total, the end of the "
        "epsilon decay (the thesis profile; the profiles shorten it)",
        integer=True,
        low=1,
    )
    experience_size: int = setting(
        100_000,
        "REC §4.6",
        "replay capacity N (Algorithm 6, line 2; ConvNetJS default 30,000)",
        integer=True,
        low=1,
    )
    start_learn_threshold: int = setting(
        1_000,
        "REC §4.6",
        "stored transitions needed before the first update, at most experience_size (= the ConvNetJS default "
        "min(0.1 N, 1000) for N >= 10,000); learning starts at len(D) >= threshold (ConvNetJS: >, one step "
        "later)",
        integer=True,
        low=1,
    )
    burnin: int = setting(
        5_000,
        "REC §4.6",
        "steps of pure exploration (epsilon = 1) before epsilon starts to decay (ConvNetJS "
        "learning_steps_burnin), below total_steps",
        integer=True,
        low=0,
    )
    epsilon_min: float = setting(
        0.05,
        "EXT §4.6",
        "final exploration rate of the decay, see epsilon_schedule (ConvNetJS default)",
        low=0.0,
        high=1.0,
    )
    epsilon_test: float = setting(
        0.0,
        "EXT §4.6",
        "exploration rate of the evaluation policy (DeepTraffic sample; ConvNetJS default 0.01)",
        low=0.0,
        high=1.0,
    )
    batch_size: int = setting(
        64,
        "EXT §4.6",
        "transitions per minibatch update (Algorithm 6, line 9: n; ConvNetJS and DeepTraffic)",
        integer=True,
        low=1,
    )
    replay: bool = setting(
        True,
        "THESIS §2.5.1",
        "True: Algorithm 6 (experience replay); False: Algorithm 5, one gradient step on the current "
        "transition only (experience_size, start_learn_threshold, batch_size and replacement are then "
        "unused)",
        boolean=True,
    )
    replacement: str = setting(
        "random",
        "EXT §4.6",
        'which slot a new transition overwrites in a full buffer: "random" (ConvNetJS) or "fifo", the oldest',
        choices=REPLACEMENTS,
    )
    optimizer: str = setting(
        "sgd",
        "EXT §4.6",
        '"sgd" (the DeepTraffic tdtrainer_options) or "adam" (REC, DQN-tgt)',
        choices=OPTIMIZERS,
    )
    learning_rate: float = setting(
        0.001,
        "EXT §4.6",
        "step size (DeepTraffic sample; ConvNetJS default 0.01; DQN-tgt REC 1e-4)",
        low=0.0,
        low_open=True,
    )
    momentum: float = setting(0.0, "EXT §4.6", "SGD momentum", low=0.0, high=1.0, high_open=True)
    weight_decay: float = setting(
        0.01,
        "EXT §4.6",
        "ConvNetJS l2_decay: the penalty weight_decay ||W||^2 / 2 on the weight matrices (not the biases) is "
        "added to the summed loss of a minibatch, so on the mean loss it weighs weight_decay / batch_size "
        "(weight_decay itself without replay)",
        low=0.0,
    )
    loss: str = setting(
        "mse",
        "EXT §4.6",
        '"mse": ConvNetJS\'s regression loss (Q(s, a) - y)^2 / 2, averaged over the batch; "huber" (REC, '
        "DQN-tgt): the Huber loss with threshold 1, the same gradient for errors below 1 and a clipped one "
        "above",
        choices=LOSSES,
    )
    target_network: str | None = setting(
        None,
        "THESIS §2.5.1 / EXT §4.6",
        'None (ConvNetJS, EXT: the target comes from the network being trained), "hard" (theta\' <- theta '
        "every sync_every updates) or \"soft\" (theta' <- tau theta + (1 - tau) theta' after every update); "
        "the thesis describes all three",
        choices=TARGET_NETWORKS,
    )
    sync_every: int = setting(1_000, "REC §4.6", "updates between hard synchronisations", integer=True, low=1)
    tau: float = setting(
        0.005,
        "REC §4.6",
        "soft-update rate, in (0, 1] (the soft-update equation is lost from the thesis text)",
        low=0.0,
        high=1.0,
        low_open=True,
    )

    def __post_init__(self) -> None:
        if isinstance(self.hidden, Iterable) and not isinstance(self.hidden, str):  # e.g. a list of widths
            object.__setattr__(self, "hidden", tuple(self.hidden))
        validate(self)
        if self.burnin >= self.total_steps:
            raise ValueError(f"burnin={self.burnin!r} must be below total_steps={self.total_steps!r}")
        if self.start_learn_threshold > self.experience_size:
            raise ValueError(
                f"start_learn_threshold={self.start_learn_threshold!r} must be at most "
                f"experience_size={self.experience_size!r}"
            )

    @classmethod
    def dqn_tgt(cls, target_network: str = "hard", **changes: Any) -> DQNConfig:
        """The "DQN-tgt" ablation (spec §4.6, REC): DT-DQN with Adam (lr 1e-4, no L2), the Huber loss
        and a target network, ``"hard"`` (sync every 1,000 updates) or ``"soft"`` (tau = 0.005).
        ``changes`` override any other field."""
        if target_network not in ("hard", "soft"):
            raise ValueError(f"target_network must be 'hard' or 'soft' for DQN-tgt, got {target_network!r}")
        preset = dict(
            optimizer="adam",
            learning_rate=1e-4,
            momentum=0.0,
            weight_decay=0.0,
            loss="huber",
            target_network=target_network,
        )
        return cls(**{**preset, **changes})


DQNConfig.__doc__ = parameters_docstring(DQNConfig)


DT_DQN = DQNConfig()
"""DT-DQN, the ConvNetJS-faithful configuration (spec §4.6)."""

DQN_TGT = DQNConfig.dqn_tgt()
"""DQN-tgt with a hard target network (spec §4.6); ``DQNConfig.dqn_tgt("soft")`` for the soft one."""


# --- exploration ------------------------------------------------------------------------------------


def epsilon_schedule(age: int, *, burnin: int, total_steps: int, epsilon_min: float) -> float:
    """ConvNetJS's exploration rate after ``age`` steps:
    ``epsilon = min(1, max(epsilon_min, 1 - (age - burnin) / (total_steps - burnin)))``.

    It is 1 for the first ``burnin`` steps, then falls linearly to ``epsilon_min`` at
    ``age = burnin + (1 - epsilon_min)(total_steps - burnin)`` and stays there.
    """
    if not 0 <= burnin < total_steps:
        raise ValueError(f"need 0 <= burnin < total_steps, got burnin={burnin}, total_steps={total_steps}")
    if age < 0:
        raise ValueError(f"age must be >= 0, got {age}")
    return min(1.0, max(epsilon_min, 1.0 - (age - burnin) / (total_steps - burnin)))


# --- the Q-network ----------------------------------------------------------------------------------


class QNetwork(nn.Module):
    """An MLP ``obs_dim -> hidden[0] ReLU -> ... -> n_actions`` (linear output), one Q value per action.

    With the defaults and DeepTraffic's 125 inputs and 5 actions this is the Fig 5.3 reconstruction
    (spec §4.6). Layers are named ``fc1, relu1, fc2, relu2, ..., out``; see :func:`layer_table`.

    Parameters
    ----------
    obs_dim, n_actions
        Input and output sizes, at least 1.
    hidden
        Hidden-layer widths (may be empty: a linear Q function).
    init
        ``"convnetjs"`` (weights ``N(0, 1/fan_in)``, biases 0.1 before a ReLU, 0 at the output) or
        ``"torch"`` (torch's default ``nn.Linear`` initialisation).
    """

    def __init__(
        self, obs_dim: int, n_actions: int, hidden: tuple[int, ...] = (100, 100), *, init: str = "convnetjs"
    ) -> None:
        super().__init__()
        if obs_dim < 1 or n_actions < 1 or any(width < 1 for width in hidden):
            raise ValueError(
                f"need obs_dim, n_actions and hidden widths >= 1, got {obs_dim}, {n_actions}, {hidden}"
            )
        if init not in INITS:
            raise ValueError(f"init must be one of {INITS}, got {init!r}")
        widths = (obs_dim, *hidden)
        layers: OrderedDict[str, nn.Module] = OrderedDict()
        for i, (n_in, n_out) in enumerate(zip(widths[:-1], widths[1:]), start=1):
            layers[f"fc{i}"] = nn.Linear(n_in, n_out)
            layers[f"relu{i}"] = nn.ReLU()
        layers["out"] = nn.Linear(widths[-1], n_actions)
        self.layers = nn.Sequential(layers)
        if init == "convnetjs":
            for name, module in self.layers.named_children():
                if isinstance(module, nn.Linear):
                    nn.init.normal_(module.weight, 0.0, module.in_features**-0.5)
                    nn.init.constant_(module.bias, 0.0 if name == "out" else 0.1)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """``(n, obs_dim)`` observations -> ``(n, n_actions)`` Q values."""
        return self.layers(obs)


def layer_table(model: nn.Module) -> list[dict[str, Any]]:
    """One row per fully connected layer of ``model``, in order, for drawing the architecture.

    Each row has ``name``, ``kind`` (``"fc"``), ``in_features``, ``out_features``, ``activation``
    (``"relu"`` when the next module is a ReLU, else ``"linear"``) and ``n_params`` (weights + biases).
    """
    modules = [(name, module) for name, module in model.named_modules() if not list(module.children())]
    rows = []
    for i, (name, module) in enumerate(modules):
        if isinstance(module, nn.Linear):
            followed_by_relu = i + 1 < len(modules) and isinstance(modules[i + 1][1], nn.ReLU)
            rows.append(
                dict(
                    name=name.rsplit(".", 1)[-1],
                    kind="fc",
                    in_features=module.in_features,
                    out_features=module.out_features,
                    activation="relu" if followed_by_relu else "linear",
                    n_params=sum(p.numel() for p in module.parameters()),
                )
            )
    if not rows:
        raise ValueError("model has no nn.Linear layer")
    return rows


def greedy_policy(
    network: nn.Module, *, epsilon: float = 0.0, rng: np.random.Generator | None = None
) -> Policy:
    """The policy ``a = argmax_a Q(s, a)`` of ``network`` (E5), as a batch function.

    The returned callable maps ``(n, obs_dim)`` observations (or ``(n, *obs_shape)``, flattened) to
    ``(n,)`` int64 actions, without gradients; ties go to the lowest action index. With
    ``epsilon > 0`` each action is replaced, with probability ``epsilon``, by a uniform one drawn
    from ``rng``. The policy reads the network's current weights at each call.
    """
    if not 0.0 <= epsilon <= 1.0:
        raise ValueError(f"epsilon must lie in [0, 1], got {epsilon}")
    if epsilon > 0 and rng is None:
        raise ValueError("an epsilon > 0 needs rng")

    def policy(obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if obs.ndim < 2:
            raise ValueError(f"obs must be a batch of shape (n, obs_dim), got shape {obs.shape}")
        with torch.no_grad():
            q = network(torch.from_numpy(obs.reshape(len(obs), -1)))
        actions = torch.argmax(q, dim=1).numpy()  # torch returns the first maximiser
        if epsilon > 0:
            explore = rng.random(len(actions)) < epsilon
            actions[explore] = rng.integers(q.shape[1], size=int(explore.sum()))
        return actions

    return policy


# --- the TD target ----------------------------------------------------------------------------------


def td_targets(
    rewards: torch.Tensor, next_q: torch.Tensor, terminal: torch.Tensor, gamma: float
) -> torch.Tensor:
    """``y_j = r_j`` if ``s_{j+1}`` is terminal, else ``r_j + gamma max_a next_q[j, a]``
    (Algorithm 6, line 10, with the E6 fix).

    Parameters
    ----------
    rewards
        ``(n,)`` rewards ``r_j``.
    next_q
        ``(n, n_actions)`` Q values of ``s_{j+1}``, from the target network when there is one.
    terminal
        ``(n,)`` bool, ``True`` only when the episode *terminated* at ``s_{j+1}``; a time-limit
        truncation is not terminal and keeps its bootstrap (spec §6 item 13).
    gamma
        Discount factor.
    """
    if next_q.ndim != 2 or rewards.shape != (len(next_q),) or terminal.shape != rewards.shape:
        raise ValueError(
            f"need rewards (n,), next_q (n, n_actions), terminal (n,); got {tuple(rewards.shape)}, "
            f"{tuple(next_q.shape)}, {tuple(terminal.shape)}"
        )
    if terminal.dtype != torch.bool:
        raise ValueError(f"terminal must be a bool tensor, got {terminal.dtype}")
    return torch.where(terminal, rewards, rewards + gamma * next_q.max(dim=1).values)


def _loss(config: DQNConfig, q_taken: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    if config.loss == "mse":
        return 0.5 * F.mse_loss(q_taken, targets)
    return F.smooth_l1_loss(q_taken, targets, beta=1.0)


def _optimizer(network: QNetwork, config: DQNConfig) -> torch.optim.Optimizer:
    """SGD or Adam with ConvNetJS's L2 decay: on weight matrices only, per sample of the update."""
    samples_per_update = config.batch_size if config.replay else 1
    weights = [p for name, p in network.named_parameters() if name.endswith("weight")]
    biases = [p for name, p in network.named_parameters() if name.endswith("bias")]
    groups = [
        dict(params=weights, weight_decay=config.weight_decay / samples_per_update),
        dict(params=biases, weight_decay=0.0),
    ]
    if config.optimizer == "sgd":
        return torch.optim.SGD(groups, lr=config.learning_rate, momentum=config.momentum)
    return torch.optim.Adam(groups, lr=config.learning_rate)


# --- training ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class DQNResult:
    """What :func:`train_dqn` returns.

    Attributes
    ----------
    network
        The trained (online) Q-network; :func:`greedy_policy` turns it into a policy.
    config, seed
        The run's settings.
    eval_curve
        ``(step, eval_fn(policy))`` pairs: at step 0 (the untrained network), every ``eval_every``
        steps and after the last step; empty without ``eval_fn``.
    episode_returns, episode_lengths
        Undiscounted return and length of each episode that ended (terminated or truncated) during
        training, in order; an episode still running at the end is left out.
    losses, loss_steps
        The minibatch loss of every gradient update and the (0-based) environment step it followed.
    wall_time_s
        Seconds spent in :func:`train_dqn`, evaluations included.
    """

    network: QNetwork
    config: DQNConfig
    seed: int
    eval_curve: list[tuple[int, Any]]
    episode_returns: np.ndarray
    episode_lengths: np.ndarray
    losses: np.ndarray
    loss_steps: np.ndarray
    wall_time_s: float


class _OneEnv:
    """A single gymnasium env seen as a vector of one that resets itself when an episode ends."""

    def __init__(self, env: gym.Env) -> None:
        self.env = env
        self.num_envs = 1
        self.single_action_space = env.action_space
        self.single_observation_space = env.observation_space

    def reset(self, *, seed: int) -> tuple[np.ndarray, dict]:
        obs, _ = self.env.reset(seed=seed)
        return np.asarray(obs)[None], {}

    def step(self, actions: np.ndarray):
        obs, reward, terminated, truncated, _ = self.env.step(int(actions[0]))
        info: dict[str, Any] = {}
        if terminated or truncated:
            info = {"final_obs": np.asarray(obs)[None], "_final_obs": np.array([True])}
            obs, _ = self.env.reset()
        return np.asarray(obs)[None], np.array([reward]), np.array([terminated]), np.array([truncated]), info


def _as_vector(env: gym.Env | gym.vector.VectorEnv):
    """``env`` itself if it is a vector env that resets sub-envs within the step, else a vector of one."""
    if not isinstance(env, gym.vector.VectorEnv):
        return _OneEnv(env)
    if env.metadata.get("autoreset_mode") != gym.vector.AutoresetMode.SAME_STEP:
        raise ValueError("a vector env must reset within the step (metadata autoreset_mode SAME_STEP)")
    return env


def train_dqn(
    env: gym.Env | gym.vector.VectorEnv,
    config: DQNConfig,
    *,
    seed: int,
    eval_fn: Callable[[Policy], Any] | None = None,
    eval_every: int | None = None,
    progress_desc: str | None = None,
) -> DQNResult:
    """Train a Q-network on ``env`` by Algorithm 6 of thesis 002 (Algorithm 5 with ``replay=False``).

    One environment step, then (once learning has started) one gradient step: on a minibatch of
    ``batch_size`` transitions drawn from replay, or on the current transition alone without replay.
    Actions are epsilon-greedy with ``argmax`` (E5) under :func:`epsilon_schedule`; targets come from
    :func:`td_targets` on ``s_{j+1}`` (E6), through the target network when ``config`` has one.

    With a vector env of ``n`` copies (gymnasium ``VectorEnv``, same-step autoreset), each round
    steps all copies, stores their ``n`` transitions and makes ``n`` gradient steps, so that the
    ratio of updates to transitions stays one; ``total_steps`` counts transitions. A single env is
    a vector of one, which is Algorithm 6 exactly.

    Parameters
    ----------
    env
        A gymnasium env, or vector env, with a ``Discrete`` action space and a ``Box`` observation
        space (observations are flattened to float32 vectors). It is reset with ``seed`` once.
    config
        The run's settings; :data:`DT_DQN` and :data:`DQN_TGT` are the spec's two configurations.
    seed
        Seeds the env, the network initialisation (torch), exploration, replay and the evaluation
        policy's exploration; the same seed gives the same weights bit for bit on one machine.
        Sets torch to one thread (:func:`thesis_lib.core.seeding.seed_everything`).
    eval_fn
        Called as ``eval_fn(policy)`` at step 0, every ``eval_every`` steps and at the end, with
        ``policy`` the network's greedy policy (batch observations -> actions; epsilon_test
        exploration when that is > 0); its return values make ``eval_curve``. The policy reads the
        current weights, so ``eval_fn`` must use it before returning.
    eval_every
        Steps between evaluations (a multiple of the number of copies); needs ``eval_fn``.
        ``None``: only at the start and the end.
    progress_desc
        Label of the progress bar (:func:`thesis_lib.core.progress.progress`).
    """
    if not isinstance(config, DQNConfig):
        raise ValueError(f"config must be a DQNConfig, got {type(config).__name__}")
    if not is_int(seed):
        raise ValueError(f"seed must be an int, got {seed!r}")
    envs = _as_vector(env)
    n_envs = envs.num_envs
    if eval_every is not None and (
        eval_fn is None or not is_int(eval_every) or eval_every < 1 or eval_every % n_envs
    ):
        raise ValueError(
            f"eval_every must be a multiple of the {n_envs} env copies and needs eval_fn, got {eval_every!r}"
        )
    if config.total_steps % n_envs:
        raise ValueError(f"config.total_steps must be a multiple of the {n_envs} env copies")
    if not isinstance(envs.single_action_space, gym.spaces.Discrete):
        raise ValueError(f"env.action_space must be Discrete, got {envs.single_action_space}")
    if not isinstance(envs.single_observation_space, gym.spaces.Box):
        raise ValueError(f"env.observation_space must be Box, got {envs.single_observation_space}")
    start = time.perf_counter()
    n_actions = int(envs.single_action_space.n)
    obs_dim = int(np.prod(envs.single_observation_space.shape))

    # Independent streams: exploration, replay, evaluation policy; torch for the initial weights.
    seed_everything(int(seed))
    streams = np.random.SeedSequence(int(seed)).spawn(3)
    explore_rng, replay_rng, eval_rng = (np.random.default_rng(stream) for stream in streams)

    q_network = QNetwork(obs_dim, n_actions, config.hidden, init=config.init)  # line 1: random weights
    target_network = None
    if config.target_network is not None:
        target_network = copy.deepcopy(q_network).requires_grad_(False)
    optimizer = _optimizer(q_network, config)
    buffer = (
        ReplayBuffer(config.experience_size, obs_dim, rng=replay_rng, replacement=config.replacement)
        if config.replay
        else None
    )  # Algorithm 6, line 2
    act_greedily = greedy_policy(q_network)
    eval_policy = greedy_policy(q_network, epsilon=config.epsilon_test, rng=eval_rng)

    eval_curve: list[tuple[int, Any]] = []
    if eval_fn is not None:
        eval_curve.append((0, eval_fn(eval_policy)))
    episode_returns: list[float] = []
    episode_lengths: list[int] = []
    losses: list[float] = []
    loss_steps: list[int] = []
    n_updates = 0
    episode_return, episode_length = np.zeros(n_envs), np.zeros(n_envs, dtype=np.int64)

    def gradient_step(batch: Batch, step: int) -> None:
        nonlocal n_updates
        # TD targets on s_{j+1} (line 10, erratum E6), from the target network when there is one
        obs_b, next_obs_b = torch.from_numpy(batch.obs), torch.from_numpy(batch.next_obs)
        with torch.no_grad():
            next_q = (target_network or q_network)(next_obs_b)
            targets = td_targets(
                torch.from_numpy(batch.rewards), next_q, torch.from_numpy(batch.terminal), config.gamma
            )
        # gradient step on the error of the taken actions only (line 11)
        q_taken = q_network(obs_b).gather(1, torch.from_numpy(batch.actions)[:, None]).squeeze(1)
        loss = _loss(config, q_taken, targets)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        n_updates += 1
        losses.append(loss.item())
        loss_steps.append(step)
        # target network: hard sync theta' <- theta, or soft theta' <- tau theta + (1 - tau) theta'
        if config.target_network == "hard" and n_updates % config.sync_every == 0:
            target_network.load_state_dict(q_network.state_dict())
        elif config.target_network == "soft":
            with torch.no_grad():
                for target_param, param in zip(target_network.parameters(), q_network.parameters()):
                    target_param.lerp_(param, config.tau)

    obs = np.asarray(envs.reset(seed=int(seed))[0], dtype=np.float32).reshape(n_envs, -1)  # observe s_0
    rounds = range(0, config.total_steps, n_envs)
    for step in progress(rounds, desc=progress_desc or "DQN", total=len(rounds)):
        # epsilon-greedy actions (Algorithm 6, line 6; argmax, erratum E5), one age per transition
        epsilon = np.array(
            [
                epsilon_schedule(
                    step + i,
                    burnin=config.burnin,
                    total_steps=config.total_steps,
                    epsilon_min=config.epsilon_min,
                )
                for i in range(n_envs)
            ]
        )
        explore = explore_rng.random(n_envs) < epsilon
        actions = np.where(explore, explore_rng.integers(n_actions, size=n_envs), 0)
        if not explore.all():
            actions = np.where(explore, actions, act_greedily(obs))

        # execute a_t, observe r_t and s_{t+1} (line 7); an ended episode's s_{t+1} is its final obs
        next_obs, rewards, terminated, truncated, info = envs.step(actions)
        next_obs = np.asarray(next_obs, dtype=np.float32).reshape(n_envs, -1)
        ended = np.asarray(terminated) | np.asarray(truncated)
        successor = next_obs.copy()
        if ended.any():
            final = np.asarray(info["final_obs"][ended].tolist(), dtype=np.float32).reshape(-1, obs_dim)
            successor[ended] = final
        episode_return += rewards
        episode_length += 1

        for i in range(n_envs):
            # the transitions to learn from: a minibatch from replay (lines 8-9), or the current one (Alg. 5)
            batch = None
            if buffer is not None:
                buffer.add(obs[i], int(actions[i]), float(rewards[i]), successor[i], bool(terminated[i]))
                if len(buffer) >= config.start_learn_threshold:
                    batch = buffer.sample(config.batch_size)
            else:
                batch = Batch(
                    obs[i : i + 1],
                    actions[i : i + 1].astype(np.int64),
                    np.array([rewards[i]], dtype=np.float32),
                    successor[i : i + 1],
                    np.array([bool(terminated[i])]),
                )
            if batch is not None:
                gradient_step(batch, step + i)

        for i in np.nonzero(ended)[0]:  # the env has already observed a fresh s_0
            episode_returns.append(float(episode_return[i]))
            episode_lengths.append(int(episode_length[i]))
            episode_return[i], episode_length[i] = 0.0, 0
        obs = next_obs

        if eval_fn is not None and eval_every is not None and (step + n_envs) % eval_every == 0:
            eval_curve.append((step + n_envs, eval_fn(eval_policy)))

    if eval_fn is not None and eval_curve[-1][0] != config.total_steps:
        eval_curve.append((config.total_steps, eval_fn(eval_policy)))
    return DQNResult(
        network=q_network,
        config=config,
        seed=int(seed),
        eval_curve=eval_curve,
        episode_returns=np.array(episode_returns, dtype=float),
        episode_lengths=np.array(episode_lengths, dtype=np.int64),
        losses=np.array(losses, dtype=np.float32),
        loss_steps=np.array(loss_steps, dtype=np.int64),
        wall_time_s=time.perf_counter() - start,
    )
