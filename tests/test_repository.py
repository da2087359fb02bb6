"""What a newcomer finds in the repository: the licences, the citation file, the package's metadata."""

import tomllib

import yaml
from conftest import ROOT


def test_the_code_and_the_book_have_their_licences_and_the_package_says_so():
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    assert "CC BY 4.0" in (ROOT / "LICENSE-CONTENT.md").read_text()
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert project["project"]["license"] == "MIT" and project["project"]["license-files"] == ["LICENSE"]
    assert any(r.startswith("setuptools>=77") for r in project["build-system"]["requires"])  # reads PEP 639
    assert project["project"]["requires-python"] == ">=3.11"
    assert set(project["project"]["optional-dependencies"]) >= {"book", "lab", "cluster", "dev"}
    assert project["project"]["scripts"]["thesis-lib"] == "thesis_lib.cli:main"
    pinned = [d for d in project["project"]["dependencies"] if "==" in d]
    assert not pinned, f"exact pins belong in environment.lock, not pyproject.toml: {pinned}"


def test_the_citation_file_names_the_three_theses_of_the_bibliography():
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert citation["cff-version"] == "1.2.0" and citation["license"] == "MIT"
    theses = {r["title"] for r in citation["references"] if r["type"] == "thesis"}
    bibliography = (ROOT / "book" / "references.bib").read_text()
    assert len(theses) == 3
    for title in theses:
        assert title.replace("UGV", "{UGV}") in bibliography, title
