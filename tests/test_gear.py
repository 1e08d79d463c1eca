"""Gear description files (shimmylib.gear), the gear study and the ``shimmylib report`` command.

The reader's errors are table-driven: each case spoils one key of a valid
file and expects the file, the key path, the line and the reason in the
message. The report runs on small gears (model m, coarse grids, narrow
ranges) so that the file stays quick; its critical speed and Hopf trails are
checked against the toolkit called directly.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import shimmylib as sl
from booktools.offline import external_loads
from shimmylib import cli, gear_study
from shimmylib.analysis.bifurcation import hopf_points
from shimmylib.continuation import ContinuationError
from shimmylib.gear import STUDY_PARAMETERS, Gear, GearError, gear_dir, load_gear
from shimmylib.report import FIGURES, TABLES, write_report
from shimmylib.thesis.chapter5 import E_RANGE

ROOT = Path(__file__).resolve().parents[1]
THESIS_TIR = ROOT / "data" / "thesis_tyre.tir"

VALID = f"""\
name = "test gear"
base = "thesis"
tyre = "{THESIS_TIR.as_posix()}"
tyre_models = ["m"]
zeta7 = "acos"
lateral = false

[suspension]
k_psi = "40 kN m/rad"
m_s = {{ value = 20, unit = "kg" }}
zeta_s = 0.02

[nominal]
e = "0.2 m"
V = "100 km/h"
F_z = "4 kN"

[ranges]
e = ["0.0 m", "0.5 m"]
V = ["30 km/h", "120 km/h"]
F_z = ["1.5 kN", "6 kN"]
"""


def _write(tmp_path: Path, text: str, name: str = "gear.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _line(text: str, fragment: str) -> int:
    return next(i for i, ln in enumerate(text.splitlines(), 1) if ln.startswith(fragment))


# (id, old text, new text, key path, reason fragment, line of the key: start of that line or None)
CASES = [
    ("unknown top key", 'zeta7 = "acos"', 'zeta7 = "acos"\ncolour = "red"', "colour",
     "unknown key", "colour ="),
    ("unknown parameter", 'k_psi = "40 kN m/rad"', 'k_pzi = "40 kN m/rad"',
     "[suspension] k_pzi", "closest names: k_psi", "k_pzi ="),
    ("missing key", 'zeta7 = "acos"\n', "", "zeta7", "missing", None),
    ("missing nominal key", 'V = "100 km/h"\n', "", "[nominal] V", "missing", "[nominal]"),
    ("base missing", 'base = "thesis"\n', "", "base", "missing", None),
    ("unknown base", 'base = "thesis"', 'base = "mine"', "base", "unknown base 'mine'",
     "base ="),
    ("unknown unit", '"40 kN m/rad"', '"40 kNm/rad"', "[suspension] k_psi",
     "unknown unit 'kNm/rad'", "k_psi ="),
    ("unit of the wrong kind", '"40 kN m/rad"', '"40 N/m"', "[suspension] k_psi",
     "is a translational stiffness, but k_psi is a rotational stiffness", "k_psi ="),
    ("no unit", '"40 kN m/rad"', "40", "[suspension] k_psi", "has no unit", "k_psi ="),
    ("unit table with a bad key", "unit = \"kg\" }", "units = \"kg\" }", "[suspension] m_s",
     "exactly the keys value and unit", "m_s ="),
    ("non-physical mass", "value = 20,", "value = -20,", "[suspension] m_s",
     "a mass must be positive", "m_s ="),
    ("non-physical damping ratio", "zeta_s = 0.02", "zeta_s = 1.5", "[suspension] zeta_s",
     "a damping ratio must lie in [0, 1)", "zeta_s ="),
    ("non-physical speed", 'V = "100 km/h"', 'V = "-100 km/h"', "[nominal] V",
     "must be positive", "V ="),
    ("a tyre entry", "zeta_s = 0.02", "zeta_s = 0.02\npKy1 = 10", "[suspension] pKy1",
     "comes from the tyre file", "pKy1 ="),
    ("operating point in suspension", "zeta_s = 0.02", 'zeta_s = 0.02\nV = "3 m/s"',
     "[suspension] V", "give it in [nominal]", None),
    ("unknown tyre model", 'tyre_models = ["m"]', 'tyre_models = ["m", "mq"]', "tyre_models",
     "unknown tyre model 'mq'", "tyre_models ="),
    ("tyre model twice", 'tyre_models = ["m"]', 'tyre_models = ["m", "m"]', "tyre_models",
     "listed twice", "tyre_models ="),
    ("missing .tir file", f'tyre = "{THESIS_TIR.as_posix()}"', 'tyre = "no_such.tir"', "tyre",
     "'no_such.tir' not found", "tyre ="),
    ("lateral not a boolean", "lateral = false", 'lateral = "no"', "lateral",
     "must be true or false", "lateral ="),
    ("range decreasing", 'e = ["0.0 m", "0.5 m"]', 'e = ["0.5 m", "0.0 m"]', "[ranges] e",
     "the range must increase", 'e = ["'),
    ("range without the nominal point", 'V = ["30 km/h", "120 km/h"]',
     'V = ["30 km/h", "80 km/h"]', "[ranges] V", "lies outside the range", 'V = ["'),
    ("range of one value", 'F_z = ["1.5 kN", "6 kN"]', 'F_z = ["1.5 kN"]', "[ranges] F_z",
     "list of two values", 'F_z = ["'),
    ("range in the wrong unit", 'F_z = ["1.5 kN", "6 kN"]', 'F_z = ["1.5 kN", "6 kg"]',
     "[ranges] F_z", "unit 'kg' is a mass", 'F_z = ["'),
    ("unknown range key", 'F_z = ["1.5 kN", "6 kN"]', 'F_z = ["1.5 kN", "6 kN"]\nk = [1, 2]',
     "[ranges] k", "unknown key", "k ="),
    ("not TOML", "lateral = false", "lateral = ", "", "not valid TOML", None),
]  # fmt: skip


@pytest.mark.parametrize(("old", "new", "key", "reason", "line"),
                         [c[1:] for c in CASES], ids=[c[0] for c in CASES])  # fmt: skip
def test_gear_file_errors_name_the_file_the_key_and_the_reason(
    tmp_path, old, new, key, reason, line
):
    assert old in VALID
    text = VALID.replace(old, new, 1)
    path = _write(tmp_path, text)
    with pytest.raises(GearError) as info:
        load_gear(path)
    err = info.value
    msg = str(err)
    assert isinstance(err, sl.ParameterError)
    assert str(path) in msg
    assert err.key == key and (not key or f": {key}: " in msg), msg
    assert reason in msg, msg
    if line is not None:
        n = _line(text, line)
        assert err.line == n and f", line {n}:" in msg, msg


def test_a_missing_gear_file_is_a_file_not_found_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="gear file not found"):
        load_gear(tmp_path / "none.toml")


def test_a_valid_file_is_read_in_si_on_the_thesis_base(tmp_path):
    g = load_gear(_write(tmp_path, VALID))
    assert isinstance(g, Gear) and g.tyre_models == ("m",) and g.zeta7 == "acos"
    assert g.nominal == pytest.approx({"e": 0.2, "V": 100 / 3.6, "F_z": 4000.0}, rel=1e-15)
    assert g.ranges["V"] == pytest.approx((30 / 3.6, 120 / 3.6))
    assert g.ranges["F_z"] == (1500.0, 6000.0)
    base = sl.load_parameters().with_tyre(sl.read_tir(THESIS_TIR))
    assert all(g.params[n] == pytest.approx(base[n], rel=1e-15) for n in base)
    with pytest.raises(AttributeError):
        g.name = "other"  # frozen


def test_the_shipped_gears_load_and_validate():
    thesis = load_gear(gear_dir() / "thesis.toml")
    base = sl.load_parameters().with_tyre(sl.read_tir(THESIS_TIR))
    assert all(thesis.params[n] == pytest.approx(base[n], rel=1e-15) for n in base)
    assert thesis.tyre_models == ("m", "mc", "mct")
    assert thesis.ranges["e"] == E_RANGE
    assert thesis.ranges["F_z"] == (1000.0, 8000.0)
    example = load_gear(gear_dir() / "nose_gear_example.toml")
    assert example.tyre == (gear_dir() / "nose_gear_example.tir").resolve()
    assert example.params["F_z0"] == 10000.0 and example.params["m_w"] == 40.0
    assert example.params["k_psi"] == 6.0e4 and example.nominal["F_z"] == 9000.0
    for name in ("nose_gear_example.toml", "nose_gear_example.tir"):
        assert "INVENTED EXAMPLE" in (gear_dir() / name).read_text(encoding="utf-8")


# ----------------------------------------------------------------------------- the report
def _html_is_self_contained(page: str) -> None:
    assert external_loads(page) == []  # the book's offline check
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//|file:)""", page, re.I)
    assert not re.search(r"<\s*(link|script|iframe|object|embed)\b", page, re.I)
    assert "url(" not in page and "@import" not in page
    srcs = re.findall(r"""<img[^>]*\ssrc\s*=\s*["']([^"']*)""", page, re.I)
    assert srcs and all(s.startswith("data:image/") for s in srcs)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """The report command on a small thesis-like gear, model m only."""
    folder = tmp_path_factory.mktemp("report")
    gear_file = _write(folder, VALID)
    out = folder / "out"
    rc = cli.main(["report", str(gear_file), "--out", str(out), "--grid", "11x9", "-q"])
    return rc, out, load_gear(gear_file)


def test_report_command_writes_every_file(report):
    rc, out, _ = report
    assert rc == 0
    expected = [f"{t}.csv" for t in TABLES] + ["report.html"]
    expected += [f"m_{f}.{ext}" for f in FIGURES for ext in ("png", "svg")]
    missing = [f for f in expected if not (out / f).is_file()]
    assert not missing, missing
    _html_is_self_contained((out / "report.html").read_text(encoding="utf-8"))


def test_report_critical_speed_and_hopf_trails_are_the_toolkits(report):
    _, out, gear = report
    model = sl.trailing_wheel("m", params=gear.params, zeta7="acos")
    direct_V = hopf_points(model.replace(e=0.2), "V", gear.ranges["V"])[0].params["V"]
    crit = pd.read_csv(out / "critical_speed.csv")
    assert crit.status.iloc[0] == "ok"
    assert crit.critical_speed_kmh.iloc[0] == pytest.approx(3.6 * direct_V, rel=1e-8)
    pts = pd.read_csv(out / "hopf_points.csv")
    trails = pts[(pts.parameter == "e") & (pts.kind == "H")].value.to_numpy()
    direct_e = [h.params["e"] for h in hopf_points(model, "e", gear.ranges["e"])]
    assert len(direct_e) == 2
    np.testing.assert_allclose(np.sort(trails), direct_e, rtol=1e-8)
    margins = pd.read_csv(out / "margins.csv").set_index("parameter")
    nearest = min(direct_e, key=lambda v: abs(v - 0.2))
    assert margins.loc["e", "hopf_margin"] == pytest.approx(nearest - 0.2, rel=1e-8)
    assert margins.loc["V", "hopf_margin"] == pytest.approx(3.6 * direct_V - 100.0, rel=1e-8)
    assert not margins.nominal_stable.any()  # the thesis baseline shimmies at 100 km/h
    page = (out / "report.html").read_text(encoding="utf-8")
    assert f"{3.6 * direct_V:.6g} km/h" in page
    cycles = pd.read_csv(out / "limit_cycles.csv")
    assert len(cycles) > 10 and cycles.psi_deg.max() > 1.0 and cycles.branch_complete.all()


def test_report_says_what_it_computed_and_how_long_it_took(report):
    _, out, _ = report
    t = pd.read_csv(out / "timings.csv")
    assert set(t.part) == set(gear_study.PARTS) and (t.status == "ok").all()
    assert (t.seconds >= 0).all()
    page = (out / "report.html").read_text(encoding="utf-8")
    assert "What was computed" in page and "Time per part" in page


def test_a_model_without_an_answer_is_reported_and_the_other_completes(tmp_path):
    # straight tangent: its Hopf speed at e = 0.2 m is 35 km/h, below this range
    text = VALID.replace('tyre_models = ["m"]', 'tyre_models = ["straight_tangent", "m"]')
    text = text.replace('V = ["30 km/h", "120 km/h"]', 'V = ["40 km/h", "120 km/h"]')
    gear = load_gear(_write(tmp_path, text))
    messages = []
    result = sl.gear_study.study(gear, parts=("modes", "critical_speed", "margins"),
                                 progress=messages.append)  # fmt: skip
    st, m = result["straight_tangent"], result["m"]
    assert st["critical_speed"].status == "failed"
    assert "no Hopf point along V in [40, 120] km/h" in st["critical_speed"].reason
    assert st["modes"].ok and st["margins"].ok
    assert all(p.status in ("ok", "skipped") for p in m.parts.values())
    assert m["critical_speed"].result["V"] * 3.6 == pytest.approx(50.93, abs=0.01)
    assert any("straight_tangent: critical speed" in s and "FAILED" in s for s in messages)
    write_report(result, tmp_path / "out")
    page = (tmp_path / "out" / "report.html").read_text(encoding="utf-8")
    section = page.split('id="model-straight_tangent"')[1].split('id="model-m"')[0]
    assert "Not computed: StudyError: no Hopf point along V" in section
    assert "50.9" in page.split('id="model-m"')[1]


def test_a_solver_error_is_caught_per_part_and_other_errors_are_not(tmp_path, monkeypatch):
    gear = load_gear(_write(tmp_path, VALID))

    def broken(*args, **kwargs):
        raise ContinuationError("forced failure for the test")

    monkeypatch.setattr(gear_study, "stability_map", broken)
    result = gear_study.study(gear, parts=("modes", "map_e_V"))
    part = result["m"]["map_e_V"]
    assert part.status == "failed" and "forced failure for the test" in part.reason
    assert result["m"]["modes"].ok
    write_report(result, tmp_path / "out")
    page = (tmp_path / "out" / "report.html").read_text(encoding="utf-8")
    assert "Not computed: ContinuationError: forced failure for the test" in page
    assert not (tmp_path / "out" / "m_map_e_V.png").exists()

    def bug(*args, **kwargs):
        raise TypeError("a bug is not a study result")

    monkeypatch.setattr(gear_study, "stability_map", bug)
    with pytest.raises(TypeError, match="a bug"):
        gear_study.study(gear, parts=("map_e_V",))


def test_the_example_gear_reduced(tmp_path):
    gear = load_gear(gear_dir() / "nose_gear_example.toml")
    result = gear_study.study(gear, tyre_models=("m",), grid=(9, 9),
                              parts=("modes", "map_e_V", "critical_speed", "margins"))  # fmt: skip
    ms = result["m"]
    assert all(p.status in ("ok", "skipped") for p in ms.parts.values()), result.timings()
    model = gear.model("m")
    hs = hopf_points(model, "V", gear.ranges["V"])
    assert ms["critical_speed"].result["V"] == pytest.approx(hs[0].params["V"], rel=1e-8)
    files = write_report(result, tmp_path)
    assert files[-1].name == "report.html" and (tmp_path / "m_map_e_V.svg").is_file()
    _html_is_self_contained(files[-1].read_text(encoding="utf-8"))


def test_cli_errors_exit_with_2(tmp_path, capsys):
    assert cli.main(["report", str(tmp_path / "none.toml"), "--out", str(tmp_path)]) == 2
    assert "gear file not found" in capsys.readouterr().err
    bad = _write(tmp_path, VALID.replace('base = "thesis"\n', ""))
    assert cli.main(["report", str(bad), "--out", str(tmp_path)]) == 2
    assert "base: missing" in capsys.readouterr().err
    good = _write(tmp_path, VALID, "good.toml")
    assert cli.main(["report", str(good), "--out", str(tmp_path), "--models", "mq"]) == 2
    assert cli.main(["report"]) == 2
    assert set(STUDY_PARAMETERS) == {"e", "V", "F_z"}
