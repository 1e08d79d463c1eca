"""The reproduction layer: what exists only to reproduce Ran (2016).

Chapter drivers, the thesis's case lists, ranges and figure settings, and the
printed values the book compares against. Everything here is built on the
toolkit (:mod:`shimmylib` and its packages); nothing in the toolkit imports
this package (a test enforces it), so a user's own gear never inherits a
thesis setting by accident.

Modules
-------
chapter5
    The trailing wheel studies of chapter 5: the thesis's trail range,
    the analytic Hopf and pitchfork positions of Sec. 5.1.1, the free
    response from an initial yaw angle.
tyre_baseline
    Chapter 4's tuning of the tyre models to the thesis's baseline tyre.
energy
    Chapter 3's printed energies and the Von Schlippe reference.
ch6_cycles, ch6_energy, ch6_stability
    Chapter 6 drivers (limit cycles confirmed by simulation, the energy polar
    cases of Figs. 6.4-6.6, the Hopf maps of the stability figures).
cycle_bifurcations
    The branches, meshes and checks of the page on period doubling and torus
    bifurcations along the cycles of Figs. 6.15-6.17 and beyond.
"""
