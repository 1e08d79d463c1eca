"""Tables of designs: full factorial, Latin hypercube and Monte Carlo samples.

A *design* is one row of a pandas DataFrame whose columns are parameter
names of ``data/parameters`` (SI values, e.g. ``k_psi`` in N m/rad); whatever
a design does not give comes from the base parameter set of
:func:`shimmylib.atlas`. Every sampler checks the names against its ``base``
(default :func:`shimmylib.load_parameters`), so a misspelt name raises
:class:`~shimmylib.UnknownParameterError` naming the closest valid ones.

The random samplers take a ``seed`` and draw from
:func:`numpy.random.default_rng`, so a seed gives the same table on every
machine.

Distributions of :func:`monte_carlo`, one per parameter:

* :class:`Tolerance` ``(percent, shape="uniform")``: a spread stated in % of
  the base value. ``"uniform"`` draws from ``base * (1 +- percent/100)``;
  ``"normal"`` reads the tolerance as three standard deviations and cuts the
  normal off at the tolerance.
* :class:`Normal` ``(mean, std, low=None, high=None)``: a normal distribution,
  truncated to ``[low, high]`` when bounds are given.
* :class:`Uniform` ``(low, high)``.

Each may also be written as a dict: ``{"tolerance": 10}``,
``{"tolerance": 10, "shape": "normal"}``, ``{"normal": (mean, std)}``,
``{"normal": (mean, std), "bounds": (low, high)}``, ``{"uniform": (low, high)}``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.special import ndtr, ndtri

from ..parameters import ParameterSet, load_parameters

__all__ = [
    "Normal",
    "Tolerance",
    "Uniform",
    "full_factorial",
    "latin_hypercube",
    "monte_carlo",
]


def _base(base: ParameterSet | None) -> ParameterSet:
    if base is None:
        return load_parameters()
    if not isinstance(base, ParameterSet):
        raise TypeError(
            f"base must be a ParameterSet (e.g. shimmylib.load_parameters()), "
            f"not {type(base).__name__}"
        )
    return base


def _check_names(names, base: ParameterSet) -> None:
    for name in names:
        base.entry(name)  # UnknownParameterError with the closest names


def _finite(name: str, what: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} of {name} = {value!r} is not a number") from None
    if not math.isfinite(v):
        raise ValueError(f"{what} of {name} = {v!r} is not a finite number")
    return v


# ----------------------------------------------------------------------------- distributions
@dataclass(frozen=True)
class Tolerance:
    """A spread in % of the base value.

    Parameters
    ----------
    percent : float
        The tolerance, e.g. 10 for +-10 %.
    shape : {"uniform", "normal"}
        ``"uniform"``: every value in ``base * (1 +- percent/100)`` equally
        likely; ``"normal"``: a normal of standard deviation ``percent/3`` %
        of the base value, cut off at the tolerance.
    """

    percent: float
    shape: str = "uniform"

    def __post_init__(self):
        p = _finite("a Tolerance", "the percentage", self.percent)
        if p < 0:
            raise ValueError(f"a tolerance of {p:g} %: the percentage cannot be negative")
        if self.shape not in ("uniform", "normal"):
            raise ValueError(f"Tolerance shape {self.shape!r}: must be 'uniform' or 'normal'")

    def resolve(self, name: str, base_value: float) -> Uniform | Normal:
        """The distribution around ``base_value`` (SI)."""
        half = abs(base_value) * self.percent / 100.0
        lo, hi = base_value - half, base_value + half
        if self.shape == "uniform":
            return Uniform(lo, hi)
        return Normal(base_value, half / 3.0, lo, hi)


@dataclass(frozen=True)
class Normal:
    """A normal distribution, truncated to ``[low, high]`` if bounds are given (SI values)."""

    mean: float
    std: float
    low: float | None = None
    high: float | None = None

    def __post_init__(self):
        _finite("a Normal", "the mean", self.mean)
        s = _finite("a Normal", "the standard deviation", self.std)
        if s < 0:
            raise ValueError(f"Normal std = {s:g}: a standard deviation cannot be negative")
        lo = -math.inf if self.low is None else float(self.low)
        hi = math.inf if self.high is None else float(self.high)
        if not lo < hi:
            raise ValueError(f"Normal bounds ({lo:g}, {hi:g}): low must be below high")
        if s == 0 and not lo <= self.mean <= hi:
            raise ValueError(f"Normal mean {self.mean:g} with std 0 lies outside its bounds")

    def resolve(self, name: str, base_value: float) -> Normal:
        return self

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` draws; the truncation by inverse CDF (no rejection loop)."""
        u = rng.random(n)
        if self.std == 0:
            return np.full(n, float(self.mean))
        lo = -math.inf if self.low is None else (self.low - self.mean) / self.std
        hi = math.inf if self.high is None else (self.high - self.mean) / self.std
        a, b = ndtr(lo), ndtr(hi)
        x = self.mean + self.std * ndtri(a + u * (b - a))
        if self.low is None and self.high is None:
            return x
        return np.clip(x, self.low, self.high)  # rounding at the cut-off only


@dataclass(frozen=True)
class Uniform:
    """Uniform on ``[low, high]`` (SI values)."""

    low: float
    high: float

    def __post_init__(self):
        lo = _finite("a Uniform", "the lower bound", self.low)
        hi = _finite("a Uniform", "the upper bound", self.high)
        if not lo <= hi:
            raise ValueError(f"Uniform({lo:g}, {hi:g}): low must not exceed high")

    def resolve(self, name: str, base_value: float) -> Uniform:
        return self

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return self.low + (self.high - self.low) * rng.random(n)


Distribution = Tolerance | Normal | Uniform


def _distribution(name: str, spec) -> Distribution:
    """A distribution from one of the classes or from its dict form."""
    if isinstance(spec, Tolerance | Normal | Uniform):
        return spec
    if isinstance(spec, Mapping):
        keys = set(spec)
        if "tolerance" in keys and keys <= {"tolerance", "shape"}:
            return Tolerance(spec["tolerance"], spec.get("shape", "uniform"))
        if "normal" in keys and keys <= {"normal", "bounds"}:
            mean, std = spec["normal"]
            lo, hi = spec.get("bounds", (None, None))
            return Normal(mean, std, lo, hi)
        if keys == {"uniform"}:
            lo, hi = spec["uniform"]
            return Uniform(lo, hi)
    raise ValueError(
        f"the distribution of {name} ({spec!r}) is not understood; give Tolerance(percent), "
        "Normal(mean, std, low, high), Uniform(low, high), or a dict {'tolerance': 10}, "
        "{'normal': (mean, std), 'bounds': (low, high)}, {'uniform': (low, high)}"
    )


# ----------------------------------------------------------------------------- samplers
def full_factorial(
    levels: Mapping[str, Sequence[float]], *, base: ParameterSet | None = None
) -> pd.DataFrame:
    """Every combination of the given levels, the last parameter varying fastest.

    Parameters
    ----------
    levels : mapping
        ``{name: values}`` in SI, e.g. ``{"k_psi": [30e3, 40e3], "e": [0.1, 0.2, 0.3]}``.
    base : ParameterSet, optional
        For checking the names; default :func:`shimmylib.load_parameters`.

    Returns
    -------
    pandas.DataFrame
        ``prod(len(values))`` rows, one column per name, index ``0..n-1``.
    """
    base = _base(base)
    _check_names(levels, base)
    names = list(levels)
    values = []
    for n in names:
        v = [_finite(n, "a level", x) for x in np.atleast_1d(np.asarray(levels[n], dtype=object))]
        if not v:
            raise ValueError(f"full_factorial: no levels given for {n}")
        values.append(v)
    rows = list(itertools.product(*values))
    return pd.DataFrame(rows, columns=names, dtype=float)


def latin_hypercube(
    bounds: Mapping[str, tuple[float, float]],
    n: int,
    seed: int,
    *,
    base: ParameterSet | None = None,
) -> pd.DataFrame:
    """A Latin hypercube sample: each parameter's range cut into ``n`` strata, one draw in each.

    Parameters
    ----------
    bounds : mapping
        ``{name: (low, high)}`` in SI.
    n : int
        Number of designs.
    seed : int
        Seed of :func:`numpy.random.default_rng`; the same seed gives the same table.
    base : ParameterSet, optional
        For checking the names; default :func:`shimmylib.load_parameters`.

    Returns
    -------
    pandas.DataFrame
        ``n`` rows, one column per name.
    """
    base, n, rng = _sampling(bounds, n, seed, base)
    cols = {}
    for name, rng_bounds in bounds.items():
        try:
            lo, hi = rng_bounds
        except (TypeError, ValueError):
            raise ValueError(
                f"the bounds of {name} must be (low, high), not {rng_bounds!r}"
            ) from None
        lo, hi = _finite(name, "the lower bound", lo), _finite(name, "the upper bound", hi)
        if not lo <= hi:
            raise ValueError(f"the bounds of {name} ({lo:g}, {hi:g}): low must not exceed high")
        u = (rng.permutation(n) + rng.random(n)) / n
        cols[name] = lo + (hi - lo) * u
    return pd.DataFrame(cols)


def monte_carlo(
    distributions: Mapping[str, Distribution | Mapping],
    n: int,
    seed: int,
    *,
    base: ParameterSet | None = None,
) -> pd.DataFrame:
    """Random designs: each parameter drawn independently from its distribution.

    Parameters
    ----------
    distributions : mapping
        ``{name: distribution}``: a :class:`Tolerance` (% of the base value),
        :class:`Normal` or :class:`Uniform`, or their dict forms (see the
        module docstring), values in SI.
    n : int
        Number of designs.
    seed : int
        Seed of :func:`numpy.random.default_rng`; the parameters draw in the
        order given, so the same seed and order give the same table.
    base : ParameterSet, optional
        The nominal values the tolerances refer to; default
        :func:`shimmylib.load_parameters`. Use the same ``base`` in
        :func:`shimmylib.atlas`.

    Returns
    -------
    pandas.DataFrame
        ``n`` rows, one column per name.
    """
    base, n, rng = _sampling(distributions, n, seed, base)
    cols = {}
    for name, spec in distributions.items():
        dist = _distribution(name, spec).resolve(name, base[name])
        cols[name] = dist.sample(rng, n)
    return pd.DataFrame(cols)


def _sampling(names, n, seed, base: ParameterSet | None):
    """What every sampler checks first: the names, the count; and its generator."""
    base = _base(base)
    _check_names(names, base)
    return base, _count(n), np.random.default_rng(seed)


def _count(n) -> int:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ValueError(f"the number of designs must be a positive integer, not {n!r}")
    return int(n)
