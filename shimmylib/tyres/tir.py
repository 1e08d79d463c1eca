"""Read TNO/MF-Tyre property files (.tir) into a Magic Formula parameter set.

A .tir file is the form in which tyre suppliers deliver Magic Formula
coefficients: ``[SECTION]`` headers, ``KEY = value`` lines and ``$`` or ``!``
comments. :func:`read_tir` picks out what the simplified Magic Formula of
Appendix I needs (see :data:`TIR_KEYS`) and returns it as an immutable
:class:`~shimmylib.ParameterSet` in SI units.
"""

from __future__ import annotations

from pathlib import Path

from ..parameters import ParameterEntry, ParameterError, ParameterSet, load_parameters
from .magic_formula import MF_PARAMETER_NAMES

__all__ = ["TIR_KEYS", "TirError", "read_tir", "write_tir"]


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

# [UNITS] entries that the values are taken to be in; anything else is refused.
_SI_UNITS = {
    "LENGTH": "meter",
    "FORCE": "newton",
    "ANGLE": "radians",
    "MASS": "kg",
    "TIME": "second",
}


class TirError(ParameterError):
    """A malformed .tir file, or one that lacks a key the model needs."""


def _strip_comment(line: str) -> str:
    for mark in ("$", "!"):
        if mark in line:
            # keep a mark that sits inside a quoted string
            head, _, _ = line.partition(mark)
            if head.count("'") % 2 == 0:
                line = head
    return line.strip()


def _parse(path: Path) -> tuple[dict[tuple[str, str], tuple[str, int]], dict[str, int]]:
    values: dict[tuple[str, str], tuple[str, int]] = {}
    sections: dict[str, int] = {}
    section = None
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
        for :func:`~shimmylib.magic_formula`.

    Raises
    ------
    TirError
        Naming the file, the line and the key, for a malformed line, a value
        that is not a number, a unit system other than SI, or a missing key.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"tyre property file not found: {path}")
    values, sections = _parse(path)
    for key, si in _SI_UNITS.items():
        if ("UNITS", key) in values:
            unit, lineno = values[("UNITS", key)]
            unit = unit.strip("'\" ").lower()
            if unit != si:
                raise TirError(
                    f"{path}, line {lineno}: [UNITS] {key} = {unit!r}; shimmylib reads "
                    f"SI property files only ({key} = '{si}')"
                )
    reference = load_parameters()
    entries = {}
    for name, (section, key) in TIR_KEYS.items():
        if (section, key) not in values:
            where = (
                f"section [{section}] (line {sections[section]})"
                if section in sections
                else f"section [{section}], which the file does not have"
            )
            raise TirError(f"{path}: key {key} missing from {where}; it gives {name}")
        text, lineno = values[(section, key)]
        try:
            value = float(text.strip("'\""))
        except ValueError:
            raise TirError(
                f"{path}, line {lineno}: value of {key} is not a number: {text!r}"
            ) from None
        ref = reference.entry(name)
        entries[name] = ParameterEntry(
            value,
            ref.unit,
            ref.kind,
            ref.description,
            f"{path.name}, line {lineno}",
            value,
            ref.unit,
        )
    try:
        return ParameterSet(entries)
    except ParameterError as exc:  # pragma: no cover - consistency checks need masses
        raise TirError(f"{path}: {exc}") from None


def write_tir(params, path: str | Path, *, comment: str = "") -> Path:
    """Write the Magic Formula parameters of ``params`` as a .tir file.

    Only the keys of :data:`TIR_KEYS` are written, in SI units.
    """
    path = Path(path)
    by_section: dict[str, list[tuple[str, float, str]]] = {}
    for name, (section, key) in TIR_KEYS.items():
        by_section.setdefault(section, []).append((key, params[name], name))
    lines = [
        "[MDI_HEADER]",
        "FILE_TYPE = 'tir'",
        "FILE_VERSION = 3.0",
        "FILE_FORMAT = 'ASCII'",
    ]
    if comment:
        lines += [f"$ {c}" for c in comment.splitlines()]
    lines += ["[UNITS]"] + [f"{k} = '{v}'" for k, v in _SI_UNITS.items()]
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
