"""Comparisons with the thesis that run with the page: checked, recorded, derived.

Every number the book compares with the thesis is a row of
``data/thesis_values.csv`` (the thesis's printed values: what it prints or
states, never the book's own results).  A page makes one :class:`Page` and
states each comparison as a check:

>>> from shimmylib.thesis import compare
>>> page = compare.Page("appendices/example", record=False)
>>> c = page.check("mf-sigma-4kN", 0.4833, atol=5e-4, figure="4.3")
>>> c.holds, c.printed
(True, 0.483)

``expect="match"`` claims agreement within ``atol + rtol * |printed|``;
``expect="differs"`` claims a difference larger than that, of the sign given
(the page explains it).  A claim that stops holding raises :class:`ClaimFailed`,
so the notebook, and with it the suite, fails.  Qualitative statements with no
printed number are checked the same way through :meth:`Page.claim` with a
computed predicate.

Each page writes its checks to ``_checks/<page>.json`` under the book's root
folder (the folder holding ``_toc.yml``, found upwards from the working
directory), or under ``$SHIMMYLIB_CHECKS`` when set; the scorecard reads them
all (:func:`read_records`).
"""

from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path

from ..parameters import closest_names, data_dir

__all__ = [
    "glue",
    "Check",
    "ClaimFailed",
    "Page",
    "PrintedValue",
    "UnknownValueError",
    "checks_dir",
    "printed_values",
    "read_records",
]

VALUES_FILE = "thesis_values.csv"
COLUMNS = ("id", "quantity", "value", "unit", "where", "page", "how", "note")
HOW = {"printed", "axis", "text"}  # a printed number, read from an axis, stated in the text


class ClaimFailed(AssertionError):
    """A comparison the page states no longer holds."""


class UnknownValueError(KeyError):
    """No printed value has this id (the message names the closest ids)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


@dataclass(frozen=True)
class PrintedValue:
    """One value the thesis prints or states."""

    id: str
    quantity: str
    value: float
    unit: str
    where: str  # figure, equation, table or section: "Fig. 5.3", "Eq. (2.29)", "Table 4.2"
    page: int | None  # page of the thesis (None where the text extraction does not show it)
    how: str  # printed | axis | text
    note: str = ""


@dataclass
class Check:
    """One executed comparison, as recorded for the scorecard."""

    id: str
    page: str
    figure: str
    kind: str  # match | differs | claim
    statement: str
    holds: bool
    computed: float | None = None
    printed: float | None = None
    unit: str = ""
    where: str = ""
    how: str = ""
    rtol: float = 0.0
    atol: float = 0.0
    difference: float | None = None  # computed - printed
    relative: float | None = None  # (computed - printed) / |printed|
    reason: str = ""
    finding: bool = False  # a result of the book's that the thesis does not state
    extra: dict = field(default_factory=dict)


def glue(name: str, value, display: bool = False) -> None:
    """``myst_nb.glue`` for the numbers a page quotes, numpy scalars included.

    numpy 2 prints a scalar as ``np.float64(0.5)``, which ``{glue:text}``
    cannot format; the value is glued as the Python number it is.
    """
    from myst_nb import glue as _glue

    item = getattr(value, "item", None)
    if callable(item) and getattr(value, "shape", None) == ():
        value = item()
    _glue(name, value, display=display)


def _float(text: str, row: int, key: str, path: Path) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ValueError(f"{path}, line {row}: {key} = {text!r} is not a number") from None
    if not math.isfinite(v):
        raise ValueError(f"{path}, line {row}: {key} = {text!r} is not finite")
    return v


@lru_cache(maxsize=4)
def _load(path: Path) -> dict[str, PrintedValue]:
    out: dict[str, PrintedValue] = {}
    text = path.read_text(encoding="utf-8").splitlines()
    kept = [(i + 1, ln) for i, ln in enumerate(text) if ln.strip() and not ln.startswith("#")]
    rows = list(csv.reader(ln for _, ln in kept))
    if not rows or tuple(rows[0]) != COLUMNS:
        raise ValueError(f"{path}: the columns must be {', '.join(COLUMNS)}")
    for (n, _), cells in zip(kept[1:], rows[1:], strict=True):
        if len(cells) != len(COLUMNS):
            raise ValueError(f"{path}, line {n}: {len(cells)} fields, not {len(COLUMNS)}")
        row = dict(zip(COLUMNS, cells, strict=True))
        if row["id"] in out:
            raise ValueError(f"{path}, line {n}: id {row['id']!r} appears twice")
        if row["how"] not in HOW:
            raise ValueError(
                f"{path}, line {n}: how = {row['how']!r}; use one of {', '.join(sorted(HOW))}"
            )
        out[row["id"]] = PrintedValue(
            row["id"],
            row["quantity"],
            _float(row["value"], n, "value", path),
            row["unit"],
            row["where"],
            int(_float(row["page"], n, "page", path)) if row["page"].strip() else None,
            row["how"],
            row["note"],
        )
    return out


def printed_values(path: str | Path | None = None) -> dict[str, PrintedValue]:
    """The thesis's printed values by id (``data/thesis_values.csv`` by default)."""
    return dict(_load(Path(path) if path is not None else data_dir() / VALUES_FILE))


def _book_root(start: Path) -> Path | None:
    for d in (start, *start.parents):
        if (d / "_toc.yml").is_file():
            return d
    return None


def checks_dir() -> Path | None:
    """Where pages write their checks: ``$SHIMMYLIB_CHECKS``, else ``_checks/``
    under the book's root; None outside a book (nothing is written)."""
    env = os.environ.get("SHIMMYLIB_CHECKS")
    if env:
        return Path(env)
    root = _book_root(Path.cwd())
    return None if root is None else root / "_checks"


def read_records(folder: str | Path | None = None) -> list[Check]:
    """Every check recorded by the pages, in page order."""
    folder = Path(folder) if folder is not None else checks_dir()
    if folder is None or not folder.is_dir():
        return []
    out = []
    for f in sorted(folder.rglob("*.json")):
        for d in json.loads(f.read_text(encoding="utf-8"))["checks"]:
            out.append(Check(**d))
    return out


class Page:
    """The checks of one page of the book.

    Parameters
    ----------
    name : str
        The page, as in ``_toc.yml`` (``"ch5/hopf-and-pitchfork"``).
    record : bool
        Write the checks to ``checks_dir()/<name>.json`` (rewritten after each
        check, so a page that fails half-way leaves what it checked).
    values : str or Path, optional
        Another table of printed values (tests).
    """

    def __init__(self, name: str, *, record: bool = True, values: str | Path | None = None):
        self.name = str(name)
        self.values = printed_values(values)
        self.checks: list[Check] = []
        folder = checks_dir() if record else None
        self.path = None if folder is None else folder / f"{self.name}.json"
        if self.path is not None:
            self._write()  # a fresh record: checks of an earlier run go

    def printed(self, id: str) -> PrintedValue:
        """The printed value ``id``; :class:`UnknownValueError` names the closest ids."""
        try:
            return self.values[id]
        except KeyError:
            near = closest_names(id, self.values)
            hint = f"; closest: {', '.join(near)}" if near else ""
            raise UnknownValueError(
                f"no printed value has the id {id!r} in {VALUES_FILE}{hint}"
            ) from None

    def check(
        self,
        id: str,
        computed: float,
        *,
        rtol: float = 0.0,
        atol: float = 0.0,
        expect: str = "match",
        sign: str | None = None,
        figure: str = "",
        reason: str = "",
    ) -> Check:
        """Compare ``computed`` with the printed value ``id`` and record it.

        Parameters
        ----------
        id : str
            Row of ``thesis_values.csv``.
        computed : float
            The book's value, in the unit of that row.
        rtol, atol : float
            The tolerance ``atol + rtol * |printed|``: within it for ``"match"``,
            beyond it for ``"differs"``.  State and justify it in the text.
        expect : {"match", "differs"}
        sign : {"+", "-"}, optional
            For ``"differs"``: the sign of ``computed - printed`` that the page
            explains.
        figure : str
            The thesis figure the comparison belongs to (``"5.3"``).
        reason : str
            One line: why it matches, or why it differs.

        Raises
        ------
        ClaimFailed
            When the claim does not hold.
        UnknownValueError
            For an id not in the table.
        """
        pv = self.printed(id)
        if expect not in ("match", "differs"):
            raise ValueError(f"expect must be 'match' or 'differs', not {expect!r}")
        if sign not in (None, "+", "-"):
            raise ValueError(f"sign must be '+', '-' or None, not {sign!r}")
        if expect == "match" and sign is not None:
            raise ValueError("sign only goes with expect='differs'")
        if rtol < 0 or atol < 0 or (rtol == 0 and atol == 0 and expect == "match"):
            raise ValueError(
                f"{id}: give a tolerance (rtol >= 0, atol >= 0, not both zero), not "
                f"rtol={rtol}, atol={atol}"
            )
        x = float(computed)
        if not math.isfinite(x):
            raise ClaimFailed(f"{self.name}: {id}: the computed value is {x}")
        diff = x - pv.value
        tol = atol + rtol * abs(pv.value)
        rel = diff / abs(pv.value) if pv.value != 0 else None
        if expect == "match":
            holds = abs(diff) <= tol
            why = "" if holds else f"differs by {diff:+.6g} {pv.unit}, beyond {tol:.3g}"
        else:
            big = abs(diff) > tol
            right = sign is None or (diff > 0 if sign == "+" else diff < 0)
            holds = big and right
            why = (
                ""
                if holds
                else (
                    f"the difference the page explains is gone ({diff:+.6g} {pv.unit}, "
                    f"within {tol:.3g})"
                    if not big
                    else f"the difference changed sign ({diff:+.6g} {pv.unit}, expected {sign})"
                )
            )
        c = Check(
            id=id,
            page=self.name,
            figure=figure,
            kind=expect,
            statement=pv.quantity,
            holds=holds,
            computed=x,
            printed=pv.value,
            unit=pv.unit,
            where=pv.where,
            how=pv.how,
            rtol=float(rtol),
            atol=float(atol),
            difference=diff,
            relative=rel,
            reason=reason,
        )
        self._add(c)
        if not holds:
            raise ClaimFailed(
                f"{self.name}: {id} ({pv.quantity}, {pv.where}): computed {x:.6g} {pv.unit}, "
                f"printed {pv.value:.6g}: expected to {expect}, but it {why}"
            )
        return c

    def claim(
        self,
        id: str,
        holds: bool,
        statement: str,
        *,
        figure: str = "",
        finding: bool = False,
        **extra: float,
    ) -> Check:
        """Record a qualitative claim (no printed number) and its computed truth.

        Parameters
        ----------
        id : str
            Unique on the page.
        holds : bool
            The claim, computed (a predicate on the page's results).
        statement : str
            What the page says, in one line.
        figure : str
            The thesis figure it belongs to, if any.
        finding : bool
            True for a result of the book's that the thesis does not state (the
            scorecard lists these apart).
        **extra : float
            The numbers the predicate was computed from, for the scorecard.

        Raises
        ------
        ClaimFailed
            When ``holds`` is False.
        """
        if not isinstance(holds, bool):
            try:
                holds = bool(holds.item())  # numpy bool
            except AttributeError:
                raise TypeError(f"{id}: holds must be a bool, not {holds!r}") from None
        c = Check(
            id=id,
            page=self.name,
            figure=figure,
            kind="claim",
            statement=statement,
            holds=holds,
            finding=bool(finding),
            extra={k: float(v) for k, v in extra.items()},
        )
        self._add(c)
        if not holds:
            raise ClaimFailed(
                f"{self.name}: {id}: the page says {statement!r}, which no longer holds"
            )
        return c

    def _add(self, c: Check) -> None:
        if any(o.id == c.id for o in self.checks):
            raise ValueError(f"{self.name}: the check {c.id!r} is made twice on this page")
        self.checks.append(c)
        if self.path is not None:
            self._write()

    def _write(self) -> None:
        assert self.path is not None
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_suffix(".json.tmp")
        data = {"page": self.name, "checks": [asdict(c) for c in self.checks]}
        tmp.write_text(json.dumps(data, indent=1), encoding="utf-8")
        tmp.replace(self.path)
