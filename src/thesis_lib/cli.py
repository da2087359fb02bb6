"""Command line: ``python -m thesis_lib {list, reproduce, claims, precompute, execute, store, premises,
highway, navigation}``; every command but ``execute`` takes ``--json`` for output a program can read.

- ``list``: every registered figure id with the notebook that shows it;
- ``reproduce ID [--profile P] [--out DIR]``: regenerate one figure as PNG (and its data as JSON);
- ``claims [--part PART] [--profile P] [--json] [--summary]``: print the claims ledger, or with
  ``--summary`` the results overview (counts by verdict per Part and the headline claims);
- ``execute NOTEBOOK``: run one page's notebook in a fresh kernel under ``$THESIS_PROFILE`` and write
  it, outputs included, as ``.ipynb`` under ``_build/executed/`` (``make run NB=...``);
- ``precompute [--part PART] [--profile P]``: run each Part's independent experiments side by side
  and cache them, with progress bars (``make book`` runs it before the pages execute);
- ``store NAME [--revalidate]``: compute a stored reference run (:mod:`thesis_lib.core.references`) and
  write its file; with ``--revalidate``, repeat only its cheap check and accept today's code if the
  piece comes out as stored;
- ``premises [--profile P] [--save]``: whether the fact behind each interpreting sentence of the pages
  (:func:`thesis_lib.core.prose.premise`) holds on the measurements its page last recorded under the
  profile; ``--save`` keeps the book profile's for the test suite (:data:`thesis_lib.core.prose.RECORD`);
- ``highway reference [--profile P] [--json]``: Part III's reference driver
  (:mod:`thesis_lib.highway.reference`), its thresholds chosen on selection runs and scored on the
  evaluation and held-out runs;
- ``navigation evaluate --agent A --sensor S --suite E --episodes N --seed S [--profile P] [--json]``:
  a Part II agent's goal, collision and time-out rates on fixed episodes of a suite, with 95%
  intervals (:mod:`thesis_lib.navigation.agents`; the agent is trained as the book trains it, or read
  from the cache).
"""

from __future__ import annotations

import argparse
import json
import sys

from thesis_lib import book
from thesis_lib.core import prose
from thesis_lib.core.profiles import PROFILES
from thesis_lib.core.runner import environment_fingerprint, library_fingerprint

#: ``navigation evaluate``'s choices (thesis_lib.navigation.agents.AGENTS and env.SUITES; named here so
#: that the command line imports no Part until a command needs one, which a test checks)
NAV_AGENTS = ("working", "thesis", "heuristic", "sb3", "sb3-td3")
NAV_SUITES = ("E0", "E1", "E2", "E3", "E4-40", "E4-60")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m thesis_lib", description=__doc__.splitlines()[0])
    parser.add_argument(
        "--version",
        action="version",
        version=f"thesis_lib {library_fingerprint()} (the release and a hash of the code that computes "
        f"results; environment {environment_fingerprint()})",
        help="print the library's version and code fingerprint, and the installed environment's, and exit",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    listing = commands.add_parser("list", help="list every registered figure id and its notebook")
    listing.add_argument("--json", action="store_true", help="print JSON instead of text")
    reproduce = commands.add_parser("reproduce", help="regenerate one figure as PNG and JSON")
    reproduce.add_argument("id", help="a figure id, e.g. background/vi-vs-pi (see `list`)")
    reproduce.add_argument(
        "--profile", help=f"one of {', '.join(PROFILES)} (default: $THESIS_PROFILE or book)"
    )
    reproduce.add_argument("--out", default=".", help="output directory (default: current)")
    reproduce.add_argument("--json", action="store_true", help="print JSON instead of text")
    claims = commands.add_parser("claims", help="print the claims ledger")
    claims.add_argument("--part", help="only this part's claims (e.g. background)")
    claims.add_argument("--profile", help=f"one of {', '.join(PROFILES)}")
    claims.add_argument("--json", action="store_true", help="print JSON instead of a table")
    claims.add_argument(
        "--summary", action="store_true", help="the results overview: verdict counts and headline claims"
    )
    precompute = commands.add_parser(
        "precompute", help="run and cache each Part's experiments, with progress bars (long)"
    )
    precompute.add_argument("--part", help="only this part (e.g. pvf)")
    precompute.add_argument("--profile", help=f"one of {', '.join(PROFILES)}")
    precompute.add_argument("--json", action="store_true", help="print JSON instead of text")
    execute = commands.add_parser("execute", help="run one notebook page; write it as .ipynb with outputs")
    execute.add_argument("notebook", help="a page, e.g. notebooks/pvf/goal_transfer.md")
    execute.add_argument("--out", default="_build/executed", help="output folder (default _build/executed)")
    store = commands.add_parser("store", help="compute a stored reference run and write its JSON file (long)")
    store.add_argument("name", help="a stored run, e.g. highway-thesis-scale (see `list`)")
    store.add_argument(
        "--revalidate",
        action="store_true",
        help="repeat only the run's cheap check; accept the code as it is now if the piece is unchanged",
    )
    store.add_argument("--json", action="store_true", help="print JSON instead of text")
    premises = commands.add_parser(
        "premises", help="the facts behind the pages' interpreting sentences, on their recorded measurements"
    )
    premises.add_argument(
        "--profile", help=f"one of {', '.join(PROFILES)} (default: $THESIS_PROFILE or book)"
    )
    premises.add_argument(
        "--save",
        action="store_true",
        help="keep the book profile's measurements for the test suite (after make book)",
    )
    premises.add_argument(
        "--pending",
        metavar="REASON",
        help="with --save: list the premises with no book measurement as pending, for this reason",
    )
    premises.add_argument("--json", action="store_true", help="print JSON instead of text")
    highway = commands.add_parser("highway", help="Part III: the reference driver")
    drivers = highway.add_subparsers(dest="action", required=True)
    reference = drivers.add_parser(
        "reference", help="the rule-based driver: thresholds chosen on selection runs, scored on others"
    )
    reference.add_argument("--profile", choices=PROFILES, help="default: $THESIS_PROFILE or book")
    reference.add_argument("--json", action="store_true", help="print JSON instead of text")
    navigation = commands.add_parser("navigation", help="Part II: evaluate a trained agent")
    actions = navigation.add_subparsers(dest="action", required=True)
    evaluate = actions.add_parser("evaluate", help="an agent's outcome rates on fixed episodes of a suite")
    evaluate.add_argument("--agent", required=True, choices=NAV_AGENTS, help="which agent")
    evaluate.add_argument("--sensor", default="laser", choices=("laser", "depth"), help="default: laser")
    evaluate.add_argument("--suite", default="E0", choices=NAV_SUITES, help="default: E0")
    evaluate.add_argument("--episodes", type=_positive, default=100, help="episodes per policy (default 100)")
    evaluate.add_argument(
        "--seed", type=_non_negative, default=5_300, help="seed of the episodes (default 5300, the book's)"
    )
    evaluate.add_argument("--profile", choices=PROFILES, help="default: $THESIS_PROFILE or book")
    evaluate.add_argument("--json", action="store_true", help="print JSON instead of a table")
    return parser


def _positive(value: str) -> int:
    """An argparse type: an integer of at least 1."""
    if not value.lstrip("+").isdigit() or int(value) < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {value!r}")
    return int(value)


def _non_negative(value: str) -> int:
    """An argparse type: an integer of at least 0."""
    if not value.lstrip("+").isdigit():
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {value!r}")
    return int(value)


def _rates_table(result: dict) -> str:
    lines = [
        f"{result['agent']} agent, {result['sensor']}, suite {result['suite']}, profile {result['profile']}: "
        f"{result['episodes']} episodes"
        + (
            f" (training seeds {', '.join(map(str, result['training_seeds']))})"
            if result["training_seeds"]
            else ""
        )
    ]
    for outcome in ("goal", "collision", "timeout"):
        r = result[outcome]
        seeds = ", ".join(f"{v:.0%}" for v in r["per_seed"])
        lines.append(
            f"  {outcome:<9} {r['rate']:6.1%}   95% interval {r['low']:.1%} to {r['high']:.1%} "
            f"({r['method']})" + (f"; per seed {seeds}" if len(r["per_seed"]) > 1 else "")
        )
    return "\n".join(lines)


def _reference_text(result: dict) -> str:
    rule, selection = result["rule"], result["selection"]
    lines = [
        f"reference driver: a car slower than {rule['block_mph']:g} mph within {rule['horizon']} patches "
        f"blocks the lane; rear gap {rule['rear_gap']} (chosen among {selection['candidates']} on "
        f"{selection['runs']} selection runs)"
    ]
    for name, label in (("evaluation", "evaluation runs"), ("heldout", "held-out runs")):
        score = result[name]
        head = f"  {label + ':':<17}"
        lines.append(
            f"{head} median {score['median']:.2f} mph, mean {score['mean']:.2f} over {score['runs']}"
        )
    return "\n".join(lines)


def _say(payload: dict, text: str, as_json: bool) -> None:
    """Print ``payload`` as JSON, or ``text``."""
    print(json.dumps(payload, indent=1) if as_json else text)


def _list(as_json: bool) -> None:
    figures = [
        {"id": id, "notebook": book.declared(id).notebook, "title": book.declared(id).title}
        for id in book.figure_ids()
    ]
    stored = [{"name": name, "part": part} for name, (part, _) in sorted(book.stored_runs().items())]
    if as_json:
        print(json.dumps({"figures": figures, "stored": stored}, indent=1))
        return
    width = max(len(f["id"]) for f in figures)
    for f in figures:
        print(f"{f['id'].ljust(width)}  {f['notebook']}  {f['title']}")
    for run in stored:
        print(
            f"{('stored: ' + run['name']).ljust(width)}  {run['part']}  (`store {run['name']}` recomputes it)"
        )


def _premises(args: argparse.Namespace) -> None:
    if args.save:
        written = prose.save_record(pending=args.pending)
        _say({"file": str(written)}, f"wrote {written}", args.json)
        return
    rows = [
        {"page": p.page, "sentence": p.sentence, "holds": holds, "measured": list(p.names)}
        for p, holds in prose.report(args.profile)
    ]
    state = {None: "not run", True: "holds", False: "FALSE"}
    text = "\n".join(f"{state[r['holds']]:<8} {r['page']}: {r['sentence']}" for r in rows)
    _say({"premises": rows}, text, args.json)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            _list(args.json)
        elif args.command == "reproduce":
            png, data = book.reproduce(args.id, profile=args.profile, out_dir=args.out)
            _say({"png": str(png), "data": str(data)}, f"wrote {png}\nwrote {data}", args.json)
        elif args.command == "navigation":
            result = book.navigation_evaluate(
                args.agent,
                sensor=args.sensor,
                suite_name=args.suite,
                episodes=args.episodes,
                seed=args.seed,
                profile=args.profile,
            )
            print(json.dumps(result, indent=1) if args.json else _rates_table(result))
        elif args.command == "highway":
            result = book.highway_reference(args.profile)
            text = _reference_text(result)
            _say(result, text, args.json)
        elif args.command == "premises":
            _premises(args)
        elif args.command == "store":
            written = book.store(args.name, revalidate=args.revalidate)
            _say({"name": args.name, "file": str(written)}, f"wrote {written}", args.json)
        elif args.command == "execute":
            print(f"wrote {book.execute_notebook(args.notebook, out_root=args.out)}")
        elif args.command == "precompute":
            computed = book.precompute(args.part, profile=args.profile)
            text = "\n".join(
                f"{part}: {n} runs computed, the rest read from the cache" for part, n in computed.items()
            )
            _say({"computed": computed}, text, args.json)
        elif args.summary:
            summary = book.summary([args.part] if args.part else None, profile=args.profile)
            print(summary.to_json() if args.json else summary.to_text())
        else:
            ledger = book.ledger(args.part, profile=args.profile)
            print(ledger.to_json() if args.json else ledger.to_text())
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0
