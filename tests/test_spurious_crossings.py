"""A torus crossing that only a coarse mesh sees is not reported, and the branch says so.

On 30 uniform intervals the cycle branch of mct along the yaw stiffness (e = 0.1 m,
150 km/h) meets a complex multiplier pair on the unit circle near k_psi = 17 kNm/rad:
the contact patch's fast lateral mode, which Gauss collocation maps near the circle
when the mesh does not resolve it. On twice the intervals the pair lies far inside.
"""

import dataclasses

from shimmylib.thesis import cycle_bifurcations as cb


def test_an_unresolved_mode_gives_no_ns_point_but_a_note():
    case = dataclasses.replace(cb.SWEEP[1], ntst=30, bounds=(15e3, 40e3))
    (br,) = cb.run_case(case).branches
    assert not br.of_kind("NS") and not br.of_kind("PD")
    (note,) = [n for n in br.notes if n.startswith("NS point on 30 mesh intervals")]
    assert "on 60 intervals its multiplier lies" in note and "k_psi = 170" in note
