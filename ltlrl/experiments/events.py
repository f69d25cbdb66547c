"""A sweep's progress events: what trials post, and the order the driver shows them in.

Trials run in other processes (Ray workers) and post events to a :class:`Board`; the driver
learns of a trial's result separately, and later than the board hears from the trial that
took over its core. So each event carries the wall-clock time it was posted, a trial posts an
``end`` event just before it returns, and :class:`EventOrder` shows everything in the order it
happened: a trial's start after the end of the trial whose core it got.
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable
from typing import NamedTuple


class Event(NamedTuple):
    """One thing a trial reports: ``kind`` is ``start``, ``frames`` or ``end``."""

    kind: str
    name: str          # the trial's name
    frames: int        # frames trained so far
    stamp: float       # time.time() when it was posted

    @classmethod
    def now(cls, kind: str, name: str, frames: int) -> Event:
        return cls(kind, name, frames, time.time())


class Board:
    """Collects the trials' events; a Ray actor under the Ray executor. With a ``listener``,
    events go straight to it instead (one process: nothing to collect)."""

    def __init__(self, listener: Callable[[Event], None] | None = None) -> None:
        self._events: list[Event] = []
        self._listener = listener

    def post(self, event: Event) -> None:
        if self._listener is not None:
            self._listener(event)
        else:
            self._events.append(event)

    def drain(self) -> list[Event]:
        events, self._events = self._events, []
        return events


class EventOrder:
    """Shows events (to ``show``) and the driver's lines for finished trials (to ``line``) in
    the order they happened.

    Events wait ``hold`` seconds after they arrive (0 when they come from this process, in
    the order they happened), so that an earlier one still on its way from another worker
    can overtake them. A trial's ``end`` event waits for the driver's line about its result
    (:meth:`finished`), and everything after it waits too, so "done A" comes before "start B"
    even when B's start reaches the driver first. A result whose trial posted no end (its
    worker died) is shown ``hold`` seconds after it comes.
    """

    def __init__(self, show: Callable[[Event], None], line: Callable[[str], None],
                 hold: float = 1.0, clock: Callable[[], float] = time.monotonic) -> None:
        self._show, self._line = show, line
        self._hold, self._clock = hold, clock
        self._queue: list[tuple[float, int, Event, float]] = []   # (stamp, tie, event, arrival)
        self._tie = itertools.count()
        self._lines: dict[str, str] = {}        # trial -> its result line, not yet shown
        self._ended: set[str] = set()           # trials whose end is queued or shown
        self._shown: set[str] = set()           # trials whose result line is shown

    def add(self, event: Event) -> None:
        """An event from the board."""
        if event.kind == "end":
            if event.name in self._shown:
                return                           # its line went out on the no-end path
            self._ended.add(event.name)
        self._push(event)

    def finished(self, name: str, line: str) -> None:
        """The driver's line for a trial whose result it has recorded."""
        self._lines[name] = line
        if name not in self._ended:              # no end event (yet): a stand-in for it
            self._push(Event("result", name, 0, time.time()))

    def flush(self, final: bool = False) -> None:
        """Show what can be shown now; ``final``: everything (the sweep is over)."""
        while self._queue:
            _, _, event, arrival = self._queue[0]
            if event.name in self._shown and event.kind in ("end", "result"):
                pass                             # its line is out: drop the other one
            elif not final and self._clock() - arrival < self._hold:
                return                           # an earlier event may still be on its way
            elif event.kind == "end" and event.name not in self._lines:
                if not final:
                    return                       # its result is not recorded yet
            elif event.kind in ("end", "result"):
                self._shown.add(event.name)
                self._line(self._lines.pop(event.name))
            else:
                self._show(event)
            heapq.heappop(self._queue)

    def _push(self, event: Event) -> None:
        heapq.heappush(self._queue, (event.stamp, next(self._tie), event, self._clock()))
