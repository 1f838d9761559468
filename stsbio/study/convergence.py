"""Whether a shipped solution's search had converged when it stopped.

A replayed solution is the best of a CMA-ES run that stopped somewhere: on its stop
criterion (``min_progress`` over ``min_progress_window`` generations,
:func:`stsbio.optimize.cmaes.relative_progress`), at ``max_generations``, or by hand.  Only
the first is converged; the others are the best found so far, and another run from them may
change the numbers the report shows.  The report says which, beside the checks
(informational), from the run's own ``status.json``, ``history.csv`` and ``scenario.toml``.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

__all__ = ["SearchState", "search_state", "CONVERGED"]

CONVERGED = "min_progress"    # the stop reason of a converged run (stsbio.optimize.cmaes)


@dataclass(frozen=True)
class SearchState:
    generations: int           # generations run
    best_generation: int       # where its best was found
    stop_reason: Optional[str]  # "min_progress", "max_generations", ... or None (stopped by hand)
    sigma_start: float
    sigma_end: float
    progress: float            # relative improvement of the per-generation best's trend
    progress_window: int       # ... over this many last generations
    min_progress: float        # the run's stop criterion
    min_progress_window: int
    final_run: bool = False    # a final run ([final] hold: effort alone, the rest held)

    @property
    def converged(self) -> bool:
        return self.stop_reason == CONVERGED

    def describe(self) -> str:
        how = {CONVERGED: "converged", None: "stopped by hand",
               "max_generations": "stopped at its generation limit"}.get(
            self.stop_reason, f"stopped ({self.stop_reason})")
        since = self.generations - 1 - self.best_generation
        # best_generation -1: the scored start (--score-start) stayed the best
        best = (f"its start the best, none better in its {self.generations}"
                if self.best_generation < 0 else
                f"best at {self.best_generation}" + (f", none better in the {since} after it"
                                                     if since > 0 else ""))
        text = ("final run (effort alone, every other term held), " if self.final_run
                else "") + (f"last run {how} after {self.generations} generations ({best}"
                f"); sigma {self.sigma_start:.3g} -> {self.sigma_end:.3g}")
        if math.isfinite(self.progress):
            text += (f"; the trend of its generations' best over the last "
                     f"{self.progress_window}: {-100 * self.progress:+.1f} %")
        if not self.converged:
            text += (f" (converged: under {100 * self.min_progress:g} % over "
                     f"{self.min_progress_window})")
        return text


def search_state(folder, window: int = 30) -> Optional[SearchState]:
    """The search state of a run folder, or None when it has no readable ``status.json``
    and ``history.csv`` with generations in it (a solution written by hand)."""
    import pandas as pd

    from ..optimize.cmaes import relative_progress
    from ..scenario import load_scenario
    folder = Path(folder)
    try:
        status = json.loads((folder / "status.json").read_text())
        history = pd.read_csv(folder / "history.csv")
    except (OSError, ValueError):
        return None
    if history.empty or "best" not in history or "sigma" not in history:
        return None
    sc = load_scenario(folder / "scenario.toml")
    opt = sc["optimizer"]
    best = [float(b) for b in history["best"] if math.isfinite(b)]
    w = min(window, len(best))
    progress = relative_progress(best, w) if w >= 2 else math.nan
    return SearchState(
        generations=int(status["generation"]), best_generation=int(status["best_generation"]),
        stop_reason=status.get("stop_reason"), sigma_start=float(history["sigma"].iloc[0]),
        sigma_end=float(status["sigma"]), progress=progress, progress_window=w,
        min_progress=float(opt["min_progress"]),
        min_progress_window=int(opt["min_progress_window"]), final_run=sc["final"]["hold"])
