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
