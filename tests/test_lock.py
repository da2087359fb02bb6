"""environment.lock pins, exactly, every dependency that pyproject.toml names, with versions the public
package index hosts."""

import json
import os
import re
import socket
import subprocess
import sys
import tomllib

import pytest
from conftest import ROOT
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name


def locked() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "environment.lock").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line and not line.startswith("-"):
            match = re.fullmatch(r"([A-Za-z0-9_.\-]+)(\[[^\]]*\])?==(\S+)", line.split(";")[0].strip())
            assert match, f"not an exact pin: {line!r}"
            pins[canonicalize_name(match.group(1))] = match.group(3)
    return pins


def declared() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    requirements = list(project["dependencies"])
    for extra in project.get("optional-dependencies", {}).values():
        requirements += extra
    return [Requirement(r) for r in requirements]


def test_every_declared_dependency_is_pinned_within_its_range():
    pins = locked()
    for requirement in declared():
        name = canonicalize_name(requirement.name)
        assert name in pins, f"{requirement.name} is in pyproject.toml but not in environment.lock"
        version = pins[name].split("+")[0]
        assert requirement.specifier.contains(version, prereleases=True), (requirement, pins[name])


def test_the_issue_s_required_packages_are_pinned():
    pins = locked()
    assert pins["jupyter-book"] == "1.0.4.post1"
    assert pins["torch"].startswith("2.13.0")
    required = [
        "nbclient",
        "jupytext",
        "ipykernel",
        "numpy",
        "scipy",
        "scikit-learn",
        "matplotlib",
        "gymnasium",
        "highway-env",
        "pymunk",
        "tqdm",
        "joblib",
        "onnx",
        "onnxruntime",
        "stable-baselines3",
        "sphinx-proof",
        "sphinxcontrib-bibtex",
        "dask",
        "distributed",
        "pytest",
        "hypothesis",
    ]
    assert not [p for p in required if p not in pins]
    assert not [p for p in pins if p.startswith("nvidia-")], "the CPU build of torch must be pinned"


def test_no_pin_carries_a_local_version_label():
    """A pin such as torch==2.13.0+cpu installs only where a local wheel folder offers it; the bare pin
    matches that wheel and the public index's alike (PEP 440)."""
    assert not [f"{name}=={version}" for name, version in locked().items() if "+" in version]


def _public_index_reachable() -> bool:
    try:
        socket.create_connection(("pypi.org", 443), timeout=5).close()
    except OSError:
        return False
    return True


def test_the_lock_resolves_against_the_public_index_alone(tmp_path):
    """Every pin, resolved by pip against the default public index, with this machine's pip
    configuration and ``PIP_*`` variables switched off (a dry run: nothing is installed)."""
    if not _public_index_reachable():
        pytest.skip("the public package index (pypi.org) cannot be reached from this machine")
    env = {k: v for k, v in os.environ.items() if not k.startswith("PIP_")}
    env["PIP_CONFIG_FILE"] = os.devnull
    report = tmp_path / "report.json"
    command = [sys.executable, "-m", "pip", "install", "--dry-run", "--no-deps", "--ignore-installed"]
    command += ["--quiet", "--disable-pip-version-check", "--report", str(report)]
    done = subprocess.run(
        [*command, "-r", str(ROOT / "environment.lock")], env=env, capture_output=True, text=True, timeout=900
    )
    assert done.returncode == 0, done.stderr[-3000:]
    resolved = {
        canonicalize_name(item["metadata"]["name"]): (
            item["metadata"]["version"],
            item["download_info"]["url"],
        )
        for item in json.loads(report.read_text())["install"]
    }
    assert {name: version for name, (version, _) in resolved.items()} == locked()
    assert all(url.startswith("https://files.pythonhosted.org/") for _, url in resolved.values())
