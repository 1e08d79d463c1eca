"""Thesis parameters: data/ -> validated, immutable parameter sets.

The tables of S. Ran (2016) (Table 4.2 and Tables II.1-II.5) are stored in
``data/parameters/*.csv`` exactly as the thesis tabulates them, with their
units. :func:`load_parameters` reads them, converts every value to SI and
checks that it is physical. The result, a :class:`ParameterSet`, is an
immutable mapping from ASCII thesis symbol to a plain float in SI units.

Derived quantities (total mass, wheel spin, string stiffnesses, ...) are
computed from the stored ones on demand and never stored twice; see
:attr:`ParameterSet.derived`.
"""

from __future__ import annotations

import csv
import difflib
import math
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from dataclasses import replace as _dc_replace
from pathlib import Path
from types import MappingProxyType

from .units import UNITS, UnitError, to_si

__all__ = [
    "KIND_RULES",
    "ParameterEntry",
    "ParameterError",
    "ParameterSet",
    "UnknownParameterError",
    "check_value",
    "closest_names",
    "data_dir",
    "load_model_table",
    "load_parameters",
]

# kind -> (allowed physical dimensions, rule, explanation)
_KINDS: dict[str, tuple[tuple[str, ...], str, str]] = {
    "mass": (("mass",), "positive", "a mass must be positive"),
    "inertia": (("inertia",), "positive", "an inertia must be positive"),
    "stiffness": (
        ("translational stiffness", "rotational stiffness", "stiffness per length"),
        "positive",
        "a stiffness must be positive",
    ),
    "damping": (
        ("translational damping", "rotational damping"),
        "nonnegative",
        "a damping coefficient cannot be negative",
    ),
    "length": (("length",), "positive", "this length must be positive"),
    "position": (("length",), "any", ""),
    "speed": (("speed",), "positive", "the forward velocity must be positive (V > 0)"),
    "force": (("force",), "positive", "a vertical force must be positive"),
    "ratio": (("dimensionless",), "unit_interval", "a damping ratio must lie in [0, 1)"),
    "coefficient": (("dimensionless",), "any", ""),
}


class ParameterError(ValueError):
    """A parameter value that is not physical, or a malformed parameter file."""


class UnknownParameterError(KeyError):
    """A parameter name that the set does not contain.

    The message names the closest valid names.
    """

    def __str__(self) -> str:  # KeyError would repr() the message
        return str(self.args[0]) if self.args else ""


@dataclass(frozen=True)
class ParameterEntry:
    """One stored parameter: SI value and unit, kind, description, source, as tabulated."""

    value: float  # SI
    unit: str  # SI unit
    kind: str
    description: str
    source: str
    table_value: float
    table_unit: str


def data_dir() -> Path:
    """The folder that holds the shipped data files.

    In an installed wheel the data lives inside the package (``_data``); in a
    source checkout (editable install) it is the top-level ``data/`` folder.
    ``$SHIMMYLIB_DATA``, when set, names another folder of the same layout
    (a modified copy: the book's mutation test runs a page on one).
    """
    env = os.environ.get("SHIMMYLIB_DATA")
    if env:
        if not (Path(env) / "parameters").is_dir():
            raise FileNotFoundError(
                f"SHIMMYLIB_DATA = {env!r} is not a shimmylib data folder (no parameters/ in it)"
            )
        return Path(env)
    here = Path(__file__).resolve().parent
    for candidate in (here / "_data", here.parent / "data"):
        if (candidate / "parameters").is_dir():
            return candidate
    raise FileNotFoundError(
        f"shimmylib data folder not found (looked in {here / '_data'} and {here.parent / 'data'})"
    )


#: kind -> (rule, explanation): ``positive``, ``nonnegative``, ``unit_interval`` or ``any``
KIND_RULES: Mapping[str, tuple[str, str]] = MappingProxyType(
    {k: (rule, why) for k, (_, rule, why) in _KINDS.items()}
)


def closest_names(name: str, names) -> list[str]:
    """Up to four valid names that look like ``name`` (for error messages)."""
    names = list(names)
    close = difflib.get_close_matches(str(name), names, n=4, cutoff=0.5)
    if not close:  # fall back on a case-insensitive prefix match
        close = [k for k in names if k.lower().startswith(str(name).lower()[:2])][:4]
    return close


def check_value(
    name: str, value: float, kind: str, description: str = "", source: str = ""
) -> None:
    """Raise :class:`ParameterError` unless ``value`` is finite and physical for its kind.

    The rules of :data:`KIND_RULES` (a mass is positive, a damping
    coefficient not negative, a damping ratio in [0, 1), ...); the message
    names the parameter, its value and the reason.
    """
    _check_value(name, value, kind, description, source)


def _check_value(name: str, value: float, kind: str, description: str, source: str) -> None:
    _, rule, why = _KINDS[kind]
    where = f"({source}: {description})" if source else f"({description})"
    if not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r} is not a finite number {where}")
    bad = (
        (rule == "positive" and not value > 0)
        or (rule == "nonnegative" and value < 0)
        or (rule == "unit_interval" and not 0 <= value < 1)
    )
    if bad:
        raise ParameterError(f"{name} = {value:g}: {why} {where}")


def _read_table(path: Path) -> dict[str, ParameterEntry]:
    entries: dict[str, ParameterEntry] = {}
    with path.open(newline="", encoding="utf-8") as fh:
        lines = [(i, ln) for i, ln in enumerate(fh, start=1) if ln.strip() and ln[0] != "#"]
    if not lines:
        raise ParameterError(f"{path}: no header line")
    header = next(csv.reader([lines[0][1]]))
    expected = ["name", "value", "unit", "kind", "description", "source"]
    if header != expected:
        raise ParameterError(f"{path}, line {lines[0][0]}: header {header} is not {expected}")
    for lineno, line in lines[1:]:
        row = next(csv.reader([line]))
        if len(row) != len(expected):
            raise ParameterError(
                f"{path}, line {lineno}: expected {len(expected)} fields, got {len(row)}"
            )
        name, value_s, unit, kind, description, source = (c.strip() for c in row)
        if not name.isidentifier() or not name.isascii():
            raise ParameterError(f"{path}, line {lineno}: {name!r} is not an ASCII identifier")
        if name in entries:
            raise ParameterError(f"{path}, line {lineno}: {name!r} is defined twice")
        try:
            table_value = float(value_s)
        except ValueError:
            raise ParameterError(
                f"{path}, line {lineno}: value {value_s!r} of {name!r} is not a number"
            ) from None
        if kind not in _KINDS:
            raise ParameterError(
                f"{path}, line {lineno}: unknown kind {kind!r} for {name!r}; "
                f"known kinds are {sorted(_KINDS)}"
            )
        try:
            value, si_unit = to_si(table_value, unit)
        except UnitError as exc:
            raise ParameterError(f"{path}, line {lineno}: {name}: {exc}") from None
        dims = _KINDS[kind][0]
        if UNITS[unit][2] not in dims:
            raise ParameterError(
                f"{path}, line {lineno}: {name} is a {kind} but its unit {unit!r} is a "
                f"{UNITS[unit][2]} (expected a {' or '.join(dims)})"
            )
        _check_value(name, value, kind, description, source)
        entries[name] = ParameterEntry(value, si_unit, kind, description, source, table_value, unit)
    return entries


class ParameterSet(Mapping[str, float]):
    """An immutable set of model parameters in SI units.

    ``p["k_psi"]`` is a plain float in SI (N m/rad). Units, descriptions and
    the source table are available through :meth:`unit`, :meth:`description`
    and :meth:`to_frame`. Use :meth:`replace` to get a changed copy.
    """

    __slots__ = ("_entries", "_values")

    def __init__(self, entries: Mapping[str, ParameterEntry]):
        self._entries = MappingProxyType(dict(entries))
        self._values = MappingProxyType({k: float(e.value) for k, e in self._entries.items()})
        self._check_consistency()

    # -- Mapping protocol -------------------------------------------------
    def __getitem__(self, name: str) -> float:
        try:
            return self._values[name]
        except KeyError:
            raise self._unknown(name) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f"<ParameterSet: {len(self)} parameters, e = {self['e']:g} m, V = {self['V']:g} m/s>"

    def __eq__(self, other: object) -> bool:
        if isinstance(other, ParameterSet):
            return dict(self._values) == dict(other._values)
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __setattr__(self, name, value):
        if name in self.__slots__ and not hasattr(self, name):
            object.__setattr__(self, name, value)
        else:
            raise AttributeError("a ParameterSet is immutable; use .replace(**changes)")

    # -- helpers ------------------------------------------------------------
    def _unknown(self, name: str) -> UnknownParameterError:
        close = closest_names(name, self._values)
        hint = f"; closest valid names: {', '.join(close)}" if close else ""
        return UnknownParameterError(f"unknown parameter {name!r}{hint}")

    def _check_consistency(self) -> None:
        """Checks that involve more than one parameter (derived masses stay positive)."""
        v = self._values
        checks = [
            ("m_w - m_c", ("m_w", "m_c"), "the wheel must be heavier than its contact patch"),
            (
                "m_w - m_b - m_c",
                ("m_w", "m_b", "m_c"),
                "the rim mass of the rigid ring model must be positive",
            ),
            (
                "I_wz - I_bz - I_cz",
                ("I_wz", "I_bz", "I_cz"),
                "the rim yaw inertia of the rigid ring model must be positive",
            ),
        ]
        for expr, names, why in checks:
            if all(n in v for n in names):
                val = v[names[0]] - sum(v[n] for n in names[1:])
                if not val > 0:
                    shown = ", ".join(f"{n} = {v[n]:g}" for n in names)
                    raise ParameterError(f"{expr} = {val:g} ({shown}): {why}")

    def unit(self, name: str) -> str:
        """SI unit of parameter ``name``."""
        return self.entry(name).unit

    def description(self, name: str) -> str:
        """Description of parameter ``name`` and the table it comes from."""
        e = self.entry(name)
        return f"{e.description} ({e.source})"

    def source(self, name: str) -> str:
        """The thesis table the parameter comes from."""
        return self.entry(name).source

    def entry(self, name: str) -> ParameterEntry:
        """The stored entry of ``name``: SI value and unit, kind, description, source."""
        try:
            return self._entries[name]
        except KeyError:
            raise self._unknown(name) from None

    @property
    def units(self) -> Mapping[str, str]:
        """Mapping name -> SI unit."""
        return MappingProxyType({k: e.unit for k, e in self._entries.items()})

    def replace(self, **changes: float) -> ParameterSet:
        """Return a new set with some values changed (given in SI units).

        Raises
        ------
        UnknownParameterError
            If a name is not a parameter of the set.
        ParameterError
            If a new value is not physical.
        """
        new = dict(self._entries)
        for name, value in changes.items():
            e = self.entry(name)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise ParameterError(f"{name} = {value!r} is not a number") from None
            _check_value(name, value, e.kind, e.description, e.source)
            new[name] = _dc_replace(e, value=value, source=f"{e.source}, replaced")
        return ParameterSet(new)

    def with_tyre(self, tyre: ParameterSet) -> ParameterSet:
        """This set with the tyre's entries taken from ``tyre`` (e.g. :func:`~shimmylib.read_tir`).

        Only the entries a tyre property file gives change: the nominal load
        ``F_z0``, the unloaded radius ``R_0`` and the Magic Formula
        coefficients. The operating load ``F_z``, the speed, the suspension and
        the tyre's structural parameters (relaxation lengths, contact patch,
        rigid ring) stay as they are in this set.

        Parameters
        ----------
        tyre : ParameterSet
            A tyre's parameters, as returned by :func:`shimmylib.read_tir`
            (their sources name the file and line).

        Returns
        -------
        ParameterSet

        Raises
        ------
        ParameterError
            ``tyre`` holds a name that is not a tyre property-file entry, or
            misses one.
        """
        from .tyres.magic_formula import MF_PARAMETER_NAMES  # tyres import this module

        if not isinstance(tyre, ParameterSet):
            raise ParameterError(
                "with_tyre needs a ParameterSet such as read_tir returns, "
                f"not {type(tyre).__name__}"
            )
        names = set(MF_PARAMETER_NAMES)
        extra = sorted(set(tyre) - names)
        if extra:
            raise ParameterError(
                "with_tyre takes the tyre property-file entries only (nominal load, radius, "
                f"Magic Formula coefficients); not {', '.join(extra)}"
            )
        missing = sorted(names - set(tyre))
        if missing:
            raise ParameterError(f"the tyre's parameters miss {', '.join(missing)}")
        new = dict(self._entries)
        for name in MF_PARAMETER_NAMES:
            new[name] = tyre._entries[name]
        return ParameterSet(new)

    def subset(self, names) -> dict[str, float]:
        """Plain dict of the named values (for solvers that take a dict)."""
        return {n: self[n] for n in names}

    # -- derived quantities ----------------------------------------------------
    @property
    def derived(self) -> Mapping[str, float]:
        """Quantities computed from the stored parameters (never stored twice).

        ``m``, ``I_z``: mass and yaw inertia of wheel plus suspension (Sec. 2.4);
        ``Omega``: wheel spin V/R_e; ``C_Fa_string``, ``C_Ma_string``,
        ``t_p_string``: steady-state stiffnesses and pneumatic trail of the
        stretched string (eq. 2.15); ``m_a_patch``: the wheel mass less the
        contact patch (eq. II.1); ``m_a_ring``, ``I_az_ring``: rim mass and yaw
        inertia of the rigid ring model (Table II.5).
        """
        v = self._values
        a, sig, cc = v["a"], v["sigma_string"], v["c_c"]
        C_Fa = 2.0 * cc * (sig + a) ** 2
        C_Ma = -2.0 * cc * a * (sig * (sig + a) + a * a / 3.0)
        return MappingProxyType(
            {
                "m": v["m_w"] + v["m_s"],
                "I_z": v["I_wz"] + v["I_sz"],
                "Omega": v["V"] / v["R_e"],
                "C_Fa_string": C_Fa,
                "C_Ma_string": C_Ma,
                "t_p_string": -C_Ma / C_Fa,
                "m_a_patch": v["m_w"] - v["m_c"],
                "m_a_ring": v["m_w"] - v["m_b"] - v["m_c"],
                "I_az_ring": v["I_wz"] - v["I_bz"] - v["I_cz"],
            }
        )

    def to_frame(self):
        """A pandas DataFrame of the parameters with SI and tabulated units.

        Columns: ``value`` and ``unit`` (SI), ``table_value`` and ``table_unit``
        (as printed in the thesis), ``kind``, ``description``, ``source``.
        """
        import pandas as pd

        rows = [
            {
                "name": k,
                "value": e.value,
                "unit": e.unit,
                "table_value": e.table_value if "replaced" not in e.source else math.nan,
                "table_unit": e.table_unit,
                "kind": e.kind,
                "description": e.description,
                "source": e.source,
            }
            for k, e in self._entries.items()
        ]
        return pd.DataFrame(rows).set_index("name")


def load_parameters(folder: str | Path | None = None) -> ParameterSet:
    """Load the thesis baseline parameters (Table 4.2, Tables II.1-II.5).

    Parameters
    ----------
    folder : path, optional
        A folder of ``table_*.csv`` files in the format of
        ``data/parameters``; default: the shipped thesis tables.

    Returns
    -------
    ParameterSet
        Immutable mapping from ASCII thesis symbol to float in SI units.
    """
    folder = Path(folder) if folder is not None else data_dir() / "parameters"
    entries: dict[str, ParameterEntry] = {}
    files = sorted(p for p in folder.glob("table_*.csv") if p.name != "table_4_1.csv")
    if not files:
        raise FileNotFoundError(f"no parameter tables (table_*.csv) in {folder}")
    for path in files:
        for name, entry in _read_table(path).items():
            if name in entries:
                raise ParameterError(
                    f"{path}: {name!r} is already defined in {entries[name].source}"
                )
            entries[name] = entry
    return ParameterSet(entries)


def load_model_table():
    """Table 4.1, the naming convention of the tyre models, as a DataFrame."""
    import pandas as pd

    return pd.read_csv(data_dir() / "parameters" / "table_4_1.csv", comment="#").set_index("model")
