"""How long ``python -m thesis_lib list`` takes, against the interpreter's own start-up and a Part's import.

    .venv/bin/python benchmarks/cli_list.py [--repeats 5] [--json]

Listing the book's figure ids reads each Part's catalog only (``tests/test_layout.py`` checks that it
imports no Part, torch or pymunk); the design asks for an answer in under a second. The script times,
in fresh processes run alternately, the interpreter starting and exiting (``python -c pass``), the
listing, and importing one Part's figures (``thesis_lib.navigation.plots``: torch, pymunk and
matplotlib), and prints the medians and their ratios to the start-up. This is a benchmark, not a
test: timings on shared machines are noisy.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

COMMANDS = {
    "start-up": [sys.executable, "-c", "pass"],
    "list": [sys.executable, "-m", "thesis_lib", "list"],
    "import Part II": [sys.executable, "-c", "import thesis_lib.navigation.plots"],
}


def wall_time(command: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs of each command (default 5)")
    parser.add_argument("--json", action="store_true", help="print JSON")
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats must be at least 1, got {args.repeats}")
    times: dict[str, list[float]] = {name: [] for name in COMMANDS}
    for command in COMMANDS.values():
        wall_time(command)  # warm the file cache and the bytecode
    for _ in range(args.repeats):
        for name, command in COMMANDS.items():
            times[name].append(wall_time(command))
    medians = {name: statistics.median(t) for name, t in times.items()}
    result = {
        "median_s": medians,
        "ratio_to_start_up": {n: m / medians["start-up"] for n, m in medians.items()},
    }
    if args.json:
        print(json.dumps(result, indent=1))
        return
    for name, median in medians.items():
        print(f"{name:15s} {median:6.2f} s  ({result['ratio_to_start_up'][name]:5.1f} x start-up)")


if __name__ == "__main__":
    main()
