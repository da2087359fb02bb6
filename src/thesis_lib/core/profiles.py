"""Run profiles: one name, read from ``THESIS_PROFILE``, sets every budget of every experiment.

- ``smoke``: every code path runs; the whole book executes in a few minutes on 2 cores (CI uses it).
- ``book`` (default): the budgets the rendered book is built with, faithful to each thesis's protocol
  and sized so that a cold build finishes on a 2-core laptop.
- ``thesis``: the thesis's own scale where it differs (hours).

Experiments ask for their budget with :func:`budget`, e.g. ``budget("background")["td_episodes"]``.
A Part adds its own entry to :data:`BUDGETS`, with a value for each of the three profiles.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from types import MappingProxyType

ENV_VAR = "THESIS_PROFILE"
DEFAULT_PROFILE = "book"
PROFILES: tuple[str, ...] = ("smoke", "book", "thesis")

# experiment -> profile -> budget. Every experiment must define all three profiles.
BUDGETS: Mapping[str, Mapping[str, Mapping[str, int]]] = MappingProxyType(
    {
        "background": MappingProxyType(
            {
                # random MDPs for VI vs PI (thesis 002 Theorem 1), and the grid world of the
                # SARSA / Q-learning curves (Algorithms 3 and 4).
                "smoke": MappingProxyType(
                    {"random_mdps": 3, "td_seeds": 3, "td_episodes": 300, "eval_every": 50}
                ),
                "book": MappingProxyType(
                    {"random_mdps": 20, "td_seeds": 10, "td_episodes": 3000, "eval_every": 50}
                ),
                "thesis": MappingProxyType(
                    {"random_mdps": 100, "td_seeds": 30, "td_episodes": 20000, "eval_every": 200}
                ),
            }
        ),
        "pvf": MappingProxyType(
            {
                # thesis 000 ch. 6: sample_percent scales the episodes of each experiment's random walk
                # (100 = the thesis's 1000 x 150, 10000 x 15 and 150000 x 1); the thesis ran each once.
                # ablation_seeds: the first seeds that the ablation over the unstated choices reruns
                # (spec sec. 8.2 asks >= 10; the book cuts it to fit its build budget).
                # scaling_*: the largest grid of the PVF scaling study and the largest one the dense
                # eigensolver runs on; larger_seeds: the seeds of the larger-domain transfer runs.
                "smoke": MappingProxyType(
                    {
                        "sample_percent": 10,
                        "seeds": 2,
                        "ablation_seeds": 1,
                        "scaling_max_states": 5_000,
                        "scaling_dense_max": 1_500,
                        "larger_seeds": 1,
                    }
                ),
                "book": MappingProxyType(
                    {
                        "sample_percent": 100,
                        "seeds": 10,
                        "ablation_seeds": 5,
                        "scaling_max_states": 100_000,
                        "scaling_dense_max": 4_000,
                        "larger_seeds": 3,
                    }
                ),
                "thesis": MappingProxyType(
                    {
                        "sample_percent": 100,
                        "seeds": 30,
                        "ablation_seeds": 10,
                        "scaling_max_states": 400_000,
                        "scaling_dense_max": 6_000,
                        "larger_seeds": 10,
                    }
                ),
            }
        ),
        "navigation": MappingProxyType(
            {
                # thesis 001 ch. 5, reconstructed (spec sec. 5.6, 8.1): env steps of a training run (the
                # thesis's recipe; working_steps and working_seeds: the working agent of issue 19), the
                # networks' widths (the thesis topology at reduced widths: the book trains 128/32, half
                # the spec's 256/64, and measures the difference in an ablation), batch,
                # warm-up, the periodic evaluation during training, training seeds per sensor, episodes
                # of each evaluation suite, the ablations' steps and seeds, and the deployment checks.
                # all_ablations: 0 runs only the ablations the issue asks for (reward form, 1/d; the
                # exploration mean needs no training), 1 also the others (C7, C9, C13, C15, widths):
                # the book profile cannot afford them within its build budget.
                "smoke": MappingProxyType(
                    {
                        "train_steps": 1_000,
                        "working_steps": 1_000,
                        "working_seeds": 2,
                        "width": 64,
                        "branch_width": 16,
                        "batch_size": 64,
                        "warmup": 200,
                        "eval_every": 500,
                        "eval_episodes": 3,
                        "seeds": 1,
                        "suite_episodes": 6,
                        "ablation_steps": 1_000,
                        "ablation_seeds": 1,
                        "all_ablations": 1,
                        "sweep_episodes": 4,
                        "early_episodes": 4,
                        "parity_states": 500,
                        "latency_calls": 200,
                        "node_steps": 60,
                    }
                ),
                "book": MappingProxyType(
                    {
                        "train_steps": 30_000,
                        "working_steps": 100_000,
                        "working_seeds": 3,
                        "width": 128,
                        "branch_width": 32,
                        "batch_size": 64,
                        "warmup": 1_000,
                        "eval_every": 5_000,
                        "eval_episodes": 20,
                        "seeds": 2,
                        "suite_episodes": 200,
                        "ablation_steps": 30_000,
                        "ablation_seeds": 1,
                        "all_ablations": 0,
                        "sweep_episodes": 100,
                        "early_episodes": 30,
                        "parity_states": 10_000,
                        "latency_calls": 2_000,
                        "node_steps": 600,
                    }
                ),
                "thesis": MappingProxyType(
                    {
                        "train_steps": 300_000,
                        "working_steps": 300_000,
                        "working_seeds": 5,
                        "width": 512,
                        "branch_width": 100,
                        "batch_size": 32,
                        "warmup": 1_000,
                        "eval_every": 5_000,
                        "eval_episodes": 50,
                        "seeds": 3,
                        "suite_episodes": 200,
                        "ablation_steps": 300_000,
                        "ablation_seeds": 3,
                        "all_ablations": 1,
                        "sweep_episodes": 200,
                        "early_episodes": 50,
                        "parity_states": 10_000,
                        "latency_calls": 10_000,
                        "node_steps": 1_500,
                    }
                ),
            }
        ),
        "highway": MappingProxyType(
            {
                # thesis 002 ch. 5, reconstructed (spec sec. 4.8): FQI batch sizes and iterations,
                # extra-trees size, evaluation runs, DQN transitions; the highway-env cross-check.
                # batch_r_seeds: seeds of FQI on batch R (Fig 5.5a), the main experiment's included; the
                # book profile cannot afford more than its one within its 15-minute build.
                # clone_counts: numbers of clones of the ego (otherAgents) evaluated beside none.
                "smoke": MappingProxyType(
                    {
                        "batch_transitions": 1_320,
                        "fqi_iterations": 3,
                        "n_trees": 10,
                        "min_samples_split": 5,
                        "eval_runs": 20,
                        "dqn_steps": 3_000,
                        "dqn_eval_every": 1_000,
                        "dqn_eval_runs": 10,
                        "tree_transitions": 660,
                        "tree_iterations": 6,
                        "tree_eval_runs": 10,
                        "highway_env_transitions": 120,
                        "highway_env_dqn_steps": 200,
                        "highway_env_episodes": 2,
                        "highway_env_fqi_iterations": 3,
                        "seeds": 2,
                        "batch_r_seeds": 1,
                        "clone_counts": (10,),
                    }
                ),
                "book": MappingProxyType(
                    {
                        "batch_transitions": 19_800,
                        "fqi_iterations": 20,
                        "n_trees": 50,
                        "min_samples_split": 5,
                        "eval_runs": 500,
                        "dqn_steps": 50_000,
                        "dqn_eval_every": 5_000,
                        "dqn_eval_runs": 50,
                        "tree_transitions": 4_950,
                        "tree_iterations": 20,
                        "tree_eval_runs": 100,
                        "highway_env_transitions": 1_500,
                        "highway_env_dqn_steps": 1_500,
                        "highway_env_episodes": 10,
                        "highway_env_fqi_iterations": 10,
                        "seeds": 3,
                        "batch_r_seeds": 1,
                        "clone_counts": (10,),
                    }
                ),
                "thesis": MappingProxyType(
                    {
                        "batch_transitions": 49_500,
                        "fqi_iterations": 30,
                        "n_trees": 50,
                        "min_samples_split": 2,
                        "eval_runs": 500,
                        "dqn_steps": 200_000,
                        "dqn_eval_every": 10_000,
                        "dqn_eval_runs": 50,
                        "tree_transitions": 19_800,
                        "tree_iterations": 30,
                        "tree_eval_runs": 500,
                        "highway_env_transitions": 20_000,
                        "highway_env_dqn_steps": 20_000,
                        "highway_env_episodes": 50,
                        "highway_env_fqi_iterations": 30,
                        "seeds": 5,
                        "batch_r_seeds": 5,
                        "clone_counts": (2, 5, 10),
                    }
                ),
            }
        ),
    }
)


def validate_profile(name: str) -> str:
    """Return ``name`` if it is a known profile, else raise a ``ValueError`` listing the valid ones."""
    if name not in PROFILES:
        raise ValueError(
            f"unknown profile {name!r} (from {ENV_VAR} or --profile); valid profiles: " + ", ".join(PROFILES)
        )
    return name


def current_profile(name: str | None = None) -> str:
    """The profile in force: ``name`` if given, else ``$THESIS_PROFILE``, else ``"book"``."""
    if name is None:
        name = os.environ.get(ENV_VAR, "").strip() or DEFAULT_PROFILE
    return validate_profile(name)


def budget(experiment: str, profile: str | None = None) -> Mapping[str, int]:
    """The budget of ``experiment`` under ``profile`` (default: :func:`current_profile`)."""
    if experiment not in BUDGETS:
        raise ValueError(
            f"unknown experiment {experiment!r}; experiments with budgets: " + ", ".join(BUDGETS)
        )
    return BUDGETS[experiment][current_profile(profile)]
