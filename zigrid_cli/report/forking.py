"""When this process may fork a figure drawer.

A fork copies the process with its calling thread only. A lock that another Python
thread holds at that moment (a buffered stream's, a logger's, a channel's) is held
in the child for good, and the child waits on it at its first use: seen once here as
a CI run hanging at 89 %, a drawer forked from a pytest-xdist worker (whose execnet
I/O thread is a Python thread) asleep on a futex, and its parent waiting for it.
So zigrid forks a drawer only from a process whose one Python thread is the caller
(the console script's early worker, forked before anything is imported, and
``zigrid run``'s drawing in two processes); elsewhere (a program of its own with
threads, a test runner's worker) the figures are drawn in the calling process. A
sweep's cases draw their figures in their own process, without a fork. Threads
without a Python thread state (OpenBLAS's, Arrow's pools) do not count: they take
no lock Python code waits on, and those libraries reset themselves in a child
(``pthread_atfork``).
"""

from __future__ import annotations

import os
import sys


def fork_is_safe() -> bool:
    """True where ``os.fork`` exists and no other Python thread runs."""
    if not hasattr(os, "fork"):
        return False
    frames = getattr(sys, "_current_frames", None)  # every thread running Python code
    if frames is not None:
        return len(frames()) == 1
    import threading

    return threading.active_count() == 1
