"""The forced periodic response of a tyre driven by a harmonic wheel-centre motion.

Two solvers of the same problem (the wheel-centre motion of eq. 3.6 and a
tyre-only model, :mod:`shimmylib.tyres.protocol`):

* :mod:`~shimmylib.periodic.fourier`: Fourier collocation, spectrally
  accurate for smooth, mildly nonlinear responses (and for the delayed string
  models);
* :mod:`~shimmylib.periodic.radau`: Radau IIA collocation in time with exact
  Jacobians, for stiff and strongly saturating tyres.

Both sit behind one front, :func:`solve_periodic` on a :class:`PeriodicProblem`,
returning one :class:`PeriodicSolution`.
"""

from .solve import METHODS, PeriodicProblem, PeriodicSolution, solve_periodic

__all__ = ["METHODS", "PeriodicProblem", "PeriodicSolution", "solve_periodic"]
