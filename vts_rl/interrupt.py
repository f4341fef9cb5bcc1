"""SIGTERM as Ctrl-C while a process waits on its workers.

A parent that only waits on worker processes (`vts-rl optimal --jobs N`, `vts-rl train --seeds`) would,
killed by SIGTERM's default action, leave its workers running for hours. Inside this context SIGTERM
raises KeyboardInterrupt instead, so the parent's interrupt path stops its workers. Only there: Python
runs signal handlers between bytecodes of the main thread, so a process computing in C (an in-process
IPOPT solve) would not stop until that call returns; it keeps the default, immediate SIGTERM.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from typing import Iterator


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM raises KeyboardInterrupt in the main thread while inside; elsewhere (a thread) a no-op."""
    if threading.current_thread() is not threading.main_thread():  # handlers may only be set there
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
