"""Synchronous in-process publish/subscribe with a simulated clock and timers: the ROS-like bus of the
deployment (spec sec. 8.3).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

# --- the bus ------------------------------------------------------------------------------------------


@dataclass
class Timer:
    """A periodic bus timer; :meth:`cancel` stops it."""

    period: float
    callback: Callable[[float], None]
    first_at: float
    node: str
    order: int = 0
    count: int = 0
    cancelled: bool = False

    def next_deadline(self) -> float:
        """When the next call is due (multiplied, not accumulated, so it does not drift)."""
        return self.first_at + self.count * self.period

    def cancel(self) -> None:
        """Stop calling back."""
        self.cancelled = True

    def restart(self, first_at: float) -> None:
        """Call back again, first at ``first_at``; the timer keeps its place among simultaneous ones."""
        self.first_at, self.count, self.cancelled = float(first_at), 0, False


class Bus:
    """Synchronous in-process publish/subscribe with a simulated clock (spec sec. 8.3, "no ROS").

    ``publish`` calls every subscriber of the topic at once, in subscription order. Time moves only
    through :meth:`advance` / :meth:`advance_to`, which fire the due timers in deadline order (ties in
    creation order), with :meth:`now` set to each deadline while its callback runs. A topic takes one
    message type, fixed by its first ``advertise``/``subscribe``/``publish``.

    Parameters
    ----------
    start_time
        Initial clock, s.
    record
        Keep every published message in :attr:`history` as ``(stamp, topic, message)``.
    """

    def __init__(self, *, start_time: float = 0.0, record: bool = False) -> None:
        self._now = float(start_time)
        self._subscribers: dict[str, list[tuple[str, Callable[[Any], None]]]] = {}
        self._types: dict[str, tuple[type, ...]] = {}
        self._advertised: dict[str, set[type]] = {}
        self._latched: dict[str, Any] = {}
        self._publishers: dict[str, set[str]] = {}
        self._timers: list[Timer] = []
        self._order = itertools.count()
        self.record = record
        self.history: list[tuple[float, str, Any]] = []
        self.counts: dict[str, int] = {}

    def now(self) -> float:
        """The simulated clock, s."""
        return self._now

    def _check(self, topic: str, msg_type: type) -> None:
        accepted = self._types.get(topic)
        if accepted and not issubclass(msg_type, accepted):
            names = tuple(t.__name__ for t in accepted)
            raise TypeError(f"topic {topic!r} carries one of {names}, not {msg_type.__name__}")

    def advertise(self, topic: str, msg_type: type, *, node: str = "anonymous", latch: bool = False) -> None:
        """Declare that ``node`` publishes ``msg_type`` on ``topic`` (for :meth:`graph`).

        ``latch=True`` is ROS's latched topic: a new subscriber gets the last message at once.
        """
        self._check(topic, msg_type)
        if latch:
            self._latched.setdefault(topic, None)
        self._publishers.setdefault(topic, set()).add(node)
        self._advertised.setdefault(topic, set()).add(msg_type)

    def subscribe(
        self,
        topic: str,
        msg_type: type | tuple[type, ...],
        callback: Callable[[Any], None],
        *,
        node: str = "anonymous",
    ) -> None:
        """Call ``callback(message)`` for every message published on ``topic``.

        ``msg_type`` (a type or a tuple of types) is what the subscriber accepts; the first subscriber
        fixes the topic's types, later ones must accept the same, and publishing anything else raises
        ``TypeError``.
        """
        types = msg_type if isinstance(msg_type, tuple) else (msg_type,)
        known = self._types.get(topic)
        if known is not None and set(known) != set(types):
            raise TypeError(
                f"topic {topic!r} carries {tuple(t.__name__ for t in known)}, a subscriber "
                f"cannot ask for {tuple(t.__name__ for t in types)}"
            )
        for advertised in self._advertised.get(topic, ()):
            if not issubclass(advertised, types):
                raise TypeError(
                    f"topic {topic!r} is advertised with {advertised.__name__}, "
                    f"not one of {tuple(t.__name__ for t in types)}"
                )
        self._types[topic] = types
        self._subscribers.setdefault(topic, []).append((node, callback))
        if self._latched.get(topic) is not None:
            callback(self._latched[topic])

    def publish(self, topic: str, message: Any) -> int:
        """Deliver ``message`` to the subscribers of ``topic`` now; returns how many got it."""
        self._check(topic, type(message))
        self.counts[topic] = self.counts.get(topic, 0) + 1
        if topic in self._latched:
            self._latched[topic] = message
        if self.record:
            self.history.append((self._now, topic, message))
        subscribers = list(self._subscribers.get(topic, ()))
        for _, callback in subscribers:
            callback(message)
        return len(subscribers)

    def create_timer(
        self,
        period: float,
        callback: Callable[[float], None],
        *,
        first_at: float | None = None,
        node: str = "anonymous",
    ) -> Timer:
        """Call ``callback(now)`` every ``period`` s, first at ``first_at`` (default ``now + period``)."""
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be a finite number > 0 (s), got {period!r}")
        timer = Timer(
            period=float(period),
            callback=callback,
            first_at=self._now + period if first_at is None else float(first_at),
            node=node,
            order=next(self._order),
        )
        self._timers.append(timer)
        return timer

    def advance_to(self, t: float) -> None:
        """Run the clock to ``t``, firing every timer due on the way (deadline <= t)."""
        if t < self._now - 1e-12:
            raise ValueError(f"t must not be before now={self._now}, got {t!r}")
        eps = 1e-9
        while True:
            due = [
                (tm.next_deadline(), tm.order, tm)
                for tm in self._timers
                if not tm.cancelled and tm.next_deadline() <= t + eps
            ]
            if not due:
                break
            earliest = min(item[0] for item in due)  # deadlines within eps are simultaneous: creation order
            deadline, _, timer = min(
                (item for item in due if item[0] <= earliest + eps), key=lambda item: item[1]
            )
            self._now = max(self._now, deadline)
            timer.count += 1
            timer.callback(self._now)
        self._now = max(self._now, float(t))

    def advance(self, dt: float) -> None:
        """Run the clock ``dt`` s forward (see :meth:`advance_to`)."""
        if not (math.isfinite(dt) and dt >= 0):
            raise ValueError(f"dt must be a finite number >= 0 (s), got {dt!r}")
        self.advance_to(self._now + dt)

    def graph(self) -> dict[str, dict[str, Any]]:
        """Topic -> message types, publishers and subscribers (the node/topic graph of figure R13)."""
        topics = set(self._types) | set(self._advertised)
        graph = {}
        for topic in sorted(topics):
            types = {t.__name__ for t in (*self._types.get(topic, ()), *self._advertised.get(topic, ()))}
            graph[topic] = {
                "types": sorted(types),
                "publishers": sorted(self._publishers.get(topic, ())),
                "subscribers": [name for name, _ in self._subscribers.get(topic, ())],
            }
        return graph
