"""Reading .tir tyre property files."""

import pytest

from shimmylib import TirError, load_parameters, read_tir
from shimmylib.parameters import data_dir
from shimmylib.tyres.magic_formula import MF_PARAMETER_NAMES
from shimmylib.tyres.tir import TIR_KEYS, write_tir

TIR = data_dir() / "thesis_tyre.tir"


def test_both_routes_give_identical_parameters():
    p = load_parameters()
    t = read_tir(TIR)
    assert set(t) == set(MF_PARAMETER_NAMES)
    for name in MF_PARAMETER_NAMES:
        assert t[name] == p[name], name


def test_round_trip(tmp_path):
    t = read_tir(TIR)
    t2 = read_tir(write_tir(t, tmp_path / "copy.tir"))
    assert dict(t2) == dict(t)


def test_keys_are_mf61_names():
    assert TIR_KEYS["pKyphi1"] == ("TURNSLIP_COEFFICIENTS", "PKYP1")
    assert TIR_KEYS["qDz1"] == ("ALIGNING_COEFFICIENTS", "QDZ1")
    assert TIR_KEYS["R_0"] == ("DIMENSION", "UNLOADED_RADIUS")
    assert TIR_KEYS["pEgphi1"] == ("TURNSLIP_COEFFICIENTS", "PECP1")


def _edit(tmp_path, old, new):
    text = TIR.read_text()
    assert old in text
    f = tmp_path / "bad.tir"
    f.write_text(text.replace(old, new, 1))
    return f


def test_missing_key_names_file_and_key(tmp_path):
    f = _edit(tmp_path, "QDZ1 ", "XQDZ1 ")
    with pytest.raises(TirError, match=r"bad\.tir: key QDZ1 missing from section "):
        read_tir(f)


def test_bad_value_names_line_and_key(tmp_path):
    f = _edit(tmp_path, "= 1.338", "= one")
    lineno = next(i for i, ln in enumerate(f.read_text().splitlines(), 1) if "PCY1" in ln)
    with pytest.raises(TirError, match=rf"bad\.tir, line {lineno}: value of PCY1"):
        read_tir(f)


def test_malformed_line_and_header(tmp_path):
    with pytest.raises(TirError, match=r"line \d+: expected 'KEY = value'"):
        read_tir(_edit(tmp_path, "PCY1 ", "PCY1 1.3 $ "))
    with pytest.raises(TirError, match="malformed section header"):
        read_tir(_edit(tmp_path, "[VERTICAL]", "[VERTICAL"))


def test_unknown_units_refused(tmp_path):
    # mm, kN, deg, ... are converted (tests/test_tir_supplier.py); a unit not known is refused
    with pytest.raises(TirError, match="LENGTH = 'furlong'"):
        read_tir(_edit(tmp_path, "LENGTH = 'meter'", "LENGTH = 'furlong'"))


def test_missing_file():
    with pytest.raises(FileNotFoundError):
        read_tir("no/such/file.tir")
