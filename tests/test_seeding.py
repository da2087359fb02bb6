import numpy as np
import pytest

from thesis_lib.core.seeding import make_rng, spawn_seeds


def test_same_seed_same_stream():
    assert np.array_equal(make_rng(3).random(5), make_rng(3).random(5))
    assert not np.array_equal(make_rng(3).random(5), make_rng(4).random(5))


def test_generator_passes_through():
    rng = np.random.default_rng(0)
    assert make_rng(rng) is rng


def test_missing_seed_is_an_error():
    with pytest.raises(ValueError, match="seed"):
        make_rng(None)


def test_spawned_seeds_are_distinct_and_reproducible():
    seeds = spawn_seeds(7, 50)
    assert seeds == spawn_seeds(7, 50)
    assert len(set(seeds)) == 50
    assert spawn_seeds(7, 3) == seeds[:3]


def test_seed_everything_seeds_python_and_torch():
    import random

    import torch

    from thesis_lib.core.seeding import seed_everything

    seed_everything(11)
    first = (random.random(), torch.rand(3))
    seed_everything(11)
    assert random.random() == first[0] and torch.equal(torch.rand(3), first[1])
    assert torch.get_num_threads() == 1
