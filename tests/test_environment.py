"""environment/ holds exact pins of third-party packages only."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PIN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*==[A-Za-z0-9.+!-]+$")


def _pins(path):
    return [ln.strip() for ln in path.read_text().splitlines() if ln.strip() and ln[0] != "#"]


def test_requirements_are_exact_pins():
    pins = _pins(ROOT / "environment" / "requirements.txt")
    assert pins
    for line in pins:
        assert PIN.match(line), f"not an exact pin: {line!r}"
        assert not line.lower().startswith("shimmylib"), line
    names = {ln.split("==")[0].lower() for ln in pins}
    for core in ("numpy", "scipy", "sympy", "pandas", "matplotlib", "jupyter-book", "ruff"):
        assert core in names, core


def test_conda_environment_has_the_same_pins():
    pins = set(_pins(ROOT / "environment" / "requirements.txt"))
    env = (ROOT / "environment" / "environment.yml").read_text().splitlines()
    conda_pins = {ln.strip()[2:] for ln in env if ln.strip().startswith("- ") and "==" in ln}
    assert conda_pins == pins
