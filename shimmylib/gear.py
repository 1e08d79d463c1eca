"""A gear description file: one small TOML file per suspension, read into a :class:`Gear`.

The file names the suspension parameters by their ``data/`` names with their
units written out, the tyre as a path to a .tir file, the tyre models to
compare and the ranges to study; :func:`load_gear` converts the units to SI
(the same unit table as ``data/parameters``, :data:`shimmylib.units.UNITS`),
checks every value and returns an immutable :class:`Gear`. A commented
example, with every key, is ``data/gears/thesis.toml``::

    name = "My nose gear"
    description = "free text, shown on the report"   # optional
    base = "thesis"        # parameters not given come from load_parameters()
    tyre = "my_tyre.tir"   # relative to this file
    tyre_models = ["m", "mc", "mct"]
    zeta7 = "acos"         # or "atan"
    lateral = false        # lateral flexibility of the hinge

    [suspension]           # any data/ parameter a .tir file does not give
    k_psi = "60 kN m/rad"  # "number unit", units as in data/parameters ...
    m_w = { value = 40, unit = "kg" }   # ... or a value and a unit
    zeta_s = 0.02          # a bare number only for dimensionless parameters

    [nominal]              # the operating point; all three required
    e = "0.15 m"
    V = "72 km/h"
    F_z = "9 kN"

    [ranges]               # the study ranges; all three required
    e = ["-0.5 m", "0.8 m"]
    V = ["10 km/h", "150 km/h"]
    F_z = ["2 kN", "14 kN"]

Nothing falls back silently: ``base`` must be given (``"thesis"`` is the only
base), every top-level key but ``description`` and ``[suspension]`` is
required, and an unknown key, a missing key, an unknown unit, a unit of the
wrong kind, a value that is not physical, an unknown tyre model, a missing
.tir file or a bad range is a :class:`GearError` naming the file, the key
path (``[suspension] k_psi``), the line where it can be found and the reason.
"""

from __future__ import annotations

import re
import tomllib
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from dataclasses import replace as _dc_replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

from .models import TYRE_MODELS, ZETA7_FORMS, TrailingWheel, trailing_wheel
from .parameters import (
    ParameterError,
    ParameterSet,
    check_value,
    closest_names,
    load_parameters,
)
from .tyres.magic_formula import MF_PARAMETER_NAMES
from .tyres.tir import TirError, read_tir
from .units import UNITS, to_si

__all__ = ["BASES", "STUDY_PARAMETERS", "Gear", "GearError", "gear_dir", "load_gear"]

#: the bases a gear file may build on: name -> what it means
BASES = {"thesis": "the thesis baseline, shimmylib.load_parameters() (Table 4.2, II.1-II.5)"}

#: the three study parameters: data/ name -> (display unit, factor SI -> display, label)
STUDY_PARAMETERS: Mapping[str, tuple[str, float, str]] = MappingProxyType(
    {
        "e": ("m", 1.0, "mechanical trail"),
        "V": ("km/h", 3.6, "forward velocity"),
        "F_z": ("kN", 1e-3, "vertical load"),
    }
)

_TOP_REQUIRED = ("name", "base", "tyre", "tyre_models", "zeta7", "lateral", "nominal", "ranges")
_TOP_OPTIONAL = ("description", "suspension")


class GearError(ParameterError):
    """A gear description file that cannot be read: names the file, the key and the reason.

    Attributes
    ----------
    path : Path
        The gear file.
    key : str
        The key path, e.g. ``"[suspension] k_psi"`` (empty for the whole file).
    reason : str
        What is wrong.
    line : int or None
        The line the key is on, where it could be found in the text.
    """

    def __init__(self, path: Path, key: str, reason: str, line: int | None = None):
        self.path, self.key, self.reason, self.line = Path(path), key, reason, line
        where = f"{path}, line {line}" if line else f"{path}"
        super().__init__(f"{where}: {key}: {reason}" if key else f"{where}: {reason}")


@dataclass(frozen=True)
class Gear:
    """A suspension with its tyre, the tyre models to compare and the ranges to study.

    Attributes
    ----------
    name : str
    params : ParameterSet
        Every parameter, SI: the base with the file's values and the tyre's
        entries; ``e``, ``V`` and ``F_z`` are the nominal operating point.
    tyre_models : tuple of str
        Tyre models to compare (:data:`shimmylib.models.TYRE_MODELS`).
    zeta7 : str
        Form of the Magic Formula's zeta_7 (``"atan"`` or ``"acos"``).
    lateral : bool
        Whether the hinge is laterally flexible.
    ranges : mapping
        ``{"e": (lo, hi), "V": (lo, hi), "F_z": (lo, hi)}``, SI.
    source : Path or None
        The gear file (None for a gear made in code).
    tyre : Path or None
        The .tir file the tyre entries come from.
    description : str
        Free text from the file.
    notes : tuple of str
        What was converted or assumed on reading (the .tir file's warnings).
    """

    name: str
    params: ParameterSet
    tyre_models: tuple[str, ...]
    zeta7: str
    lateral: bool
    ranges: Mapping[str, tuple[float, float]]
    source: Path | None = None
    tyre: Path | None = None
    description: str = ""
    notes: tuple[str, ...] = field(default=())

    @property
    def nominal(self) -> dict[str, float]:
        """The nominal operating point ``{"e": ..., "V": ..., "F_z": ...}`` (SI)."""
        return {n: self.params[n] for n in STUDY_PARAMETERS}

    def model(self, tyre_model: str) -> TrailingWheel:
        """The trailing wheel of this gear with one tyre model, at the nominal point."""
        return trailing_wheel(tyre_model, self.lateral, self.params, zeta7=self.zeta7)

    def replace(self, **changes: Any) -> Gear:
        """A copy with some fields changed (e.g. ``tyre_models=("m",)`` for a quick run)."""
        if "ranges" in changes:
            changes["ranges"] = MappingProxyType(dict(changes["ranges"]))
        if "tyre_models" in changes:
            changes["tyre_models"] = tuple(changes["tyre_models"])
        return _dc_replace(self, **changes)


def gear_dir() -> Path:
    """The folder of the shipped gear files (``data/gears``)."""
    from .parameters import data_dir

    return data_dir() / "gears"


# ----------------------------------------------------------------------------- the reader
class _Reader:
    """Reads one file; knows its path and text, for the messages."""

    def __init__(self, path: Path, text: str):
        self.path = path
        self.lines = text.splitlines()

    def line_of(self, table: str | None, key: str | None = None) -> int | None:
        """The line of ``key`` in ``[table]`` (or of the table header), by searching the text."""
        current: str | None = None
        key_re = (
            re.compile(rf"""^\s*(?:{re.escape(key)}|"{re.escape(key)}"|'{re.escape(key)}')\s*=""")
            if key
            else None
        )
        for i, raw in enumerate(self.lines, start=1):
            m = re.match(r"^\s*\[\s*([^\[\]]+?)\s*\]", raw)
            if m:
                current = m.group(1).strip("\"'")
                if key is None and current == table:
                    return i
                continue
            if key_re is not None and current == table and key_re.match(raw):
                return i
        return None

    def error(self, table: str | None, key: str | None, reason: str) -> GearError:
        path = f"[{table}] {key}" if table and key else (f"[{table}]" if table else key or "")
        return GearError(self.path, path, reason, self.line_of(table, key))


def _dimension(unit: str) -> str:
    return UNITS[unit][2]


def _units_of(dimension: str) -> str:
    return ", ".join(repr(u) for u, (_, _, d) in UNITS.items() if d == dimension)


def _quantity(r: _Reader, table: str, key: str, raw: Any, name: str, ref: ParameterSet) -> float:
    """A value with its unit (string, table or bare number) -> SI float, for parameter ``name``."""
    entry = ref.entry(name)
    dimension = _dimension(entry.table_unit)
    example = f'"{entry.table_value:g} {entry.table_unit}"'

    def no_unit() -> GearError:
        return r.error(
            table,
            key,
            f"{raw!r} has no unit; {name} is a {dimension}, write "
            f"e.g. {key} = {example} (units: {_units_of(dimension)})",
        )

    if isinstance(raw, bool):
        raise r.error(table, key, f"{raw!r} is not a value; write e.g. {key} = {example}")
    if isinstance(raw, int | float):
        if dimension != "dimensionless":
            raise no_unit()
        number, unit = float(raw), "-"
    elif isinstance(raw, str):
        parts = raw.strip().split(None, 1)
        if not parts:
            raise r.error(table, key, f"empty value; write e.g. {key} = {example}")
        try:
            number = float(parts[0])
        except ValueError:
            raise r.error(
                table, key, f"{raw!r} does not start with a number; write e.g. {key} = {example}"
            ) from None
        if len(parts) == 1 and dimension != "dimensionless":
            raise no_unit()
        unit = parts[1].strip() if len(parts) == 2 else "-"
    elif isinstance(raw, dict):
        if set(raw) != {"value", "unit"}:
            raise r.error(
                table,
                key,
                f"a value table has exactly the keys value and unit, "
                f"not {', '.join(sorted(raw)) or 'none'}",
            )
        v, unit = raw["value"], raw["unit"]
        if isinstance(v, bool) or not isinstance(v, int | float) or not isinstance(unit, str):
            raise r.error(
                table,
                key,
                "value must be a number and unit a string, e.g. "
                f'{{ value = {entry.table_value:g}, unit = "{entry.table_unit}" }}',
            )
        number, unit = float(v), unit.strip()
    else:
        raise r.error(
            table, key, f"{raw!r} is not a value with a unit; write e.g. {key} = {example}"
        )
    if unit not in UNITS:
        raise r.error(
            table,
            key,
            f"unknown unit {unit!r}; {name} is a {dimension}, its units are {_units_of(dimension)}",
        )
    if _dimension(unit) != dimension:
        raise r.error(
            table,
            key,
            f"unit {unit!r} is a {_dimension(unit)}, but {name} is a "
            f"{dimension} (units: {_units_of(dimension)})",
        )
    value = to_si(number, unit)[0]
    try:
        check_value(name, value, entry.kind, entry.description)
    except ParameterError as exc:
        raise r.error(table, key, f"{raw!r}: {exc}") from None
    return value


def _table(r: _Reader, doc: Mapping[str, Any], table: str, required: bool) -> dict[str, Any]:
    if table not in doc:
        if required:
            raise r.error(table, None, "missing table")
        return {}
    value = doc[table]
    if not isinstance(value, dict):
        raise GearError(
            r.path, table, f"must be a table [{table}], not {value!r}", r.line_of(None, table)
        )
    return value


def _string(r: _Reader, doc: Mapping[str, Any], key: str) -> str:
    value = doc[key]
    if not isinstance(value, str) or not value.strip():
        raise r.error(None, key, f"must be a non-empty string, not {value!r}")
    return value


def load_gear(path: str | Path) -> Gear:
    """Read a gear description file (TOML) into a :class:`Gear`.

    Parameters
    ----------
    path : str or Path
        The file; its format is described in :mod:`shimmylib.gear` and, with
        comments, in ``data/gears/thesis.toml``.

    Returns
    -------
    Gear
        Parameters in SI: the base (``"thesis"``: :func:`shimmylib.load_parameters`)
        with the file's ``[suspension]`` and ``[nominal]`` values and the tyre's
        entries (:meth:`ParameterSet.with_tyre`).

    Raises
    ------
    FileNotFoundError
        The gear file does not exist.
    GearError
        Naming the file, the key path and the reason (and the line, where the
        key could be found): not valid TOML, an unknown or missing key, an
        unknown unit or one of the wrong kind, a value that is not physical,
        an unknown tyre model, a .tir file missing or invalid, a bad range.

    Warns
    -----
    TirWarning
        Whatever :func:`shimmylib.read_tir` converted or assumed (also kept
        in :attr:`Gear.notes`).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"gear file not found: {path}")
    text = path.read_text(encoding="utf-8")
    r = _Reader(path, text)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise GearError(path, "", f"not valid TOML: {exc}") from None

    known = _TOP_REQUIRED + _TOP_OPTIONAL
    for key in doc:
        if key not in known:
            close = closest_names(key, known)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise r.error(None, key, f"unknown key{hint} (known keys: {', '.join(known)})")
    for key in _TOP_REQUIRED:
        if key not in doc:
            raise GearError(path, key, f"missing; every gear file gives {', '.join(_TOP_REQUIRED)}")

    name = _string(r, doc, "name")
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise r.error(None, "description", f"must be a string, not {description!r}")
    base = doc["base"]
    if base not in BASES:
        raise r.error(
            None,
            "base",
            f"unknown base {base!r}; the bases are: "
            + "; ".join(f'"{k}" ({v})' for k, v in BASES.items()),
        )
    ref = load_parameters()

    tyre_models = doc["tyre_models"]
    if not isinstance(tyre_models, list) or not tyre_models:
        raise r.error(
            None,
            "tyre_models",
            f'must be a non-empty list such as ["m", "mc"], not {tyre_models!r}',
        )
    for tm in tyre_models:
        if tm not in TYRE_MODELS:
            raise r.error(
                None,
                "tyre_models",
                f"unknown tyre model {tm!r}; the tyre models are {', '.join(TYRE_MODELS)}",
            )
    if len(set(tyre_models)) != len(tyre_models):
        raise r.error(None, "tyre_models", f"a tyre model is listed twice: {tyre_models!r}")
    zeta7 = doc["zeta7"]
    if zeta7 not in ZETA7_FORMS:
        raise r.error(
            None, "zeta7", f"must be one of {', '.join(map(repr, ZETA7_FORMS))}, not {zeta7!r}"
        )
    lateral = doc["lateral"]
    if not isinstance(lateral, bool):
        raise r.error(None, "lateral", f"must be true or false, not {lateral!r}")

    # the tyre: a .tir file relative to the gear file
    tyre_text = _string(r, doc, "tyre")
    tyre_path = Path(tyre_text)
    if not tyre_path.is_absolute():
        tyre_path = path.parent / tyre_path
    if not tyre_path.is_file():
        raise r.error(
            None,
            "tyre",
            f"tyre property file {tyre_text!r} not found (looked for "
            f"{tyre_path}; a relative path is relative to the gear file)",
        )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            tyre = read_tir(tyre_path)
        except TirError as exc:
            raise r.error(None, "tyre", str(exc)) from None
    notes = tuple(str(w.message) for w in caught)
    for w in caught:  # passed on, and kept for the report
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)

    # the suspension: any data/ parameter that the .tir file does not give
    changes: dict[str, float] = {}
    for key, raw in _table(r, doc, "suspension", required=False).items():
        if key in STUDY_PARAMETERS:
            raise r.error(
                "suspension", key, f"{key} is part of the operating point; give it in [nominal]"
            )
        if key in MF_PARAMETER_NAMES:
            raise r.error(
                "suspension", key, f"{key} comes from the tyre file ({tyre_text}); change it there"
            )
        if key not in ref:
            close = closest_names(key, [n for n in ref if n not in MF_PARAMETER_NAMES])
            hint = f"; closest names: {', '.join(close)}" if close else ""
            raise r.error(
                "suspension",
                key,
                f"unknown parameter{hint} (the names are those of data/parameters/*.csv)",
            )
        changes[key] = _quantity(r, "suspension", key, raw, key, ref)

    nominal = _table(r, doc, "nominal", required=True)
    ranges_doc = _table(r, doc, "ranges", required=True)
    for table, content in (("nominal", nominal), ("ranges", ranges_doc)):
        for key in content:
            if key not in STUDY_PARAMETERS:
                raise r.error(
                    table, key, f"unknown key; [{table}] has exactly {', '.join(STUDY_PARAMETERS)}"
                )
        for key, (unit, _, label) in STUDY_PARAMETERS.items():
            if key not in content:
                raise GearError(
                    path,
                    f"[{table}] {key}",
                    f"missing; give the {label} (in {unit}, e.g.) for every gear",
                    r.line_of(table),
                )
    for key in STUDY_PARAMETERS:
        changes[key] = _quantity(r, "nominal", key, nominal[key], key, ref)

    ranges: dict[str, tuple[float, float]] = {}
    for key, (unit, scale, _) in STUDY_PARAMETERS.items():
        raw = ranges_doc[key]
        if not isinstance(raw, list) or len(raw) != 2:
            raise r.error(
                "ranges",
                key,
                f"must be a list of two values [low, high], e.g. "
                f'["{0.5 * changes[key] * scale:g} {unit}", '
                f'"{2 * changes[key] * scale:g} {unit}"], not {raw!r}',
            )
        lo, hi = (_quantity(r, "ranges", key, v, key, ref) for v in raw)
        if not lo < hi:
            raise r.error(
                "ranges", key, f"the range must increase: {raw[0]!r} is not below {raw[1]!r}"
            )
        if not lo <= changes[key] <= hi:
            raise r.error(
                "ranges",
                key,
                f"the nominal {key} = {changes[key] * scale:g} {unit} "
                f"lies outside the range [{lo * scale:g}, {hi * scale:g}] {unit}",
            )
        ranges[key] = (lo, hi)

    try:
        params = ref.replace(**changes).with_tyre(tyre)
    except ParameterError as exc:  # a check across parameters (e.g. m_w - m_c > 0)
        raise GearError(path, "[suspension]", str(exc), r.line_of("suspension")) from None
    return Gear(
        name=name.strip(),
        params=params,
        tyre_models=tuple(tyre_models),
        zeta7=zeta7,
        lateral=lateral,
        ranges=MappingProxyType(ranges),
        source=path.resolve(),
        tyre=tyre_path.resolve(),
        description=description.strip(),
        notes=notes,
    )
