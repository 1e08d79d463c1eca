"""Side by side with AUTO-07p: period doubling of the Roessler cycle, its doubled branch, PD curve.

    python benchmarks/bench_cycle_bifurcations_auto.py [--repeat 3]

Roessler: x' = -y - z, y' = x + a y, z' = b + z (x - c), b = 2, c = 4.  Both codes
compute: equilibria in a from 0.05 to the Hopf point; the cycles from it in a over
(0.05, 0.4) with their period doubling PD; the period-doubled branch from the PD
(AUTO: ISW=-1); the PD curve in (a, c) with the period free (AUTO: ISW=2, then a
restart from the start data in both directions).  The same collocation on both
sides (NTST = 40, NCOL = 4, adaptive mesh; 80 intervals on the doubled branch),
Newton tolerances 1e-10.  Values are compared at user points both codes land on
exactly (AUTO: UZR; shimmylib: user_points).  Wall times are the best of
``--repeat`` runs (AUTO: of the executable, without compiling), single-threaded;
the ratios are shimmylib / AUTO.  Prints only; asserts nothing.  Needs AUTO-07p
built (see benchmarks/auto07p.py); otherwise prints "skipped" and exits 0.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # single-threaded, like the AUTO runs

import argparse  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import auto07p  # noqa: E402
from bench_continuation import rossler  # noqa: E402

NTST, NCOL = 40, 4
TOL = 1e-10
A_BOUNDS = (0.05, 0.4)
C_BOUNDS = (2.0, 8.0)
A_DOUBLED = 0.36  # between the first and second period doubling
A_CURVE = (0.2, 0.25, 0.3, 0.35, 0.38)  # a values at which c of the PD curve is compared

ROSSLER_F90 = """\
! Roessler system for AUTO-07p: PAR(1) = a, PAR(2) = b, PAR(3) = c, PAR(11) = period
SUBROUTINE FUNC(NDIM, U, ICP, PAR, IJAC, F, DFDU, DFDP)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM, NDIM), DFDP(NDIM, *)
  F(1) = -U(2) - U(3)
  F(2) = U(1) + PAR(1) * U(2)
  F(3) = PAR(2) + U(3) * (U(1) - PAR(3))
  IF (IJAC == 0) RETURN
  DFDU(1, :) = (/ 0d0, -1d0, -1d0 /)
  DFDU(2, :) = (/ 1d0, PAR(1), 0d0 /)
  DFDU(3, :) = (/ U(3), 0d0, U(1) - PAR(3) /)
  IF (IJAC == 1) RETURN
  DFDP(:, 1) = (/ 0d0, U(2), 0d0 /)
  DFDP(:, 2) = (/ 0d0, 0d0, 1d0 /)
  DFDP(:, 3) = (/ 0d0, 0d0, -U(3) /)
END SUBROUTINE FUNC

SUBROUTINE STPNT(NDIM, U, PAR, T)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T
  DOUBLE PRECISION :: x
  PAR(1) = 0.05d0
  PAR(2) = 2d0
  PAR(3) = 4d0
  x = (PAR(3) - SQRT(PAR(3)**2 - 4d0 * PAR(1) * PAR(2))) / 2d0
  U(1) = x
  U(2) = -x / PAR(1)
  U(3) = x / PAR(1)
END SUBROUTINE STPNT

SUBROUTINE BCND
END SUBROUTINE BCND

SUBROUTINE ICND
END SUBROUTINE ICND

SUBROUTINE FOPT
END SUBROUTINE FOPT

SUBROUTINE PVLS
END SUBROUTINE PVLS
"""

BASE = {
    **auto07p.COMMON_CONSTANTS,
    "NDIM": 3,
    "NTST": NTST,
    "NCOL": NCOL,
    "NPR": 10000,
    "EPSL": TOL,
    "EPSU": TOL,
    "DSMIN": 1e-6,
    "DSMAX": 0.1,
    "UZSTOP": {1: list(A_BOUNDS)},
}


def run_auto(repeat: int) -> dict[str, Any]:
    """All AUTO runs; their results by stage."""
    with auto07p.AutoProblem("ross", ROSSLER_F90) as prob:
        print(f"AUTO: compiled ross.f90 in {prob.compile_time:.2f} s (not timed below)")
        eq = prob.run(BASE, repeat=repeat)
        hb = eq.special("HB")[0]
        lc = prob.run(
            {**BASE, "IPS": 2, "IRS": hb.label, "ICP": [1, 11]}, restart=eq, repeat=repeat
        )
        pd = lc.special("PD")[0]
        dbl = prob.run(
            {
                **BASE,
                "IPS": 2,
                "IRS": pd.label,
                "ISW": -1,
                "NTST": 2 * NTST,
                "ICP": [1, 11],
                "UZR": {1: [A_DOUBLED]},
            },
            restart=lc,
            repeat=repeat,
        )
        curve = {
            **BASE,
            "IPS": 2,
            "IRS": pd.label,
            "ISW": 2,
            "ICP": [1, 3, 11],
            "UZSTOP": {1: list(A_BOUNDS), 3: list(C_BOUNDS)},
        }
        start = prob.run(curve, restart=lc, repeat=repeat)  # the PD's eigenfunction
        ep = start.special("EP")[-1]
        curve.update(IRS=ep.label, UZR={1: list(A_CURVE)})
        fwd = prob.run(curve, restart=start, repeat=repeat)
        bwd = prob.run({**curve, "DS": -curve["DS"]}, restart=start, repeat=repeat)
    return {"eq": eq, "hb": hb, "lc": lc, "pd": pd, "dbl": dbl, "start": start, "fwd": fwd,
            "bwd": bwd}  # fmt: skip


def run_shimmylib(repeat: int) -> dict[str, Any]:
    """All shimmylib runs; their results and wall times by stage."""
    from shimmylib import continuation as cont

    sys_ = rossler(False)
    x0 = (4.0 - np.sqrt(16.0 - 4 * 0.05 * 2.0)) / 2
    eq, t_eq = auto07p.best_of(
        repeat, lambda: cont.equilibria(sys_, [x0, -x0 / 0.05, x0 / 0.05], "a", A_BOUNDS)
    )
    h = eq.of_kind("H")[0]
    lc, t_lc = auto07p.best_of(
        repeat, lambda: cont.cycles(sys_, h, "a", A_BOUNDS, ntst=NTST, ncol=NCOL)
    )
    pd = lc.of_kind("PD")[0]
    dbl, t_dbl = auto07p.best_of(
        repeat,
        lambda: cont.cycles(sys_, pd, "a", A_BOUNDS, ncol=NCOL, user_points={"a": [A_DOUBLED]}),
    )
    pc, t_pc = auto07p.best_of(
        repeat,
        lambda: cont.period_doubling_curve(
            sys_, pd, ("a", "c"), {"a": A_BOUNDS, "c": C_BOUNDS}, user_points={"a": list(A_CURVE)}
        ),
    )
    return {"eq": eq, "h": h, "lc": lc, "pd": pd, "dbl": dbl, "pc": pc,
            "times": {"eq": t_eq, "lc": t_lc, "dbl": t_dbl, "pc": t_pc}}  # fmt: skip


def _near(values: list[tuple[float, Any]], target: float, tol: float = 1e-7) -> Any:
    hits = [v for a, v in values if abs(a - target) < tol]
    return hits[0] if hits else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per stage; the best time counts")
    args = ap.parse_args()
    auto07p.require_auto()

    print(
        f"settings: NTST = {NTST}, NCOL = {NCOL} on both sides (2 x {NTST} on the doubled "
        f"branch), adaptive mesh (AUTO IAD=3, shimmylib adapt=3), Newton tolerance {TOL:g} "
        f"(AUTO EPSL=EPSU, shimmylib xtol); AUTO DS={BASE['DS']}, DSMAX={BASE['DSMAX']}; "
        f"shimmylib default step settings; best of {args.repeat} runs; single-threaded"
    )
    A = run_auto(args.repeat)
    S = run_shimmylib(args.repeat)

    print("\nHopf point")
    a_h_auto, a_h_s = A["hb"].par(1), S["h"].params["a"]
    print(f"  a_H   AUTO {a_h_auto:.12f}   shimmylib {a_h_s:.12f}   diff {a_h_s - a_h_auto:+.2e}")

    print("\nPeriod doubling on the primary cycle branch")
    pd_a, pd_s = A["pd"], S["pd"]
    print(
        f"  a_PD  AUTO {pd_a.par(1):.12f}   shimmylib {pd_s.params['a']:.12f}   "
        f"diff {pd_s.params['a'] - pd_a.par(1):+.2e}"
    )
    print(
        f"  T_PD  AUTO {pd_a.par(11):.12f}   shimmylib {pd_s.data['period']:.12f}   "
        f"diff {pd_s.data['period'] - pd_a.par(11):+.2e}"
    )
    print(f"  shimmylib multiplier at the PD: {complex(pd_s.data['multiplier']):.10f}")

    print(f"\nPeriod-doubled branch at a = {A_DOUBLED} (user point on both sides)")
    uz_a = _near([(r.par(1), r) for r in A["dbl"].special("UZ")], A_DOUBLED)
    dbl = S["dbl"]
    uz_s = _near([(s.params["a"], s) for s in dbl.of_kind("UZ")], A_DOUBLED)
    if uz_a is None or uz_s is None:
        print(f"  missing user point: AUTO {uz_a is not None}, shimmylib {uz_s is not None}")
    else:
        row = dbl.points.iloc[uz_s.index]
        print(
            f"  period  AUTO {uz_a.par(11):.10f}   shimmylib {row.period:.10f}   "
            f"diff {row.period - uz_a.par(11):+.2e}"
        )
        print(
            f"  max x   AUTO {uz_a.max_u(1):.10f}   shimmylib {row.max_x:.10f}   "
            f"diff {row.max_x - uz_a.max_u(1):+.2e}  (AUTO: max over the mesh)"
        )
    pd2_a, pd2_s = A["dbl"].special("PD"), dbl.of_kind("PD")
    if pd2_a and pd2_s:
        print(
            f"  second PD a  AUTO {pd2_a[0].par(1):.10f}   shimmylib {pd2_s[0].params['a']:.10f}"
            f"   diff {pd2_s[0].params['a'] - pd2_a[0].par(1):+.2e}"
        )
    else:
        print(f"  second PD: AUTO {len(pd2_a)} found, shimmylib {len(pd2_s)} found")

    print("\nPD curve in (a, c): c at user points in a")
    pc = S["pc"]
    auto_uz = [(r.par(1), r) for run in (A["fwd"], A["bwd"]) for r in run.special("UZ")]
    shim_uz = [(s.params["a"], s) for s in pc.of_kind("UZ")]
    print(f"  {'a':>6s} {'c AUTO':>16s} {'c shimmylib':>16s} {'diff':>10s} {'T diff':>10s}")
    for a in A_CURVE:
        ra, rs = _near(auto_uz, a), _near(shim_uz, a)
        if ra is None or rs is None:
            print(f"  {a:6.3f}  missing: AUTO {ra is not None}, shimmylib {rs is not None}")
            continue
        c_s = rs.params["c"]
        t_s = pc.points.period.iloc[rs.index]
        print(
            f"  {a:6.3f} {ra.par(3):16.10f} {c_s:16.10f} {c_s - ra.par(3):+10.2e} "
            f"{t_s - ra.par(11):+10.2e}"
        )
    ends_a = sorted((r.par(1), r.par(3)) for run in (A["fwd"], A["bwd"]) for r in run.rows[-1:])
    print(f"  AUTO ends (a, c): {[(round(a, 8), round(c, 8)) for a, c in ends_a]}")
    print(f"  shimmylib stop: {pc.stop_reason}")

    print("\nWall times (s), best of runs; ratio = shimmylib / AUTO; CPU: user + sys")
    t = S["times"]
    stages = [
        ("equilibria to the Hopf point", [A["eq"]], S["eq"], t["eq"]),
        ("cycles from the Hopf point", [A["lc"]], S["lc"], t["lc"]),
        ("period-doubled cycles", [A["dbl"]], dbl, t["dbl"]),
        ("PD curve (AUTO: start data + 2 runs)", [A["start"], A["fwd"], A["bwd"]], pc, t["pc"]),
    ]
    print(
        f"  {'stage':<38s} {'AUTO pts':>8s} {'AUTO s':>8s} {'shim pts':>8s} {'shim s':>8s}"
        f" {'ratio':>7s} {'per pt':>7s} {'AUTO cpu':>8s} {'shim cpu':>8s} {'cpu rat':>7s}"
    )
    tot = np.zeros(4)
    for label, runs, br, (ts, cs) in stages:
        ta = sum(r.wall_time for r in runs)
        ca = sum(r.cpu_time for r in runs)
        na = sum(len(r) for r in runs[-2:]) if len(runs) > 1 else len(runs[0])
        ns = len(br)
        tot += (ta, ts, ca, cs)
        print(
            f"  {label:<38s} {na:8d} {ta:8.4f} {ns:8d} {ts:8.3f} {ts / ta:7.1f} "
            f"{(ts / ns) / (ta / na):7.1f} {ca:8.4f} {cs:8.3f} {cs / max(ca, 1e-3):7.1f}"
        )
    print(
        f"  {'total':<38s} {'':8s} {tot[0]:8.4f} {'':8s} {tot[1]:8.3f} {tot[1] / tot[0]:7.1f} "
        f"{'':7s} {tot[2]:8.4f} {tot[3]:8.3f} {tot[3] / max(tot[2], 1e-3):7.1f}"
    )
    for name, br in (("cycles", S["lc"]), ("doubled", dbl), ("PD curve", pc)):
        for note in br.notes:
            print(f"  shimmylib {name} note: {note}")


if __name__ == "__main__":
    main()
