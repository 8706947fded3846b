"""Clean interruptions: SIGINT and SIGTERM end a `tav` command with one line and exit 130/143.

Outside FMU calls the handler raises Interrupted at once (finally blocks remove temporary
files). While an FMU runs in this process (pythonfmu runs the model's Python on this thread),
an exception raised there would become an FMU error ("Fatal py exception"), so inside
`deferred()` the handler only records the signal: the loops that drive the FMU poll
`requested()` between communication steps, stop, keep what was finished and then raise.

Only the first signal stops the command: once it is under way, later signals (an impatient
second Ctrl-C) are recorded and nothing more, so that the partial result is written whole and
the command still ends with one line. `shielded()` marks a section that must not be cut (the
rename of a written file): a first signal arriving there is raised at its end.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from typing import Iterator, Optional

SIGNALS = (signal.SIGINT, signal.SIGTERM)
_state = {"signum": None, "defer": 0}


class Interrupted(BaseException):
    """The user asked the command to stop (SIGINT or SIGTERM). A BaseException, like
    KeyboardInterrupt, so that no `except Exception` (ours or a library's) takes it for an
    error of the work under way."""

    def __init__(self, signum: int = signal.SIGINT) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


def _handler(signum, frame):
    if _state["signum"] is not None:  # a stop is under way: it finishes what it writes
        return
    _state["signum"] = signum
    if _state["defer"] == 0:
        raise Interrupted(signum)


@contextlib.contextmanager
def handling() -> Iterator[None]:
    """Install the handlers for the duration of one command (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.getsignal(s) for s in SIGNALS}
    _state["signum"], _state["defer"] = None, 0
    for s in SIGNALS:
        signal.signal(s, _handler)
    try:
        yield
    finally:
        # after an interruption the process is ending: one more signal on the way out (Python
        # restores the default action of a signal with a Python handler at exit) is ignored
        for s, h in old.items():
            signal.signal(s, h if _state["signum"] is None else signal.SIG_IGN)
        _state["defer"] = 0


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """A section (an FMU running in this process) where a signal is only recorded."""
    _state["defer"] += 1
    try:
        yield
    finally:
        _state["defer"] -= 1


@contextlib.contextmanager
def shielded() -> Iterator[None]:
    """A section that runs whole (renaming a finished file): a signal arriving in it is raised
    at its end, unless a stop was already under way before it."""
    before = _state["signum"]
    with deferred():
        yield
    if before is None and _state["signum"] is not None and _state["defer"] == 0:
        raise Interrupted(_state["signum"])


def requested() -> Optional[int]:
    """The signal number received so far, or None."""
    return _state["signum"]


@contextlib.contextmanager
def ignored_by_children() -> Iterator[None]:
    """SIGINT ignored while child processes start: a child started by spawn (exec) keeps an
    ignored signal ignored, and Python then installs no KeyboardInterrupt handler of its own, so
    a Ctrl-C at the terminal (sent to the whole process group) reaches only this process, which
    stops the children itself. A child forked meanwhile starts as a spawned one would: SIGINT
    ignored, SIGTERM back to its default action (not this command's handler) and no stop
    recorded. A SIGINT that arrives during the start is lost (the start takes a second or two);
    SIGTERM is handled as usual."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if not _state.get("at_fork") and hasattr(os, "register_at_fork"):
        os.register_at_fork(after_in_child=_after_fork_in_child)
        _state["at_fork"] = True
    old = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _state["starting_children"] = True
    try:
        yield
    finally:
        _state["starting_children"] = False
        signal.signal(signal.SIGINT, old)


def _after_fork_in_child() -> None:
    if _state.get("starting_children"):
        _state.update(signum=None, defer=0, starting_children=False)
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
