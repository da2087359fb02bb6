"""Run (config, seed) jobs in parallel, each cached on disk.

A sweep is a list of ``(config, seed)`` pairs and a top-level function ``fn(config, seed)`` returning
plain data (arrays, dataclasses). :func:`run_jobs` runs them with ``joblib.Parallel`` and caches every
result with ``joblib.Memory`` under the cache directory (``.cache/`` at the project root, or
``$THESIS_CACHE_DIR``), keyed by the function, its config, its seed and :func:`cache_key`: the
release number, a hash of the code the function can run (:func:`code_fingerprint`: its module and
every ``thesis_lib`` module that module imports, directly or not, plotting code left out) and the
installed environment's :func:`environment_fingerprint`. An edited algorithm, or another version of a
pinned package, is never served stale results, while an edit of code the function never runs (a
ledger, a plot, another Part) keeps its results: a re-run after it is instant.

The joblib backend is the caller's choice. To take a sweep to a Dask cluster::

    from dask.distributed import Client
    client = Client("tcp://scheduler:8786")        # or Client(LocalCluster())
    results = run_jobs(fn, jobs, backend="dask")
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.metadata
import os
import warnings
from collections.abc import Callable, Sequence
from functools import cache
from pathlib import Path
from typing import Any, TypeVar

import joblib

from thesis_lib import __version__
from thesis_lib.core import sources
from thesis_lib.core.progress import progress

# loky restarts a worker whose memory grew by more than 300 MB over a task (its guard against leaks;
# a training run's replay buffer and torch's allocator grow that much) and warns from its management
# thread when jobs were waiting: they are given to the new worker and their results are unchanged. The
# warning would print into an executed page's output, so it is silenced, and only it.
warnings.filterwarnings(
    "ignore", message="A worker stopped while some jobs were given to the executor", category=UserWarning
)

R = TypeVar("R")
Job = tuple[Any, int]

CACHE_ENV_VAR = "THESIS_CACHE_DIR"


def cache_dir() -> Path:
    """Where results are cached: ``$THESIS_CACHE_DIR``, else ``.cache/`` at the project root.

    The project root is the source checkout that holds this package (an editable install); for a
    plain install it is ``~/.cache/thesis_lib``.
    """
    if os.environ.get(CACHE_ENV_VAR):
        return Path(os.environ[CACHE_ENV_VAR]).expanduser().resolve()
    root = Path(__file__).resolve().parents[3]  # src/thesis_lib/core/runner.py -> the checkout
    if (root / "pyproject.toml").is_file():
        return root / ".cache"
    return Path.home() / ".cache" / "thesis_lib"


#: Modules whose code cannot change a result; editing them keeps the cache.
PRESENTATION_MODULES = frozenset({"cli.py", "book.py", "sphinxext.py", "core/progress.py", "core/style.py"})
"""Modules (paths inside the package) that draw or present results but never compute them; with every
Part's ``plots*.py`` and ``catalog.py`` they are left out of the results fingerprint."""


def is_presentation(path: str) -> bool:
    name = path.rsplit("/", 1)[-1]
    return path in PRESENTATION_MODULES or name.startswith("plots") or name == "catalog.py"


@cache
def library_fingerprint(*, results_only: bool = True) -> str:
    """``<version>+<hash>``: the release and a SHA-256 of the package's Python sources.

    With ``results_only`` the presentation modules (:data:`PRESENTATION_MODULES`) are left out, so
    that a change of a figure's style does not invalidate cached results.
    """
    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for source in sorted(package.rglob("*.py")):
        if results_only and is_presentation(source.relative_to(package).as_posix()):
            continue
        digest.update(str(source.relative_to(package)).encode())
        digest.update(source.read_bytes())
    return f"{__version__}+{digest.hexdigest()[:12]}"


@cache
def environment_fingerprint() -> str:
    """A SHA-256 (12 hex digits) of every installed distribution's name and version: the environment
    that ``environment.lock`` installs. A change of any pinned package gives results a new cache key."""
    installed = sorted(
        f"{d.metadata['Name']}=={d.version}".lower()
        for d in importlib.metadata.distributions()
        if d.metadata["Name"]
    )
    return hashlib.sha256("\n".join(installed).encode()).hexdigest()[:12]


def _with_packages(names: set[str]) -> set[str]:
    """``names``, the packages above them (whose ``__init__`` runs on import) and what those import."""
    known = sources.modules()
    done: set[str] = set()
    todo = set(names)
    while todo:
        module = todo.pop()
        if module in done:
            continue
        done.add(module)
        parts = module.split(".")
        todo.update(p for p in (".".join(parts[:i]) for i in range(1, len(parts))) if p in known)
        todo.update(sources.closure(module))
    return done


@cache
def code_fingerprint(modules: tuple[str, ...]) -> str:
    """``<version>+<hash>``: the release and a SHA-256 of the code that functions of ``modules`` can run.

    That code is each module, every ``thesis_lib`` module it imports, directly or not (read from the
    sources by :func:`thesis_lib.core.sources.closure`, as for stored runs), and the packages above them,
    presentation modules left out.
    """
    known = sources.modules()
    unknown = [m for m in modules if m not in known]
    if unknown or not modules:
        raise ValueError(f"not modules of thesis_lib: {unknown or modules!r}")
    used = [
        m
        for m in sorted(_with_packages(set(modules)))
        if not is_presentation(known[m].relative_to(sources.PACKAGE).as_posix())
    ]
    digest = hashlib.sha256()
    for path, fingerprint in sources.fingerprints(used).items():
        digest.update(f"{path}:{fingerprint}\n".encode())
    return f"{__version__}+{digest.hexdigest()[:12]}"


def cache_key(fn: Callable[..., Any] | None = None, config: Any = None) -> str:
    """What a cached result of ``fn(config, seed)`` is keyed on besides the function, configuration and
    seed: the code they can run (:func:`code_fingerprint` of the function's module and of the
    configuration's class) and the installed environment (:func:`environment_fingerprint`). Without a
    function, or for a function outside the package (a test's), the whole library's
    :func:`library_fingerprint`."""
    known = sources.modules()
    owners = {getattr(fn, "__module__", None), type(config).__module__} if fn is not None else set()
    owners = {m for m in owners if m in known}
    if fn is None or getattr(fn, "__module__", None) not in known:
        code = library_fingerprint()
    else:
        code = code_fingerprint(tuple(sorted(owners)))
    return f"{code}+env.{environment_fingerprint()}"


@cache
def _memory(location: str) -> joblib.Memory:
    return joblib.Memory(location, verbose=0)


def _call(fn: Callable[[Any, int], R], config: Any, seed: int, key: str) -> R:
    """One job. ``key`` is not used here: it is part of the cache key (:func:`cache_key`)."""
    del key
    return fn(config, seed)


def _in_cache(fn: Callable[[Any, int], Any], config: Any, seed: int, location: str, key: str) -> bool:
    """Whether ``fn(config, seed)`` under cache key ``key`` is cached under ``location``."""
    return _memory(location).cache(_call).check_call_in_cache(fn, config, seed, key)


def _cached_call(fn: Callable[[Any, int], R], config: Any, seed: int, location: str | None, key: str) -> R:
    """``fn(config, seed)`` through the cache. ``key`` is the caller's :func:`cache_key`, passed
    on so that a worker files its result under the key the caller will look for, even if the sources
    changed on disk in between."""
    if location is None:
        return fn(config, seed)
    return _memory(location).cache(_call)(fn, config, seed, key)


def run_jobs(
    fn: Callable[[Any, int], R],
    jobs: Sequence[Job],
    *,
    n_jobs: int | None = None,
    backend: str | None = None,
    cache: bool = True,
    desc: str | None = None,
) -> list[R]:
    """Run ``fn(config, seed)`` for every ``(config, seed)`` in ``jobs``; results in the jobs' order.

    Parameters
    ----------
    fn
        A module-level function (it must pickle by reference for process backends and the cache).
    jobs
        ``(config, seed)`` pairs; a config is any picklable, hashable-by-value object (a frozen
        dataclass is best).
    n_jobs
        Number of parallel workers; default: ``$THESIS_N_JOBS``, else one per CPU core.
    backend
        A joblib backend name (``"loky"``, ``"threading"``, ``"sequential"``, ``"dask"``, ...);
        default joblib's (``"loky"``). ``"dask"`` needs a running ``dask.distributed.Client``.
    cache
        Cache every result on disk (see :func:`cache_dir`).
    desc
        Label of the progress bar; default the function's name.
    """
    if not callable(fn):
        raise ValueError(f"fn must be callable, got {fn!r}")
    jobs = list(jobs)
    for job in jobs:
        if not (isinstance(job, tuple) and len(job) == 2):
            raise ValueError(f"each job must be a (config, seed) pair, got {job!r}")
    if n_jobs is None:
        n_jobs = int(os.environ.get("THESIS_N_JOBS", "0")) or (os.cpu_count() or 1)
    location = str(cache_dir()) if cache else None
    if location is not None:
        Path(location).mkdir(parents=True, exist_ok=True)

    keys = [cache_key(fn, config) for config, _ in jobs]
    # cached results are read here: starting worker processes only to read them would cost seconds
    in_cache = [
        location is not None and _in_cache(fn, config, seed, location, key)
        for (config, seed), key in zip(jobs, keys)
    ]
    todo = [(job, key) for job, key, hit in zip(jobs, keys, in_cache) if not hit]
    tasks = (joblib.delayed(_cached_call)(fn, config, seed, location, key) for (config, seed), key in todo)
    # parallel_config, unlike Parallel(backend=...), also knows the external backends ("dask")
    backend_context = joblib.parallel_config(backend=backend) if backend else contextlib.nullcontext()
    with backend_context:
        computed = iter(
            joblib.Parallel(n_jobs=max(1, min(n_jobs, len(todo))), return_as="generator")(tasks)
            if todo
            else ()
        )
        results = (
            _cached_call(fn, config, seed, location, key) if hit else next(computed)
            for (config, seed), key, hit in zip(jobs, keys, in_cache)
        )
        return list(progress(results, desc=desc or getattr(fn, "__name__", "jobs"), total=len(jobs)))


def _warm(fn: Callable[[Any, int], Any], config: Any, seed: int, location: str, key: str) -> None:
    _cached_call(fn, config, seed, location, key)


def warm_cache(
    calls: Sequence[tuple[Callable[[Any, int], Any], Any, int]],
    *,
    n_jobs: int | None = None,
    desc: str = "experiments",
) -> int:
    """Compute and cache every ``(fn, config, seed)`` call not cached yet, in parallel processes.

    For a chapter whose experiments are independent but of different kinds (one function each), so
    that :func:`run_jobs` cannot take them as one sweep: they run side by side, each as its own job,
    and later calls of :func:`run_jobs` with the same arguments read the cache. List the longest
    first: workers take the calls in order. Returns how many calls were computed.
    """
    location = str(cache_dir())
    Path(location).mkdir(parents=True, exist_ok=True)
    todo = [
        (fn, config, seed, cache_key(fn, config))
        for fn, config, seed in dict.fromkeys(calls)  # each distinct call once
    ]
    todo = [call for call in todo if not _in_cache(*call[:3], location, call[3])]
    if not todo:
        return 0
    if n_jobs is None:
        n_jobs = int(os.environ.get("THESIS_N_JOBS", "0")) or (os.cpu_count() or 1)
    tasks = (joblib.delayed(_warm)(fn, config, seed, location, key) for fn, config, seed, key in todo)
    runner = joblib.Parallel(
        n_jobs=max(1, min(n_jobs, len(todo))), batch_size=1, return_as="generator_unordered"
    )
    for _ in progress(runner(tasks), desc=desc, total=len(todo)):
        pass
    return len(todo)
