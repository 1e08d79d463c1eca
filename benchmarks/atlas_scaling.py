"""How an atlas scales: designs per second on 1 and 2 worker processes, and the cost per task.

Run: ``python benchmarks/atlas_scaling.py`` (``--help`` for the options). It
prints, with the tyre model of ``--model`` (default mct):

* the overhead of one task on a LocalCluster: the wall time of many empty
  tasks, per task, with 1 and 2 workers;
* designs per second of :func:`shimmylib.atlas` with 1 and 2 worker processes
  (one thread each, workers warmed up first) and the ratio of the two;
* the cost per design of each quantity alone, serially in this process
  (``--no-cycles`` leaves out the limit-cycle quantities, which take seconds
  per design).

The generated code should be cached before (``$SHIMMYLIB_CACHE``); the
cluster start is not part of any number.
"""

from __future__ import annotations

import argparse
import os
import time

import shimmylib as sl
from shimmylib.atlases import QUANTITIES, atlas, latin_hypercube, prepare_worker


def _noop(i: int) -> int:
    return i


def _designs(n: int, seed: int = 11):
    # around the thesis baseline: yaw stiffness, damping, trail, load
    return latin_hypercube(
        {"k_psi": (34e3, 46e3), "d_psi": (0.0, 5.0), "e": (0.15, 0.25), "F_z": (3600.0, 4400.0)},
        n,
        seed=seed,
    )


def _cluster(workers: int, model: str):
    from distributed import Client, LocalCluster

    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
    )
    client = Client(cluster)
    client.run(prepare_worker, model)
    return cluster, client


def task_overhead(client, n: int) -> float:
    """Wall seconds per empty task (submit, schedule, run, gather), ``n`` tasks."""
    client.gather(client.map(_noop, range(20), pure=False))  # warm up
    t = time.perf_counter()
    client.gather(client.map(_noop, range(n), pure=False))
    return (time.perf_counter() - t) / n


def designs_per_second(client, model: str, quantities, n: int) -> float:
    """Designs per second of one atlas of ``n`` designs on ``client``."""
    t = time.perf_counter()
    atlas(_designs(n), quantities, model=model, client=client, progress=False)
    return n / (time.perf_counter() - t)


def quantity_costs(model: str, n: int, cycles: bool) -> dict[str, float]:
    """Seconds per design of each quantity alone, serially (model built beforehand)."""
    prepare_worker(model)
    out = {}
    for q in QUANTITIES:
        if q in ("cycle_amplitude", "bistable") and not cycles:
            continue
        k = 1 if q in ("cycle_amplitude", "bistable") else n
        # designs inside the unstable trail interval, so that the cycles are computed
        d = _designs(k, seed=5).assign(e=0.3)
        r = atlas(d, [q], model=model, client="serial", progress=False)
        out[q] = float(r["seconds"].mean())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="mct")
    ap.add_argument("--designs", type=int, default=24, help="designs per atlas run")
    ap.add_argument("--tasks", type=int, default=400, help="empty tasks for the overhead")
    ap.add_argument("--quantities", default="critical_speed,modes")
    ap.add_argument("--no-cycles", action="store_true", help="skip the limit-cycle costs")
    args = ap.parse_args()
    qs = args.quantities.split(",")
    print(f"cores: {os.cpu_count()}, load average: {os.getloadavg()[0]:.1f}, model {args.model}")
    print(f"shimmylib {sl.__version__}; quantities {qs}; {args.designs} designs per run")
    rates, overhead = {}, {}
    for workers in (1, 2):
        t = time.perf_counter()
        cluster, client = _cluster(workers, args.model)
        start = time.perf_counter() - t
        try:
            overhead[workers] = task_overhead(client, args.tasks)
            rates[workers] = designs_per_second(client, args.model, qs, args.designs)
        finally:
            client.close()
            cluster.close()
        print(
            f"{workers} worker(s): start {start:5.1f} s, empty task {1e3 * overhead[workers]:6.2f} "
            f"ms, {rates[workers]:6.2f} designs/s"
        )
    print(f"speed-up 2 workers / 1 worker: {rates[2] / rates[1]:.2f}")
    print(f"overhead per task / cost per design (1 worker): {overhead[1] * rates[1]:.4f}")
    costs = quantity_costs(args.model, 3, not args.no_cycles)
    print(f"seconds per design and quantity, serial, model {args.model}:")
    for q, s in costs.items():
        print(f"  {q:<16s} {s:7.3f} s")


if __name__ == "__main__":
    main()
