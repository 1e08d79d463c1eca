"""Run AUTO-07p problems from Python for side-by-side benchmarks (no AUTO code here).

AUTO-07p is built outside the repository (default ``/tmp/auto-07p``, or the
directory in the environment variable ``AUTO_DIR``) with::

    ./configure --enable-plaut=no --enable-plaut04=no --enable-gui=no --without-openmp
    make            # serially: make -j2 races on support.mod

Its Python shell is not needed: a problem is an equation file ``<name>.f90``
(FUNC, STPNT, BCND, ICND, FOPT, PVLS), compiled once and linked against
``$AUTO_DIR/lib/*.o``; each run writes the constants to ``fort.2`` and the
restart solutions to ``fort.3``, runs the executable and reads the branch
table ``fort.7`` and the solutions ``fort.8``.

Example
-------
>>> auto = require_auto()  # doctest: +SKIP
>>> with AutoProblem("ross", SOURCE, auto) as prob:  # doctest: +SKIP
...     eq = prob.run({"NDIM": 3, "IPS": 1, "ICP": [1]})
...     hb = eq.special("HB")[0]
"""

from __future__ import annotations

import math
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "TYPE_NAMES",
    "AutoProblem",
    "AutoResult",
    "BranchRow",
    "Solution",
    "type_name",
    "auto_dir",
    "auto_available",
    "require_auto",
    "constants_text",
    "fortran_func",
    "fortran_problem",
    "parse_fort7",
    "parse_fort8",
]

DEFAULT_AUTO_DIR = Path("/tmp/auto-07p")

#: AUTO constants both benchmarks start from: one continuation parameter from an
#: equilibrium, mesh adaptation every 3 steps, exact Jacobians (JAC = 1), branch
#: point and fold detection on; each benchmark adds NDIM, NTST, NCOL, tolerances
#: and steps.
COMMON_CONSTANTS: dict[str, Any] = {
    "IPS": 1,
    "IRS": 0,
    "ILP": 1,
    "ICP": [1],
    "IAD": 3,
    "ISP": 2,
    "ISW": 1,
    "IPLT": 0,
    "NBC": 0,
    "NINT": 0,
    "NMX": 1000,
    "MXBF": 10,
    "IID": 2,
    "ITMX": 8,
    "ITNW": 7,
    "NWTN": 3,
    "JAC": 1,
    "EPSS": 1e-8,
    "DS": 0.01,
    "IADS": 1,
    "NPAR": 11,
    "THL": {11: 0.0},
    "THU": {},
}

#: AUTO's point type names by ``MOD(TY, 10)`` (Fortran MOD: the sign of TY is kept):
#: 1 BP, 2 LP, 3 HB, 4 regular output, -4 UZ, 5 LP of cycles, 6 BP of cycles,
#: 7 PD, 8 TR, 9 EP, -9 MX, -1 BT, -2 CP, -3 ZH, -5..-8 R1..R4.
TYPE_NAMES: dict[int, str] = {
    -9: "MX", -8: "R4", -7: "R3", -6: "R2", -5: "R1", -4: "UZ", -3: "ZH", -2: "CP",
    -1: "BT", 0: "", 1: "BP", 2: "LP", 3: "HB", 4: "", 5: "LP", 6: "BP", 7: "PD",
    8: "TR", 9: "EP",
}  # fmt: skip
#: Type codes whose name is not that of ``MOD(TY, 10)`` (AUTO's LBTYPE).
_SPECIAL_TYPES = {-32: "GH", 23: "LTR", 83: "LTR", 77: "PTR", 87: "PTR", 28: "LPD",
                  78: "LPD", 88: "TTR"}  # fmt: skip


def type_name(code: int) -> str:
    """AUTO's name of a point type code (its LBTYPE): 7 -> "PD", -4 -> "UZ", -32 -> "GH".

    Parameters
    ----------
    code : int
        TY of ``fort.7`` or ITP of ``fort.8``.

    Returns
    -------
    str
        "" for a regular point.
    """
    if code in _SPECIAL_TYPES:
        return _SPECIAL_TYPES[code]
    return TYPE_NAMES[int(math.fmod(code, 10))]


def auto_dir() -> Path:
    """The AUTO-07p directory: ``$AUTO_DIR`` or ``/tmp/auto-07p``.

    Returns
    -------
    Path
    """
    return Path(os.environ.get("AUTO_DIR", str(DEFAULT_AUTO_DIR)))


def best_of(repeat: int, fn: Callable[[], Any]) -> tuple[Any, tuple[float, float]]:
    """Run ``fn`` ``repeat`` times: its last result, the smallest wall time and its CPU time."""
    times = []
    for _ in range(max(1, repeat)):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        times.append((time.perf_counter() - t0, time.process_time() - c0))
    return out, min(times)


def auto_available(path: Path | None = None) -> bool:
    """True when AUTO-07p is built at ``path`` (its ``lib/main.o`` exists) and gfortran runs.

    Parameters
    ----------
    path : Path, optional
        Default :func:`auto_dir`.

    Returns
    -------
    bool
    """
    path = auto_dir() if path is None else Path(path)
    return (path / "lib" / "main.o").is_file() and shutil.which(_compiler(path)[0]) is not None


def require_auto(path: Path | None = None) -> Path:
    """The AUTO-07p directory, or print a "skipped" line and exit with status 0.

    Parameters
    ----------
    path : Path, optional
        Default :func:`auto_dir`.

    Returns
    -------
    Path
        The directory, when AUTO-07p is built there.
    """
    path = auto_dir() if path is None else Path(path)
    if not auto_available(path):
        print(
            f"skipped: AUTO-07p not built at {path} (set AUTO_DIR, or build it there: "
            "./configure --enable-plaut=no --enable-plaut04=no --enable-gui=no "
            "--without-openmp && make)"
        )
        raise SystemExit(0)
    return path


def _compiler(path: Path) -> list[str]:
    """FC, FFLAGS and OPT of AUTO's own ``cmds/cmds.make`` (default ``gfortran -g -O``)."""
    values = {"FC": "gfortran", "FFLAGS": "-g", "OPT": "-O"}
    make = path / "cmds" / "cmds.make"
    if make.is_file():
        for line in make.read_text().splitlines():
            m = re.match(r"^(FC|FFLAGS|OPT)\s*=\s*(.*)$", line)
            if m:
                values[m.group(1)] = m.group(2).strip()
    return [values["FC"], *values["FFLAGS"].split(), *values["OPT"].split()]


def _fmt(value: Any) -> str:
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k}: {_fmt(v)}" for k, v in value.items()) + "}"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, Iterable):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def constants_text(constants: Mapping[str, Any]) -> str:
    """AUTO constants in the keyword format of ``c.<name>`` files (read from ``fort.2``).

    Parameters
    ----------
    constants : mapping
        ``{"NDIM": 3, "ICP": [1, 11], "UZSTOP": {1: [0.05, 0.4]}, ...}``.

    Returns
    -------
    str
        One ``KEY = value`` per line.
    """
    return "".join(f"{key} = {_fmt(value)}\n" for key, value in constants.items())


@dataclass(frozen=True)
class BranchRow:
    """One point of AUTO's branch table (``fort.7``).

    Attributes
    ----------
    branch : int
        Branch number BR (its sign is AUTO's, negative for periodic solutions).
    point : int
        Point number PT, positive (AUTO writes it negative for stable points).
    stable : bool
        AUTO's stability flag (negative PT).
    type_code : int
        TY: 0 regular, 1 BP, 2 LP, 3 HB, -4 UZ, 5 LP of cycles, 6 BP of cycles,
        7 PD, 8 TR, 9 EP, -9 MX, -32 GH; on a two-parameter curve ten times the
        curve's type plus the point's (e.g. -74 a UZ on a PD curve); see
        :func:`type_name`.
    label : int
        LAB: the label of the solution stored in ``fort.8`` (0 if none).
    values : dict
        The remaining columns by AUTO's names: ``PAR(1)``, ``L2-NORM``, ``U(1)`` or
        ``MAX U(1)``, ``PERIOD``, ...
    """

    branch: int
    point: int
    stable: bool
    type_code: int
    label: int
    values: dict[str, float]

    @property
    def type_name(self) -> str:
        """The name of the point type ("PD", "HB", "UZ", ...; "" for a regular point)."""
        return type_name(self.type_code)

    def par(self, i: int) -> float:
        """PAR(i); the period (``PAR(11)``) is the column ``PERIOD``."""
        key = f"PAR({i})"
        if key not in self.values and i == 11:
            key = "PERIOD"
        return self.values[key]

    @property
    def l2_norm(self) -> float:
        """The L2 norm (of the state; over one period for cycles)."""
        return self.values["L2-NORM"]

    def max_u(self, i: int) -> float:
        """The maximum of U(i) over the orbit (``U(i)`` for equilibria)."""
        return self.values.get(f"MAX U({i})", self.values.get(f"U({i})", np.nan))


@dataclass(frozen=True)
class Solution:
    """One solution stored in ``fort.8``: its header and its parameter values.

    Attributes
    ----------
    branch, point, type_code, label : int
        As in :class:`BranchRow`.
    nfpr, isw, ntpl, nar, nrowpr, ntst, ncol, npar : int
        Free parameters, ISW, mesh points, state columns + 1, rows of the block,
        mesh intervals (0 for an equilibrium), collocation points, parameters.
    params : ndarray
        ``PAR(1)`` ... ``PAR(npar)`` (``params[10]`` is the period ``PAR(11)``).
    icp : tuple of int
        The free parameters (empty when the file stores no direction).
    rldot : ndarray
        Their derivatives along the branch (AUTO's RLDOT), in the order of ``icp``.
    """

    branch: int
    point: int
    type_code: int
    label: int
    nfpr: int
    isw: int
    ntpl: int
    nar: int
    nrowpr: int
    ntst: int
    ncol: int
    npar: int
    params: np.ndarray = field(repr=False, compare=False)
    icp: tuple[int, ...] = ()
    rldot: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False, compare=False)

    @property
    def type_name(self) -> str:
        """The name of the point type (see :func:`type_name`)."""
        return type_name(self.type_code)

    def par(self, i: int) -> float:
        """PAR(i), 1-based as in AUTO."""
        return float(self.params[i - 1])


def _float(token: str) -> float:
    # Fortran drops the E of exponents with three digits in some formats (1.7976+308)
    if re.fullmatch(r"[-+]?\d*\.\d*[-+]\d+", token):
        token = re.sub(r"(\d)([-+]\d+)$", r"\1E\2", token)
    return float(token)


def parse_fort7(text: str) -> list[BranchRow]:
    """Parse AUTO's branch table (``fort.7``) into rows.

    Parameters
    ----------
    text : str
        The contents of ``fort.7`` (one run, or several concatenated).

    Returns
    -------
    list of BranchRow
        Every point, in the order written; the column names are those of the
        latest header line (``0  PT  TY  LAB  PAR(1) ...``).
    """
    rows: list[BranchRow] = []
    columns: list[str] = []
    for line in text.splitlines():
        tokens = line.split()
        if not tokens:
            continue
        if tokens[0] == "0":
            if len(tokens) > 3 and tokens[1:4] == ["PT", "TY", "LAB"]:
                columns = re.split(r"\s{2,}", line.strip())[4:]
            continue
        if len(tokens) != 4 + len(columns):
            continue
        br, pt, ty, lab = (int(t) for t in tokens[:4])
        values = {c: _float(t) for c, t in zip(columns, tokens[4:], strict=True)}
        rows.append(BranchRow(br, abs(pt), pt < 0, ty, lab, values))
    return rows


def parse_fort8(text: str) -> list[Solution]:
    """The solutions in ``fort.8`` (or ``fort.3``): headers and parameter values.

    Parameters
    ----------
    text : str
        The contents of ``fort.8``.

    Returns
    -------
    list of Solution
        In file order; the states and the mesh are not kept.
    """
    lines = text.splitlines()
    out: list[Solution] = []
    i = 0
    while i < len(lines):
        tokens = lines[i].split()
        if len(tokens) < 12:
            break
        head = [int(t) for t in tokens[:12]]
        nfpr, ntpl, nar, nrowpr, npar = head[4], head[6], head[7], head[8], head[11]
        block = lines[i + 1 : i + 1 + nrowpr]
        # row counts as AUTO writes them (WRTBV8 in bvp.f90, WRTSP8 in ae.f90)
        n_state = ((nar - 1) // 7 + 1) * ntpl
        n_par = (npar + 6) // 7
        values = [_float(t) for line in block[len(block) - n_par :] for t in line.split()]
        icp: tuple[int, ...] = ()
        rldot = np.zeros(0)
        if nrowpr > n_state + n_par:
            n_icp = (nfpr + 19) // 20
            icp = tuple(int(t) for line in block[n_state : n_state + n_icp] for t in line.split())
            rl = block[n_state + n_icp : n_state + n_icp + (nfpr + 6) // 7]
            rldot = np.array([_float(t) for line in rl for t in line.split()])
        out.append(Solution(*head, params=np.array(values[:npar]), icp=icp, rldot=rldot))
        i += 1 + nrowpr
    return out


@dataclass
class AutoResult:
    """The outcome of one AUTO run.

    Attributes
    ----------
    rows : list of BranchRow
        The branch table (``fort.7``).
    fort7, fort8, stdout : str
        AUTO's files and its terminal output.
    wall_time : float
        Wall time of the executable (s): the smallest over the repeats.
    cpu_time : float
        User + system CPU time of the executable (s) in that fastest repeat.
    wall_times : list of float
        Wall time of every repeat.
    constants : str
        The ``fort.2`` the run read.
    """

    rows: list[BranchRow]
    fort7: str
    fort8: str
    stdout: str
    wall_time: float
    cpu_time: float
    wall_times: list[float] = field(default_factory=list)
    constants: str = ""

    def __len__(self) -> int:
        return len(self.rows)

    def special(self, name: str) -> list[BranchRow]:
        """The labelled points of one type ("HB", "PD", "UZ", "EP", ...).

        Parameters
        ----------
        name : str

        Returns
        -------
        list of BranchRow
        """
        return [r for r in self.rows if r.label and r.type_name == name]

    def column(self, name: str) -> np.ndarray:
        """One column of the branch table (``"PAR(1)"``, ``"PERIOD"``, ...).

        Parameters
        ----------
        name : str

        Returns
        -------
        ndarray
        """
        return np.array([r.values[name] for r in self.rows])

    @property
    def solutions(self) -> list[Solution]:
        """The solutions this run stored in ``fort.8``."""
        return parse_fort8(self.fort8)

    def solution(self, label: int) -> Solution:
        """The stored solution with label ``label``.

        Parameters
        ----------
        label : int

        Returns
        -------
        Solution

        Raises
        ------
        KeyError
            When this run stored no such label.
        """
        for sol in self.solutions:
            if sol.label == label:
                return sol
        raise KeyError(f"no solution with label {label} in fort.8")


class AutoProblem:
    """An AUTO-07p equation file compiled in a temporary directory, run as often as needed.

    Parameters
    ----------
    name : str
        The equation name (``<name>.f90``, ``<name>.exe``).
    source : str
        The Fortran source: FUNC, STPNT, BCND, ICND, FOPT, PVLS.
    auto : Path, optional
        The AUTO-07p directory (default :func:`require_auto`).
    workdir : Path, optional
        Where to work (default: a new temporary directory, removed by :meth:`close`).

    Attributes
    ----------
    compile_time : float
        Wall time of compiling and linking (s), not part of any run's time.
    """

    def __init__(
        self,
        name: str,
        source: str,
        auto: Path | None = None,
        workdir: Path | None = None,
    ) -> None:
        self.name = name
        self.auto = require_auto() if auto is None else Path(auto)
        self._tmp = None if workdir is not None else tempfile.TemporaryDirectory(prefix="auto07p-")
        self.workdir = Path(workdir) if workdir is not None else Path(self._tmp.name)
        self.workdir.mkdir(parents=True, exist_ok=True)
        (self.workdir / f"{name}.f90").write_text(source)
        self.compile_time = self._compile()

    def _compile(self) -> float:
        fc = _compiler(self.auto)
        libs = sorted(str(p) for p in (self.auto / "lib").glob("*.o"))
        t0 = time.perf_counter()
        for cmd in (
            [*fc, "-c", f"{self.name}.f90", "-o", f"{self.name}.o"],
            [*fc, f"{self.name}.o", "-o", f"{self.name}.exe", *libs],
        ):
            proc = subprocess.run(cmd, cwd=self.workdir, capture_output=True, text=True)
            if proc.returncode:
                raise RuntimeError(f"{' '.join(cmd[:4])} ... failed:\n{proc.stderr}")
        return time.perf_counter() - t0

    def run(
        self,
        constants: Mapping[str, Any] | str,
        restart: AutoResult | str | Sequence[AutoResult | str] | None = None,
        repeat: int = 1,
        timeout: float = 600.0,
    ) -> AutoResult:
        """Run AUTO once (or ``repeat`` times, keeping the fastest) and read its output.

        Parameters
        ----------
        constants : mapping or str
            The constants (see :func:`constants_text`) or a ``c.<name>`` file's text.
        restart : AutoResult or str or sequence of them, optional
            The solutions to restart from (their ``fort.8`` texts concatenated into
            ``fort.3``); needed when ``IRS`` is a label.
        repeat : int
            Runs to time; the result is that of the last, the time the smallest.
        timeout : float
            Seconds after which a run is killed (RuntimeError).

        Returns
        -------
        AutoResult
        """
        text = constants if isinstance(constants, str) else constants_text(constants)
        if restart is None:
            restart = []
        elif isinstance(restart, (AutoResult, str)):
            restart = [restart]
        fort3 = "".join(r.fort8 if isinstance(r, AutoResult) else r for r in restart)
        wd = self.workdir
        env = dict(os.environ, OMP_NUM_THREADS="1")
        walls: list[float] = []
        cpus: list[float] = []
        for _ in range(max(1, repeat)):
            for f in ("fort.3", "fort.7", "fort.8", "fort.9"):
                (wd / f).unlink(missing_ok=True)
            (wd / "fort.2").write_text(text)
            if fort3:
                (wd / "fort.3").write_text(fort3)
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            proc = subprocess.run(
                [str(wd / f"{self.name}.exe")],
                cwd=wd,
                capture_output=True,
                text=True,
                env=env,
                timeout=timeout,
            )
            walls.append(time.perf_counter() - t0)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
            if proc.returncode:
                raise RuntimeError(f"AUTO run failed ({proc.returncode}):\n{proc.stdout}")
        fort7 = _read(wd / "fort.7")
        best = int(np.argmin(walls))
        return AutoResult(
            rows=parse_fort7(fort7),
            fort7=fort7,
            fort8=_read(wd / "fort.8"),
            stdout=proc.stdout,
            wall_time=walls[best],
            cpu_time=cpus[best],
            wall_times=walls,
            constants=text,
        )

    def close(self) -> None:
        """Remove the temporary directory (if this object made it)."""
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    def __enter__(self) -> AutoProblem:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


_RESERVED = {"ndim", "u", "icp", "par", "ijac", "f", "dfdu", "dfdp", "t"}


def _fortran_literal(value: float) -> str:
    text = repr(float(value))
    return text.replace("e", "d") if "e" in text else text + "d0"


def fortran_func(
    f: Sequence[Any],
    states: Sequence[Any],
    free: Sequence[Any],
    fixed: Mapping[str, float],
) -> str:
    """AUTO's FUNC from sympy expressions, with exact DFDU and DFDP (sympy ``diff``, ``cse``).

    Parameters
    ----------
    f : sequence of sympy expressions
        The right-hand side, one per state.
    states : sequence of sympy Symbol
        The states, ``U(1)``, ``U(2)``, ... in this order.
    free : sequence of sympy Symbol
        The parameters AUTO may vary, ``PAR(1)``, ``PAR(2)``, ... in this order
        (at most 10: ``PAR(11)`` is the period).
    fixed : mapping
        Values of every other symbol in ``f`` by name; they become Fortran
        ``PARAMETER`` constants.

    Returns
    -------
    str
        The Fortran 95 source of ``SUBROUTINE FUNC``: ``F`` alone for ``IJAC = 0``,
        with ``DFDU`` for 1, with ``DFDP`` (columns of ``free``) for 2.

    Raises
    ------
    ValueError
        A symbol without a value, more than 10 free parameters, or names that
        clash in Fortran (case-insensitive, or with FUNC's arguments).
    """
    import sympy as sp
    from sympy.printing.fortran import fcode

    f = sp.Matrix(list(f))
    states, free = list(states), list(free)
    if len(free) > 10:
        raise ValueError("at most 10 free parameters (PAR(11) is the period)")
    needed = set().union(*(e.free_symbols for e in f)) - set(states) - set(free)
    missing = sorted(s.name for s in needed if s.name not in fixed)
    if missing:
        raise ValueError(f"no value for {', '.join(missing)}")
    consts = sorted(needed, key=lambda s: s.name)
    names = [s.name for s in [*states, *free, *consts]]
    lower = [n.lower() for n in names]
    if (
        len(set(lower)) != len(lower)
        or set(lower) & _RESERVED
        or any(re.fullmatch(r"w\d+", n) for n in lower)
    ):
        raise ValueError(f"names that clash in Fortran among {names}")
    jac = f.jacobian(states)
    jac_p = f.jacobian(free) if free else sp.zeros(len(f), 0)
    n, k = len(states), len(free)
    targets_f = [f"F({i + 1})" for i in range(n)]
    targets_j = [f"DFDU({i + 1}, {j + 1})" for i in range(n) for j in range(n)]
    targets_p = [f"DFDP({i + 1}, {j + 1})" for i in range(n) for j in range(k)]
    numbers: dict[str, str] = {}
    n_temps = 0

    def block(exprs: list[Any], targets: list[str]) -> list[str]:
        nonlocal n_temps
        reps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("w"), optimizations="basic")
        n_temps = max(n_temps, len(reps))
        lines = []
        for lhs, rhs in [*((str(a), b) for a, b in reps), *zip(targets, reduced, strict=True)]:
            cst, unsupported, code = fcode(
                rhs, assign_to=lhs, standard=95, source_format="free", human=False
            )
            if unsupported:
                raise ValueError(f"fcode cannot print {unsupported}")
            numbers.update((str(c), str(v)) for c, v in cst)  # fcode gives Fortran text
            lines.append(code)
        return lines

    b0 = block(list(f), targets_f)
    b1 = block(list(f) + list(jac), targets_f + targets_j)
    b2 = block(list(f) + list(jac) + list(jac_p), targets_f + targets_j + targets_p)

    def declare(items: list[str]) -> list[str]:
        return [
            "  DOUBLE PRECISION :: " + ", ".join(items[i : i + 10])
            for i in range(0, len(items), 10)
        ]

    src = [
        "SUBROUTINE FUNC(NDIM, U, ICP, PAR, IJAC, F, DFDU, DFDP)",
        "  ! generated from sympy expressions (benchmarks/auto07p.py: fortran_func)",
        "  IMPLICIT NONE",
        "  INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC",
        "  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)",
        "  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)",
        "  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM, NDIM), DFDP(NDIM, *)",
    ]
    src += [
        f"  DOUBLE PRECISION, PARAMETER :: {c.name} = {_fortran_literal(fixed[c.name])}"
        for c in consts
    ]
    src += [f"  DOUBLE PRECISION, PARAMETER :: {a} = {v}" for a, v in sorted(numbers.items())]
    src += declare([s.name for s in [*states, *free]])
    src += declare([f"w{i}" for i in range(n_temps)])
    src += [f"  {s.name} = U({i + 1})" for i, s in enumerate(states)]
    src += [f"  {s.name} = PAR({i + 1})" for i, s in enumerate(free)]
    src += ["  IF (IJAC == 0) THEN", *b0, "  ELSE IF (IJAC == 1) THEN", *b1, "  ELSE", *b2]
    src += ["  END IF", "END SUBROUTINE FUNC", ""]
    return "\n".join(src)


def fortran_problem(func: str, u0: Sequence[float], par0: Mapping[int, float]) -> str:
    """A complete equation file: ``func`` plus STPNT and empty BCND, ICND, FOPT, PVLS.

    Parameters
    ----------
    func : str
        The source of ``SUBROUTINE FUNC`` (e.g. from :func:`fortran_func`).
    u0 : sequence of float
        The starting state ``U``.
    par0 : mapping
        Starting parameter values ``{i: PAR(i)}``.

    Returns
    -------
    str
    """
    stpnt = [
        "SUBROUTINE STPNT(NDIM, U, PAR, T)",
        "  IMPLICIT NONE",
        "  INTEGER, INTENT(IN) :: NDIM",
        "  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)",
        "  DOUBLE PRECISION, INTENT(IN) :: T",
        *[f"  U({i + 1}) = {_fortran_literal(v)}" for i, v in enumerate(u0)],
        *[f"  PAR({i}) = {_fortran_literal(v)}" for i, v in sorted(par0.items())],
        "END SUBROUTINE STPNT",
        "",
    ]
    stubs = [f"SUBROUTINE {n}\nEND SUBROUTINE {n}\n" for n in ("BCND", "ICND", "FOPT", "PVLS")]
    return func + "\n" + "\n".join(stpnt) + "\n" + "\n".join(stubs)


def _read(path: Path) -> str:
    return path.read_text() if path.is_file() else ""


if __name__ == "__main__":  # report where AUTO is and whether it is usable
    where = auto_dir()
    ok = auto_available(where)
    print(f"AUTO-07p at {where}: {'built' if ok else 'not built'}; compiler {_compiler(where)}")
    sys.exit(0)
