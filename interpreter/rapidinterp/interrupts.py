"""Interrupts: CONNECT ... WITH trap, the sources that order them (ISignalDI/DO, ITimer,
TriggInt) and the queue of interrupts waiting for their TRAP.

An interrupt number (``intnum``) gets an identity from ``CONNECT``; a source subscribes it
(:meth:`Interrupts.on_signal`, :meth:`Interrupts.timer`); an event puts it in the queue with
its simulated time; the runtime runs the queued TRAPs between instructions
(:meth:`rapidinterp.runtime.Runtime.service`). Semantics from the RAPID reference (CONNECT,
ISignalDI, ITimer, ISleep, IWatch, IDisable, IEnable, IDelete): while interrupts are disabled
(IDisable) they are queued and run after IEnable; a deactivated one (ISleep) is discarded;
``\\Single`` subscriptions end after the first interrupt.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Any

__all__ = ["Interrupts", "SignalSub", "TimerSub"]


@dataclass
class SignalSub:
    """ISignalDI/DO: ``edge`` 1 (to 1), 0 (to 0) or 2 (any change) of signal ``key``."""

    key: str
    edge: int
    single: bool


@dataclass
class TimerSub:
    """ITimer: every ``period`` s from ``next_time`` (once with ``single``)."""

    period: float
    next_time: float
    single: bool


class Interrupts:
    """Connections, subscriptions and the queue (times in s of the controller clock)."""

    def __init__(self) -> None:
        self.traps: dict[int, Any] = {}  # intno -> the TRAP's RoutineInfo
        self.signal_subs: dict[int, SignalSub] = {}
        self.timers: dict[int, TimerSub] = {}
        self.asleep: set[int] = set()
        self.enabled = True
        self.queue: list[tuple[float, int, int]] = []  # (time, seq, intno)
        self._seq = 0
        self._next_no = 0
        #: True while something may fire: the one flag the runtime checks after instructions.
        self.active = False

    def new_number(self) -> int:
        """A fresh interrupt identity for CONNECT."""
        self._next_no += 1
        return self._next_no

    def connect(self, intno: int, trap: Any) -> None:
        """CONNECT intno WITH trap."""
        self.traps[intno] = trap

    def delete(self, intno: int) -> None:
        """IDelete: forget the interrupt entirely (it can be connected again)."""
        self.traps.pop(intno, None)
        self.signal_subs.pop(intno, None)
        self.timers.pop(intno, None)
        self.asleep.discard(intno)
        self.queue = [q for q in self.queue if q[2] != intno]
        self._update()

    def on_signal(self, intno: int, key: str, edge: int, single: bool) -> None:
        """ISignalDI / ISignalDO."""
        self.signal_subs[intno] = SignalSub(key, edge, single)
        self._update()

    def timer(self, intno: int, now: float, period: float, single: bool) -> None:
        """ITimer: first interrupt ``period`` s after ``now``."""
        self.timers[intno] = TimerSub(period, now + period, single)
        self._update()

    def _update(self) -> None:
        self.active = bool(self.signal_subs or self.timers or self.queue)

    def order(self, intno: int, t: float) -> None:
        """An event for ``intno`` at time ``t`` (s): queue it unless it is asleep."""
        if intno in self.asleep or intno not in self.traps:
            return
        self._seq += 1
        bisect.insort(self.queue, (t, self._seq, intno))
        self.active = True

    def signal_changed(self, key: str, t: float, new: float) -> None:
        """A signal changed at ``t``: queue the subscribed interrupts."""
        for intno, sub in list(self.signal_subs.items()):
            if sub.key == key and (sub.edge == 2 or float(sub.edge) == new):
                self.order(intno, t)
                if sub.single:
                    del self.signal_subs[intno]
        self._update()

    def next_timer(self) -> float | None:
        """When the next timer interrupt is due (s), or None."""
        return min((s.next_time for s in self.timers.values()), default=None)

    def due_timers(self, now: float) -> None:
        """Queue every timer interrupt due at or before ``now`` (s)."""
        for intno, sub in list(self.timers.items()):
            while sub.next_time <= now:
                self.order(intno, sub.next_time)
                if sub.single:
                    del self.timers[intno]
                    break
                sub.next_time += sub.period
        self._update()

    def pop_due(self, now: float) -> tuple[float, int] | None:
        """The first queued interrupt due at or before ``now`` while enabled, removed."""
        if not self.enabled or not self.queue or self.queue[0][0] > now:
            return None
        t, _, intno = self.queue.pop(0)
        self._update()
        return t, intno
