""".tir files as suppliers write them: FITTYP, [UNITS], sign convention, ranges.

Every file here is the thesis tyre as write_tir writes it (SI, FITTYP 61),
edited one way; the SI file is the reference the edited ones must reproduce.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from shimmylib import TirError, load_parameters, magic_formula
from shimmylib.tyres import tir
from shimmylib.tyres.tir import TIR_KEYS, TirWarning, read_tir, write_tir

NAME = "supplier.tir"


@pytest.fixture
def si_text(tmp_path) -> str:
    return write_tir(load_parameters(), tmp_path / "si.tir").read_text()


@pytest.fixture
def si(tmp_path, si_text):
    params, caught = _read(_write(tmp_path, si_text, "reference.tir"))
    assert caught == []
    return dict(params)


def _write(tmp_path: Path, text: str, name: str = NAME) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _set(text: str, key: str, value: str) -> str:
    """``text`` with the value of ``key`` replaced (its comment kept)."""
    new, n = re.subn(rf"^{key}\s*=[^$\n]*", f"{key} = {value} ", text, count=1, flags=re.M)
    assert n == 1, key
    return new


def _drop(text: str, key: str) -> str:
    new, n = re.subn(rf"^{key}\s*=.*\n", "", text, count=1, flags=re.M)
    assert n == 1, key
    return new


def _after(text: str, anchor: str, line: str) -> str:
    assert anchor in text
    return text.replace(anchor, f"{anchor}\n{line}", 1)


def _line(path: Path, key: str) -> int:
    for i, raw in enumerate(path.read_text().splitlines(), start=1):
        if re.match(rf"\s*{key}\s*=", raw):
            return i
    raise AssertionError(key)


def _read(path: Path):
    """read_tir's result and the messages of its TirWarnings."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        params = read_tir(path)
    return params, [str(w.message) for w in caught if issubclass(w.category, TirWarning)]


def _refused(path: Path, key: str, *fragments: str) -> str:
    """Assert a TirError naming the file, the line of ``key``, ``key`` and ``fragments``."""
    with pytest.raises(TirError) as info:
        read_tir(path)
    msg = str(info.value)
    assert f"{path}, line {_line(path, key)}: " in msg
    assert key in msg
    for fragment in fragments:
        assert fragment in msg, (fragment, msg)
    return msg


# -- the warning class ----------------------------------------------------------------


def test_tir_warning_is_an_exported_user_warning():
    assert issubclass(TirWarning, UserWarning)
    assert "TirWarning" in tir.__all__


# -- FITTYP ---------------------------------------------------------------------------


@pytest.mark.parametrize("value", ["61", "62", "'61'", "61.0"])
@pytest.mark.parametrize("section", ["MODEL", "MDI_HEADER"])
def test_fittyp_61_and_62_accepted(tmp_path, si_text, si, value, section):
    text = _drop(si_text, "FITTYP")
    text = _after(text, f"[{section}]", f"FITTYP = {value}")
    params, caught = _read(_write(tmp_path, text))
    assert caught == []
    assert dict(params) == si


def test_fittyp_missing_warns_once(tmp_path, si_text, si):
    params, caught = _read(_write(tmp_path, _drop(si_text, "FITTYP")))
    assert len(caught) == 1
    assert "no FITTYP" in caught[0] and "FITTYP = 61" in caught[0] and NAME in caught[0]
    assert dict(params) == si


@pytest.mark.parametrize(
    ("value", "reason"),
    [
        ("6", "MF-Tyre 5.x"),
        ("21", "no PKY4"),
        ("52", "not supported"),
        ("5", "not supported"),
        ("abc", "not a Magic Formula version code"),
        ("6.1", "not a Magic Formula version code"),
        ("nan", "not a Magic Formula version code"),
        ("", "not a Magic Formula version code"),
    ],
)
def test_fittyp_unsupported_or_unreadable_refused(tmp_path, si_text, value, reason):
    path = _write(tmp_path, _set(si_text, "FITTYP", value))
    _refused(path, "FITTYP", f"FITTYP = {value!r}", reason, "61 (MF 6.1) and 62 (MF 6.2)")


def test_fittyp_contradicting_sections_refused(tmp_path, si_text):
    text = _after(si_text, "[MDI_HEADER]", "FITTYP = 62")
    path = _write(tmp_path, text)
    with pytest.raises(
        TirError, match=r"line 2: FITTYP = 62 in \[MDI_HEADER\] contradicts FITTYP = 61 "
    ):
        read_tir(path)


# -- [UNITS] --------------------------------------------------------------------------


def test_no_units_section_warns_once_and_reads_si(tmp_path, si_text, si):
    text = re.sub(r"\[UNITS\]\n(.*\n){5}", "", si_text)
    assert "[UNITS]" not in text and "LENGTH" not in text
    params, caught = _read(_write(tmp_path, text))
    assert len(caught) == 1
    assert "no [UNITS]" in caught[0] and "SI" in caught[0] and NAME in caught[0]
    assert dict(params) == si


@pytest.mark.parametrize(
    ("length", "radius", "force", "fnomin", "angle", "converted"),
    [
        ("mm", "313.5", "kN", "4.0", "deg", {"UNLOADED_RADIUS", "FNOMIN", "ANGLE"}),
        ("millimeter", "313.5", "newton", "4000", "radians", {"UNLOADED_RADIUS"}),
        ("cm", "31.35", "N", "4000.0", "radian", {"UNLOADED_RADIUS"}),
        ("meter", "0.3135", "knewton", "4", "degree", {"FNOMIN", "ANGLE"}),
        ("m", "0.3135", "N", "4000", "rad", set()),
    ],
)
def test_units_converted_to_the_si_values(
    tmp_path, si_text, si, length, radius, force, fnomin, angle, converted
):
    text = _set(si_text, "LENGTH", f"'{length}'")
    text = _set(text, "FORCE", f"'{force}'")
    text = _set(text, "ANGLE", f"'{angle}'")
    text = _set(_set(text, "UNLOADED_RADIUS", radius), "FNOMIN", fnomin)
    path = _write(tmp_path, text)
    params, caught = _read(path)
    assert dict(params) == si  # exactly: mm and cm divide, as an SI file's decimal reads
    assert len(caught) == len(converted)
    for key in converted:
        (msg,) = [m for m in caught if f": {key} = " in m or f"] {key} = " in m]
        assert f"line {_line(path, key)}" in msg
    if "UNLOADED_RADIUS" in converted:
        assert params.entry("R_0").table_value == float(radius)
        assert params.entry("R_0").table_unit == {"millimeter": "mm"}.get(length, length)


def test_degrees_convert_no_coefficient(tmp_path, si_text, si):
    path = _write(tmp_path, _set(si_text, "ANGLE", "'degree'"))
    params, caught = _read(path)
    assert dict(params) == si
    (msg,) = caught
    assert "ANGLE = 'degree'" in msg and "no key converted" in msg and "per radian" in msg


def test_non_si_mass_and_time_convert_nothing(tmp_path, si_text, si):
    text = _set(_set(si_text, "MASS", "'gram'"), "TIME", "'millisecond'")
    params, caught = _read(_write(tmp_path, text))
    assert dict(params) == si
    assert len(caught) == 2
    assert any("MASS = 'gram'" in m for m in caught)
    assert any("TIME = 'millisecond'" in m for m in caught)


def test_units_without_length_warns(tmp_path, si_text, si):
    params, caught = _read(_write(tmp_path, _drop(si_text, "LENGTH")))
    assert dict(params) == si
    (msg,) = caught
    assert "has no LENGTH" in msg and "UNLOADED_RADIUS" in msg


@pytest.mark.parametrize(
    ("key", "unit"),
    [
        ("LENGTH", "furlong"),
        ("FORCE", "kip"),
        ("ANGLE", "grad"),
        ("MASS", "stone"),
        ("TIME", "fortnight"),
    ],
)
def test_unsupported_unit_refused(tmp_path, si_text, key, unit):
    path = _write(tmp_path, _set(si_text, key, f"'{unit}'"))
    _refused(path, key, f"[UNITS] {key} = '{unit}'", "not supported")


# -- physical ranges ------------------------------------------------------------------


@pytest.mark.parametrize(
    ("key", "value", "reason"),
    [
        ("FNOMIN", "0", "finite positive force"),
        ("FNOMIN", "-1", "finite positive force"),
        ("FNOMIN", "nan", "finite positive force"),
        ("FNOMIN", "inf", "finite positive force"),
        ("UNLOADED_RADIUS", "inf", "finite positive length"),
        ("UNLOADED_RADIUS", "0", "finite positive length"),
        ("UNLOADED_RADIUS", "-0.3135", "finite positive length"),
        ("UNLOADED_RADIUS", "nan", "finite positive length"),
        ("QBZ1", "nan", "qBz1 must be a finite number"),
        ("PHYP2", "-inf", "pHyphi2 must be a finite number"),
        ("PKY1", "0", "zero cornering stiffness"),
    ],
)
def test_values_out_of_range_refused(tmp_path, si_text, key, value, reason):
    path = _write(tmp_path, _set(si_text, key, value))
    _refused(path, key, f"{key} = {value}:", reason)


def test_negative_load_in_kn_refused_after_conversion(tmp_path, si_text):
    text = _set(_set(si_text, "FORCE", "'kN'"), "FNOMIN", "-4")
    _refused(_write(tmp_path, text), "FNOMIN", "FNOMIN = -4:", "finite positive force")


@pytest.mark.parametrize(("key", "value"), [("PKY2", "abc"), ("QDRP2", "'1.5x'")])
def test_coefficient_not_a_number_refused(tmp_path, si_text, key, value):
    path = _write(tmp_path, _set(si_text, key, value))
    _refused(path, key, f"value of {key} is not a number", value)


# -- sign convention ------------------------------------------------------------------


def test_negative_pky1_refused_with_the_convention_named(tmp_path, si_text):
    path = _write(tmp_path, _set(si_text, "PKY1", "-15.324"))
    msg = _refused(path, "PKY1", "PKY1 = -15.324 is negative", "ISO", "adapted SAE")
    assert "PKY1, PKY6, PKY7, QBZ9, QDZ6, QDZ7, QDZ8, QDZ9" in msg
    assert "PKY1, QBZ9, QDZ6, QDZ7" in msg


def _busy_thesis_tyre() -> dict[str, float]:
    """The thesis tyre with the coefficients it leaves at zero made non-zero."""
    p = {n: load_parameters()[n] for n in TIR_KEYS}
    p.update(pKy7=0.2, qBz9=0.3, qDz6=0.02, qDz7=0.01, qDz9=0.1, qEz2=0.2, pDyphi2=0.1)
    p.update(pDyphi3=0.2, pDyphi4=0.1, pHyphi3=0.05, pEgphi1=0.3, pEgphi2=0.1)
    return p


def _forces(p, alpha, phi):
    return np.array(magic_formula(alpha, 3500.0, phi, p))


def _negated(p, names):
    return {**p, **{n: -p[n] for n in names}}


ALPHA = np.linspace(-0.3, 0.3, 13)[:, None]
PHI = np.linspace(-2.0, 2.0, 9)[None, :]


def test_documented_sign_sets_reverse_fy_and_mz():
    """The two sets read_tir names turn (Fy, Mz) into (-Fy, -Mz); PKY1 alone does not."""
    p = _busy_thesis_tyre()
    ref = _forces(p, ALPHA, PHI)
    same_phi = _forces(_negated(p, tir._SIGN_FLIP_SAME_PHI), ALPHA, PHI)
    opposite_phi = _forces(_negated(p, tir._SIGN_FLIP_OPPOSITE_PHI), ALPHA, -PHI)
    np.testing.assert_allclose(same_phi, -ref, rtol=0, atol=1e-9)
    np.testing.assert_allclose(opposite_phi, -ref, rtol=0, atol=1e-9)
    pky1_only = _forces(_negated(p, ["pKy1"]), ALPHA, PHI)
    assert np.max(np.abs(pky1_only + ref)) > 100.0  # newtons: why a lone flip is refused


def test_formula_is_mirror_symmetric_but_for_the_asymmetric_keys():
    p = {**_busy_thesis_tyre(), "qDz6": 0.0, "qDz7": 0.0, "qEz4": 0.0}
    np.testing.assert_allclose(_forces(p, -ALPHA, -PHI), -_forces(p, ALPHA, PHI), atol=1e-9)
    for name in tir._ASYMMETRIC:
        q = {**p, name: 0.2}
        mirrored = _forces(_negated(q, [name]), -ALPHA, -PHI)
        np.testing.assert_allclose(mirrored, -_forces(q, ALPHA, PHI), atol=1e-9)
        assert np.max(np.abs(_forces(q, -ALPHA, -PHI) + _forces(q, ALPHA, PHI))) > 1.0


@pytest.mark.parametrize("side", ["'LEFT'", "'RIGHT'", "'SYMMETRIC'", "'left'"])
def test_tyreside_accepted_and_nothing_mirrored(tmp_path, si_text, si, side):
    params, caught = _read(_write(tmp_path, _after(si_text, "[MODEL]", f"TYRESIDE = {side}")))
    assert caught == []  # the thesis tyre has QDZ6 = QDZ7 = QEZ4 = 0
    assert dict(params) == si


def test_tyreside_with_asymmetric_coefficients_warns(tmp_path, si_text):
    text = _set(_set(si_text, "QDZ6", "0.002"), "QEZ4", "0.3")
    params, caught = _read(_write(tmp_path, text))
    assert caught == []  # no side named: nothing assumed about it
    path = _write(tmp_path, _after(text, "[MODEL]", "TYRESIDE = 'RIGHT'"))
    params, caught = _read(path)
    (msg,) = caught
    assert f"line {_line(path, 'TYRESIDE')}: TYRESIDE = 'RIGHT'" in msg
    assert "QDZ6, QEZ4" in msg and "not mirrored" in msg
    assert params["qDz6"] == 0.002 and params["qEz4"] == 0.3


def test_unknown_tyreside_refused(tmp_path, si_text):
    path = _write(tmp_path, _after(si_text, "[MODEL]", "TYRESIDE = 'UP'"))
    _refused(path, "TYRESIDE", "TYRESIDE = 'UP'", "LEFT, RIGHT or SYMMETRIC")


# -- a supplier's layout and write_tir ------------------------------------------------


def test_supplier_layout_reads_without_warning(tmp_path, si_text, si):
    """Extra sections and keys, a [SHAPE] table, '!' comments, lower-case keys."""
    text = _after(si_text, "[MODEL]", "TYRESIDE = 'LEFT'  ! measured on the left\nLONGVL = 16.7")
    text = _after(text, "[DIMENSION]", "WIDTH = 0.205\nrim_radius = 0.1905 $ lower case")
    text = text.replace(
        "[VERTICAL]",
        "[SHAPE]\n{radial width}\n 1.0    0.0\n 1.0    0.4\n 0.9    1.0\n[VERTICAL]",
    )
    text = _after(text, "[VERTICAL]", "VERTICAL_STIFFNESS = 200000")
    text = text.replace("PCY1            =", "pcy1\t=")
    text += "[INERTIA]\nMASS = 9.3\n[SCALING_COEFFICIENTS]\nLKY = 1\n"
    params, caught = _read(_write(tmp_path, text))
    assert caught == []
    assert dict(params) == si


def test_write_tir_round_trip_without_warning(tmp_path):
    t = load_parameters()
    path = write_tir({n: np.float64(t[n]) for n in TIR_KEYS}, tmp_path / "copy.tir")
    text = path.read_text()
    assert re.search(r"^\[MODEL\]\nFITTYP\s*= 61 ", text, flags=re.M)
    assert "[UNITS]\nLENGTH = 'meter'\nFORCE = 'newton'" in text
    with warnings.catch_warnings():
        warnings.simplefilter("error", TirWarning)
        back = read_tir(path)
    assert dict(back) == {n: t[n] for n in TIR_KEYS}
