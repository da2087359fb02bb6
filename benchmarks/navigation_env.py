"""Speed of the 2-D navigation environment (thesis 001 sec. 5.2.3; spec sec. 4.2).

    .venv/bin/python benchmarks/navigation_env.py [--steps 20000] [--seed 0] [--json]

For the kinematic (training, E0) and the dynamic (E1 body) robot, each with the laser and the depth
sensor, it runs ``--steps`` control steps of uniformly random actions, resetting when an episode
ends, and prints control steps per second counting only ``step()`` calls, the same with the resets
included, the cost of one step in milliseconds and the cost of one full reset. The spec measured
about 0.13 ms per control step (4 substeps, 16 rays, 10 obstacles, pymunk 7.4). The suites E3 and
E4-60 are timed as well, since they are the costliest. This is a benchmark, not a test: timings
on shared machines are noisy.
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from thesis_lib.navigation.env import MaplessNavEnv, NavConfig, suite  # noqa: E402


def measure(config: NavConfig, steps: int, seed: int) -> dict[str, float]:
    env = MaplessNavEnv(config)
    rng = np.random.default_rng(seed)
    actions = rng.uniform([0.0, -1.0], [1.0, 1.0], size=(steps, 2)).astype(np.float32)
    env.reset(seed=seed)
    step_time = reset_time = 0.0
    resets = 0
    clock = time.perf_counter
    for action in actions:
        start = clock()
        _, _, terminated, truncated, _ = env.step(action)
        step_time += clock() - start
        if terminated or truncated:
            start = clock()
            env.reset(options={"mode": "full"})
            reset_time += clock() - start
            resets += 1
    return {
        "steps_per_s": steps / step_time,
        "steps_per_s_with_resets": steps / (step_time + reset_time),
        "ms_per_step": 1e3 * step_time / steps,
        "ms_per_reset": 1e3 * reset_time / max(resets, 1),
        "resets": resets,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    cases = {
        f"{dynamics}/{sensor}": NavConfig(dynamics=dynamics, sensor=sensor)
        for dynamics in ("kinematic", "dynamic")
        for sensor in ("laser", "depth")
    }
    cases["E3/laser"] = suite("E3", "laser")
    cases["E4-60/laser"] = suite("E4-60", "laser")
    results = {name: measure(config, args.steps, args.seed) for name, config in cases.items()}
    if args.json:
        print(json.dumps(results))
        return
    print(f"{'case':<18}{'steps/s':>10}{'  incl. resets':>15}{'ms/step':>10}{'ms/reset':>10}{'resets':>8}")
    for name, r in results.items():
        print(
            f"{name:<18}{r['steps_per_s']:>10.0f}{r['steps_per_s_with_resets']:>15.0f}"
            f"{r['ms_per_step']:>10.3f}{r['ms_per_reset']:>10.2f}{r['resets']:>8d}"
        )


if __name__ == "__main__":
    main()
