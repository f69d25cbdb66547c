"""A one-time warning for tasks that progression may never reward (tasks that are not co-safe).

Progression rewards +1 when a task progresses to ``true``, which happens on a finite prefix of
every satisfying trace only for co-safe (guarantee) tasks. ``G F a`` or ``G(a -> F b)`` never
progress to ``true``: an agent can only be punished (-1) for them. A task drawn from an
unknown source is checked with ``ltlcore.is_cosafe`` (a syntactic check, also tried on the
simplified task) and warned about once per process; the paper's samplers are co-safe by
construction and cost nothing.
"""

from __future__ import annotations

import warnings
from typing import Any

from ltlcore import classify, is_cosafe, simplify
from ltlcore.formula import Formula
from ltlcore.tasks import Avoidance, FixedTasks, PartiallyOrdered

from ..errors import TaskWarning

_CHECKED: dict[Formula, bool] = {}
_CACHE_LIMIT = 50_000
_WARNED: set[Formula] = set()


def rewardable(task: Formula) -> bool:
    """Whether ``task`` (or its simplified form) is syntactically co-safe; memoized."""
    known = _CHECKED.get(task)
    if known is None:
        if len(_CHECKED) >= _CACHE_LIMIT:
            _CHECKED.clear()
        known = _CHECKED[task] = is_cosafe(task) or is_cosafe(simplify(task))
    return known


def warn_if_not_cosafe(task: Formula, stacklevel: int = 3) -> None:
    """Warn (:class:`~ltlrl.errors.TaskWarning`, once per task) if ``task`` is not co-safe."""
    if task in _WARNED or rewardable(task):
        return
    _WARNED.add(task)
    kind = classify(task)
    article = "an" if kind[0] in "aeiou" else "a"
    warnings.warn(f"task {task} is not co-safe (its syntax makes it {article} {kind} "
                  "property): progression may never reach true, so it may never earn the +1 "
                  "reward, only the -1 of a violation; the automaton-tracked env rewards it "
                  "(automaton=True)", TaskWarning, stacklevel=stacklevel)


class CoSafetyCheck:
    """The check for one env's sampler: done once for a fixed list of tasks, per drawn task
    for other samplers, never for the paper's samplers (co-safe by construction)."""

    def __init__(self, sampler: Any, enabled: bool = True) -> None:
        self.per_draw = enabled and not isinstance(sampler,
                                                   (PartiallyOrdered, Avoidance, FixedTasks))
        if enabled and isinstance(sampler, FixedTasks):
            for task in sampler.formulas:
                warn_if_not_cosafe(task, stacklevel=4)

    def drawn(self, task: Formula) -> None:
        """Check a task drawn from the sampler."""
        if self.per_draw:
            warn_if_not_cosafe(task, stacklevel=4)
