"""Speed of the DeepTraffic re-implementation, against highway-env measured in the same run.

    .venv/bin/python benchmarks/deeptraffic_speed.py [--runs 500] [--frames 2000] [--json]

Measures (one process, one thread):
- the batched evaluation protocol: ``runs`` x ``frames`` frames of the do-nothing policy
  (target: the full 500 x 2000 evaluation of one policy in 5 s or less on one core);
- the same with 10 clones of the ego (the game's ``otherAgents``), which the policy also drives;
- the gymnasium view (one road): decisions per second, and frames per second (30 per decision);
- the vector env with 10 and with 50 roads (DQN's grid input, random actions): transitions per
  second (why DT-DQN and the SB3 reference step 50 roads at once);
- highway-env's ``highway-fast-v0``: steps (decisions) per second, with random actions.

It prints each rate and the ratios between them. This is a benchmark, not a test: timings on shared
machines are noisy, so only the ratios measured in one run are comparable.
"""

from __future__ import annotations

import argparse
import json
import os
import time
import warnings

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

from thesis_lib.highway import deeptraffic as dt  # noqa: E402
from thesis_lib.highway import env as traffic_env


def batched_evaluation(runs: int, frames: int, other_agents: int = 0) -> dict[str, float]:
    config = dt.DeepTrafficConfig(frames_per_run=frames, other_agents=other_agents)
    start = time.perf_counter()
    dt.evaluate(dt.fixed_policy("noop"), config, runs=runs)
    seconds = time.perf_counter() - start
    return {"seconds": seconds, "frames_per_s": runs * frames / seconds}


def single_env(decisions: int) -> dict[str, float]:
    env = gym.make("thesis_lib/DeepTraffic-v0")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    for _ in range(decisions):
        _, _, terminated, truncated, _ = env.step(int(rng.integers(5)))
        if terminated or truncated:
            env.reset()
    seconds = time.perf_counter() - start
    frames_per_decision = env.unwrapped.config.frames_per_decision
    return {"decisions_per_s": decisions / seconds, "frames_per_s": decisions * frames_per_decision / seconds}


def vector_env(n_envs: int, transitions: int) -> dict[str, float]:
    envs = traffic_env.DeepTrafficVectorEnv(n_envs, observation="grid", reward="deeptraffic")
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    steps = max(1, transitions // n_envs)
    start = time.perf_counter()
    for _ in range(steps):
        envs.step(rng.integers(len(dt.ACTIONS), size=n_envs))
    seconds = time.perf_counter() - start
    return {"transitions_per_s": steps * n_envs / seconds}


def highway_env(steps: int) -> dict[str, float]:
    import highway_env  # noqa: F401  (registers the environments)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env = gym.make("highway-fast-v0")
        env.reset(seed=0)
        start = time.perf_counter()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                env.reset()
        seconds = time.perf_counter() - start
    return {"decisions_per_s": steps / seconds}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=500)
    parser.add_argument("--frames", type=int, default=2000)
    parser.add_argument("--decisions", type=int, default=1000, help="steps of each single env")
    parser.add_argument("--transitions", type=int, default=3000, help="transitions of each vector env")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass
    result = {
        "batched": batched_evaluation(args.runs, args.frames),
        "batched_clones": batched_evaluation(args.runs, args.frames, dt.MAX_OTHER_AGENTS),
        "single": single_env(args.decisions),
        "vector_10": vector_env(10, args.transitions),
        "vector_50": vector_env(50, args.transitions),
        "highway_fast": highway_env(args.decisions),
    }
    result["ratios"] = {
        "batched_over_single_frames": result["batched"]["frames_per_s"] / result["single"]["frames_per_s"],
        "clones_over_none_seconds": result["batched_clones"]["seconds"] / result["batched"]["seconds"],
        "vector_50_over_10_transitions": result["vector_50"]["transitions_per_s"]
        / result["vector_10"]["transitions_per_s"],
        "single_over_highway_decisions": result["single"]["decisions_per_s"]
        / result["highway_fast"]["decisions_per_s"],
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    b, s, h, r = result["batched"], result["single"], result["highway_fast"], result["ratios"]
    print(
        f"batched evaluation: {args.runs} runs x {args.frames} frames in {b['seconds']:.2f} s "
        f"({b['frames_per_s']:,.0f} frames/s; target <= 5 s for 500 x 2000)"
    )
    print(
        f"  with {dt.MAX_OTHER_AGENTS} clones:    {result['batched_clones']['seconds']:.2f} s "
        f"({r['clones_over_none_seconds']:.2f}x the time without)"
    )
    print(f"single env:         {s['decisions_per_s']:,.0f} decisions/s ({s['frames_per_s']:,.0f} frames/s)")
    print(
        f"vector env:         {result['vector_10']['transitions_per_s']:,.0f} transitions/s with 10 roads, "
        f"{result['vector_50']['transitions_per_s']:,.0f} with 50 ({r['vector_50_over_10_transitions']:.1f}x)"
    )
    print(f"highway-fast-v0:    {h['decisions_per_s']:,.0f} decisions/s")
    print(f"ratio batched / single (frames):       {r['batched_over_single_frames']:.1f}x")
    print(f"ratio single / highway-fast (decisions): {r['single_over_highway_decisions']:.1f}x")


if __name__ == "__main__":
    main()
