"""Find, name and signal the processes one run of the suite started.

``.ci/run`` exports ``SHIMMYLIB_CI_RUN`` with a value of its own; every process
of the run inherits it (nox, pytest and its workers, Jupyter kernels and the
process pools they start, chromedriver and chromium, the C compiler). Reading
``/proc/*/environ`` finds them all, also those that left the run's process
group (Jupyter starts each kernel in a session of its own).

    python3 .ci/reap.py SIGNAL   # spares itself and its caller

Prints one line per process signalled; stdlib only (runs before any install).
SIGABRT goes to one process a second, newest first (the innermost: a kernel
before the pytest worker that runs it), so that the stacks each prints through
faulthandler do not interleave in the log.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from pathlib import Path


def marked(tag: bytes, spare: set[int]) -> list[tuple[int, int, str]]:
    """(start time, pid, command line) of every process whose environment holds ``tag``."""
    found = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit() or int(proc.name) in spare:
            continue
        try:
            if tag not in (proc / "environ").read_bytes().split(b"\0"):
                continue
            cmd = (proc / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            # field 22 of stat, counted after the command name in parentheses
            started = int((proc / "stat").read_text().rsplit(")", 1)[1].split()[19])
        except OSError:  # gone meanwhile, or not ours to read
            continue
        found.append((started, int(proc.name), cmd.strip()[:200]))
    return found


def main() -> int:
    run = os.environ.get("SHIMMYLIB_CI_RUN")
    if not run:
        print("reap.py: SHIMMYLIB_CI_RUN is not set; nothing to find", file=sys.stderr)
        return 2
    sig = getattr(signal, sys.argv[1])
    spare = {os.getpid(), os.getppid()}  # itself and the .ci/run shell that called it
    found = marked(f"SHIMMYLIB_CI_RUN={run}".encode(), spare)
    for _, pid, cmd in sorted(found, reverse=True):
        print(f"  {sig.name} to {pid}: {cmd}", flush=True)
        try:
            os.kill(pid, sig)
        except OSError:
            pass
        if sig == signal.SIGABRT:
            time.sleep(1.0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
