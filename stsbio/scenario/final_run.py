"""The thesis's final runs (3.4): effort the only term, every other measure held.

"These measures [effort] were the only non-zero term in all final runs of the
simulations."  A scenario with ::

    [final]
    hold = true          # every measure but the effort ones is held at its start
    hold_factor = 10.0   # a held measure's score above its start counts this many times
    hold_margin = 0.5    # ... above its start plus this (fitness units)
    hold_tolerance = 0.02  # ... and this fraction of its start's score, that is

scores a candidate as the sum of its effort measures' scores (``Measure.effort``: cubed
activation, motor torque, Wang2012) plus, for every other measure, ``hold_factor`` times
the amount by which its score exceeds the score the start ([controller] init, the
template's values) has on it, plus ``hold_margin``, plus ``hold_tolerance`` times that
score.  At the start the fitness is its effort alone; a candidate that makes a penalty
worse by more than the margin pays for it many times over, and one that makes a penalty
better gains nothing for it.  So the search
minimizes effort with every task term of the solution it starts from held as a
constraint: where the thesis's penalties were met (zero) in its final runs, ours are met
at the level the earlier runs reached.

The margin is what makes that a search CMA-ES can do: our solutions' penalties are active
(the GRF peak above 1.5 BW, the seat-off after 0.9 s, ...), and a step of the mean makes
each of them better or worse about as often; with eight held at exactly their start, a
candidate that worsens none is one in 2^8, and a final run from AS_normal (population 16,
sigma 0.005) found none in 8 generations.  0.5 is a GRF peak 2.5 mN/N higher, a lean 5
deg s higher, a trunk 5 deg farther from upright: within what the report's checks read
as the same solution.  The tolerance scales it to the large terms: AS_low's arm rotation
scores 258 on each of its two seats and moves by several units a step, and with the margin
alone its final run (sigma 0.01) found no candidate better than its start in 12
generations; 2 % of it is 5.

The start's scores are computed once per objective (one more simulation in each worker;
the runs are deterministic, so every worker holds the same values).
"""
from __future__ import annotations

import math
from typing import Mapping

from .objective import measure_name

__all__ = ["held_scores"]


def held_scores(scores: Mapping[str, float], start: Mapping[str, float],
                effort_names, factor: float, margin: float = 0.0,
                tolerance: float = 0.0) -> dict:
    """Each measure's contribution to a held fitness (they sum to it): the effort measures'
    scores as they are, every other one ``factor`` times its excess over its ``start``
    score plus ``margin`` plus ``tolerance`` times that score."""
    effort_names = set(effort_names)
    out = {}
    for key, score in scores.items():
        if measure_name(key) in effort_names:
            out[key] = score
            continue
        ref = start.get(key)
        if ref is None:
            raise KeyError(f"held measure {key!r} has no score at the start")
        if not math.isfinite(score):
            out[key] = math.inf
        else:
            out[key] = factor * max(0.0, score - ref - margin - tolerance * abs(ref))
    return out
