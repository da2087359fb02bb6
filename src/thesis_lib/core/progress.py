"""Progress for long loops: tqdm bars on an interactive terminal, plain lines in a log file, nothing in CI
or in a notebook's output.

``THESIS_PROGRESS=1`` forces the bars on, ``THESIS_PROGRESS=0`` forces everything off. Otherwise a
terminal gets tqdm's bar; a standard error that is not a terminal (``make book > build.log 2>&1``,
``nohup``, a cluster job) gets one line when a loop starts and one at most every
:data:`LINE_EVERY_S` seconds after (one per item for a loop of at most :data:`EACH_UP_TO` items,
such as a list of jobs), with the count, the elapsed time and an estimate of the time left;
``CI`` set, or a Jupyter kernel (a page being built) and the workers it starts, get nothing.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterable, Iterator
from typing import TypeVar

from tqdm.std import tqdm

T = TypeVar("T")

# A page being executed (a Jupyter kernel) shows no progress, nor do the worker processes it starts: a
# job that runs a sweep of its own inside a worker would otherwise write its lines to the worker's
# standard error, which the kernel captures into the page.
if "ipykernel" in sys.modules:
    os.environ.setdefault("THESIS_PROGRESS", "0")

#: Seconds between two progress lines in a log.
LINE_EVERY_S = 60.0
#: A loop of at most this many items (jobs, iterations) gets a line per item in a log.
EACH_UP_TO = 100


def mode() -> str:
    """``"bar"``, ``"lines"`` or ``"off"``, as the module docstring says."""
    forced = os.environ.get("THESIS_PROGRESS", "").strip()
    if forced in {"0", "1"}:
        return "bar" if forced == "1" else "off"
    if os.environ.get("CI") or "ipykernel" in sys.modules:
        return "off"
    return "bar" if sys.stderr.isatty() else "lines"


def progress(
    iterable: Iterable[T], *, desc: str, total: int | None = None, each: bool = False
) -> Iterator[T]:
    """``iterable`` with its progress shown as :func:`mode` says, labelled ``desc``; in a log, a line
    for each item where ``each`` (a loop of long jobs)."""
    shown = mode()
    if shown == "bar":
        return iter(tqdm(iterable, desc=desc, total=total, leave=False))
    if shown == "lines":
        return _lines(
            iterable, desc, total if total is not None else _length(iterable), 0.0 if each else LINE_EVERY_S
        )
    return iter(iterable)


def _length(iterable: Iterable) -> int | None:
    try:
        return len(iterable)  # type: ignore[arg-type]
    except TypeError:
        return None


def _clock(seconds: float) -> str:
    minutes, seconds = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{seconds:02d}" if hours else f"{minutes}:{seconds:02d}"


def _lines(iterable: Iterable[T], desc: str, total: int | None, every: float = LINE_EVERY_S) -> Iterator[T]:
    """``iterable``, writing a line to standard error when it starts, at most every ``every`` seconds,
    and when it ends: ``desc: 12/40 (30%), 2:05 elapsed, about 4:52 left``."""
    of = f"/{total}" if total else ""
    print(f"{desc}: started" + (f", {total} to do" if total else ""), file=sys.stderr, flush=True)
    start = last = time.monotonic()
    done = 0
    for item in iterable:
        yield item
        done += 1
        now = time.monotonic()
        if now - last >= every or done == total:
            last = now
            elapsed = now - start
            line = f"{desc}: {done}{of}"
            if total:
                line += f" ({done / total:.0%})"
            line += f", {_clock(elapsed)} elapsed"
            if total and done < total:
                line += f", about {_clock(elapsed / done * (total - done))} left"
            print(line, file=sys.stderr, flush=True)
