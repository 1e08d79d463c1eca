"""How many worker processes a study starts by default.

A study that spreads independent cases over processes (the energy polar plots
of chapter 6, an atlas on a local Dask cluster) takes by default one process
per CPU this process may run on (its affinity: a cpuset, as a container may
set, can allow fewer CPUs than the host has; a CPU quota is not seen), at most
a cap. ``$SHIMMYLIB_WORKERS``, when set,
replaces that count: on a shared machine, or where several studies run at once,
each can be given its share of the cores.
"""

from __future__ import annotations

import os

__all__ = ["available_cpus", "default_workers"]

ENV = "SHIMMYLIB_WORKERS"


def available_cpus() -> int:
    """The CPUs this process may run on (its affinity; at least 1)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def default_workers(cap: int | None = None) -> int:
    """Worker processes to start when the caller did not say how many.

    Parameters
    ----------
    cap : int, optional
        At most this many (a study whose cases are few, or whose memory is
        large); ``$SHIMMYLIB_WORKERS`` is not capped.

    Returns
    -------
    int
        ``$SHIMMYLIB_WORKERS`` when set, else :func:`available_cpus`, at most ``cap``.

    Raises
    ------
    ValueError
        If ``$SHIMMYLIB_WORKERS`` is set to anything but a positive whole number.
    """
    value = os.environ.get(ENV)
    if value is not None and value.strip():
        try:
            n = int(value)
        except ValueError:
            n = 0
        if n < 1:
            raise ValueError(
                f"{ENV} = {value!r}: the number of worker processes must be a whole "
                "number of at least 1 (unset it to use one per CPU)"
            )
        return n
    n = available_cpus()
    return n if cap is None else max(1, min(n, int(cap)))
