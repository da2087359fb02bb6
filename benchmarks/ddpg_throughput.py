"""Training throughput of the library's DDPG against stable-baselines3's, on the same env and networks.

    .venv/bin/python benchmarks/ddpg_throughput.py [--steps 4000] [--seeds 3] [--json]

Each trainer runs ``--steps`` env steps of ``thesis_lib/MaplessNav-v0`` (the working agent's reward),
one gradient update per step after a warm-up of 1,000 steps, with two hidden layers of 128 units,
batch 128 and Gaussian exploration, and no evaluation:

- ``sb3 ddpg``: stable-baselines3's DDPG (one seed);
- ``thesis_lib ddpg``: :func:`thesis_lib.navigation.ddpg.train`, plain networks (one seed);
- ``thesis_lib ddpg, N seeds batched``: :func:`thesis_lib.navigation.batched.train_seeds`, counted as
  ``N`` times the steps and updates.

It prints env steps plus updates per second for each, and each one's ratio to stable-baselines3's,
measured in the same run on the same machine (issue 19 asks for at least 1.5). Torch runs on one
thread. This is a benchmark, not a test: timings on shared machines are noisy.
"""

from __future__ import annotations

import argparse
import json
import time

import torch

from thesis_lib.navigation import batched, ddpg
from thesis_lib.navigation.env import MaplessNavEnv, NavConfig
from thesis_lib.navigation.sb3 import train_sb3

WIDTH, BATCH, WARMUP = 128, 128, 1_000
ENV = NavConfig(reward_progress=10.0, shaping="none", step_cost=0.0)


def config(steps: int) -> ddpg.DDPGConfig:
    return ddpg.DDPGConfig(
        net=ddpg.NetConfig(topology="mlp", width=WIDTH, norm="none"),
        noise=ddpg.NoiseConfig(mode="gaussian", sigma=0.2, eps_decay=1.0),
        tau=0.005,
        actor_lr=1e-3,
        critic_lr=1e-3,
        batch_size=BATCH,
        warmup=WARMUP,
        total_steps=steps,
        eval_every=steps,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4_000, help="env steps per run (default 4000)")
    parser.add_argument("--seeds", type=int, default=3, help="seeds of the batched run (default 3)")
    parser.add_argument("--json", action="store_true", help="print JSON")
    args = parser.parse_args()
    if args.steps <= WARMUP or args.seeds < 1:
        parser.error(f"--steps must exceed the warm-up ({WARMUP}) and --seeds be at least 1")
    torch.set_num_threads(1)
    work = args.steps + (args.steps - WARMUP)  # env steps plus updates, per seed
    rates: dict[str, float] = {}

    start = time.perf_counter()
    train_sb3(
        MaplessNavEnv(ENV), algo="ddpg", total_steps=args.steps, width=WIDTH, seed=0,
        learning_starts=WARMUP, batch_size=BATCH, tau=0.005,
    )  # fmt: skip
    rates["sb3 ddpg"] = work / (time.perf_counter() - start)

    start = time.perf_counter()
    ddpg.train(MaplessNavEnv(ENV), config(args.steps), seed=0)
    rates["thesis_lib ddpg"] = work / (time.perf_counter() - start)

    seeds = list(range(args.seeds))
    start = time.perf_counter()
    batched.train_seeds([MaplessNavEnv(ENV) for _ in seeds], config(args.steps), seeds=seeds)
    rates[f"thesis_lib ddpg, {args.seeds} seeds batched"] = args.seeds * work / (time.perf_counter() - start)

    reference = rates["sb3 ddpg"]
    result = {name: {"per_s": rate, "ratio_to_sb3": rate / reference} for name, rate in rates.items()}
    if args.json:
        print(json.dumps(result, indent=1))
        return
    for name, r in result.items():
        print(f"{name:<36} {r['per_s']:8.0f} env steps + updates per s   x{r['ratio_to_sb3']:.2f} of sb3")


if __name__ == "__main__":
    main()
