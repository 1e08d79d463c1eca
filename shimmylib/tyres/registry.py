"""The one registry of tyre model names.

Every list of tyre names in the package is derived from the table here, so a
new tyre model is added in one place. A tyre model is one of

* a *string* model of chapter 2 (Table 2.1): ``segel`` and ``von_schlippe``
  carry a pure delay of the contact length and have their own stability and
  energy routes; ``kluiters`` and ``straight_tangent`` are ordinary
  differential equations;
* a *Magic Formula* model of chapter 4 (Table 4.1): ``m``, ``mc``, ``mct``,
  ``mctr``, ordinary differential equations with the nonlinear force element.

The ODE models are the ones :func:`shimmylib.trailing_wheel` can put on a
suspension; the string models and the Magic Formula models are the ones the
energy flow method (:mod:`shimmylib.energy`) drives with a wheel-centre motion.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "DELAYED_MODELS",
    "MF_MODELS",
    "ODE_MODELS",
    "STRING_MODELS",
    "TYRES",
    "TyreInfo",
    "describe",
]


@dataclass(frozen=True)
class TyreInfo:
    """What the package knows of one tyre model name."""

    name: str
    family: str  # "string" or "magic_formula"
    delayed: bool  # a pure delay of the contact length: not an ODE
    description: str
    source: str  # where the thesis defines it


TYRES: dict[str, TyreInfo] = {
    t.name: t
    for t in (
        TyreInfo("segel", "string", True, "stretched string, exact (Segel)", "Sec. 2.2, Table 2.1"),
        TyreInfo("von_schlippe", "string", True, "Von Schlippe, exact delay", "Sec. 2.2, eq. 2.17"),
        TyreInfo("kluiters", "string", False, "Kluiters' third-order approximation", "eq. 2.22"),
        TyreInfo("straight_tangent", "string", False, "straight tangent approximation", "eq. 2.24"),
        TyreInfo("m", "magic_formula", False, "MF with first-order relaxation", "eq. 4.1"),
        TyreInfo("mc", "magic_formula", False, "m with contact patch mass", "eqs. 4.2-4.3"),
        TyreInfo("mct", "magic_formula", False, "mc with turn slip", "eq. 4.4"),
        TyreInfo("mctr", "magic_formula", False, "mct with a rigid ring", "eqs. 4.5-4.14"),
    )
}

#: the string models of chapter 2, in the order of Table 2.1
STRING_MODELS: tuple[str, ...] = tuple(n for n, t in TYRES.items() if t.family == "string")
#: the string models with a pure delay (their own stability functions)
DELAYED_MODELS: tuple[str, ...] = tuple(n for n, t in TYRES.items() if t.delayed)
#: the Magic Formula models of Table 4.1
MF_MODELS: tuple[str, ...] = tuple(n for n, t in TYRES.items() if t.family == "magic_formula")
#: every tyre model that is an ODE, i.e. can go on a suspension as states
ODE_MODELS: tuple[str, ...] = tuple(n for n, t in TYRES.items() if not t.delayed)


def describe() -> str:
    """One line per tyre model: name, family, description, where it is defined."""
    return "\n".join(
        f"{t.name:17s} {t.family:14s} {t.description} ({t.source})" for t in TYRES.values()
    )
