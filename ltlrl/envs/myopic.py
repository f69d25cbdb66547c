"""The Myopic baseline's task feature: what making one proposition true does to the task.

LTL2Action's Myopic agent sees, instead of the formula, one number per proposition (Section 5,
docs/environments.md): +1 if a step where only it is true progresses the task, -1 if that step
falsifies it, 0 if it does the same as a step where nothing is true.
"""

from __future__ import annotations

from collections.abc import Iterable

from ltlcore.formula import Formula, Op
from ltlcore.progression import progress

__all__ = ["PROGRESSES", "NO_EFFECT", "FALSIFIES", "myopic_vector"]

PROGRESSES, NO_EFFECT, FALSIFIES = 1, 0, -1


def myopic_vector(f: Formula, propositions: Iterable[str]) -> tuple[int, ...]:
    """For each proposition p, the effect of a step where only p is true, versus a step where
    nothing is: -1 if it progresses ``f`` to FALSE, 0 if the result is the same as with
    nothing true, +1 otherwise."""
    idle = progress(f, frozenset())
    out = []
    for p in propositions:
        after = progress(f, frozenset((p,)))
        if after.op is Op.FALSE:
            out.append(FALSIFIES)
        elif after is idle:
            out.append(NO_EFFECT)
        else:
            out.append(PROGRESSES)
    return tuple(out)
