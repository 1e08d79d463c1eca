"""The Parquet store of an atlas: results written as they arrive, read back to resume.

A store is a folder. Each batch of results is one Parquet file
``part-<time>-<id>.parquet``, written to a hidden temporary name first and
then renamed, so a killed run leaves only complete files (the temporaries
start with ``.`` and every Parquet reader skips them). A row holds the
design's key (:func:`design_key`), the design's own columns, the quantity
columns, ``status``, ``notes`` and ``seconds``.

A design's key is the SHA-256 of its full parameter values (the base with
the design's values, every float written exactly as ``float.hex``), the
model settings and the set of quantities; the same design asked again with
the same settings finds its stored row and is not recomputed, while a
change of any parameter, setting or quantity makes a new key.

``pandas.read_parquet(store)`` reads a store whose files share their
columns (one kind of atlas); :func:`read_store` reads any store.
"""

from __future__ import annotations

import hashlib
import math
import os
import time
import uuid
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

__all__ = ["design_key", "read_store", "write_part"]


def _text(v: Any) -> str:
    if isinstance(v, bool):
        return repr(v)
    try:
        f = float(v)
    except (TypeError, ValueError):
        return repr(v)
    return f.hex() if math.isfinite(f) else repr(f)


def design_key(names: Sequence[str], values: Sequence[Any], token: str) -> str:
    """The key of a design: SHA-256 of its full parameter values (sorted by name) and ``token``.

    Parameters
    ----------
    names, values : sequences
        Every parameter of the design (the base with the design's values).
    token : str
        The model settings and quantities (:meth:`AtlasSpec.token`).
    """
    pairs = sorted(zip(names, values, strict=True))
    text = ";".join(f"{n}={_text(v)}" for n, v in pairs) + "|" + token
    return hashlib.sha256(text.encode()).hexdigest()


def _parts(folder: Path) -> list[Path]:
    return sorted(p for p in folder.glob("*.parquet") if not p.name.startswith((".", "_")))


def read_store(path: str | os.PathLike) -> pd.DataFrame:
    """Every stored row of a store, one per key (the first written wins), indexed by key.

    Parameters
    ----------
    path : path
        The store folder; a missing folder is an empty store.

    Returns
    -------
    pandas.DataFrame
        Index ``key``; the columns of all its files (missing ones NaN).
    """
    import pyarrow.parquet as pq

    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise NotADirectoryError(f"the atlas store {folder} is a file, not a folder")
    frames = [pq.read_table(p).to_pandas() for p in _parts(folder)] if folder.exists() else []
    frames = [f for f in frames if len(f)]
    if not frames:
        return pd.DataFrame(columns=["key"]).set_index("key")
    df = pd.concat(frames, ignore_index=True)
    return df.drop_duplicates("key", keep="first").set_index("key")


def write_part(path: str | os.PathLike, rows: list[Mapping[str, Any]], dtypes: Mapping[str, str]):
    """Write one batch of result rows as a new file of the store (atomically).

    Parameters
    ----------
    path : path
        The store folder (created if missing).
    rows : list of dict
        Each with ``key`` and the columns to store.
    dtypes : mapping
        Column -> pandas dtype for the columns that have one (so that a
        column of missing values keeps its type).

    Returns
    -------
    Path
        The file written.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    folder = Path(path)
    folder.mkdir(parents=True, exist_ok=True)
    df = pd.DataFrame(list(rows))
    for c, dt in dtypes.items():
        if c in df:
            df[c] = df[c].astype(dt)
    table = pa.Table.from_pandas(df, preserve_index=False)
    name = f"part-{time.time_ns():020d}-{uuid.uuid4().hex[:12]}.parquet"
    tmp = folder / f".{name}.tmp"
    pq.write_table(table, tmp)
    os.replace(tmp, folder / name)
    return folder / name
