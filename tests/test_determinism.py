"""Determinism across processes: the same seed gives the same numbers in two fresh interpreters.

One small stochastic computation per Part runs twice, each time in a new process with an empty cache
(so nothing is read back), and the two results' hashes must be equal. Timing fields, which measure the
machine, are left out of the hash.
"""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import ROOT

SCRIPT = """
import hashlib, json, sys
from thesis_lib.core import registry

TIMING = ("wall", "seconds", "time_s")

def clean(value):
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items() if not any(t in k for t in TIMING)}
    if isinstance(value, list):
        return [clean(v) for v in value]
    return value

part = sys.argv[1]
if part == "background":
    from thesis_lib.background import experiments as bg
    result = bg.td_curves("smoke")
elif part == "pvf":
    from thesis_lib.pvf import experiments as pvf
    result = pvf.transfer_run(pvf.experiment("tilt-against", "smoke"), 3)
elif part == "navigation":
    from thesis_lib.navigation import experiments as nav
    result = nav.train_run(nav.rung_config("smoke", nav.WORKING), 5).result
else:
    from thesis_lib.highway import deeptraffic as dt
    from thesis_lib.highway import experiments as hw
    config = hw.protocol("smoke")
    result = hw.collect_batch(dt.fixed_policy("random", seed=4), config.env, 660, 4)
text = json.dumps(clean(registry.to_jsonable(result)), sort_keys=True)
print(hashlib.sha256(text.encode()).hexdigest())
"""


def _hash(part: str, cache) -> str:
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, part],
        cwd=ROOT,
        env={"THESIS_CACHE_DIR": str(cache), "THESIS_PROFILE": "smoke", "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout.strip().splitlines()[-1]


@pytest.mark.parametrize("part", ["background", "pvf", "navigation", "highway"])
def test_the_same_seed_gives_the_same_result_in_two_fresh_processes(part, tmp_path):
    first, second = _hash(part, tmp_path / "a"), _hash(part, tmp_path / "b")
    assert len(first) == 64 and first == second
