"""Progress: bars on a terminal, lines in a log, nothing in CI or in a page's output."""

import sys

from thesis_lib.core import progress


def test_the_mode_follows_the_switch_ci_the_kernel_and_the_terminal(monkeypatch):
    monkeypatch.setenv("THESIS_PROGRESS", "1")
    assert progress.mode() == "bar"
    monkeypatch.setenv("THESIS_PROGRESS", "0")
    assert progress.mode() == "off"
    monkeypatch.delenv("THESIS_PROGRESS")
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.delitem(sys.modules, "ipykernel", raising=False)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False, raising=False)
    assert progress.mode() == "lines"
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    assert progress.mode() == "bar"
    monkeypatch.setitem(sys.modules, "ipykernel", object())  # a page being built
    assert progress.mode() == "off"
    monkeypatch.delitem(sys.modules, "ipykernel")
    monkeypatch.setenv("CI", "true")
    assert progress.mode() == "off"


def test_a_log_gets_a_line_at_the_start_and_the_end_with_the_time_left_between(capsys, monkeypatch):
    clock = iter([0.0, 30.0, 61.0, 62.0])  # start, after item 1, after item 2, after item 3
    monkeypatch.setattr(progress.time, "monotonic", lambda: next(clock))
    assert list(progress._lines(iter("abc"), "FQI", 3)) == ["a", "b", "c"]
    lines = capsys.readouterr().err.splitlines()
    assert lines == [
        "FQI: started, 3 to do",
        "FQI: 2/3 (67%), 1:01 elapsed, about 0:30 left",
        "FQI: 3/3 (100%), 1:02 elapsed",
    ]
    clock = iter([0.0, 1.0, 2.0])
    assert list(progress._lines(iter("ab"), "jobs", 2, every=0.0)) == ["a", "b"]  # a line per finished job
    assert len(capsys.readouterr().err.splitlines()) == 3
    assert list(progress.progress([1, 2], desc="quiet", total=2)) == [1, 2]  # the tests run with progress off
    assert capsys.readouterr().err == ""


def test_a_page_silences_the_progress_of_the_workers_it_starts():
    import subprocess

    code = (
        "import os, sys, types; sys.modules['ipykernel'] = types.ModuleType('ipykernel'); "
        "os.environ.pop('THESIS_PROGRESS', None); from thesis_lib.core import progress; "
        "print(os.environ.get('THESIS_PROGRESS'), progress.mode())"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["0", "off"]  # and a worker inherits THESIS_PROGRESS=0
