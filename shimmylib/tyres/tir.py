"""Read TNO/MF-Tyre property files (.tir) into a Magic Formula parameter set.

A .tir file is the form in which tyre suppliers deliver Magic Formula
coefficients: ``[SECTION]`` headers, ``KEY = value`` lines, ``$`` or ``!``
comments and, in some sections such as ``[SHAPE]``, tables that open with a
``{column headings}`` line. :func:`read_tir` picks out what the simplified
Magic Formula of Appendix I needs (see :data:`TIR_KEYS`) and returns it as an
immutable :class:`~shimmylib.ParameterSet` in SI units.

The file is read as its supplier wrote it, or refused:

* Magic Formula version: ``FITTYP`` 61 (MF 6.1) and 62 (MF 6.2) are read;
  MF 5.x (``FITTYP`` 6 or 21) and any other code are refused. A file without
  ``FITTYP`` is read as the thesis's simplified MF 6.1-style formula.
* Units: ``[UNITS]`` LENGTH and FORCE are converted (the only keys read that
  carry a unit are UNLOADED_RADIUS and FNOMIN); a unit shimmylib does not
  know is refused. A file without ``[UNITS]`` is read as SI.
* Sign convention: the thesis's formulas need a positive cornering stiffness
  (PKY1 > 0); a file with PKY1 < 0 (the ISO convention of MF-Tyre files) is
  refused, because no single sign flip converts it (see :func:`read_tir`).
* Ranges: FNOMIN and UNLOADED_RADIUS finite and positive, every coefficient
  finite.

Errors are :class:`TirError` naming the file, the line and the key. Every
conversion and every assumption is reported as a :class:`TirWarning`.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from pathlib import Path

from ..parameters import ParameterEntry, ParameterError, ParameterSet, load_parameters
from .magic_formula import MF_PARAMETER_NAMES

__all__ = ["TIR_KEYS", "TirError", "TirWarning", "read_tir", "write_tir"]


def _tir_key(name: str) -> tuple[str, str]:
    """ASCII thesis name -> (.tir section, .tir key)."""
    special = {
        "R_0": ("DIMENSION", "UNLOADED_RADIUS"),
        "F_z0": ("VERTICAL", "FNOMIN"),
        "pEgphi1": ("TURNSLIP_COEFFICIENTS", "PECP1"),
        "pEgphi2": ("TURNSLIP_COEFFICIENTS", "PECP2"),
    }
    if name in special:
        return special[name]
    if "phi" in name:
        return "TURNSLIP_COEFFICIENTS", name.replace("phi", "P").upper()
    section = "LATERAL_COEFFICIENTS" if name.startswith("p") else "ALIGNING_COEFFICIENTS"
    return section, name.upper()


#: thesis name -> (section, key) in a .tir file
TIR_KEYS: dict[str, tuple[str, str]] = {n: _tir_key(n) for n in MF_PARAMETER_NAMES}

# [UNITS] entries that write_tir writes (the SI system of shimmylib)
_SI_UNITS = {
    "LENGTH": "meter",
    "FORCE": "newton",
    "ANGLE": "radians",
    "MASS": "kg",
    "TIME": "second",
}

# [UNITS] key -> {unit as written, lower case: (short name, multiplier, divisor) to SI}.
# A divisor keeps decimal sub-units exact: 313.5 mm / 1000 is the double nearest
# 0.3135, the value an SI file gives; 313.5 * 1e-3 need not be.
_UNIT_TABLES: dict[str, dict[str, tuple[str, float, float]]] = {
    "LENGTH": {
        **dict.fromkeys(("meter", "metre", "meters", "metres", "m"), ("m", 1.0, 1.0)),
        **dict.fromkeys(("mm", "millimeter", "millimetre"), ("mm", 1.0, 1000.0)),
        **dict.fromkeys(("cm", "centimeter", "centimetre"), ("cm", 1.0, 100.0)),
        **dict.fromkeys(("inch", "in"), ("in", 0.0254, 1.0)),
        **dict.fromkeys(("foot", "ft"), ("ft", 0.3048, 1.0)),
    },
    "FORCE": {
        **dict.fromkeys(("newton", "newtons", "n"), ("N", 1.0, 1.0)),
        **dict.fromkeys(("kn", "knewton", "kilonewton"), ("kN", 1000.0, 1.0)),
        **dict.fromkeys(("kg_force", "kgf"), ("kgf", 9.80665, 1.0)),
        **dict.fromkeys(("pound_force", "lbf"), ("lbf", 4.4482216152605, 1.0)),
    },
    "ANGLE": {
        **dict.fromkeys(("radians", "radian", "rad"), ("rad", 1.0, 1.0)),
        **dict.fromkeys(("degree", "degrees", "deg"), ("deg", math.pi, 180.0)),
    },
    "MASS": {
        **dict.fromkeys(("kg", "kilogram"), ("kg", 1.0, 1.0)),
        **dict.fromkeys(("gram", "g"), ("g", 1.0, 1000.0)),
        **dict.fromkeys(("pound_mass", "lbm"), ("lbm", 0.45359237, 1.0)),
    },
    "TIME": {
        **dict.fromkeys(("second", "sec", "s"), ("s", 1.0, 1.0)),
        **dict.fromkeys(("millisecond", "ms"), ("ms", 1.0, 1000.0)),
        **dict.fromkeys(("minute", "min"), ("min", 60.0, 1.0)),
        **dict.fromkeys(("hour", "h"), ("h", 3600.0, 1.0)),
    },
}
_SI = {dim: table[_SI_UNITS[dim]] for dim, table in _UNIT_TABLES.items()}

# The keys read that carry a unit. Every other key is dimensionless: Appendix I
# multiplies each turn slip by R_0 (R_0 phi, R_0^2 phi^2, sqrt(R_0 |phi|)) and
# each force or moment coefficient by F_z, F_z0 or F_z R_0, and the slip angle
# enters in radians (tan alpha in eq. I.6b), so no coefficient depends on LENGTH,
# FORCE or ANGLE.
_DIMENSION = {"R_0": "LENGTH", "F_z0": "FORCE"}

# FITTYP codes read, with the version they name. MF 6.2 changed the loaded and
# effective radius, the overturning and rolling moments and the contact patch;
# its lateral force, aligning moment and turn slip equations, and so the meaning
# of every key in TIR_KEYS, are those of MF 6.1 (MFeval, for one, branches its
# Fy and Mz only for MF 5.2).
_FITTYP = {61: "MF 6.1", 62: "MF 6.2"}
_FITTYP_MF5 = (6, 21)
_FITTYP_SUPPORTED = (
    "shimmylib reads FITTYP = 61 (MF 6.1) and 62 (MF 6.2), whose coefficients mean "
    "what the thesis's simplified Magic Formula (Appendix I) reads"
)
_FITTYP_DEFAULT = 61

# A negative cornering stiffness cannot be converted by negating PKY1 alone. The
# thesis's formula gives -Fy, -Mz at the same (alpha, phi) with the first set
# negated, and -Fy, -Mz at (alpha, -phi) with the second; which applies depends
# on the supplier's sign of turn slip, which the file does not state.
_SIGN_FLIP_SAME_PHI = ("pKy1", "pKy6", "pKy7", "qBz9", "qDz6", "qDz7", "qDz8", "qDz9")
_SIGN_FLIP_OPPOSITE_PHI = ("pKy1", "qBz9", "qDz6", "qDz7")

# Keys read that break the mirror symmetry Fy(-alpha, -phi) = -Fy(alpha, phi)
# (same for Mz): a tyre mounted on the other side has them negated.
_ASYMMETRIC = ("qDz6", "qDz7", "qEz4")
_TYRESIDES = ("LEFT", "RIGHT", "SYMMETRIC")


class TirError(ParameterError):
    """A malformed .tir file, or one that lacks a key the model needs."""


class TirWarning(UserWarning):
    """A conversion or an assumption made while reading a .tir file.

    The message names the file, the key and what was done (a unit converted,
    SI assumed for a file without ``[UNITS]``, MF 6.1 assumed without
    ``FITTYP``, ...).
    """


def _strip_comment(line: str) -> str:
    for mark in ("$", "!"):
        if mark in line:
            # keep a mark that sits inside a quoted string
            head, _, _ = line.partition(mark)
            if head.count("'") % 2 == 0:
                line = head
    return line.strip()


def _unquote(text: str) -> str:
    return text.strip().strip("'\"").strip()


_Values = dict[tuple[str, str], tuple[str, int]]


def _parse(path: Path) -> tuple[_Values, dict[str, int]]:
    values: _Values = {}
    sections: dict[str, int] = {}
    section = None
    in_table = False
    text = path.read_text(encoding="utf-8", errors="replace").splitlines()
    for lineno, raw in enumerate(text, start=1):
        line = _strip_comment(raw)
        if not line:
            continue
        if line.startswith("["):
            if not line.endswith("]") or len(line) < 3:
                raise TirError(f"{path}, line {lineno}: malformed section header {raw.strip()!r}")
            section = line[1:-1].strip().upper()
            sections.setdefault(section, lineno)
            in_table = False
            continue
        if line.startswith("{") and section is not None:
            # a table such as [SHAPE]: '{radial width}' and rows of numbers; nothing we read
            in_table = True
            continue
        if in_table and "=" not in line:
            continue
        if "=" not in line:
            raise TirError(f"{path}, line {lineno}: expected 'KEY = value', got {raw.strip()!r}")
        if section is None:
            raise TirError(f"{path}, line {lineno}: key before any [SECTION] header")
        key, _, value = (s.strip() for s in line.partition("="))
        if not key:
            raise TirError(f"{path}, line {lineno}: empty key")
        key = key.upper()
        if (section, key) in values:
            raise TirError(
                f"{path}, line {lineno}: key {key} in [{section}] already set on line "
                f"{values[(section, key)][1]}"
            )
        values[(section, key)] = (value, lineno)
    return values, sections


def _fittyp(path: Path, values: _Values, notes: list[str]) -> int:
    """The file's FITTYP, from [MODEL] or [MDI_HEADER]; refuse what Appendix I cannot read."""
    found = []
    for section in ("MODEL", "MDI_HEADER"):
        if (section, "FITTYP") not in values:
            continue
        text, lineno = values[(section, "FITTYP")]
        where = f"{path}, line {lineno}: FITTYP = {text!r} in [{section}]"
        try:
            number = float(_unquote(text))
        except ValueError:
            number = math.nan
        if not number.is_integer():
            raise TirError(f"{where} is not a Magic Formula version code; {_FITTYP_SUPPORTED}")
        code = int(number)
        if code in _FITTYP_MF5:
            raise TirError(
                f"{where} is MF-Tyre 5.x, whose coefficients do not mean what Appendix I "
                "reads: MF 5.2 has no PKY4 (the exponent of its cornering stiffness is fixed "
                "at 2) and no PKY6, PKY7 (its camber stiffness, which sets the turn slip "
                "shift of eq. I.8h, comes from PHY3 and PVY3); "
                f"{_FITTYP_SUPPORTED}"
            )
        if code not in _FITTYP:
            raise TirError(f"{where} is not supported; {_FITTYP_SUPPORTED}")
        found.append((code, section, lineno))
    if not found:
        notes.append(
            f"{path}: no FITTYP in [MODEL] or [MDI_HEADER]; read as the thesis's "
            f"simplified MF 6.1-style Magic Formula (as FITTYP = {_FITTYP_DEFAULT})"
        )
        return _FITTYP_DEFAULT
    (code, section, lineno), *rest = found
    for other, other_section, other_line in rest:
        if other != code:
            raise TirError(
                f"{path}, line {other_line}: FITTYP = {other} in [{other_section}] contradicts "
                f"FITTYP = {code} in [{section}] (line {lineno})"
            )
    return code


def _units(
    path: Path, values: _Values, sections: dict[str, int], notes: list[str]
) -> dict[str, tuple[str, float, float, int | None]]:
    """[UNITS] key -> (short unit name, multiplier, divisor, line); refuse unknown units."""
    if "UNITS" not in sections:
        notes.append(
            f"{path}: no [UNITS] section; read as SI (UNLOADED_RADIUS in meter, FNOMIN in newton)"
        )
        return {dim: (*si, None) for dim, si in _SI.items()}
    read_dims = {dim: name for name, dim in _DIMENSION.items()}
    units = {}
    for dim, table in _UNIT_TABLES.items():
        if ("UNITS", dim) not in values:
            if dim in read_dims:
                key = TIR_KEYS[read_dims[dim]][1]
                notes.append(
                    f"{path}: [UNITS] (line {sections['UNITS']}) has no {dim}; {key} read "
                    f"in {_SI_UNITS[dim]}"
                )
            units[dim] = (*_SI[dim], None)
            continue
        text, lineno = values[("UNITS", dim)]
        unit = _unquote(text)
        if unit.lower() not in table:
            known = ", ".join(f"'{u}'" for u in table)
            raise TirError(
                f"{path}, line {lineno}: [UNITS] {dim} = {text}: unit not supported; "
                f"shimmylib reads {dim} in {known}"
            )
        short, mult, div = table[unit.lower()]
        if (mult, div) != (1.0, 1.0) and dim not in read_dims:
            why = (
                "the Magic Formula coefficients are per radian of slip (Appendix I takes "
                "tan and cos of the slip angle)"
                if dim == "ANGLE"
                else f"no key shimmylib reads is a {dim.lower()}"
            )
            notes.append(f"{path}, line {lineno}: [UNITS] {dim} = {text}: no key converted; {why}")
        units[dim] = (short, mult, div, lineno)
    return units


def _number(path: Path, key: str, text: str, lineno: int) -> float:
    try:
        return float(_unquote(text))
    except ValueError:
        raise TirError(f"{path}, line {lineno}: value of {key} is not a number: {text!r}") from None


def _check_range(path: Path, name: str, key: str, text: str, lineno: int, value: float) -> None:
    """Refuse values that would make the Magic Formula return NaN or the wrong sign."""
    where = f"{path}, line {lineno}: {key} = {text}"
    if name == "F_z0" and not (math.isfinite(value) and value > 0):
        raise TirError(
            f"{where}: the nominal load F_z0 must be a finite positive force "
            "(dfz = (F_z - F_z0)/F_z0, eq. I.1)"
        )
    if name == "R_0" and not (math.isfinite(value) and value > 0):
        raise TirError(f"{where}: the unloaded radius R_0 must be a finite positive length")
    if not math.isfinite(value):
        raise TirError(f"{where}: {name} must be a finite number")
    if name == "pKy1" and value == 0:
        raise TirError(
            f"{where}: zero cornering stiffness K_ya = PKY1 FNOMIN sin(...) (eq. I.4g); "
            "B_y and the turn slip shift divide by it"
        )
    if name == "pKy1" and value < 0:
        raise TirError(
            f"{where} is negative: the file gives a negative cornering stiffness (the ISO "
            "sign convention of MF-Tyre files), while the thesis's formulas (adapted SAE "
            "axes, Sec. 2.2.2) need K_ya = PKY1 FNOMIN sin(...) > 0. shimmylib does not "
            "convert it: negating PKY1 alone reverses the turn slip shift and the residual "
            "moment. Give a file in the thesis's convention: if its turn slip has the "
            f"thesis's sign, negate {', '.join(TIR_KEYS[n][1] for n in _SIGN_FLIP_SAME_PHI)}; "
            "if the opposite sign, negate "
            f"{', '.join(TIR_KEYS[n][1] for n in _SIGN_FLIP_OPPOSITE_PHI)} (see read_tir)"
        )


def _tyreside(path: Path, values: _Values, numbers: Mapping[str, float], notes: list[str]):
    for section in ("MODEL", "MDI_HEADER"):
        if (section, "TYRESIDE") not in values:
            continue
        text, lineno = values[(section, "TYRESIDE")]
        side = _unquote(text).upper()
        if side not in _TYRESIDES:
            raise TirError(
                f"{path}, line {lineno}: TYRESIDE = {text} in [{section}] is not "
                f"{', '.join(_TYRESIDES[:-1])} or {_TYRESIDES[-1]}"
            )
        asymmetric = [TIR_KEYS[n][1] for n in _ASYMMETRIC if numbers[n] != 0]
        if asymmetric:
            notes.append(
                f"{path}, line {lineno}: TYRESIDE = {text}: coefficients used as fitted, not "
                f"mirrored; {', '.join(asymmetric)} make the tyre asymmetric (a tyre on the "
                "other side has them negated)"
            )


def read_tir(path: str | Path) -> ParameterSet:
    """Read a Magic Formula tyre property file.

    Parameters
    ----------
    path : str or Path
        A .tir file with at least the sections [DIMENSION], [VERTICAL],
        [LATERAL_COEFFICIENTS], [ALIGNING_COEFFICIENTS] and
        [TURNSLIP_COEFFICIENTS] and the keys of :data:`TIR_KEYS`.

    Returns
    -------
    ParameterSet
        The Magic Formula parameters by ASCII thesis name, in SI units, ready
        for :func:`~shimmylib.magic_formula`. Each entry's source names the
        file and line; ``table_value`` and ``table_unit`` keep the number as
        written.

    Raises
    ------
    TirError
        Naming the file, the line and the key: a malformed line, a value that
        is not a number, a missing key, an unsupported ``FITTYP`` or unit, a
        value out of range, or a negative PKY1.

    Warns
    -----
    TirWarning
        For every conversion and assumption, naming the key and what was done:
        a converted UNLOADED_RADIUS or FNOMIN, a non-SI unit that no key read
        depends on, no ``[UNITS]`` section (SI assumed), no ``FITTYP`` (MF 6.1
        assumed), asymmetric coefficients of a file that names its TYRESIDE.

    Notes
    -----
    *Versions.* The thesis's formulas (Appendix I) are a simplified MF 6.1
    (Pacejka 2012) with turn slip. ``FITTYP = 61`` (MF 6.1) and ``62``
    (MF 6.2, whose lateral force, aligning moment and turn slip equations are
    those of MF 6.1) are read; ``FITTYP`` may stand in [MODEL] or
    [MDI_HEADER] (both must agree). MF 5.x files (``FITTYP`` 6 or 21) are
    refused: MF 5.2 has no PKY4, PKY6, PKY7 (its cornering stiffness has the
    exponent 2 and its camber stiffness, which the turn slip shift of
    eq. I.8h uses, comes from PHY3 and PVY3). A file without ``FITTYP`` is
    read as the thesis's formula, with a warning.

    *Units.* Only UNLOADED_RADIUS (LENGTH: m, mm, cm, inch, foot) and FNOMIN
    (FORCE: N, kN, kgf, lbf) carry a unit; every coefficient is
    dimensionless, because Appendix I multiplies each turn slip by R_0 and
    each force coefficient by a load, and takes the slip angle in radians. A
    non-SI ANGLE, MASS or TIME therefore converts nothing (with a warning);
    a unit not listed is refused. No ``[UNITS]`` section: SI, with a warning.

    *Sign convention.* The thesis uses adapted SAE axes (Sec. 2.2.2): a
    positive slip angle gives a positive lateral force, so the cornering
    stiffness K_ya = PKY1 FNOMIN sin(PKY4 atan(F_z / (PKY2 FNOMIN))) is
    positive and so is PKY1. MF-Tyre files in the ISO convention have
    PKY1 < 0; they are refused rather than converted, because negating PKY1
    alone turns the turn slip shift (B_Hyphi ~ K_yg / K_ya, eq. I.8f) and the
    residual moment the wrong way. With the thesis's formula, negating PKY1,
    PKY6, PKY7, QBZ9, QDZ6, QDZ7, QDZ8, QDZ9 gives (-Fy, -Mz) at the same
    (alpha, phi); negating PKY1, QBZ9, QDZ6, QDZ7 gives (-Fy, -Mz) at
    (alpha, -phi). Which set turns a supplier's file into the thesis's
    convention depends on the supplier's sign of turn slip, so that
    conversion is left to the user.

    *Tyre side.* ``TYRESIDE`` (LEFT, RIGHT or SYMMETRIC) is checked but
    nothing is mirrored: the thesis's wheel has no side, and the formula is
    mirror symmetric, Fy(-alpha, -phi) = -Fy(alpha, phi) and the same for Mz,
    except for QDZ6, QDZ7 and QEZ4, which a mirrored tyre has negated. If a
    file names its side and these are not zero, a warning says they are used
    as fitted.

    *Ranges.* FNOMIN and UNLOADED_RADIUS must be finite and positive, every
    coefficient finite, PKY1 positive.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"tyre property file not found: {path}")
    values, sections = _parse(path)
    notes: list[str] = []
    _fittyp(path, values, notes)
    units = _units(path, values, sections, notes)
    reference = load_parameters()
    entries = {}
    numbers: dict[str, float] = {}
    for name, (section, key) in TIR_KEYS.items():
        if (section, key) not in values:
            where = (
                f"section [{section}] (line {sections[section]})"
                if section in sections
                else f"section [{section}], which the file does not have"
            )
            raise TirError(f"{path}: key {key} missing from {where}; it gives {name}")
        text, lineno = values[(section, key)]
        number = _number(path, key, text, lineno)
        ref = reference.entry(name)
        table_unit = ref.unit
        value = number
        if name in _DIMENSION:
            dim = _DIMENSION[name]
            table_unit, mult, div, unit_line = units[dim]
            value = number * mult / div
            if (mult, div) != (1.0, 1.0):
                notes.append(
                    f"{path}, line {lineno}: {key} = {_unquote(text)} {table_unit} converted "
                    f"to {value!r} {ref.unit} ([UNITS] {dim}, line {unit_line})"
                )
        _check_range(path, name, key, _unquote(text), lineno, value)
        numbers[name] = value
        entries[name] = ParameterEntry(
            value,
            ref.unit,
            ref.kind,
            ref.description,
            f"{path.name}, line {lineno}",
            number,
            table_unit,
        )
    _tyreside(path, values, numbers, notes)
    try:
        result = ParameterSet(entries)
    except ParameterError as exc:  # pragma: no cover - consistency checks need masses
        raise TirError(f"{path}: {exc}") from None
    for note in notes:
        warnings.warn(note, TirWarning, stacklevel=2)
    return result


def write_tir(params: Mapping[str, float], path: str | Path, *, comment: str = "") -> Path:
    """Write the Magic Formula parameters of ``params`` as a .tir file.

    Parameters
    ----------
    params : mapping
        At least the names of :data:`TIR_KEYS` (a :class:`~shimmylib.ParameterSet`
        or a :func:`read_tir` result), in SI units.
    path : str or Path
        The file to write.
    comment : str, optional
        Written as ``$`` comment lines after the header.

    Returns
    -------
    Path
        ``path``. The file states ``FITTYP = 61`` and SI ``[UNITS]``, so that
        :func:`read_tir` reads it back with no warning.
    """
    path = Path(path)
    by_section: dict[str, list[tuple[str, float, str]]] = {}
    for name, (section, key) in TIR_KEYS.items():
        by_section.setdefault(section, []).append((key, float(params[name]), name))
    lines = [
        "[MDI_HEADER]",
        "FILE_TYPE = 'tir'",
        "FILE_VERSION = 3.0",
        "FILE_FORMAT = 'ASCII'",
    ]
    if comment:
        lines += [f"$ {c}" for c in comment.splitlines()]
    lines += ["[UNITS]"] + [f"{k} = '{v}'" for k, v in _SI_UNITS.items()]
    lines += [
        "[MODEL]",
        f"{'FITTYP':<16}= {_FITTYP_DEFAULT!r:<14} $ MF 6.1, the thesis's simplified Magic Formula",
    ]
    for section in (
        "DIMENSION",
        "VERTICAL",
        "LATERAL_COEFFICIENTS",
        "ALIGNING_COEFFICIENTS",
        "TURNSLIP_COEFFICIENTS",
    ):
        lines.append(f"[{section}]")
        for key, value, name in by_section[section]:
            lines.append(f"{key:<16}= {value!r:<14} $ {name}")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
