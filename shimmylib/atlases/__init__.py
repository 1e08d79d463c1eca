"""Atlases of many designs: shimmy quantities over a table of parameter sets, on Dask.

>>> import shimmylib as sl
>>> designs = sl.monte_carlo({"k_psi": sl.Tolerance(10), "e": {"uniform": (0.1, 0.3)}},
...                          n=200, seed=1)                      # doctest: +SKIP
>>> table = sl.atlas(designs, ["critical_speed", "modes"])      # doctest: +SKIP

* :mod:`.designs`: the tables of designs (:func:`full_factorial`,
  :func:`latin_hypercube`, :func:`monte_carlo` and its distributions);
* :mod:`.quantities`: what is computed per design, and how;
* :mod:`.run`: :func:`atlas`, the scheduling on dask.distributed (or serially),
  and what a cluster needs installed;
* :mod:`.store`: the Parquet store that lets an interrupted atlas resume.

Importing this package imports neither dask nor the models; both load when
an atlas runs.

``shimmylib.atlas`` is the function :func:`atlas` of this package.
"""

from .designs import Normal, Tolerance, Uniform, full_factorial, latin_hypercube, monte_carlo
from .quantities import DEFAULT_CYCLES, DEFAULT_RANGES, QUANTITIES, AtlasSpec
from .run import AtlasProgress, atlas, prepare_worker, run_batch
from .store import design_key, read_store

__all__ = [
    "DEFAULT_CYCLES",
    "DEFAULT_RANGES",
    "QUANTITIES",
    "AtlasProgress",
    "AtlasSpec",
    "Normal",
    "Tolerance",
    "Uniform",
    "atlas",
    "design_key",
    "full_factorial",
    "latin_hypercube",
    "monte_carlo",
    "prepare_worker",
    "read_store",
    "run_batch",
]
