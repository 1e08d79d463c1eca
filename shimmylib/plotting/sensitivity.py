"""Tornado charts of the tables of :func:`shimmylib.sensitivity`."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

__all__ = ["plot_tornado", "top_parameters"]


def _one(df: pd.DataFrame, quantity: str | None) -> pd.Series:
    q = quantity or df.attrs.get("quantity") or df["quantity"].iloc[0]
    rows = df[df["quantity"] == q]
    if rows.empty:
        have = ", ".join(dict.fromkeys(df["quantity"]))
        raise ValueError(f"the table has no quantity {q!r}; it has {have}")
    return rows.set_index("parameter")["elasticity"]


def top_parameters(
    tables: Mapping[str, pd.DataFrame], quantity: str | None = None, top: int = 8
) -> list[str]:
    """The ``top`` parameters by largest ``|elasticity|`` over all tables, largest first.

    Parameters
    ----------
    tables : mapping label -> DataFrame
        Tables of :func:`shimmylib.sensitivity` (e.g. one per tyre model).
    quantity : str, optional
        The quantity to rank (default each table's ``attrs["quantity"]``).
    top : int
        How many parameters.
    """
    el = pd.concat([_one(df, quantity).abs() for df in tables.values()], axis=1)
    return list(el.max(axis=1).sort_values(ascending=False).index[:top])


def plot_tornado(
    ax,
    tables: Mapping[str, pd.DataFrame] | pd.DataFrame,
    quantity: str | None = None,
    *,
    top: int = 8,
    colors: Sequence[str] | Mapping[str, str] | None = None,
    labels: Mapping[str, str] | None = None,
):
    """Horizontal bars of the elasticities of one quantity, largest at the top.

    Several tables (one per model, say) share the rows, one bar each per
    parameter, so that a change of ranking between them shows; a parameter a
    model does not have gets no bar.

    Parameters
    ----------
    ax : matplotlib Axes
    tables : DataFrame or mapping label -> DataFrame
        Tables of :func:`shimmylib.sensitivity`.
    quantity : str, optional
        The quantity (default each table's ``attrs["quantity"]``).
    top : int
        Number of parameters shown, by largest ``|elasticity|`` over the tables.
    colors : sequence or mapping label -> colour, optional
    labels : mapping parameter -> text, optional
        Axis labels for the parameters (default their names).

    Returns
    -------
    Axes
    """
    if isinstance(tables, pd.DataFrame):
        tables = {"": tables}
    names = top_parameters(tables, quantity, top)
    k = len(tables)
    height = 0.8 / k
    y = np.arange(len(names))[::-1]
    for i, (label, df) in enumerate(tables.items()):
        el = _one(df, quantity).reindex(names)
        if isinstance(colors, Mapping):
            c = colors.get(label)
        elif colors is not None:
            c = colors[i % len(colors)]
        else:
            c = f"C{i}"
        off = (k - 1) / 2 * height - i * height
        ax.barh(y + off, el.to_numpy(dtype=float), height=height, color=c, label=label or None)
    ax.axvline(0.0, color="0.3", lw=0.8)
    ax.set_yticks(y)
    ax.set_yticklabels([(labels or {}).get(n, n) for n in names])
    ax.set_xlabel("elasticity (p/q) dq/dp")
    if k > 1:
        ax.legend(fontsize="small", loc="best")
    return ax
