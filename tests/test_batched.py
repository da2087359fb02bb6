"""Several seeds trained as one batched model give the runs of separate training, to rounding."""

from __future__ import annotations

import numpy as np
import pytest

from thesis_lib.navigation import batched, ddpg
from thesis_lib.navigation.env import MaplessNavEnv, NavConfig

CONFIG = ddpg.DDPGConfig(
    net=ddpg.NetConfig(topology="mlp", width=32, norm="none"),
    noise=ddpg.NoiseConfig(mode="gaussian", sigma=0.2, eps_decay=1.0),
    td3=True,
    tau=0.005,
    actor_lr=1e-3,
    critic_lr=1e-3,
    batch_size=32,
    warmup=150,
    warmup_actions="uniform",
    total_steps=450,
    eval_every=450,
    eval_episodes=2,
)
ENV = NavConfig(reward_progress=10.0, shaping="none", step_cost=0.0)


def test_batched_seeds_are_the_separate_runs_to_rounding():
    # A batched matrix product may sum in another order than a separate one, so weights agree to
    # float32 rounding (about 1e-7 after these 300 updates); the episodes they play are then the same,
    # outcome for outcome. Over long runs the difference grows, as in any chaotic process: a short run.
    seeds = [3, 4, 5]
    separate = [ddpg.train(MaplessNavEnv(ENV), CONFIG, seed=s, eval_env=MaplessNavEnv(ENV)) for s in seeds]
    together = batched.train_seeds(
        [MaplessNavEnv(ENV) for _ in seeds],
        CONFIG,
        seeds=seeds,
        eval_envs=[MaplessNavEnv(ENV) for _ in seeds],
    )
    for a, b in zip(separate, together):
        assert a.seed == b.seed and a.n_updates == b.n_updates == 301
        np.testing.assert_array_equal(a.episodes["outcome"], b.episodes["outcome"])
        np.testing.assert_array_equal(a.episodes["steps"], b.episodes["steps"])
        np.testing.assert_allclose(a.episodes["return"], b.episodes["return"], rtol=1e-4, atol=1e-4)
        np.testing.assert_allclose(a.episodes["critic_loss"], b.episodes["critic_loss"], rtol=1e-4)
        for key in a.actor_state:
            np.testing.assert_allclose(a.actor_state[key], b.actor_state[key], rtol=0, atol=1e-5, err_msg=key)
        np.testing.assert_array_equal(a.evaluations["success_rate"], b.evaluations["success_rate"])
    # and the seeds are different runs
    assert not np.allclose(
        together[0].actor_state["merge.0.weight"], together[1].actor_state["merge.0.weight"]
    )


def test_the_batched_trainer_refuses_what_it_cannot_batch():
    with pytest.raises(ValueError, match='topology="mlp" and norm="none"'):
        batched.train_seeds([MaplessNavEnv(ENV)], ddpg.DDPGConfig(total_steps=10), seeds=[1])
    with pytest.raises(ValueError, match="distinct ints"):
        batched.train_seeds([MaplessNavEnv(ENV)] * 2, CONFIG, seeds=[1, 1])
    with pytest.raises(ValueError, match="one env and one eval_envs entry per seed"):
        batched.train_seeds([MaplessNavEnv(ENV)], CONFIG, seeds=[1, 2])
