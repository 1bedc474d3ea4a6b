"""Monte Carlo samples of a mission's ``[dispersion]`` table (docs/mission-reference.md).

Reproducibility contract: the parameters of flight ``i`` depend only on ``(seed, i)``, never on
how many flights are drawn, in which chunks, on which worker or in which order. Flight ``i`` owns
one generator, ``default_rng(SeedSequence(seed, spawn_key=(i,)))`` -- the same stream as
``SeedSequence(seed).spawn(i + 1)[i]`` -- and draws one uniform variate per dispersed parameter,
in the order of the mission's ``[dispersion]`` table. Each uniform is then mapped through the
inverse CDF of its parameter's distribution (vectorised over the chunk):

- normal: ``mean + sigma * Phi^-1(u)`` (mean: the parameter's nominal value unless given);
- uniform: ``low + (high - low) * u``;
- truncated normal on ``[low, high]``: ``Phi^-1(Phi(a) + u (Phi(b) - Phi(a)))`` with
  ``a, b = (low - mean) / sigma, (high - mean) / sigma``, evaluated on the side of the mean where
  the CDF keeps its precision.

One uniform per parameter (no rejection) keeps every parameter's draw independent of the others'.
``sigma = 0`` gives exactly the nominal (or mean) value.
"""

from __future__ import annotations

import math

import numpy as np

from lhvts.errors import InputError

# Generator.random() returns k * 2**-53, k in [0, 2**53): shift by half a step into (0, 1) so that
# the inverse normal CDF stays finite (at most 8.3 sigma).
_HALF_ULP = 2.0 ** -54


def _compiled(mission_or_compiled):
    from lhvts.core.compile import Compiled, compile_mission
    if isinstance(mission_or_compiled, Compiled):
        return mission_or_compiled
    return compile_mission(mission_or_compiled)


def check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"the seed must be an integer >= 0 (got {seed!r})", key="--seed")
    return int(seed)


def uniforms(seed: int, n: int, k: int, start: int = 0) -> np.ndarray:
    """An (n, k) array of uniforms in (0, 1): row j belongs to flight ``start + j``."""
    seed = check_seed(seed)
    out = np.empty((n, k))
    for j in range(n):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(start + j,)))
        out[j] = rng.random(k)
    out += _HALF_ULP
    return out


def _truncnormal(u: np.ndarray, a: float, b: float) -> np.ndarray:
    """Standard normal restricted to [a, b], by inverse CDF."""
    from scipy.special import ndtr, ndtri
    if a > 0.0:  # upper tail: reflect, where ndtr(-x) is accurate
        return -_truncnormal(1.0 - u, -b, -a)
    pa, pb = ndtr(a), ndtr(b)
    z = ndtri(pa + u * (pb - pa))
    return np.clip(z, a, b)


def transform(dist, nominal: float, u: np.ndarray) -> np.ndarray:
    """Values of one dispersed parameter from uniforms ``u`` in (0, 1)."""
    if dist.kind == "uniform":
        return dist.low + (dist.high - dist.low) * (u - _HALF_ULP)
    centre = nominal if dist.mean is None else float(dist.mean)
    if dist.sigma == 0.0:
        return np.full(u.shape, centre)
    if dist.kind == "normal":
        from scipy.special import ndtri
        return centre + dist.sigma * ndtri(u)
    if dist.kind == "truncnormal":
        a = (dist.low - centre) / dist.sigma
        b = (dist.high - centre) / dist.sigma
        x = centre + dist.sigma * _truncnormal(u, a, b)
        return np.clip(x, dist.low, dist.high)
    raise InputError(f"unknown distribution kind {dist.kind!r}", key="dispersion")


def nominal_values(mission_or_compiled) -> dict[str, float]:
    """The nominal value of every dispersed parameter, in the table's order."""
    from lhvts.studies.batch import nominal_value
    c = _compiled(mission_or_compiled)
    return {path: nominal_value(c, path) for path, _ in c.mission.dispersion}


def sample(mission_or_compiled, n: int, seed: int, start: int = 0) -> dict[str, np.ndarray]:
    """Parameter values of flights ``start .. start + n - 1``: {path: array of n}, in the order of
    the mission's ``[dispersion]`` table. InputError if the mission has no dispersion."""
    c = _compiled(mission_or_compiled)
    m = c.mission
    if not m.dispersion:
        raise InputError("the mission has no [dispersion] table: nothing to disperse",
                         file=m.source, key="dispersion")
    n = int(n)
    if n < 0 or start < 0:
        raise InputError(f"need n >= 0 and start >= 0 (got n = {n}, start = {start})", key="-n")
    nominal = nominal_values(c)
    u = uniforms(seed, n, len(m.dispersion), start)
    out = {}
    for j, (path, dist) in enumerate(m.dispersion):
        v = transform(dist, nominal[path], u[:, j])
        if not np.all(np.isfinite(v)):  # cannot happen with validated distributions
            raise InputError("the distribution gives non-finite values", file=m.source,
                             key=f'dispersion."{path}"')
        out[path] = v
    return out


def describe(dist, nominal: float) -> str:
    """A short text of a distribution, for tables and plots."""
    if dist.kind == "uniform":
        return f"uniform [{dist.low:g}, {dist.high:g}]"
    centre = nominal if dist.mean is None else dist.mean
    text = f"normal {centre:g} +- {dist.sigma:g}"
    if dist.kind == "truncnormal":
        lo = "-inf" if math.isinf(dist.low) else f"{dist.low:g}"
        hi = "inf" if math.isinf(dist.high) else f"{dist.high:g}"
        text += f" in [{lo}, {hi}]"
    return text
