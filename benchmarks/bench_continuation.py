"""Wall times of the continuation solver (run: python benchmarks/bench_continuation.py).

Targets on a 2-core machine: a 200-point cycle branch of a 3-state system with
NTST 40, NCOL 4 under 2 s, of a 7-state system under 5 s; a 200-point Hopf curve
under 0.5 s.  Prints points/s and Newton iterations per point as well.
"""

from __future__ import annotations

import time

import numpy as np

from shimmylib import continuation as cont


def rossler(batch: bool) -> cont.ODE:
    """Roessler: x' = -y - z, y' = x + a y, z' = b + z (x - c)."""

    def f(x, p):
        return np.array([-x[1] - x[2], x[0] + p["a"] * x[1], p["b"] + x[2] * (x[0] - p["c"])])

    def jac(x, p):
        return np.array([[0.0, -1.0, -1.0], [1.0, p["a"], 0.0], [x[2], 0.0, x[0] - p["c"]]])

    def jac_p(x, p, name):
        return {
            "a": np.array([0.0, x[1], 0.0]),
            "b": np.array([0.0, 0.0, 1.0]),
            "c": np.array([0.0, 0.0, -x[2]]),
        }[name]

    def jac_batch(X, p):
        m = X.shape[1]
        J = np.zeros((m, 3, 3))
        J[:, 0, 1] = J[:, 0, 2] = -1.0
        J[:, 1, 0] = 1.0
        J[:, 1, 1] = p["a"]
        J[:, 2, 0] = X[2]
        J[:, 2, 2] = X[0] - p["c"]
        return J

    kw = dict(f_batch=f, jac_batch=jac_batch) if batch else {}
    return cont.ODE(f, {"a": 0.05, "b": 2.0, "c": 4.0}, jac, jac_p, ["x", "y", "z"], **kw)


def rossler_eq(c: float = 4.0, a: float = 0.05, b: float = 2.0) -> np.ndarray:
    x = (c - np.sqrt(c * c - 4 * a * b)) / 2
    return np.array([x, -x / a, x / a])


def seven_state(batch: bool) -> cont.ODE:
    """A Hopf oscillator with cubic damping driving two mass-spring-dampers and a lag."""
    w, k1, c1, k2, c2, tau = 1.0, 40.0, 0.8, 25.0, 0.5, 0.3

    def f(x, p):
        r2 = x[0] ** 2 + x[1] ** 2
        mu = p["mu"]
        return np.array(
            [
                mu * x[0] - w * x[1] - x[0] * r2 + 0.1 * x[6],
                w * x[0] + mu * x[1] - x[1] * r2,
                x[3],
                k1 * (x[0] - x[2]) - c1 * x[3],
                x[5],
                k2 * (x[2] - x[4]) - c2 * x[5] - x[4] ** 3,
                (x[4] - x[6]) / tau,
            ]
        )

    def jac_batch(X, p):
        m = X.shape[1]
        mu = p["mu"]
        J = np.zeros((m, 7, 7))
        J[:, 0, 0] = mu - 3 * X[0] ** 2 - X[1] ** 2
        J[:, 0, 1] = -w - 2 * X[0] * X[1]
        J[:, 0, 6] = 0.1
        J[:, 1, 0] = w - 2 * X[0] * X[1]
        J[:, 1, 1] = mu - X[0] ** 2 - 3 * X[1] ** 2
        J[:, 2, 3] = 1.0
        J[:, 3, 0], J[:, 3, 2], J[:, 3, 3] = k1, -k1, -c1
        J[:, 4, 5] = 1.0
        J[:, 5, 2], J[:, 5, 4], J[:, 5, 5] = k2, -k2 - 3 * X[4] ** 2, -c2
        J[:, 6, 4], J[:, 6, 6] = 1 / tau, -1 / tau
        return J

    def jac(x, p):
        return jac_batch(x[:, None], p)[0]

    def jac_p(x, p, name):
        return np.array([x[0], x[1], 0, 0, 0, 0, 0.0])

    kw = dict(f_batch=f, jac_batch=jac_batch) if batch else {}
    return cont.ODE(f, {"mu": -0.2}, jac, jac_p, [f"s{i}" for i in range(7)], **kw)


def timed(label: str, fn) -> None:
    t0, c0 = time.perf_counter(), time.process_time()
    br = fn()
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    npts = len(br.points)
    per = f"{br.points.newton_iterations.iloc[1:].mean():.2f}"
    print(f"{label:<60s} {npts:4d} {dt:7.3f} s {dc:7.3f} s {npts / dt:7.1f}  {per}")


def main() -> None:
    print("CPU time is shown besides wall time: other jobs on the machine inflate the latter.")
    print(f"{'case':<60s} pts     wall       cpu   pts/s  Newton (chord) its/pt")
    for batch in (False, True):
        tag = "batch" if batch else "plain f/jac"
        sys = rossler(batch)
        eq = cont.equilibria(sys, rossler_eq(), "a", (0.05, 0.4))
        h = eq.of_kind("H")[0]
        timed(
            f"Roessler cycles in a, 3 states, NTST 40 NCOL 4 ({tag})",
            lambda sys=sys, h=h: cont.cycles(sys, h, "a", (0.0, 10.0), max_points=200, ds_max=0.02),
        )
        sys7 = seven_state(batch)
        eq7 = cont.equilibria(sys7, np.zeros(7), "mu", (-0.2, 1.0))
        h7 = eq7.of_kind("H")[0]
        timed(
            f"7-state cycles, NTST 40 NCOL 4 ({tag})",
            lambda sys7=sys7, h7=h7: cont.cycles(
                sys7, h7, "mu", (-0.2, 100.0), max_points=200, ds_max=0.05
            ),
        )
    sys = rossler(False)
    eq = cont.equilibria(sys, rossler_eq(), "c", (0.45, 8.0))
    h = eq.of_kind("H")[0]
    timed(
        "Roessler Hopf curve in (a, c), 200 points",
        lambda: cont.hopf_curve(
            sys,
            h,
            ("c", "a"),
            {"c": (-100, 100), "a": (-5, 5)},
            max_points=200,
            ds_max=0.01,
            direction="+",
        ),
    )


if __name__ == "__main__":
    main()
