"""Analysis of a suspension model: simulation, modes, frequency responses, linear stability and
the bifurcation studies (stability maps, limit cycles) built on :mod:`shimmylib.continuation`."""
