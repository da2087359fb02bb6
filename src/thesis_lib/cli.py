"""Command line: ``python -m thesis_lib {list, reproduce, claims, store}``.

- ``list``: every registered figure id with the notebook that shows it;
- ``reproduce ID [--profile P] [--out DIR]``: regenerate one figure as PNG (and its data as JSON);
- ``claims [--part PART] [--profile P] [--json]``: print the claims ledger;
- ``store NAME [--revalidate]``: compute a stored reference run (:mod:`thesis_lib.core.references`) and
  write its file; with ``--revalidate``, repeat only its cheap check and accept today's code if the
  piece comes out as stored.
"""

from __future__ import annotations

import argparse
import sys

from thesis_lib import book
from thesis_lib.core.profiles import PROFILES


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m thesis_lib", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("list", help="list every registered figure id and its notebook")
    reproduce = commands.add_parser("reproduce", help="regenerate one figure as PNG and JSON")
    reproduce.add_argument("id", help="a figure id, e.g. background/vi-vs-pi (see `list`)")
    reproduce.add_argument(
        "--profile", help=f"one of {', '.join(PROFILES)} (default: $THESIS_PROFILE or book)"
    )
    reproduce.add_argument("--out", default=".", help="output directory (default: current)")
    claims = commands.add_parser("claims", help="print the claims ledger")
    claims.add_argument("--part", help="only this part's claims (e.g. background)")
    claims.add_argument("--profile", help=f"one of {', '.join(PROFILES)}")
    claims.add_argument("--json", action="store_true", help="print JSON instead of a table")
    store = commands.add_parser("store", help="compute a stored reference run and write its JSON file (long)")
    store.add_argument("name", help="a stored run, e.g. highway-thesis-scale (see `list`)")
    store.add_argument(
        "--revalidate",
        action="store_true",
        help="repeat only the run's cheap check; accept the code as it is now if the piece is unchanged",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            width = max(len(i) for i in book.figure_ids())
            for id in book.figure_ids():
                spec = book.declared(id)
                print(f"{id.ljust(width)}  {spec.notebook}  {spec.title}")
            for name, (part, _) in sorted(book.stored_runs().items()):
                print(f"{('stored: ' + name).ljust(width)}  {part}  (`store {name}` recomputes it)")
        elif args.command == "reproduce":
            png, data = book.reproduce(args.id, profile=args.profile, out_dir=args.out)
            print(f"wrote {png}\nwrote {data}")
        elif args.command == "store":
            print(f"wrote {book.store(args.name, revalidate=args.revalidate)}")
        else:
            ledger = book.ledger(args.part, profile=args.profile)
            print(ledger.to_json() if args.json else ledger.to_text())
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0
