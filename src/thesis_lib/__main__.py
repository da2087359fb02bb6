"""``python -m thesis_lib``: see :mod:`thesis_lib.cli`."""

from thesis_lib.cli import main

raise SystemExit(main())
