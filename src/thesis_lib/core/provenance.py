"""What made a result: the commit, the library's code, the installed packages, the profile, the machine.

A figure's data (its JSON, from :func:`thesis_lib.book.reproduce` or a book build), the page "How this
build ran" and every stored run (:mod:`thesis_lib.core.references`) carry :func:`provenance`, so that a
number can be traced to the code and the environment that computed it.
"""

from __future__ import annotations

import datetime
import importlib.metadata
import os
import platform
import subprocess
from pathlib import Path

from thesis_lib.core.profiles import current_profile
from thesis_lib.core.runner import environment_fingerprint, library_fingerprint

#: The packages whose versions a result names (all of them are in the environment's fingerprint).
KEY_PACKAGES = (
    "numpy",
    "scipy",
    "scikit-learn",
    "torch",
    "gymnasium",
    "pymunk",
    "highway-env",
    "stable-baselines3",
    "joblib",
    "matplotlib",
    "jupyter-book",
)


#: The source checkout that holds this package (an editable install's): src/thesis_lib/core/ -> it.
CHECKOUT = Path(__file__).resolve().parents[3]


def commit() -> str:
    """The checkout's commit, marked where ``src/`` has uncommitted changes; "unknown" outside a git
    checkout (an installed package)."""
    root = CHECKOUT
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "src"],
            cwd=root,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return f"{head} with uncommitted changes to src/" if dirty else head


def _version(package: str) -> str:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def machine() -> str:
    """``"2 CPUs, x86_64, Python 3.11.7"``."""
    return f"{os.cpu_count()} CPUs, {platform.machine()}, Python {platform.python_version()}"


def provenance(profile: str | None = None) -> dict[str, object]:
    """The commit, the library's and the environment's fingerprints, Python's and the key packages'
    versions, the profile, the core count and the date (UTC) of a result computed now."""
    return {
        "commit": commit(),
        "library": library_fingerprint(),
        "environment": environment_fingerprint(),
        "python": platform.python_version(),
        "packages": {p: _version(p) for p in KEY_PACKAGES},
        "profile": current_profile(profile),
        "cpus": os.cpu_count(),
        "machine": platform.machine(),
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
    }
