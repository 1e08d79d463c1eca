"""The Jacobian a Hopf or fold system keeps for its latest point."""

import numpy as np
import pytest

from shimmylib.continuation._systems import _LastJacobian


class _Counting:
    def __init__(self):
        self.calls = 0

    def jac(self, x, p):
        self.calls += 1
        return np.outer(x, x) * p["a"]


def test_the_same_point_is_evaluated_once_and_a_new_one_again():
    holder = _LastJacobian()
    holder.sys = _Counting()
    x = np.array([1.0, 2.0])
    J1 = holder.jac_at(x, {"a": 2.0})
    J2 = holder.jac_at(x.copy(), {"a": 2.0})
    assert J2 is J1 and holder.sys.calls == 1
    np.testing.assert_array_equal(holder.jac_at(x, {"a": 3.0}), 3.0 * np.outer(x, x))
    holder.jac_at(x + 1e-15, {"a": 3.0})
    assert holder.sys.calls == 3
    with pytest.raises(ValueError):
        J1[0, 0] = 0.0  # shared by its callers: read-only


def test_second_derivatives_in_one_batch_equal_the_name_by_name_route():
    """A generated model takes the state and parameter steps in one batch; the result
    is that of jac_dirs, jac_pdir and jac_p called one by one."""
    import shimmylib as sl
    from shimmylib.continuation._systems import jac_dirs, jac_pdir, second_derivatives

    m = sl.trailing_wheel("mct", lateral=True).replace(e=0.2)
    rng = np.random.default_rng(1)
    x = 1e-2 * rng.normal(size=m.n)
    p = dict(m.params)
    vs = [rng.normal(size=m.n), rng.normal(size=m.n)]
    names = ["e", "k_psi"]
    H, dJ, fp = second_derivatives(m, x, p, vs, names)
    for a, b in zip(H, jac_dirs(m, x, p, vs), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10 * np.abs(b).max())
    for j, nm in enumerate(names):
        ref = jac_pdir(m, x, p, nm)
        np.testing.assert_allclose(dJ[j], ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())
        np.testing.assert_allclose(fp[j], m.jac_p(x, p, nm), rtol=1e-13, atol=1e-13)
