"""The thesis layer's executed comparisons (shimmylib.thesis.compare)."""

import json

import pytest

from shimmylib.thesis import compare

VALUES = """# a comment line
id,quantity,value,unit,where,page,how,note
a,a length,0.5,m,Fig. 1.1,12,printed,
b,a speed,100.0,km/h,Sec. 2.3,,text,stated in the text
"""


@pytest.fixture
def checks(tmp_path, monkeypatch):
    monkeypatch.setenv("SHIMMYLIB_CHECKS", str(tmp_path / "checks"))
    return tmp_path / "checks"


@pytest.fixture
def new_page(tmp_path, checks):
    f = tmp_path / "values.csv"
    f.write_text(VALUES)
    return lambda name="ch9/example", record=True: compare.Page(name, values=f, record=record)


def test_a_match_that_holds_is_recorded(new_page, checks):
    page = new_page()
    c = page.check("a", 0.5004, atol=1e-3, figure="1.1", reason="tuned")
    assert c.holds and c.difference == pytest.approx(4e-4) and c.relative == pytest.approx(8e-4)
    rec = json.loads((checks / "ch9" / "example.json").read_text())
    assert rec["page"] == "ch9/example" and [d["id"] for d in rec["checks"]] == ["a"]
    assert compare.read_records(checks) == [c]


def test_a_match_that_stops_matching_raises_and_names_both_values(new_page, checks):
    with pytest.raises(compare.ClaimFailed, match=r"computed 0\.52 m, printed 0\.5\b.*\+0\.02"):
        new_page().check("a", 0.52, rtol=0.01)
    (c,) = compare.read_records(checks)  # recorded, as not holding
    assert not c.holds


def test_a_difference_that_vanishes_or_changes_sign_raises(new_page):
    assert new_page().check("b", 110.0, rtol=0.05, expect="differs", sign="+").holds
    with pytest.raises(compare.ClaimFailed, match="difference the page explains is gone"):
        new_page().check("b", 101.0, rtol=0.05, expect="differs")
    with pytest.raises(compare.ClaimFailed, match="changed sign"):
        new_page().check("b", 90.0, rtol=0.05, expect="differs", sign="+")


def test_an_unknown_id_raises_with_the_closest_ids(new_page):
    with pytest.raises(compare.UnknownValueError, match="'aa'.*closest: a"):
        new_page().check("aa", 1.0, atol=1)
    with pytest.raises(KeyError):  # a KeyError, like unknown parameter names
        new_page().printed("nope")


def test_a_claim_is_recorded_and_a_false_one_raises(new_page, checks):
    page = new_page()
    page.claim("trend", True, "the area shrinks with frequency", figure="3.3", slope=-0.2)
    page.claim("new", True, "a result the thesis does not state", finding=True)
    with pytest.raises(compare.ClaimFailed, match="mc decays while mct grows"):
        page.claim("mc-vs-mct", False, "mc decays while mct grows")
    recs = compare.read_records(checks)
    assert [(r.id, r.kind, r.holds, r.finding) for r in recs] == [
        ("trend", "claim", True, False),
        ("new", "claim", True, True),
        ("mc-vs-mct", "claim", False, False),
    ]
    assert recs[0].extra == {"slope": -0.2}


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"expect": "same"}, "expect must be"),
        ({"expect": "match", "sign": "+", "atol": 1}, "sign only goes with"),
        ({"sign": "up", "expect": "differs"}, "sign must be"),
        ({}, "give a tolerance"),
        ({"rtol": -1}, "give a tolerance"),
    ],
)
def test_bad_check_arguments_are_refused(new_page, kwargs, message):
    with pytest.raises(ValueError, match=message):
        new_page(record=False).check("a", 0.5, **kwargs)


def test_a_non_finite_computed_value_fails(new_page):
    with pytest.raises(compare.ClaimFailed, match="computed value is nan"):
        new_page(record=False).check("a", float("nan"), atol=1)


def test_the_same_check_twice_on_a_page_is_refused(new_page):
    page = new_page(record=False)
    page.check("a", 0.5, atol=1e-9)
    with pytest.raises(ValueError, match="made twice"):
        page.check("a", 0.5, atol=1e-9)


def test_a_new_page_run_replaces_the_old_record(new_page, checks):
    new_page().check("a", 0.5, atol=1e-9)
    new_page()  # the page executed again: its earlier checks go
    assert compare.read_records(checks) == []


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("c,x,1.0,m,Fig. 1,1,guessed,", "line 5: how = .guessed."),
        ("c,x,1.0,m,Fig. 1,1", "line 5: 6 fields, not 8"),
        ("c,x,one,m,Fig. 1,1,text,", "line 5: value = 'one' is not a number"),
        ("c,x,inf,m,Fig. 1,1,text,", "is not finite"),
        ("a,x,1.0,m,Fig. 1,1,text,", "id 'a' appears twice"),
    ],
)
def test_a_bad_values_table_names_the_line(tmp_path, line, message):
    f = tmp_path / "v.csv"
    f.write_text(VALUES.replace("b,a speed", "#b") + line + "\n")
    with pytest.raises(ValueError, match=message):
        compare.printed_values(f)


def test_the_shipped_table_reads_and_holds_only_printed_values():
    values = compare.printed_values()
    assert values["mf-sigma-4kN"].value == 0.483
    assert all(v.how in compare.HOW and v.where for v in values.values())


def test_outside_a_book_nothing_is_written(tmp_path, monkeypatch):
    monkeypatch.delenv("SHIMMYLIB_CHECKS", raising=False)
    monkeypatch.chdir(tmp_path)
    assert compare.checks_dir() is None
    (tmp_path / "_toc.yml").write_text("root: intro\n")
    (tmp_path / "ch1").mkdir()
    monkeypatch.chdir(tmp_path / "ch1")
    assert compare.checks_dir() == tmp_path / "_checks"
