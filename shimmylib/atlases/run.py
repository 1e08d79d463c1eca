"""Running an atlas: designs batched into tasks on dask.distributed, or serially here.

:func:`atlas` is the entry point. The designs not yet in the store are cut
into batches; each batch is one task, run by :func:`run_batch` on a worker.
A worker builds each model once (a per-process cache) and only changes its
parameters from one design to the next, so the cost of loading the generated
code is paid once per worker and model, not per design. Results are taken in
the order they finish, written to the store at once and shown in the
progress bar; the returned table follows the order of the designs.

What a cluster needs
--------------------
Every worker imports ``shimmylib`` with its ``atlas`` extra (``pip install
"shimmylib[atlas]"``, the same version as the client) and reads the
generated model code from its code cache: ``$SHIMMYLIB_CACHE``, default
``~/.cache/shimmylib`` (:mod:`shimmylib.symbolic.codegen`). A worker with an
empty cache generates the code on first use (tens of seconds per model and
worker); fill the cache once, e.g. ``python -c "import shimmylib as sl;
sl.trailing_wheel('mct')"``, and share or copy the folder to the workers.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from ..parameters import ParameterSet, load_parameters
from .quantities import (
    DEFAULT_CYCLES,
    DEFAULT_RANGES,
    AtlasSpec,
    base_from_entries,
    check_quantities,
    evaluate,
)
from .store import design_key, read_store, write_part

__all__ = ["AtlasProgress", "atlas", "prepare_worker", "run_batch"]

_EXTRA = ("status", "notes", "seconds")

#: the forms of zeta_7 (:data:`shimmylib.models.ZETA7_FORMS`; not imported, it loads sympy)
ZETA7_FORMS = ("atan", "acos")


@dataclass(frozen=True)
class AtlasProgress:
    """Where an atlas stands, passed to a ``progress`` callable after every batch.

    Attributes
    ----------
    total : int
        Distinct designs (rows with the same key count once).
    done : int
        Designs with a result, stored before or computed now, ``ok`` or not.
    failed : int
        Of those, designs whose status is not ``ok``.
    from_store : int
        Designs found in the store at the start.
    computed : int
        Designs computed by this run so far.
    batches : int
        Batches of this run finished so far.
    elapsed : float
        Seconds since the computation started.
    """

    total: int
    done: int
    failed: int
    from_store: int
    computed: int
    batches: int
    elapsed: float

    @property
    def remaining(self) -> int:
        """Designs still to compute."""
        return self.total - self.done

    @property
    def rate(self) -> float:
        """Designs computed per second by this run."""
        return self.computed / self.elapsed if self.elapsed > 0 else math.nan


def run_batch(
    batch: Sequence[tuple[str, Mapping[str, Any]]],
    entries: Mapping[str, Any],
    spec: AtlasSpec,
) -> list[dict[str, Any]]:
    """Evaluate a batch of designs (the task a worker runs).

    Parameters
    ----------
    batch : sequence of (key, overrides)
    entries : mapping
        The base parameter set as its entries (``{name: base.entry(name)}``).
    spec : AtlasSpec

    Returns
    -------
    list of dict
        One row per design: ``key``, the quantity columns, ``status``,
        ``notes``, ``seconds``.
    """
    base = base_from_entries(entries)
    return [{"key": key, **evaluate(over, base, spec)} for key, over in batch]


def prepare_worker(model: str = "mct", lateral: bool = False, zeta7: str = "atan") -> bool:
    """Load a model into this process's cache before the first batch arrives.

    For ``client.run(prepare_worker, "mct")`` on a cluster: every worker
    imports shimmylib and builds the model once, up front, instead of in
    its first batch.

    Returns
    -------
    bool
        Whether the model's code had to be generated (the code cache was cold).
    """
    from .quantities import _cached_model

    return bool(_cached_model(model, lateral, zeta7).generated)


def _check_designs(designs, base: ParameterSet) -> list[str]:
    if not isinstance(designs, pd.DataFrame):
        raise TypeError(
            "designs must be a pandas DataFrame with one row per design and parameter "
            f"names as columns, not {type(designs).__name__}"
        )
    names = [str(c) for c in designs.columns]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"the designs name a parameter twice: {', '.join(dup)}")
    for n in names:
        base.entry(n)  # UnknownParameterError naming the closest names
    return names


def _spec(model, lateral, zeta7, quantities, ranges, cycles) -> AtlasSpec:
    # checked here without importing shimmylib.models, which loads sympy: the client of a
    # cluster never builds a model
    from ..tyres.registry import ODE_MODELS

    if not isinstance(model, str) or model not in ODE_MODELS:
        raise ValueError(f"unknown tyre model {model!r}; the models are {', '.join(ODE_MODELS)}")
    if not isinstance(lateral, bool | np.bool_):
        raise ValueError(f"lateral must be True or False, not {lateral!r}")
    if not isinstance(zeta7, str) or zeta7 not in ZETA7_FORMS:
        raise ValueError(f"zeta7 must be one of {ZETA7_FORMS}, not {zeta7!r}")
    rng = dict(DEFAULT_RANGES)
    for name, bounds in dict(ranges or {}).items():
        if name not in rng:
            raise ValueError(f"ranges: {name!r} is not searched; the ranges are of e and V")
        try:
            lo, hi = (float(b) for b in bounds)
        except (TypeError, ValueError):
            raise ValueError(f"ranges: {name} must be (low, high), not {bounds!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"ranges: {name} = ({lo:g}, {hi:g}) must be finite and increasing")
        rng[name] = (lo, hi)
    cyc = dict(DEFAULT_CYCLES)
    for k, v in dict(cycles or {}).items():
        if k not in cyc:
            raise ValueError(f"cycles: unknown option {k!r}; the options are {', '.join(cyc)}")
        cyc[k] = v
    return AtlasSpec(
        model,
        bool(lateral),
        zeta7,
        check_quantities(quantities),
        tuple(sorted(rng.items())),
        tuple(sorted(cyc.items())),
    )


def _batch_size(batch_size: int | None, n: int, workers: int) -> int:
    if batch_size is None:  # a few tasks per worker, small enough to share out the tail
        return max(1, min(25, math.ceil(n / (4 * max(workers, 1)))))
    if isinstance(batch_size, bool) or not isinstance(batch_size, int | np.integer):
        raise ValueError(f"batch_size must be a positive integer, not {batch_size!r}")
    if batch_size < 1:
        raise ValueError(f"batch_size = {batch_size}: must be at least 1")
    return int(batch_size)


def atlas(
    designs: pd.DataFrame,
    quantities: str | Sequence[str],
    model: str = "mct",
    base: ParameterSet | None = None,
    client: Any = None,
    store: str | os.PathLike | None = None,
    progress: bool | Callable[[AtlasProgress], None] = True,
    *,
    lateral: bool = False,
    zeta7: str = "atan",
    ranges: Mapping[str, tuple[float, float]] | None = None,
    cycles: Mapping[str, Any] | None = None,
    batch_size: int | None = None,
) -> pd.DataFrame:
    """Compute shimmy quantities for many designs of the trailing wheel, in parallel.

    Parameters
    ----------
    designs : pandas.DataFrame
        One row per design; columns are parameter names of ``data/parameters``
        (SI values), e.g. from :func:`monte_carlo`, :func:`latin_hypercube`
        or :func:`full_factorial`. A misspelt name raises
        :class:`~shimmylib.UnknownParameterError` (with the closest names)
        before anything runs; a value that is not physical only fails its
        design.
    quantities : str or sequence of str
        Any of ``"critical_speed"``, ``"hopf_trails"``, ``"cycle_amplitude"``,
        ``"bistable"``, ``"modes"`` (their columns:
        :mod:`shimmylib.atlases.quantities`).
    model : str
        Tyre model of :func:`shimmylib.trailing_wheel`: ``"m"`` (fastest),
        ``"mc"``, ``"mct"`` (default) or ``"mctr"``.
    base : ParameterSet, optional
        Parameters a design does not give; ``None`` means
        :func:`shimmylib.load_parameters` (the thesis baseline).
    client : None, "serial" or distributed.Client
        ``None`` starts a ``dask.distributed.LocalCluster`` with one
        single-threaded worker process per CPU this process may use (or
        ``$SHIMMYLIB_WORKERS``, :func:`shimmylib.processes.default_workers`) and
        closes it at the end; a ``distributed.Client`` (e.g. ``Client("tcp://host:8786")``)
        runs the batches on its cluster; ``"serial"`` runs them one after the
        other in this process, through the same code (no dask needed).
    store : path, optional
        A folder for a Parquet store (:mod:`shimmylib.atlases.store`): each
        batch is written as it arrives, and designs already stored with the
        same parameters, settings and quantities are read, not recomputed, so
        an interrupted atlas resumes where it stopped.
    progress : bool or callable
        ``True``: a tqdm bar (designs done, failed, remaining, rate);
        ``False``: nothing; a callable gets an :class:`AtlasProgress` after
        every batch (an exception it raises stops the atlas, keeping what is
        stored).
    lateral, zeta7 : optional, keyword-only
        Model options of :func:`shimmylib.trailing_wheel`.
    ranges : mapping, optional, keyword-only
        Search ranges ``{"e": (lo, hi), "V": (lo, hi)}`` (SI) of the Hopf
        points and cycles; default :data:`~shimmylib.atlases.quantities.DEFAULT_RANGES`
        (the thesis gear's, e in [-0.9, 0.7] m, V in [10, 150] km/h).
    cycles : mapping, optional, keyword-only
        Options of the limit-cycle branches (``ntst``, ``max_points``,
        ``ds_max``, ``time_limit``); default
        :data:`~shimmylib.atlases.quantities.DEFAULT_CYCLES`.
    batch_size : int, optional, keyword-only
        Designs per task; default a few tasks per worker, at most 25 designs.

    Returns
    -------
    pandas.DataFrame
        The rows and index of ``designs``, in their order: the design
        columns, the quantity columns, ``status`` (``"ok"``, or the error's
        name and message, e.g. ``"ParameterError: k_psi = -1: a stiffness must
        be positive ..."``), ``notes`` (warnings, e.g. a cycle branch that
        stopped short) and ``seconds`` (time of the design's computation,
        in the run that computed it). ``attrs["atlas"]`` holds the run's
        counts: ``total``, ``computed``, ``from_store``, ``failed``,
        ``batches``, ``seconds``, ``rate`` (designs computed per second).

    Notes
    -----
    A worker of a cluster needs shimmylib and its generated code; see
    :mod:`shimmylib.atlases.run`. A design never stops the atlas: an error of
    its parameters or of one of its quantities goes into its status. A
    worker that dies takes its running batch with it; the scheduler runs
    that batch again elsewhere, so every design is computed and stored once.
    """
    base = load_parameters() if base is None else base
    if not isinstance(base, ParameterSet):
        raise TypeError(
            f"base must be a ParameterSet (e.g. shimmylib.load_parameters()), "
            f"not {type(base).__name__}"
        )
    names = _check_designs(designs, base)
    spec = _spec(model, lateral, zeta7, quantities, ranges, cycles)
    if not (isinstance(client, str) and client == "serial"):
        if client is not None:
            _check_client(client)
    token = spec.token()
    all_names = list(base)
    base_values = dict(base)
    where = {n: all_names.index(n) for n in names}
    full = np.array([base_values[n] for n in all_names], dtype=object)
    keys: list[str] = []
    pending: dict[str, dict[str, Any]] = {}
    for row in designs.itertuples(index=False, name=None):
        vals = full.copy()
        for n, v in zip(names, row, strict=True):
            vals[where[n]] = v
        k = design_key(all_names, vals, token)
        keys.append(k)
        if k not in pending:
            pending[k] = dict(zip(names, row, strict=True))
    results: dict[str, dict[str, Any]] = {}
    if store is not None:
        stored = read_store(store)
        cols = [c for c in (*spec.columns, *_EXTRA) if c in stored.columns]
        hit = [k for k in pending if k in stored.index]
        if hit:
            results.update(zip(hit, stored.loc[hit, cols].to_dict("records"), strict=True))
    todo = [(k, over) for k, over in pending.items() if k not in results]
    state = _Tracker(len(pending), len(results), sum(r["status"] != "ok" for r in results.values()))
    dtypes = {**spec.columns, "status": "string", "notes": "string", "seconds": "float64"}

    def take(rows: list[dict[str, Any]]) -> None:
        if store is not None and rows:
            design = [{n: _as_float(v) for n, v in pending[r["key"]].items()} for r in rows]
            write_part(store, [{**r, **d} for r, d in zip(rows, design, strict=True)], dtypes)
        for r in rows:
            results[r["key"]] = r
        state.add(rows)
        state.report(progress)

    entries = {n: base.entry(n) for n in all_names}
    t0 = time.perf_counter()
    state.start(progress)
    try:
        if todo:
            if isinstance(client, str):
                size = _batch_size(batch_size, len(todo), 1)
                for batch in _chunks(todo, size):
                    take(run_batch(batch, entries, spec))
            else:
                _run_distributed(todo, entries, spec, client, batch_size, take)
    finally:
        state.close()
    seconds = time.perf_counter() - t0
    out = designs.copy()
    for c, dt in dtypes.items():
        out[c] = pd.Series([results[k].get(c) for k in keys], index=out.index, dtype=dt)
    out.attrs["atlas"] = {
        "total": len(pending),
        "computed": state.computed,
        "from_store": state.from_store,
        "failed": state.failed,
        "batches": state.batches,
        "seconds": seconds,
        "rate": state.computed / seconds if seconds > 0 and state.computed else math.nan,
    }
    return out


def _as_float(v: Any) -> float:
    """A design value for the store's float columns (NaN for what is not a number)."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _chunks(items: list, size: int) -> list[list]:
    return [items[i : i + size] for i in range(0, len(items), size)]


def _check_client(client) -> None:
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - the atlas extra is missing
        raise ImportError(
            'a dask client needs the atlas extra: pip install "shimmylib[atlas]"'
        ) from None
    if not isinstance(client, Client):
        raise TypeError(f'client must be None, "serial" or a distributed.Client, not {client!r}')


def _run_distributed(todo, entries, spec, client, batch_size, take) -> None:
    """Submit the batches to a cluster (ours if ``client`` is None) and take them as they finish."""
    from distributed import Client, LocalCluster, as_completed

    from ..processes import default_workers

    own = client is None
    cluster = None
    if own:
        cluster = LocalCluster(
            n_workers=default_workers(),
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
        client = Client(cluster)
    futures: dict = {}
    try:
        workers = max(
            1, sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())
        )
        size = _batch_size(batch_size, len(todo), workers)
        batches = _chunks(todo, size)
        for i, batch in enumerate(batches):
            fut = client.submit(run_batch, batch, entries, spec, pure=False)
            futures[fut] = i
        for fut in as_completed(list(futures)):
            try:
                rows = fut.result()
            except Exception as exc:  # e.g. KilledWorker: the batch failed, not the atlas
                from .quantities import _failure

                rows = [
                    {"key": k, **{c: None for c in spec.columns}, "status": _failure(exc),
                     "notes": "", "seconds": math.nan}
                    for k, _ in batches[futures[fut]]
                ]  # fmt: skip
            fut.release()
            take(rows)
    except BaseException:
        if futures:
            client.cancel(list(futures))
        raise
    finally:
        if own:
            client.close()
            cluster.close()


class _Tracker:
    """Counts for the progress report, and the tqdm bar if one is shown."""

    def __init__(self, total: int, from_store: int, failed: int):
        self.total, self.from_store, self.failed = total, from_store, failed
        self.computed = self.batches = 0
        self.t0 = time.perf_counter()
        self.bar = None

    def start(self, progress) -> None:
        self.t0 = time.perf_counter()
        if progress is True:
            from tqdm import tqdm

            self.bar = tqdm(total=self.total, initial=self.from_store, unit="design",
                            desc="atlas", dynamic_ncols=True)  # fmt: skip
            self.bar.set_postfix(failed=self.failed, remaining=self.total - self.from_store)
        elif progress not in (False, None) and not callable(progress):
            raise TypeError(f"progress must be True, False or a callable, not {progress!r}")

    def add(self, rows) -> None:
        self.computed += len(rows)
        self.failed += sum(r["status"] != "ok" for r in rows)
        self.batches += 1
        if self.bar is not None:
            self.bar.update(len(rows))
            self.bar.set_postfix(failed=self.failed, remaining=self.snapshot().remaining)

    def snapshot(self) -> AtlasProgress:
        return AtlasProgress(
            self.total,
            self.from_store + self.computed,
            self.failed,
            self.from_store,
            self.computed,
            self.batches,
            time.perf_counter() - self.t0,
        )

    def report(self, progress) -> None:
        if callable(progress) and progress is not True:
            progress(self.snapshot())

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
