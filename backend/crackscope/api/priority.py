"""The server's share of the CPU against a browser on the same machine.

Linux schedules by session first (``sched_autogroup_enabled``): a browser, a session of its
own, gets no more CPU than the server's session however its threads are niced.  A server
that leads its session (``scripts/serve.sh``, a service manager, a container) lowers that
session's weight once its kernels are ready (a first start's compile would otherwise wait
for whatever else runs), when ``CRACKSCOPE_SESSION_NICE`` asks (scripts/serve.sh: 10), so
the pages drawn on this machine come before its simulations and jobs, and so does any other
work; one that shares a terminal's session leaves it alone, as the lower weight would
outlast the server in that terminal.
"""

from __future__ import annotations

import os
from pathlib import Path

AUTOGROUP = Path("/proc/self/autogroup")


def session_nice(pid: int | str = "self") -> int | None:
    """The nice value of a process's session (this one's by default) under autogroup
    scheduling, or None where there is none."""
    try:
        return int(Path(f"/proc/{pid}/autogroup").read_text().split("nice")[1])
    except (OSError, IndexError, ValueError):
        return None


def yield_to_browsers(nice: int) -> str:
    """Give this process's session at least ``nice``, where it leads the session; returns
    the sentence for the server's log."""
    now = session_nice()
    if nice <= 0 or now is None:
        return "CPU: the server's session keeps its priority (CRACKSCOPE_SESSION_NICE)"
    if os.getsid(0) != os.getpid():
        return ("CPU: the server shares this terminal's session, so a browser on this machine "
                "gets no more CPU than it; start it with scripts/serve.sh for the pages to come "
                "first")
    try:
        AUTOGROUP.write_text(str(max(nice, now)))
    except OSError as exc:
        return f"CPU: the session's priority could not be lowered ({exc.strerror})"
    return (f"CPU: the server's session runs at nice {session_nice()}, so the pages a browser "
            "on this machine draws come before its simulations (CRACKSCOPE_SESSION_NICE)")
