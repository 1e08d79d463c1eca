"""The parameter loader: names, SI conversion, validation, derived quantities."""

import math

import pytest

import shimmylib
from shimmylib import ParameterError, UnknownParameterError, load_parameters
from shimmylib.parameters import _read_table


@pytest.fixture(scope="module")
def p():
    return load_parameters()


REQUIRED = ["e", "k_psi", "d_psi", "k_y", "d_y", "m_s", "I_sz", "V", "F_z", "zeta_s", "m_w", "I_wz"]


def test_required_names_are_plain_si_floats(p):
    for name in REQUIRED:
        assert type(p[name]) is float, name
    assert p["k_psi"] == 40e3  # 40 kN m/rad tabulated
    assert p["V"] == pytest.approx(100 / 3.6)  # 100 km/h tabulated
    assert p["F_z"] == 4000.0
    assert p["zeta_s"] == 0.02


def test_two_relaxation_lengths_are_distinct(p):
    assert p["sigma_string"] == 0.448
    assert p["sigma_mf"] == 0.483


def test_immutable(p):
    with pytest.raises(TypeError):
        p["e"] = 0.1  # type: ignore[index]
    with pytest.raises(AttributeError):
        p.foo = 1  # type: ignore[attr-defined]


def test_replace_returns_new_set(p):
    q = p.replace(e=0.1, V=shimmylib.units.from_kmh(50))
    assert q["e"] == 0.1 and p["e"] == 0.2
    assert q["V"] == pytest.approx(50 / 3.6)
    assert q is not p and q != p
    assert p.replace() == p


def test_unknown_name_suggests_closest(p):
    with pytest.raises(KeyError) as info:
        p["k_phi"]
    assert isinstance(info.value, UnknownParameterError)
    assert "k_psi" in str(info.value)
    with pytest.raises(UnknownParameterError, match="zeta_s"):
        p.replace(zeta=0.1)


@pytest.mark.parametrize(
    "change, words",
    [
        ({"m_s": -1.0}, "mass must be positive"),
        ({"m_w": 0.0}, "mass must be positive"),
        ({"I_sz": -0.1}, "inertia must be positive"),
        ({"k_psi": 0.0}, "stiffness must be positive"),
        ({"d_y": -1.0}, "cannot be negative"),
        ({"V": 0.0}, "V > 0"),
        ({"V": -3.0}, "V > 0"),
        ({"F_z": 0.0}, "force must be positive"),
        ({"zeta_s": 1.0}, r"\[0, 1\)"),
        ({"zeta_s": -0.01}, r"\[0, 1\)"),
        ({"e": math.nan}, "not a finite number"),
        ({"m_b": 18.0}, "rim mass"),
    ],
)
def test_non_physical_values_are_refused(p, change, words):
    with pytest.raises(ValueError, match=words) as info:
        p.replace(**change)
    assert isinstance(info.value, ParameterError)
    assert next(iter(change)) in str(info.value)


def test_negative_trail_and_zero_damping_are_allowed(p):
    assert p.replace(e=-0.5, d_psi=0.0, zeta_s=0.0)["e"] == -0.5


def test_derived_quantities(p):
    d = p.derived
    assert d["m"] == pytest.approx(37.65)
    assert d["I_z"] == pytest.approx(1.66)
    assert d["Omega"] == pytest.approx(p["V"] / 0.305)
    # READING-NOTES values for Table II.2 (eq. 2.15 with the factor a restored)
    assert d["C_Fa_string"] == pytest.approx(59521, abs=1)
    assert d["C_Ma_string"] == pytest.approx(-2687.2, abs=0.1)
    assert d["t_p_string"] == pytest.approx(0.0451, abs=1e-4)
    # Table II.5 prints m_a = 10 kg, I_az = 0.32 kg m^2 (not stored; derived)
    assert d["m_a_ring"] == pytest.approx(10.0, abs=1e-12)
    assert d["I_az_ring"] == pytest.approx(0.32, abs=1e-12)
    # eq. II.1 prints 17.65 kg; 17.65 - 0.01 is 17.64
    assert d["m_a_patch"] == pytest.approx(17.64)
    # derived values follow a replaced parameter
    assert p.replace(m_s=30.0).derived["m"] == pytest.approx(47.65)


def test_ring_table_consistency(p):
    """Appendix II's relations between the printed rigid ring values."""
    k_cpsi = 1 / (1 / p["k_psi_tyre"] - 1 / p["k_bpsi"])  # eq. II.8
    assert k_cpsi == pytest.approx(p["k_cpsi"], rel=2e-3)  # 5502 vs printed 5510
    d_by = 2 * 0.05 * math.sqrt(p["m_b"] * p["k_by"])  # eq. II.5, zeta_b = 5 %
    assert d_by == pytest.approx(p["d_by"], rel=1e-3)


def test_to_frame_has_units_and_sources(p):
    df = p.to_frame()
    assert {"value", "unit", "table_value", "table_unit", "description", "source"} <= set(
        df.columns
    )
    assert df.loc["k_psi", "unit"] == "N m/rad"
    assert df.loc["k_psi", "table_unit"] == "kN m/rad"
    assert df.loc["k_psi", "table_value"] == 40
    assert set(df["source"]) >= {"Table 4.2", "Table II.1", "Table II.2", "Table II.3"}
    assert len(df) == len(p)


def _write(tmp_path, body):
    f = tmp_path / "table_x.csv"
    f.write_text("name,value,unit,kind,description,source\n" + body)
    return f


def test_wrong_unit_is_refused(tmp_path):
    with pytest.raises(ParameterError, match="line 2.*is a mass but its unit 'm'"):
        _read_table(_write(tmp_path, "m_s,20,m,mass,suspension mass,T\n"))
    with pytest.raises(ParameterError, match="unknown unit 'lb'"):
        _read_table(_write(tmp_path, "m_s,20,lb,mass,suspension mass,T\n"))


def test_malformed_table_names_the_line(tmp_path):
    with pytest.raises(ParameterError, match="line 2.*not a number"):
        _read_table(_write(tmp_path, "m_s,twenty,kg,mass,suspension mass,T\n"))
    with pytest.raises(ParameterError, match="line 2.*expected 6 fields"):
        _read_table(_write(tmp_path, "m_s,20,kg\n"))


def test_model_table():
    t = shimmylib.load_model_table()
    assert list(t.index) == ["m", "mc", "mct", "mctr"]
    assert t.loc["mct", "turn slip"] == "yes" and t.loc["mc", "turn slip"] == "no"
