"""What a kernel was doing when a cell timed out: running the cell, or nothing.

A cell that runs past the timeout is either slow (the kernel is inside the
cell's code: a failure to look at) or lost (the kernel is idle in its event
loop: the request or the reply went missing between client and kernel). The
kernel is started with a faulthandler stack dump on SIGUSR1; at a timeout the
client takes that dump and the kernel's CPU use over a short sample.
"""

from __future__ import annotations

import os
import signal
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["KernelState", "kernel_arguments", "kernel_state"]

# the frame of IPython that runs a cell's code: present in the main thread's
# stack exactly while a cell executes
_RUNNING_A_CELL = " in run_code"


def kernel_arguments(dump: Path) -> list[str]:
    """ipykernel command-line options that make SIGUSR1 dump every thread's stack to ``dump``."""
    code = (
        "import faulthandler as _fh, signal as _sg; "
        f"_fh.register(_sg.SIGUSR1, file=open({str(dump)!r}, 'w'), all_threads=True)"
    )
    return [f"--IPKernelApp.exec_lines={code}"]


@dataclass(frozen=True)
class KernelState:
    """A kernel's state at a cell timeout.

    Attributes
    ----------
    cpu : float
        Fraction of one core the kernel used during the sample (nan if unknown).
    stacks : str
        The faulthandler dump of all its threads ('' if none was written).
    """

    cpu: float
    stacks: str

    @property
    def running_a_cell(self) -> bool | None:
        """True if a cell's code is on the stack, False if not, None without a dump."""
        if "most recent call first" not in self.stacks:
            return None
        return _RUNNING_A_CELL in self.stacks

    def report(self) -> str:
        """A few lines for the log: what the kernel was doing, and its main stack."""
        where = {
            True: "inside the cell's code",
            False: "idle, not running any cell (the request or its reply was lost)",
            None: "unknown (no stack dump)",
        }[self.running_a_cell]
        lines = [f"kernel state at the timeout: {where}; CPU {100 * self.cpu:.0f}% of a core"]
        if self.stacks:
            # the main thread ("Current thread": it takes the signal) first
            blocks = self.stacks.strip().split("\n\n")
            blocks.sort(key=lambda b: not b.startswith("Current thread"))
            lines += ["  " + s for s in "\n\n".join(blocks).splitlines()[:60]]
        return "\n".join(lines)


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def kernel_state(pid: int | None, dump: Path, sample: float = 1.0) -> KernelState:
    """Sample the kernel process ``pid``'s CPU use, then ask it for its stacks."""
    if pid is None:
        return KernelState(float("nan"), "")
    try:
        c0 = _cpu_seconds(pid)
        time.sleep(sample)
        cpu = (_cpu_seconds(pid) - c0) / sample
    except (OSError, ValueError, IndexError):
        cpu = float("nan")
    stacks = ""
    try:
        os.kill(pid, signal.SIGUSR1)
        for _ in range(30):  # written by the kernel's signal handler: wait until it stops growing
            time.sleep(0.1)
            before, stacks = stacks, dump.read_text(errors="replace") if dump.exists() else ""
            if stacks and stacks == before:
                break
    except OSError:
        pass
    return KernelState(cpu, stacks)
