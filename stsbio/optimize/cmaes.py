"""A thin, documented driver over ``cma.CMAEvolutionStrategy`` (SCONE-style settings).

Search distribution
    The initial mean is ``x0``; the initial standard deviation of parameter ``i`` is
    ``sigma * std[i]`` (cma's ``sigma0 = sigma`` and ``CMA_stds = std``), as in SCONE
    where ``sigma`` scales each parameter's std from the .par/scenario file.
    Population ``popsize`` (default 10, the seed study's value; cma's own default is
    ``4 + floor(3 ln N)``), weighted recombination of the best half (cma's default).

Bounds (``bounds_handling``)
    ``"reflect"`` (default, as SCONE): cma samples without bounds (the *genotype*);
    each sample is reflected into ``[lower, upper]`` (mirrored at the violated bound,
    repeatedly for samples more than a box width away) and the reflected point is
    evaluated; cma is told the fitness together with its own, unreflected sample.
    Reflection is thus a genotype-to-phenotype map; the reported mean is the
    reflected genotype mean (always inside the box).  Telling cma the reflected points
    instead was tried and fails when the optimum lies on a bound (step size grows
    without end), so it is not offered.
    ``"transform"``: cma's own ``BoundTransform``, the same idea with a smoothed
    (piecewise quadratic) periodic map.

Randomness
    cma samples with its option ``randn``; :class:`CMAES` gives it the ``randn`` of
    its own ``np.random.RandomState(seed)`` (the same numbers cma's ``seed`` option
    would give), which travels inside the pickled cma object.  (Pickling a cma object
    that uses the default ``np.random.randn`` silently detaches it from the global RNG
    onto a copy of the global state *at pickling time*, which breaks exact resume.)
    For the few places where cma calls ``np.random`` directly, :class:`CMAES` also
    swaps its own global-RNG state in around every cma call.  Several optimizations
    can thus be interleaved (a batch of seeds) and each stays reproducible, and the
    caller's ``np.random`` state is left alone.

Stopping (:meth:`CMAES.stop_reason`)
    ``max_generations``; ``min_progress`` over ``min_progress_window`` generations (see
    :func:`relative_progress`); and, if ``cma_stops`` is true, cma's own termination
    criteria (tolfun, tolx, stagnation, ...) except ``maxiter``/``tolflatfitness``,
    which this driver disables (failed candidates get near-equal penalties and must
    not end a run).  ``cma_options`` is passed through last and overrides everything.
"""
from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

__all__ = ["CMAESSettings", "CMAES", "reflect", "relative_progress", "theil_sen"]


@dataclass
class CMAESSettings:
    """Settings of one CMA-ES run (SCONE's ``CmaOptimizer`` names where they exist)."""

    popsize: int = 10
    sigma: float = 1.0
    seed: int = 1
    max_generations: int = 1000
    min_progress: float = 1e-4
    min_progress_window: int = 500
    bounds_handling: str = "reflect"  # or "transform"
    max_errors: int | None = None  # stop after this many faulty evaluations (None: never)
    penalty: float = 1e6
    cma_stops: bool = True
    cma_options: dict[str, Any] = field(default_factory=dict)
    #: also evaluate the start point ``x0`` with generation 0 (one extra evaluation, not
    #: told to CMA-ES): it is the run's best, generation -1, until a candidate beats it, so
    #: a warm-started run never ends above its start (CMA-ES itself only scores samples)
    score_start: bool = False

    def __post_init__(self):
        if self.popsize < 2:
            raise ValueError(f"popsize must be >= 2, got {self.popsize}")
        if not self.sigma > 0:
            raise ValueError(f"sigma must be > 0, got {self.sigma}")
        if self.bounds_handling not in ("reflect", "transform"):
            raise ValueError(f"bounds_handling must be 'reflect' or 'transform', got {self.bounds_handling!r}")
        if self.min_progress_window < 2:
            raise ValueError(f"min_progress_window must be >= 2, got {self.min_progress_window}")


def reflect(x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Reflect ``x`` into ``[lower, upper]`` elementwise (infinite bounds allowed)."""
    x = np.array(x, dtype=float)
    lo_only = np.isfinite(lower) & ~np.isfinite(upper)
    hi_only = ~np.isfinite(lower) & np.isfinite(upper)
    both = np.isfinite(lower) & np.isfinite(upper)
    x[lo_only] = lower[lo_only] + np.abs(x[lo_only] - lower[lo_only])
    x[hi_only] = upper[hi_only] - np.abs(upper[hi_only] - x[hi_only])
    if both.any():
        lo, hi = lower[both], upper[both]
        width = hi - lo
        safe = np.where(width > 0, width, 1.0)
        t = np.mod(x[both] - lo, 2.0 * safe)
        y = lo + np.where(t <= safe, t, 2.0 * safe - t)
        x[both] = np.where(width > 0, np.clip(y, lo, hi), lo)
    return x


def theil_sen(y: Sequence[float]) -> tuple[float, float]:
    """Robust line through ``y`` over ``t = 0..n-1``: (slope, intercept) by Theil-Sen
    (median of pairwise slopes; intercept = median(y - slope t))."""
    y = np.asarray(y, dtype=float)
    n = y.size
    t = np.arange(n, dtype=float)
    i, j = np.triu_indices(n, k=1)
    slope = float(np.median((y[j] - y[i]) / (j - i)))
    return slope, float(np.median(y - slope * t))


def relative_progress(best: Sequence[float], window: int) -> float:
    """Relative improvement over the last ``window`` generations of a robust trend of
    the per-generation best fitness: ``-slope * (window - 1) / |trend at window start|``.

    Positive while improving (minimization); ``inf`` until ``window`` values exist.
    A run stops when this falls below ``min_progress``.
    """
    if len(best) < window:
        return math.inf
    slope, start = theil_sen(best[-window:])
    return -slope * (window - 1) / max(abs(start), 1e-300)


def _as_vector(v: Any, n: int, fill: float, what: str) -> np.ndarray:
    if v is None:
        return np.full(n, fill)
    a = np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy() if np.ndim(v) == 0 else np.asarray(v, dtype=float)
    if a.shape != (n,):
        raise ValueError(f"{what} has {a.size} values, expected {n} (one per parameter)")
    return a


@contextmanager
def _numpy_global_rng(state: dict):
    """Install ``state`` in ``np.random`` for the block, then save it back into ``state``."""
    outer = np.random.get_state()
    np.random.set_state(state["rng"])
    try:
        yield
    finally:
        state["rng"] = np.random.get_state()
        np.random.set_state(outer)


class CMAES:
    """One CMA-ES search: ``ask()`` candidates, ``tell(candidates, fitness)``.

    ``x0``: initial mean; ``std``: per-parameter initial std (default 1; must be > 0);
    ``lower``/``upper``: bounds (None or +-inf for none).  ``x0`` is reflected into the
    bounds if outside (``self.x0``: the start as searched).
    """

    def __init__(self, x0, std=None, lower=None, upper=None, settings: CMAESSettings | None = None):
        import cma

        self.settings = s = settings or CMAESSettings()
        x0 = np.asarray(x0, dtype=float).ravel()
        n = self.n = x0.size
        if n < 1:
            raise ValueError("x0 is empty")
        self.std = _as_vector(std, n, 1.0, "std")
        if not np.all(np.isfinite(self.std) & (self.std > 0)):
            raise ValueError("every std must be finite and > 0")
        self.lower = _as_vector(lower, n, -np.inf, "lower")
        self.upper = _as_vector(upper, n, np.inf, "upper")
        if np.any(self.lower > self.upper):
            raise ValueError(f"lower > upper for parameters {np.flatnonzero(self.lower > self.upper).tolist()}")
        self.has_bounds = bool(np.any(np.isfinite(self.lower) | np.isfinite(self.upper)))
        x0 = self.x0 = reflect(x0, self.lower, self.upper)
        opts: dict[str, Any] = {
            "popsize": s.popsize, "seed": math.nan, "randn": np.random.RandomState(s.seed).randn,
            "CMA_stds": self.std.tolist(),
            "verbose": -9, "verb_log": 0, "verb_disp": 0, "maxiter": math.inf, "tolflatfitness": 10**9,
        }
        if self.has_bounds and s.bounds_handling == "transform":
            opts["bounds"] = [self.lower.tolist(), self.upper.tolist()]
        opts.update(s.cma_options)
        self._asked: list[np.ndarray] | None = None
        self._rng: dict = {"rng": np.random.RandomState(s.seed + 1).get_state()}
        with _numpy_global_rng(self._rng):
            self.es = cma.CMAEvolutionStrategy(x0, s.sigma, opts)

    # --- the loop -------------------------------------------------------------------
    @property
    def _reflecting(self) -> bool:
        return self.has_bounds and self.settings.bounds_handling == "reflect"

    def ask(self) -> list[np.ndarray]:
        """The next population, inside the bounds (the points to evaluate)."""
        with _numpy_global_rng(self._rng):
            self._asked = [np.asarray(x, dtype=float) for x in self.es.ask()]
        if self._reflecting:
            return [reflect(x, self.lower, self.upper) for x in self._asked]
        return [x.copy() for x in self._asked]

    def tell(self, fitness: Sequence[float]) -> None:
        """Update the distribution with the fitness of the last ``ask()``'s points
        (same order, all finite)."""
        fitness = [float(f) for f in fitness]
        if self._asked is None or len(fitness) != len(self._asked):
            raise ValueError("tell() needs one fitness value per point of the preceding ask()")
        if not all(math.isfinite(f) for f in fitness):
            raise ValueError("CMAES.tell needs finite fitness values; penalize faults first")
        with _numpy_global_rng(self._rng):
            self.es.tell(self._asked, fitness)
        self._asked = None

    # --- read-outs ------------------------------------------------------------------
    @property
    def generation(self) -> int:
        """Generations told so far."""
        return int(self.es.countiter)

    @property
    def evaluations(self) -> int:
        return int(self.es.countevals)

    @property
    def sigma(self) -> float:
        return float(self.es.sigma)

    @property
    def mean(self) -> np.ndarray:
        """The distribution mean in parameter space (inside the bounds)."""
        m = np.asarray(self.es.result.xfavorite, dtype=float)
        return reflect(m, self.lower, self.upper) if self._reflecting else m

    @property
    def stds(self) -> np.ndarray:
        """Current per-parameter standard deviations (sigma * CMA_stds * sqrt(diag C))."""
        return np.asarray(self.es.result.stds, dtype=float)

    def distances(self) -> np.ndarray:
        """Each point of the last ``ask()``: its RMS distance from the mean in units of
        the current per-parameter stds (in cma's search space)."""
        if self._asked is None:
            raise RuntimeError("distances() needs a preceding ask()")
        m, sd = np.asarray(self.es.result.xfavorite, dtype=float), np.maximum(self.stds, 1e-300)
        return np.array([float(np.sqrt(np.mean(((x - m) / sd) ** 2))) for x in self._asked])

    def stop_reason(self, best_history: Sequence[float]) -> str | None:
        """Why the run should stop now, or None (``best_history``: per-generation best)."""
        s = self.settings
        if self.generation >= s.max_generations:
            return "max_generations"
        if s.min_progress > 0 and relative_progress(best_history, s.min_progress_window) < s.min_progress:
            return "min_progress"
        if s.cma_stops:
            stops = {k: v for k, v in self.es.stop().items() if k not in ("maxiter", "tolflatfitness")}
            if stops:
                return "cma:" + ",".join(sorted(stops))
        return None

    # --- state for checkpoints --------------------------------------------------------
    def state(self) -> dict:
        """Everything needed to continue exactly: the cma object (with its RNG) and the
        global-RNG state (pickle both together)."""
        return {"es": self.es, "rng": self._rng["rng"]}

    def restore(self, state: dict) -> None:
        self.es = state["es"]
        self._rng = {"rng": state["rng"]}
        self._asked = None
