"""Signals: SIGTERM and SIGHUP end a run like Ctrl-C; commits hold all three.

``terminate_as_interrupt()`` (installed by the CLI's entry point) makes SIGTERM and
SIGHUP raise :class:`Terminated`, a ``KeyboardInterrupt``: every path that ends a
run on Ctrl-C (what was simulated committed with ``complete: false``, exit status
130) then serves them too. ``deferred()`` holds SIGINT, SIGTERM and SIGHUP while a
file or a folder is written and delivers them afterwards, so no signal leaves a
file half-written. Both only act on the main thread (the only one Python runs
signal handlers on); elsewhere they do nothing.
"""

from __future__ import annotations

import contextlib
import signal
import threading

#: the signals that end a run; ``deferred`` holds them
ENDING = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised wherever the main thread was, like Ctrl-C."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def describe(exc: KeyboardInterrupt) -> str:
    """What ended the run: the signal's name, or Ctrl-C."""
    return str(exc) if isinstance(exc, Terminated) else "Ctrl-C"


def _raise_terminated(signum, frame):
    raise Terminated(signum)


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def _handlers(handler, signums):
    """Install ``handler`` for ``signums``; yields the previous handlers, restored on exit."""
    if not _main_thread():
        yield None
        return
    old = {s: signal.signal(s, handler) for s in signums}
    try:
        yield old
    finally:
        for s, h in old.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)


@contextlib.contextmanager
def terminate_as_interrupt():
    """SIGTERM and SIGHUP raise :class:`Terminated` inside the block."""
    with _handlers(_raise_terminated, (signal.SIGTERM, signal.SIGHUP)):
        yield


@contextlib.contextmanager
def deferred():
    """Hold SIGINT, SIGTERM and SIGHUP inside the block; afterwards each one that came
    is delivered to the handler that was there before (raising its exception), or with
    its default action. If the block raises, that exception wins."""
    pending: list[int] = []
    with _handlers(lambda signum, frame: pending.append(signum), ENDING) as old:
        yield
    for signum in dict.fromkeys(pending):
        handler = old[signum] or signal.SIG_DFL
        if callable(handler):
            handler(signum, None)
        elif handler == signal.SIG_DFL:
            signal.raise_signal(signum)
