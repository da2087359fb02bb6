"""environment.lock pins, exactly, every dependency that pyproject.toml names."""

import re
import tomllib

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
