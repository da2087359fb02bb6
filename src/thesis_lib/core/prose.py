"""Computed prose: the checks behind the sentences of a page that interpret a result.

A number that a page's text quotes from a run is glued from the cell that computes it (myst-nb's
``glue`` and ``{glue:text}``), so that the text is right under every profile. A sentence that
*interprets* a result ("FQI levels off at about 68 mph") cannot be glued; :func:`premise` states the
fact it rests on, in a hidden cell next to it, and fails the build when a run no longer supports it.
Numbers printed in a thesis are quoted with the book's ``{thesis}`` role (see ``sphinxext``).
"""

from __future__ import annotations

from thesis_lib.core.profiles import current_profile

#: The profiles whose runs the book's interpretive sentences describe. The ``smoke`` profile only
#: exercises the code on tiny budgets, where a sentence about the results need not hold.
DESCRIBED_PROFILES = ("book", "thesis")


def premise(holds: bool, sentence: str, *, profile: str | None = None) -> bool:
    """Check that ``holds``, the fact behind ``sentence`` of the prose, is true of this run.

    Under a profile of :data:`DESCRIBED_PROFILES` a false premise raises an ``AssertionError`` that
    quotes the sentence, so the build fails instead of publishing a sentence its run contradicts; under
    the others it returns ``holds`` unchecked.
    """
    profile = current_profile(profile)
    holds = bool(holds)
    if not holds and profile in DESCRIBED_PROFILES:
        raise AssertionError(
            f"the page says {sentence!r}, which this run ({profile} profile) no longer supports: "
            "rewrite the sentence or find what changed"
        )
    return holds
