"""Stopping a run cleanly from outside: a flag that signal handlers (or another thread) set and the master polls.

The master checks :attr:`StopRequest.requested` after every instantiation, between the initialization phases and
between the blocks of the stepping loop (a block is at most ~0.25 s of wall time), then frees every FMU and
returns the rows so far with ``SimulationResult.interrupted`` set. The handlers of :func:`signals_stop` only set
the flag: no exception is raised inside an FMU that happens to run Python code when the signal arrives (a
pythonfmu FMU executes its model in this interpreter; a KeyboardInterrupt there would turn into fmi2Error or
fmi2Fatal and "[fatal]" log lines).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from typing import Iterator, Optional, Sequence


class StopRequest:
    """Set once (:meth:`request`); ``name`` says by what (``SIGINT``, ``SIGTERM``, or a caller's word)."""

    def __init__(self) -> None:
        self.name: Optional[str] = None
        self.signal_number: Optional[int] = None

    @property
    def requested(self) -> bool:
        return self.name is not None

    def request(self, name: str = "stop", signal_number: Optional[int] = None) -> None:
        if self.name is None:
            self.name, self.signal_number = name, signal_number

    @property
    def exit_code(self) -> int:
        """The shell's code of a process ended by the signal: 128 + signal number (130 SIGINT, 143 SIGTERM)."""
        return 128 + (self.signal_number or signal.SIGINT)


@contextlib.contextmanager
def signals_stop(stop: StopRequest, signals: Sequence[int] = (signal.SIGINT, signal.SIGTERM),
                 ) -> Iterator[StopRequest]:
    """While inside: SIGINT/SIGTERM set ``stop`` instead of raising/ending the process (main thread only;
    elsewhere nothing is installed). The previous handlers come back on exit."""
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return
    previous = {}

    def handler(signum: int, frame: object) -> None:
        stop.request(signal.Signals(signum).name, signum)

    for sig in signals:
        previous[sig] = signal.signal(sig, handler)
    try:
        yield stop
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
